// Wall anchors: the lattice points of the layer just outside a wall's fluid region (Section 3.6).
#include "wall_anchors.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <set>
#include <tuple>

using namespace tfsi;

namespace {

config::WallSpec tube(double radius, double length, double thickness) {
  config::WallSpec w;
  w.name = "tube";
  w.fluid_region.emplace();
  w.fluid_region->type = config::ShapeType::Cylinder;
  w.fluid_region->base = {0, 0, 0};
  w.fluid_region->axis = {length, 0, 0};
  w.fluid_region->radius = radius;
  w.thickness = thickness;
  return w;
}

double radial(const double* p) { return std::hypot(p[1], p[2]); }

}  // namespace

TEST_CASE("tube anchors: outside the fluid, inside the layer, and the whole layer", "[anchors]") {
  const double d = 0.001, R = 0.00635, L = 0.02, t = 3 * d;
  const std::vector<double> a = engine::make_wall_anchors(tube(R, L, t), d);
  REQUIRE(a.size() % 3 == 0);
  REQUIRE(a.size() > 0);
  std::set<std::tuple<long, long, long>> ids;
  for (std::size_t i = 0; i < a.size(); i += 3) {
    const double* p = &a[i];
    const bool in_x = p[0] >= 0 && p[0] <= L;
    // Outside the fluid: beyond the radius, or beyond an end cap.
    CHECK((radial(p) > R || !in_x));
    // Within t of a lattice point inside: at most t outside the radius (and the caps).
    CHECK(radial(p) <= R + t + 1e-12);
    CHECK(p[0] >= -t - 1e-12);
    CHECK(p[0] <= L + t + 1e-12);
    // On the lattice (i + 1/2) d.
    for (int k = 0; k < 3; ++k) CHECK(std::fabs(p[k] / d - 0.5 - std::round(p[k] / d - 0.5)) < 1e-9);
    ids.emplace(std::lround(p[0] / d - 0.5), std::lround(p[1] / d - 0.5), std::lround(p[2] / d - 0.5));
  }
  CHECK(ids.size() == a.size() / 3);  // no duplicates
  // Complete: every lattice point of the radial shell R < r <= R + t - sqrt(3) d (away from the caps) is an
  // anchor (its nearest inside lattice point is closer than t).
  long shell = 0;
  for (long i = 3; i < static_cast<long>(L / d) - 3; ++i)
    for (long j = -12; j <= 12; ++j)
      for (long k = -12; k <= 12; ++k) {
        const double p[3] = {(i + 0.5) * d, (j + 0.5) * d, (k + 0.5) * d};
        if (radial(p) > R && radial(p) <= R + t - std::sqrt(3.0) * d) {
          ++shell;
          CHECK(ids.count({i, j, k}) == 1);
        }
      }
  CHECK(shell > 100);
}

TEST_CASE("anchors only inside the wall's region; thicker layers hold more", "[anchors]") {
  const double d = 0.001, R = 0.00635, L = 0.02;
  config::WallSpec w = tube(R, L, 3 * d);
  const std::size_t all = engine::make_wall_anchors(w, d).size() / 3;
  w.region = config::ShapeSpec{};
  w.region->type = config::ShapeType::Box;
  w.region->min = {0.005, -1, -1};
  w.region->max = {0.010, 1, 0};  // the lower half of a 5 mm stretch
  const std::vector<double> a = engine::make_wall_anchors(w, d);
  REQUIRE(a.size() > 0);
  for (std::size_t i = 0; i < a.size(); i += 3) {
    CHECK(a[i] >= 0.005);
    CHECK(a[i] <= 0.010);
    CHECK(a[i + 2] <= 0.0);
  }
  // About a quarter of the lateral wall of a 5 mm stretch (of 20 mm + the caps) and half its circumference.
  CHECK(a.size() / 3 < all / 6);
  w.region.reset();
  w.thickness = 2 * d;
  CHECK(engine::make_wall_anchors(w, d).size() / 3 < all);
}
