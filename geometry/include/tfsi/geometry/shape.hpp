#pragma once
// Geometric primitives for particle clouds and per-particle parameter regions: box, cylinder,
// sphere and their unions / intersections / differences (e.g. the Tobin clot = cylinder & cylinder).
#include <array>
#include <memory>
#include <vector>

namespace tfsi::geometry {

using Vec3 = std::array<double, 3>;

class Shape {
 public:
  static Shape box(const Vec3& lo, const Vec3& hi);
  // Finite cylinder between the axis end points a and b.
  static Shape cylinder(const Vec3& a, const Vec3& b, double radius);
  static Shape sphere(const Vec3& centre, double radius);
  // Intersection of two cylinders of radius r and length len centred at c, axes along e1 and e2
  // (the Tobin clot: paper Fig. 10(b)).
  static Shape orthogonal_cylinders(const Vec3& c, const Vec3& e1, const Vec3& e2, double radius, double len);

  Shape operator|(const Shape& o) const;  // union
  Shape operator&(const Shape& o) const;  // intersection
  Shape operator-(const Shape& o) const;  // difference

  bool contains(const Vec3& p) const;
  // Axis-aligned bounding box (conservative).
  void bounds(Vec3& lo, Vec3& hi) const;

  struct Node;

 private:
  explicit Shape(std::shared_ptr<const Node> n) : node_(std::move(n)) {}
  std::shared_ptr<const Node> node_;
};

// Points of the lattice origin + (i + 1/2, j + 1/2, k + 1/2) dp (cell centres of a grid of spacing dp
// anchored at origin, e.g. the pMesh) that lie inside the shape; interleaved x0 y0 z0 x1 ...
std::vector<double> lattice_points(const Shape& shape, double dp, const Vec3& origin = {0.0, 0.0, 0.0});

}  // namespace tfsi::geometry
