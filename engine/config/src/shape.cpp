#include "tfsi/config/run_config.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tfsi::config {

namespace {
constexpr double kPi = 3.14159265358979323846;
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
}  // namespace

bool contains(const ShapeSpec& s, const Vec3& p) {
  switch (s.type) {
    case ShapeType::Box:
      for (int i = 0; i < 3; ++i) {
        if (p[i] < s.min[i] || p[i] > s.max[i]) return false;
      }
      return true;
    case ShapeType::Sphere: {
      const Vec3 d = sub(p, s.centre);
      return dot(d, d) <= s.radius * s.radius;
    }
    case ShapeType::Cylinder: {
      // Axial coordinate t in [0, 1] along axis, radial distance <= radius.
      const Vec3 d = sub(p, s.base);
      const double aa = dot(s.axis, s.axis);
      const double t = dot(d, s.axis) / aa;
      if (t < 0.0 || t > 1.0) return false;
      const double radial2 = dot(d, d) - t * t * aa;
      return radial2 <= s.radius * s.radius;
    }
    case ShapeType::Intersection:
      return std::all_of(s.children.begin(), s.children.end(), [&](const ShapeSpec& c) { return contains(c, p); });
    case ShapeType::Union:
      return std::any_of(s.children.begin(), s.children.end(), [&](const ShapeSpec& c) { return contains(c, p); });
  }
  return false;
}

Aabb bounding_box(const ShapeSpec& s) {
  Aabb b;
  switch (s.type) {
    case ShapeType::Box:
      b.min = s.min;
      b.max = s.max;
      return b;
    case ShapeType::Sphere:
      for (int i = 0; i < 3; ++i) {
        b.min[i] = s.centre[i] - s.radius;
        b.max[i] = s.centre[i] + s.radius;
      }
      return b;
    case ShapeType::Cylinder: {
      // The end-cap discs have half-extent r * sqrt(1 - (a_i/|a|)^2) along axis i.
      const double aa = dot(s.axis, s.axis);
      for (int i = 0; i < 3; ++i) {
        const double e = s.radius * std::sqrt(std::max(0.0, 1.0 - s.axis[i] * s.axis[i] / aa));
        const double end = s.base[i] + s.axis[i];
        b.min[i] = std::min(s.base[i], end) - e;
        b.max[i] = std::max(s.base[i], end) + e;
      }
      return b;
    }
    case ShapeType::Intersection:
    case ShapeType::Union: {
      const bool inter = s.type == ShapeType::Intersection;
      const double inf = std::numeric_limits<double>::infinity();
      b.min.fill(inter ? -inf : inf);
      b.max.fill(inter ? inf : -inf);
      for (const auto& c : s.children) {
        const Aabb cb = bounding_box(c);
        if (!inter && cb.empty()) continue;
        for (int i = 0; i < 3; ++i) {
          b.min[i] = inter ? std::max(b.min[i], cb.min[i]) : std::min(b.min[i], cb.min[i]);
          b.max[i] = inter ? std::min(b.max[i], cb.max[i]) : std::max(b.max[i], cb.max[i]);
        }
      }
      return b;
    }
  }
  return b;
}

LatticeWalk lattice_walk(const Aabb& box, double d, double max_points) {
  LatticeWalk w;
  w.spacing = d;
  if (box.empty()) return w;
  for (int k = 0; k < 3; ++k) {
    w.lo[k] = std::floor(box.min[k] / d - 0.5);
    w.n[k] = std::max(0.0, std::ceil(box.max[k] / d - 0.5) - w.lo[k] + 1.0);
  }
  if (w.empty()) return w;
  // Budget the axes from the one with the fewest points: each takes what an even split of the rest leaves.
  int order[3] = {0, 1, 2};
  std::sort(order, order + 3, [&](int a, int b) { return w.n[a] < w.n[b]; });
  double budget = std::max(1.0, max_points);
  for (int r = 0; r < 3; ++r) {
    const int k = order[r];
    const double share = std::max(1.0, std::floor(std::pow(budget, 1.0 / (3 - r)) + 1e-9));
    w.m[k] = std::min(w.n[k], share);
    budget /= w.m[k];
  }
  return w;
}

Vec3 LatticeWalk::point(double j0, double j1, double j2) const {
  const double j[3] = {j0, j1, j2};
  Vec3 p{};
  for (int k = 0; k < 3; ++k) {
    // The lattice index at the middle of the j-th of m equal parts of the axis (j itself when m == n).
    const double i = m[k] == n[k] ? j[k] : std::floor((j[k] + 0.5) * n[k] / m[k]);
    p[k] = (lo[k] + i + 0.5) * spacing;
  }
  return p;
}

Vec3 MotionSpec::velocity_at(double t) const {
  const double c = std::cos(2.0 * kPi * frequency * t + phase);
  return {velocity[0] + amplitude[0] * c, velocity[1] + amplitude[1] * c, velocity[2] + amplitude[2] * c};
}

}  // namespace tfsi::config
