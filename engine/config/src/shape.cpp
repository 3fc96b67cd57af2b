#include "tfsi/config/run_config.hpp"

#include "tfsi/geometry/surface.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tfsi::config {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

geometry::Shape to_shape(const ShapeSpec& s) {
  using geometry::Shape;
  switch (s.type) {
    case ShapeType::Box: return Shape::box(s.min, s.max);
    case ShapeType::Sphere: return Shape::sphere(s.centre, s.radius);
    case ShapeType::Cylinder: return Shape::cylinder_along(s.base, s.axis, s.radius);
    case ShapeType::Surface:
      if (!s.surface) throw std::logic_error("config: surface '" + s.file + "' was never loaded");
      return Shape::surface(s.surface);
    case ShapeType::Intersection:
    case ShapeType::Union: {
      if (s.children.empty()) throw std::logic_error("config: a combination without shapes");
      Shape out = to_shape(s.children[0]);
      for (std::size_t i = 1; i < s.children.size(); ++i)
        out = s.type == ShapeType::Union ? (out | to_shape(s.children[i])) : (out & to_shape(s.children[i]));
      return out;
    }
  }
  throw std::logic_error("config: unknown shape type");
}

bool contains(const ShapeSpec& s, const Vec3& p) { return to_shape(s).contains(p); }

Aabb bounding_box(const ShapeSpec& s) { return to_shape(s).bounding_box(); }

bool has_surface(const ShapeSpec& s) {
  if (s.type == ShapeType::Surface) return true;
  for (const auto& c : s.children)
    if (has_surface(c)) return true;
  return false;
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
