#pragma once
// Solid shapes for particle clouds, per-particle regions, clamps and walls: box, sphere, cylinder, closed
// triangulated surface, and their unions / intersections / differences (e.g. the Tobin clot = cylinder &
// cylinder). One evaluation for the whole code: the pd tests, the config and the engine all test points here.
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace tfsi::geometry {

using Vec3 = std::array<double, 3>;

// Axis-aligned box; empty() when min > max in some component (e.g. a disjoint intersection).
struct Aabb {
  Vec3 min{};
  Vec3 max{};
  bool empty() const { return min[0] > max[0] || min[1] > max[1] || min[2] > max[2]; }
};

class Surface;

class Shape {
 public:
  static Shape box(const Vec3& lo, const Vec3& hi);
  // Finite cylinder between the axis end points a and b.
  static Shape cylinder(const Vec3& a, const Vec3& b, double radius);
  // Finite cylinder from the centre of its first end cap, `base`, along `axis` (whose length is its length).
  static Shape cylinder_along(const Vec3& base, const Vec3& axis, double radius);
  static Shape sphere(const Vec3& centre, double radius);
  // Intersection of two cylinders of radius r and length len centred at c, axes along e1 and e2
  // (the Tobin clot: paper Fig. 10(b)).
  static Shape orthogonal_cylinders(const Vec3& c, const Vec3& e1, const Vec3& e2, double radius, double len);
  // The inside of a closed surface (shared, immutable: loaded once, queried by every shape that holds it).
  static Shape surface(std::shared_ptr<const Surface> s);

  Shape operator|(const Shape& o) const;  // union
  Shape operator&(const Shape& o) const;  // intersection
  Shape operator-(const Shape& o) const;  // difference

  // Is p inside (boundary included)?
  bool contains(const Vec3& p) const;
  // The same for n points x0 y0 z0 x1 ...: inside[i] = 1 or 0. Surfaces answer the whole batch at once.
  void contains(const double* xyz, std::size_t n, std::uint8_t* inside) const;
  // Smallest axis-aligned box holding the shape (exact for box, sphere, cylinder and surface; for an
  // intersection the intersection of the children's boxes, for a union their hull, for a difference the first's).
  Aabb bounding_box() const;
  void bounds(Vec3& lo, Vec3& hi) const;

  struct Node;

 private:
  explicit Shape(std::shared_ptr<const Node> n) : node_(std::move(n)) {}
  std::shared_ptr<const Node> node_;
};

}  // namespace tfsi::geometry
