// The same scene described twice: body 0 of ANALYTIC.yaml (an intersection of cylinders) and of SURFACE.yaml
// (its triangulated surface). Prints both particle counts and their differences; exits 1 unless the surface's
// particles are a subset of the analytic ones and every missing one lies within TOLERANCE of a cylinder's
// surface (the triangulation's chordal error: the facets are inscribed in the convex clot).
//   tobin_stl_compare ANALYTIC.yaml SURFACE.yaml TOLERANCE
#include "rigid_cloud.hpp"
#include "wall_anchors.hpp"
#include "tfsi/config/run_config.hpp"
#include "tfsi/geometry/surface.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>

using namespace tfsi;

namespace {
std::set<std::array<double, 3>> body_points(const config::RunConfig& c) {
  const engine::RigidCloud cloud = engine::make_rigid_cloud(c.bodies, c.particles.spacing);
  std::set<std::array<double, 3>> s;
  for (std::size_t p = 0; p < cloud.size(); ++p)
    if (cloud.body[p] == 0) s.insert({cloud.x0[3 * p], cloud.x0[3 * p + 1], cloud.x0[3 * p + 2]});
  return s;
}

// Distance from p to the nearest of the cylinder surfaces of an intersection of cylinders (their mantles).
double to_mantles(const config::ShapeSpec& s, const std::array<double, 3>& p) {
  double best = HUGE_VAL;
  for (const auto& c : s.children) {
    const double aa = c.axis[0] * c.axis[0] + c.axis[1] * c.axis[1] + c.axis[2] * c.axis[2];
    double d[3], t = 0;
    for (int k = 0; k < 3; ++k) d[k] = p[k] - c.base[k], t += d[k] * c.axis[k] / aa;
    double r2 = 0;
    for (int k = 0; k < 3; ++k) r2 += (d[k] - t * c.axis[k]) * (d[k] - t * c.axis[k]);
    best = std::min(best, std::fabs(std::sqrt(r2) - c.radius));
  }
  return best;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: tobin_stl_compare ANALYTIC.yaml SURFACE.yaml TOLERANCE\n");
    return 2;
  }
  const config::RunConfig a = config::load_run_config(argv[1]), s = config::load_run_config(argv[2]);
  const double tol = std::atof(argv[3]);
  const auto pa = body_points(a), ps = body_points(s);
  std::size_t extra = 0, missing = 0;
  double worst = 0;
  for (const auto& p : ps) extra += pa.count(p) == 0;
  for (const auto& p : pa)
    if (!ps.count(p)) {
      ++missing;
      worst = std::max(worst, to_mantles(a.bodies[0].shape, p));
    }
  bool same_anchors = true;
  for (std::size_t w = 0; w < a.walls.size(); ++w)
    same_anchors = same_anchors && engine::make_wall_anchors(a.walls[w], a.particles.spacing) ==
                                       engine::make_wall_anchors(s.walls[w], s.particles.spacing);
  const auto& surface = *s.bodies[0].shape.surface;
  std::printf("d_p %.2g mm: analytic %zu particles, STL %zu (%zu triangles, repairs: %s); %zu only analytic "
              "(within %.3g m of the surface), %zu only STL; anchors %s\n",
              a.particles.spacing * 1e3, pa.size(), ps.size(), surface.triangle_count(),
              surface.repairs().summary().c_str(), missing, worst, extra, same_anchors ? "identical" : "DIFFER");
  return extra == 0 && worst <= tol && same_anchors ? 0 : 1;
}
