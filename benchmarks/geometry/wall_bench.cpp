// Speed of wall anchors from a wall patch (one core): an open tube of ~100,000 triangles (R 3 mm, L 60 mm),
// d_p 0.2 mm, a layer of 3 d_p.
//   bench_geometry_wall [n_faces] [d_p]
// Rows, side by side in one run:
//   from the wall faces     geometry::lattice_points_beyond_wall (close the openings, AABB distance, side test)
//   from an analytic shape  engine::make_wall_anchors with the tube as a cylinder fluid_region (the lattice
//                           stencil rule: within the thickness of a lattice point inside the fluid)
// and how the two anchor sets differ (the rules differ: distance to the wall, or to the nearest fluid lattice
// point). Not a timed test.
#include "wall_anchors.hpp"
#include "tfsi/geometry/wall_layer.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <vector>

namespace {
double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }
}  // namespace

int main(int argc, char** argv) {
  const long n_faces = argc > 1 ? std::atol(argv[1]) : 100000;
  const double d = argc > 2 ? std::atof(argv[2]) : 0.2e-3, R = 3e-3, L = 60e-3, t = 3 * d;
  // n_sides x n_rings quads, two triangles each, with quads about square.
  const int n_sides = static_cast<int>(std::lround(std::sqrt(n_faces / 2.0 * 2 * M_PI * R / L)));
  const int n_rings = static_cast<int>(n_faces / (2 * n_sides));
  std::vector<double> wall;
  auto vertex = [&](int i, int j, double* p) {
    const double a = 2 * M_PI * (i % n_sides) / n_sides;
    p[0] = L * j / n_rings, p[1] = R * std::cos(a), p[2] = R * std::sin(a);
  };
  for (int j = 0; j < n_rings; ++j)
    for (int i = 0; i < n_sides; ++i) {
      double a[3], b[3], c[3], e[3];
      vertex(i, j, a), vertex(i + 1, j, b), vertex(i + 1, j + 1, c), vertex(i, j + 1, e);
      for (const double* p : {a, b, c, a, c, e}) wall.insert(wall.end(), p, p + 3);
    }
  double t0 = now();
  const std::vector<double> mesh = tfsi::geometry::lattice_points_beyond_wall(wall, d, t);
  const double t_mesh = now() - t0;

  tfsi::config::WallSpec w;
  w.name = "tube";
  w.fluid_region.emplace();
  w.fluid_region->type = tfsi::config::ShapeType::Cylinder;
  w.fluid_region->base = {0, 0, 0};
  w.fluid_region->axis = {L, 0, 0};
  w.fluid_region->radius = R;
  w.thickness = t;
  t0 = now();
  const std::vector<double> shape = tfsi::engine::make_wall_anchors(w, d);
  const double t_shape = now() - t0;

  std::set<std::array<double, 3>> a, b;
  for (std::size_t i = 0; i < mesh.size(); i += 3) a.insert({mesh[i], mesh[i + 1], mesh[i + 2]});
  for (std::size_t i = 0; i < shape.size(); i += 3) b.insert({shape[i], shape[i + 1], shape[i + 2]});
  std::size_t only_mesh = 0, only_shape = 0;
  for (const auto& p : a) only_mesh += b.count(p) == 0;
  for (const auto& p : b) only_shape += a.count(p) == 0;
  std::printf("wall: open tube R %g mm, L %g mm, %zu triangles; d_p %g mm, layer %g mm\n", R * 1e3, L * 1e3,
              wall.size() / 9, d * 1e3, t * 1e3);
  std::printf("%-36s %10s %10s\n", "method", "time (s)", "anchors");
  std::printf("%-36s %10.3f %10zu\n", "from the wall faces (signed distance)", t_mesh, mesh.size() / 3);
  std::printf("%-36s %10.3f %10zu\n", "from the analytic cylinder (stencil)", t_shape, shape.size() / 3);
  std::printf("only from the faces: %zu, only from the cylinder: %zu\n", only_mesh, only_shape);
  std::printf("target: anchors from a 100,000-face wall patch under 1 s on one core: %s\n",
              t_mesh < 1.0 ? "met" : "MISSED");
  return 0;
}
