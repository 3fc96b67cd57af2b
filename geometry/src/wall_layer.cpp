#include "tfsi/geometry/wall_layer.hpp"

#include "tfsi/geometry/lattice.hpp"
#include "tfsi/geometry/surface.hpp"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

namespace tfsi::geometry {

namespace {
using Kernel = CGAL::Simple_cartesian<double>;
using Triangle = Kernel::Triangle_3;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, std::vector<Triangle>::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

// Marks, in a bitmap over the lattice block around the wall, the points within `t` of each triangle's plane and
// inside its box grown by t: the candidates, a few times the layer's points.
std::vector<std::uint64_t> candidates(const std::vector<double>& w, const LatticeBlock& b, double t) {
  std::vector<std::uint64_t> bits((b.size() + 63) / 64);
  const double d = b.spacing;
  for (std::size_t f = 0; f + 9 <= w.size(); f += 9) {
    const double* a = &w[f];
    const double u[3] = {w[f + 3] - a[0], w[f + 4] - a[1], w[f + 5] - a[2]};
    const double v[3] = {w[f + 6] - a[0], w[f + 7] - a[1], w[f + 8] - a[2]};
    double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    const double nn = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (double& c : n) c = nn > 0 ? c / nn : 0.0;
    long lo[3], hi[3];
    for (int k = 0; k < 3; ++k) {
      const double mn = std::min({w[f + k], w[f + 3 + k], w[f + 6 + k]}) - t - b.origin[k];
      const double mx = std::max({w[f + k], w[f + 3 + k], w[f + 6 + k]}) + t - b.origin[k];
      lo[k] = std::max(0L, static_cast<long>(std::ceil(mn / d - 0.5)) - b.first[k]);
      hi[k] = std::min(b.count[k] - 1, static_cast<long>(std::floor(mx / d - 0.5)) - b.first[k]);
    }
    for (long i = lo[0]; i <= hi[0]; ++i)
      for (long j = lo[1]; j <= hi[1]; ++j)
        for (long k = lo[2]; k <= hi[2]; ++k) {
          const Vec3 p = b.point(i, j, k);
          if (nn > 0 && std::fabs(n[0] * (p[0] - a[0]) + n[1] * (p[1] - a[1]) + n[2] * (p[2] - a[2])) > t) continue;
          const std::size_t q = b.at(i, j, k);
          bits[q / 64] |= std::uint64_t{1} << (q % 64);
        }
  }
  return bits;
}
}  // namespace

std::vector<double> lattice_points_beyond_wall(const std::vector<double>& wall, double d, double thickness,
                                               const Vec3& origin) {
  if (!(d > 0.0) || !(thickness > 0.0)) throw std::invalid_argument("wall layer: spacing and thickness must be > 0");
  SurfaceOptions close_openings;
  close_openings.max_hole_fraction = std::numeric_limits<double>::infinity();
  const auto fluid = Surface::from_triangles(wall, close_openings);
  Aabb box = fluid->bounding_box();
  for (int k = 0; k < 3; ++k) box.min[k] -= thickness, box.max[k] += thickness;
  const LatticeBlock block = covering_block(box, d, origin);
  if (block.size() > (std::size_t{1} << 36))
    throw std::invalid_argument("wall layer: the wall's box holds more than 2^36 lattice points");
  const std::vector<std::uint64_t> bits = candidates(wall, block, thickness);

  std::vector<Triangle> tri;
  tri.reserve(wall.size() / 9);
  for (std::size_t t = 0; t + 9 <= wall.size(); t += 9)
    tri.emplace_back(Kernel::Point_3(wall[t], wall[t + 1], wall[t + 2]),
                     Kernel::Point_3(wall[t + 3], wall[t + 4], wall[t + 5]),
                     Kernel::Point_3(wall[t + 6], wall[t + 7], wall[t + 8]));
  Tree tree(tri.begin(), tri.end());
  tree.accelerate_distance_queries();
  const double t2 = thickness * thickness;
  std::vector<double> out;
  const std::size_t plane = static_cast<std::size_t>(block.count[1] * block.count[2]);
  for (std::size_t word = 0; word < bits.size(); ++word)
    for (std::uint64_t m = bits[word]; m; m &= m - 1) {
      const std::size_t q = 64 * word + static_cast<std::size_t>(__builtin_ctzll(m));
      const long i = static_cast<long>(q / plane), j = static_cast<long>(q % plane) / block.count[2],
                 k = static_cast<long>(q % plane) % block.count[2];
      const Vec3 p = block.point(i, j, k);
      if (fluid->contains(p)) continue;
      if (tree.squared_distance(Kernel::Point_3(p[0], p[1], p[2])) > t2) continue;
      out.insert(out.end(), p.begin(), p.end());
    }
  return out;
}

}  // namespace tfsi::geometry
