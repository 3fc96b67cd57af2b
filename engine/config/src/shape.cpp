#include "tfsi/config/run_config.hpp"

#include "tfsi/geometry/surface.hpp"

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

Vec3 MotionSpec::velocity_at(double t) const {
  const double c = std::cos(2.0 * kPi * frequency * t + phase);
  return {velocity[0] + amplitude[0] * c, velocity[1] + amplitude[1] * c, velocity[2] + amplitude[2] * c};
}

}  // namespace tfsi::config
