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

Vec3 MotionSpec::velocity_at(double t) const {
  const double c = std::cos(2.0 * kPi * frequency * t + phase);
  return {velocity[0] + amplitude[0] * c, velocity[1] + amplitude[1] * c, velocity[2] + amplitude[2] * c};
}

}  // namespace tfsi::config
