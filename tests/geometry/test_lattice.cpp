// The one lattice generator: both orders hold the same set, on the lattice (i + 1/2) d, and nothing is missed.
#include "tfsi/geometry/lattice.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <set>

using namespace tfsi::geometry;

namespace {
std::set<std::array<double, 3>> as_set(const std::vector<double>& x) {
  std::set<std::array<double, 3>> s;
  for (std::size_t i = 0; i < x.size(); i += 3) s.insert({x[i], x[i + 1], x[i + 2]});
  return s;
}
}  // namespace

TEST_CASE("lattice: lexicographic and Morton orders hold the same points, each once", "[geometry]") {
  const Shape s = Shape::cylinder_along({0.1, -0.2, 0.05}, {0.3, 0.4, -0.5}, 0.2) | Shape::sphere({0.5, 0.5, 0.5}, 0.15);
  const double d = 0.02;
  const std::vector<double> lex = lattice_points(s, d, {0, 0, 0}, LatticeOrder::Lexicographic);
  const std::vector<double> mor = lattice_points(s, d);
  REQUIRE(lex.size() == mor.size());
  CHECK(as_set(lex) == as_set(mor));
  CHECK(as_set(lex).size() == lex.size() / 3);
  CHECK(lex != mor);
  // Lexicographic: x, then y, then z increasing; every point inside and on the lattice.
  for (std::size_t i = 0; i < lex.size(); i += 3) {
    for (int k = 0; k < 3; ++k) CHECK(std::fabs(lex[i + k] / d - 0.5 - std::round(lex[i + k] / d - 0.5)) < 1e-9);
    CHECK(s.contains({lex[i], lex[i + 1], lex[i + 2]}));
    if (i > 0) CHECK(std::lexicographical_compare(lex.begin() + i - 3, lex.begin() + i, lex.begin() + i, lex.begin() + i + 3));
  }
  // Nothing missed: brute force over a box well beyond the shape.
  std::size_t n = 0;
  for (long i = -60; i < 60; ++i)
    for (long j = -60; j < 60; ++j)
      for (long k = -60; k < 60; ++k) n += s.contains({(i + 0.5) * d, (j + 0.5) * d, (k + 0.5) * d});
  CHECK(n == lex.size() / 3);
}

TEST_CASE("lattice: an origin shifts the lattice; an empty shape gives no points", "[geometry]") {
  const Shape b = Shape::box({0, 0, 0}, {1, 1, 1});
  const std::vector<double> x = lattice_points(b, 0.25, {0.1, 0.0, 0.0});
  CHECK(x.size() == 3 * 4 * 4 * 4);  // x at 0.225, 0.475, 0.725, 0.975; y and z at 0.125 .. 0.875
  CHECK(x[0] == 0.1 + 0.5 * 0.25);
  const Shape none = Shape::box({0, 0, 0}, {1, 1, 1}) & Shape::box({2, 2, 2}, {3, 3, 3});
  CHECK(none.bounding_box().empty());
  CHECK(lattice_points(none, 0.1).empty());
  CHECK_FALSE(holds_lattice_point(none, 0.1));
  CHECK_FALSE(holds_lattice_point(Shape::sphere({0, 0, 0}, 0.01), 0.1));  // between lattice points
  CHECK(holds_lattice_point(Shape::sphere({0.05, 0.05, 0.05}, 0.01), 0.1));
}

TEST_CASE("covering block: a layer of lattice points beyond the box on each side", "[geometry]") {
  const LatticeBlock b = covering_block({{0.0, -0.3, 0.12}, {1.0, 0.3, 0.13}}, 0.1);
  for (int k = 0; k < 3; ++k) CHECK(b.count[k] >= 3);
  CHECK(b.point(0, 0, 0)[0] <= 0.0 - 0.05);
  CHECK(b.point(b.count[0] - 1, 0, 0)[0] >= 1.0 + 0.05);
  CHECK(b.point(0, 0, 0)[2] <= 0.12 - 0.05);
  CHECK(b.point(0, 0, b.count[2] - 1)[2] >= 0.13 + 0.05);
  CHECK(b.size() == static_cast<std::size_t>(b.count[0] * b.count[1] * b.count[2]));
}
