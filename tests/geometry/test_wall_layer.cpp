// Wall anchors from wall faces: the lattice points beyond an open tube's wall within a thickness of it.
#include "meshes.hpp"
#include "tfsi/geometry/wall_layer.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <set>

using namespace tfsi::geometry;
namespace mesh = tfsi::geometry::test;

namespace {
const double kR = 0.005, kL = 0.02, kD = 0.0005, kT = 3 * kD;
const int kSides = 256;
const double kBase[3] = {0.0001, -0.0002, 0.0};

// The side of a closed cylinder mesh: its wall, open at both ends (what an OpenFOAM wall patch of a tube is).
std::vector<double> tube_wall() {
  const std::vector<double> c = mesh::cylinder_z(kBase, kR, kL, kSides);
  std::vector<double> side;
  for (std::size_t i = 0; i < c.size(); i += 36) side.insert(side.end(), c.begin() + i + 18, c.begin() + i + 36);
  return side;
}
}  // namespace

TEST_CASE("wall layer: beyond an open tube's wall, within the thickness (up to the chordal error)", "[geometry]") {
  const std::vector<double> x = lattice_points_beyond_wall(tube_wall(), kD, kT);
  const double chord = kR * (1 - std::cos(M_PI / kSides));
  std::set<std::array<double, 3>> got;
  for (std::size_t i = 0; i < x.size(); i += 3) got.insert({x[i], x[i + 1], x[i + 2]});
  CHECK(got.size() == x.size() / 3);
  // The exact tube: outside it (r > R, or beyond an end) and within kT of its mantle.
  auto classify = [&](const std::array<double, 3>& p, double& margin) {
    const double r = std::hypot(p[0] - kBase[0], p[1] - kBase[1]);
    const double dz = std::max({0.0, -p[2], p[2] - kL});
    const double dist = std::hypot(r - kR, dz);  // to the nearest point of the mantle (r = R, 0 <= z <= L)
    const bool outside = r > kR || dz > 0;
    margin = std::min(std::fabs(dist - kT), dz > 0 ? HUGE_VAL : std::fabs(r - kR));
    return outside && dist <= kT;
  };
  std::size_t expected = 0, wrong = 0;
  for (long i = -20; i < 20; ++i)
    for (long j = -20; j < 20; ++j)
      for (long k = -10; k < 60; ++k) {
        const std::array<double, 3> p{(i + 0.5) * kD, (j + 0.5) * kD, (k + 0.5) * kD};
        double margin = 0;
        const bool want = classify(p, margin);
        expected += want;
        if (want != (got.count(p) == 1)) {
          ++wrong;
          CHECK(margin <= chord + 1e-9);  // only at the chordal error of the polygonal tube
        }
      }
  INFO(expected << " expected anchors, " << wrong << " differ (chordal error " << chord << " m)");
  CHECK(expected > 10000);
  CHECK(wrong < expected / 200);
  for (const auto& p : got) CHECK(std::fabs(p[2] - kL / 2) < kL / 2 + kT + kD);  // nothing far beyond the ends
}

TEST_CASE("wall layer: independent of the faces' orientation and order; lexicographic output", "[geometry]") {
  const std::vector<double> w = tube_wall();
  const std::vector<double> x = lattice_points_beyond_wall(w, kD, kT);
  REQUIRE(!x.empty());
  for (std::size_t i = 3; i < x.size(); i += 3)
    REQUIRE(std::lexicographical_compare(x.begin() + i - 3, x.begin() + i, x.begin() + i, x.begin() + i + 3));
  std::vector<double> reordered;  // flipped normals, the faces in reverse order (as ranks' parts might come)
  const std::vector<double> f = mesh::flipped(w);
  for (std::size_t i = f.size(); i >= 9; i -= 9) reordered.insert(reordered.end(), f.begin() + i - 9, f.begin() + i);
  CHECK(lattice_points_beyond_wall(reordered, kD, kT) == x);
  // A thinner layer is a subset.
  const std::vector<double> thin = lattice_points_beyond_wall(w, kD, kD);
  CHECK(thin.size() < x.size() / 2);
}
