// Speed of the surface inside test (one core): a closed bumpy sphere of ~200,000 triangles, 10^6 lattice points.
//   bench_geometry_surface [n_triangles] [n_points]
// Rows, side by side in one run:
//   load + repair + index     Surface::from_triangles (CGAL repair, orientation, AABB tree)
//   lattice_points            the engine's path: the lattice block by planes, batched Side_of_triangle_mesh
//   point by point            Surface::contains per point (how config::contains tests regions and clamps)
//   brute-force winding no.   the generalized winding number summed over every triangle, O(n_tri) per point,
//                             on a sample (time extrapolated to all points); also its disagreements
// Not a timed test: it prints, and exits 1 only when the two answers disagree.
#include "tfsi/geometry/lattice.hpp"
#include "tfsi/geometry/surface.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

using namespace tfsi::geometry;

namespace {

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// r(theta, phi) = 1 + 0.15 sin(5 theta) cos(4 phi): a closed star-shaped surface, n_phi x n_theta quads.
std::vector<double> bumpy_sphere(int n_phi, int n_theta) {
  auto at = [&](int i, int j, double* p) {
    const double th = M_PI * j / n_theta, ph = 2 * M_PI * (i % n_phi) / n_phi;
    const double r = 1 + 0.15 * std::sin(5 * th) * std::cos(4 * ph);
    p[0] = r * std::sin(th) * std::cos(ph);
    p[1] = r * std::sin(th) * std::sin(ph);
    p[2] = r * std::cos(th);
    if (j == 0 || j == n_theta) p[0] = p[1] = 0, p[2] = j == 0 ? 1 : -1;  // one pole vertex, not n_phi close ones
  };
  std::vector<double> t;
  auto add = [&t](const double* a, const double* b, const double* c) {
    for (const double* p : {a, b, c}) t.insert(t.end(), p, p + 3);
  };
  for (int j = 0; j < n_theta; ++j)
    for (int i = 0; i < n_phi; ++i) {
      double a[3], b[3], d[3], e[3];
      at(i, j, a), at(i, j + 1, b), at(i + 1, j + 1, d), at(i + 1, j, e);
      if (j > 0) add(a, b, e);
      if (j < n_theta - 1) add(b, d, e);
    }
  return t;
}

// Generalized winding number (Jacobson et al. 2013): the solid angles of all triangles over 4 pi.
double winding_number(const std::vector<double>& t, const double* p) {
  double w = 0;
  for (std::size_t i = 0; i < t.size(); i += 9) {
    double a[3], b[3], c[3];
    for (int k = 0; k < 3; ++k) a[k] = t[i + k] - p[k], b[k] = t[i + 3 + k] - p[k], c[k] = t[i + 6 + k] - p[k];
    const double la = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    const double lb = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
    const double lc = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    const double det = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
    const double ab = a[0] * b[0] + a[1] * b[1] + a[2] * b[2], bc = b[0] * c[0] + b[1] * c[1] + b[2] * c[2];
    const double ca = c[0] * a[0] + c[1] * a[1] + c[2] * a[2];
    w += 2 * std::atan2(det, la * lb * lc + ab * lc + bc * la + ca * lb);
  }
  return w / (4 * M_PI);
}

}  // namespace

int main(int argc, char** argv) {
  const long n_tri = argc > 1 ? std::atol(argv[1]) : 200000;
  const long n_pts = argc > 2 ? std::atol(argv[2]) : 1000000;
  const int n_theta = static_cast<int>(std::lround(std::sqrt(n_tri / 4.0)));
  const std::vector<double> tri = bumpy_sphere(2 * n_theta, n_theta);

  double t0 = now();
  const auto s = Surface::from_triangles(tri);
  const double t_load = now() - t0;
  // Spacing such that the lattice block over the surface's box holds n_pts points.
  const Aabb box = s->bounding_box();
  double vol = 1;
  for (int k = 0; k < 3; ++k) vol *= box.max[k] - box.min[k];
  double d = std::cbrt(vol / n_pts);
  LatticeBlock block = covering_block(box, d);
  d *= std::cbrt(static_cast<double>(block.size()) / n_pts);
  block = covering_block(box, d);

  t0 = now();
  const std::vector<double> inside = lattice_points(Shape::surface(s), d, {0, 0, 0}, LatticeOrder::Lexicographic);
  const double t_lattice = now() - t0;

  std::vector<double> xyz;
  xyz.reserve(3 * block.size());
  for (long i = 0; i < block.count[0]; ++i)
    for (long j = 0; j < block.count[1]; ++j)
      for (long k = 0; k < block.count[2]; ++k) {
        const Vec3 p = block.point(i, j, k);
        xyz.insert(xyz.end(), p.begin(), p.end());
      }
  t0 = now();
  std::size_t n_in = 0;
  for (std::size_t q = 0; q < block.size(); ++q) n_in += s->contains({xyz[3 * q], xyz[3 * q + 1], xyz[3 * q + 2]});
  const double t_point = now() - t0;

  // The brute-force peer on every (block.size() / sample)-th point.
  const std::size_t sample = 2000, stride = block.size() / sample;
  std::size_t disagree = 0, n_sampled = 0;
  t0 = now();
  for (std::size_t q = 0; q < block.size(); q += stride, ++n_sampled) {
    const bool gwn = winding_number(tri, &xyz[3 * q]) > 0.5;
    disagree += gwn != s->contains({xyz[3 * q], xyz[3 * q + 1], xyz[3 * q + 2]});
  }
  const double t_gwn = (now() - t0) * static_cast<double>(block.size()) / n_sampled;

  std::printf("surface: %zu triangles (bumpy sphere; repairs: %s), lattice block %zu points (d = %.4g), %zu inside; "
              "enclosed volume %.5f, particles x d^3 %.5f\n",
              s->triangle_count(), s->repairs().summary().c_str(), block.size(), d, inside.size() / 3, s->enclosed_volume(),
              inside.size() / 3 * d * d * d);
  std::printf("%-34s %12s %16s\n", "method", "time (s)", "per point (us)");
  std::printf("%-34s %12.3f %16s\n", "load + repair + index", t_load, "-");
  std::printf("%-34s %12.3f %16.3f\n", "lattice_points (engine path)", t_lattice, 1e6 * t_lattice / block.size());
  std::printf("%-34s %12.3f %16.3f\n", "Surface::contains point by point", t_point, 1e6 * t_point / block.size());
  std::printf("%-34s %12.1f %16.1f   (extrapolated from %zu points; %zu disagree)\n",
              "brute-force winding number", t_gwn, 1e6 * t_gwn / block.size(), n_sampled, disagree);
  std::printf("target: inside test for 10^6 points under 2 s on one core: %s\n", t_lattice < 2.0 ? "met" : "MISSED");
  return (disagree == 0 && n_in == inside.size() / 3) ? 0 : 1;
}
