// Closed surfaces: the inside test against analytic shapes, file formats, placement, repairs and bad files.
#include "meshes.hpp"
#include "tfsi/geometry/lattice.hpp"
#include "tfsi/geometry/surface.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>

#include <unistd.h>

namespace fs = std::filesystem;
using namespace tfsi::geometry;
namespace mesh = tfsi::geometry::test;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("tfsi_test_surface_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}

using PointSet = std::set<std::array<double, 3>>;
PointSet as_set(const std::vector<double>& x) {
  PointSet s;
  for (std::size_t i = 0; i < x.size(); i += 3) s.insert({x[i], x[i + 1], x[i + 2]});
  return s;
}

std::vector<double> inside(const std::shared_ptr<const Surface>& s, double d) {
  return lattice_points(Shape::surface(s), d, {0, 0, 0}, LatticeOrder::Lexicographic);
}

double norm(const std::array<double, 3>& p, const double c[3]) {
  return std::sqrt((p[0] - c[0]) * (p[0] - c[0]) + (p[1] - c[1]) * (p[1] - c[1]) + (p[2] - c[2]) * (p[2] - c[2]));
}

const double kC[3] = {0.013, -0.021, 0.007};  // off the lattice's symmetry
const double kR = 0.4, kD = 0.02;
const int kPhi = 96, kTheta = 48;

}  // namespace

TEST_CASE("sphere STL: the lattice points inside match the analytic sphere up to the triangulation error", "[geometry]") {
  const auto s = Surface::from_triangles(mesh::sphere(kC, kR, kPhi, kTheta));
  // The triangles are inscribed: every point inside them is inside the sphere; the sphere's points they miss
  // lie within the chordal error of the surface, below r (1 - cos(sqrt(dtheta^2 + dphi^2))).
  const double dth = M_PI / kTheta, dph = 2 * M_PI / kPhi;
  const double chord = kR * (1 - std::cos(std::sqrt(dth * dth + dph * dph)));
  const PointSet got = as_set(inside(s, kD));
  const PointSet exact = as_set(lattice_points(Shape::sphere({kC[0], kC[1], kC[2]}, kR), kD));
  std::size_t missed = 0;
  for (const auto& p : got) CHECK(norm(p, kC) <= kR * (1 + 1e-6));
  for (const auto& p : exact)
    if (!got.count(p)) {
      ++missed;
      CHECK(norm(p, kC) >= kR - chord);
    }
  INFO("chordal error " << chord << " m, " << missed << " of " << exact.size() << " points in the shell");
  CHECK(missed < exact.size() / 50);
  CHECK(got.size() + missed == exact.size());
  // The enclosed volume is the polyhedron's: below the sphere's by at most the shell of the chordal error.
  const double v = 4.0 / 3.0 * M_PI * kR * kR * kR;
  CHECK(s->enclosed_volume() < v);
  CHECK(s->enclosed_volume() > v * std::pow(1 - chord / kR, 3));
  CHECK_FALSE(s->repairs().any());
}

TEST_CASE("cylinder STL: the same against the analytic cylinder", "[geometry]") {
  const double base[3] = {0.011, 0.004, -0.3}, r = 0.25, len = 0.6;
  const int n = 128;
  const auto s = Surface::from_triangles(mesh::cylinder_z(base, r, len, n));
  const double chord = r * (1 - std::cos(M_PI / n));
  const PointSet got = as_set(inside(s, kD));
  const PointSet exact =
      as_set(lattice_points(Shape::cylinder_along({base[0], base[1], base[2]}, {0, 0, len}, r), kD));
  std::size_t missed = 0;
  for (const auto& p : exact)
    if (!got.count(p)) {
      ++missed;
      CHECK(std::hypot(p[0] - base[0], p[1] - base[1]) >= r - chord);
    }
  for (const auto& p : got) CHECK(exact.count(p) == 1);
  CHECK(missed < 20);
  CHECK_FALSE(s->repairs().any());
  CHECK(s->enclosed_volume() == Approx(0.5 * n * r * r * std::sin(2 * M_PI / n) * len).epsilon(1e-5));
}

TEST_CASE("binary STL, ASCII STL and OBJ give the same particles", "[geometry]") {
  const std::vector<double> t = mesh::sphere(kC, kR, 40, 20);
  write_stl_binary(scratch("s_bin.stl").string(), t);
  write_stl_ascii(scratch("s_ascii.stl").string(), t);
  write_obj(scratch("s.obj").string(), t);
  const std::vector<double> ref = inside(Surface::from_triangles(t), kD);
  REQUIRE(ref.size() > 3000);
  for (const char* f : {"s_bin.stl", "s_ascii.stl", "s.obj"}) {
    INFO(f);
    const auto s = Surface::from_file(scratch(f).string());
    CHECK(s->triangle_count() == t.size() / 9);
    CHECK(inside(s, kD) == ref);
  }
  std::ifstream a(scratch("s_ascii.stl"));
  std::string word;
  a >> word;
  CHECK(word == "solid");  // the writers made what they claim
  CHECK(fs::file_size(scratch("s_bin.stl")) == 84 + 50 * t.size() / 9);
}

TEST_CASE("placement: scale, then rotation about the origin, then translation", "[geometry]") {
  // A 10 x 20 x 30 mm box in a file in mm; its faces at whole multiples of d_p, half a spacing from the lattice.
  const double lo[3] = {0, 0, 0}, hi[3] = {10, 20, 30};
  write_stl_ascii(scratch("box_mm.stl").string(), mesh::box(lo, hi));
  const double d = 1e-3;
  Placement p;
  p.scale = 1e-3;
  p.rotation_axis = {0, 0, 2};  // any length
  p.rotation_angle_deg = 90;    // (x, y, z) -> (-y, x, z)
  p.translation = {0.05, -0.01, 0.002};
  const auto s = Surface::from_file(scratch("box_mm.stl").string(), p);
  // Expected: x in [0.05 - 0.02, 0.05], y in [-0.01, 0.0], z in [0.002, 0.032].
  const std::vector<double> want =
      lattice_points(Shape::box({0.03, -0.01, 0.002}, {0.05, 0.0, 0.032}), d, {0, 0, 0}, LatticeOrder::Lexicographic);
  CHECK(want.size() / 3 == 20 * 10 * 30);
  CHECK(inside(s, d) == want);
  CHECK(s->enclosed_volume() == Approx(0.02 * 0.01 * 0.03).epsilon(1e-9));
  CHECK(s->bounding_box().min[0] == Approx(0.03));
  CHECK(s->bounding_box().max[1] == Approx(0.0).margin(1e-15));
  // The rotation is right-handed: a point on +x goes to +y.
  Placement q;
  q.rotation_angle_deg = 90;
  const Vec3 y = q.apply({1, 0, 0});
  CHECK(y[0] == Approx(0).margin(1e-15));
  CHECK(y[1] == Approx(1));
}

TEST_CASE("repairs: holes, duplicates, flipped triangles, inverted normals, non-manifold edges", "[geometry]") {
  const std::vector<double> t = mesh::sphere(kC, kR, kPhi, kTheta);
  const auto closed = Surface::from_triangles(t);
  const std::vector<double> ref = inside(closed, kD);
  SECTION("small holes are closed (and counted); the particles stay those of the closed surface") {
    std::vector<double> holed;
    for (std::size_t i = 0; i < t.size(); i += 9)
      if (i / 9 % 997 != 5) holed.insert(holed.end(), t.begin() + i, t.begin() + i + 9);
    const auto s = Surface::from_triangles(holed);
    CHECK(s->repairs().holes_filled == (t.size() / 9 + 991) / 997);
    CHECK(s->repairs().hole_area > 0);
    CHECK(inside(s, kD) == ref);
    CHECK(s->enclosed_volume() == Approx(closed->enclosed_volume()).epsilon(1e-6));
  }
  SECTION("duplicated triangles (also of opposite orientation) are removed") {
    std::vector<double> dup(t);
    const std::vector<double> back = mesh::flipped(t);
    for (std::size_t i = 0; i < 200 * 9; i += 9) dup.insert(dup.end(), t.begin() + i, t.begin() + i + 9);
    for (std::size_t i = 900; i < 1800; i += 9) dup.insert(dup.end(), back.begin() + i, back.begin() + i + 9);
    const auto s = Surface::from_triangles(dup);
    CHECK(s->repairs().duplicate_or_degenerate_removed == 300);
    CHECK(s->triangle_count() == t.size() / 9);
    CHECK(inside(s, kD) == ref);
  }
  SECTION("flipped triangles and fully inverted normals are turned outward") {
    std::vector<double> mixed(t);
    const std::vector<double> back = mesh::flipped(t);
    std::mt19937 rng(7);
    for (std::size_t i = 0; i < t.size(); i += 9)
      if (rng() % 5 == 0) std::copy(back.begin() + i, back.begin() + i + 9, mixed.begin() + i);
    for (const std::vector<double>* tri : std::vector<const std::vector<double>*>{&mixed, &back}) {
      const auto s = Surface::from_triangles(*tri);
      CHECK(inside(s, kD) == ref);
      CHECK(s->enclosed_volume() == Approx(closed->enclosed_volume()).epsilon(1e-12));
      CHECK(s->repairs().any());
    }
    CHECK(Surface::from_triangles(back)->repairs().orientation_reversed);
    CHECK(Surface::from_triangles(mixed)->repairs().triangles_reoriented > t.size() / 9 / 10);
  }
  SECTION("non-manifold: two boxes sharing an edge, and a stray fin triangle on the sphere") {
    const double a0[3] = {0, 0, 0}, a1[3] = {0.2, 0.2, 0.2}, b0[3] = {0.2, 0.2, 0}, b1[3] = {0.4, 0.4, 0.2};
    std::vector<double> two = mesh::box(a0, a1);
    const std::vector<double> second = mesh::box(b0, b1);
    two.insert(two.end(), second.begin(), second.end());
    const auto s = Surface::from_triangles(two);
    const Shape both = Shape::box({0, 0, 0}, {0.2, 0.2, 0.2}) | Shape::box({0.2, 0.2, 0}, {0.4, 0.4, 0.2});
    CHECK(inside(s, 0.01) == lattice_points(both, 0.01, {0, 0, 0}, LatticeOrder::Lexicographic));
    CHECK(s->enclosed_volume() == Approx(2 * 0.008));
    CHECK(s->repairs().non_manifold_vertices_split >= 2);

    std::vector<double> fin(t);
    const double p[3] = {t[0], t[1], t[2]}, q[3] = {t[3], t[4], t[5]}, out[3] = {kC[0], kC[1], kC[2] + 2 * kR};
    mesh::add_triangle(fin, p, q, out);  // a third triangle on the edge pq, sticking out of the sphere
    const auto f = Surface::from_triangles(fin);
    CHECK(inside(f, kD) == ref);
    CHECK(f->enclosed_volume() == Approx(closed->enclosed_volume()).epsilon(1e-9));
  }
}

TEST_CASE("bad surfaces: each a SurfaceError saying what is wrong", "[geometry]") {
  auto error_of = [](const std::string& path) -> std::string {
    try {
      Surface::from_file(path);
    } catch (const SurfaceError& e) {
      return e.what();
    }
    return "no error";
  };
  CHECK(error_of(scratch("nothing_here.stl").string()) == "surface file not found");
  std::ofstream(scratch("empty.stl")).flush();
  CHECK(error_of(scratch("empty.stl").string()) == "the file is empty");
  std::ofstream(scratch("blank.stl")) << "   \n\n";
  CHECK(error_of(scratch("blank.stl").string()) == "the file holds no triangles");
  std::ofstream(scratch("words.stl")) << "this is not a mesh at all, just some text that is long enough to be one"
                                         " binary header of eighty-four bytes and more, more and more.\n";
  CHECK(error_of(scratch("words.stl").string()).find("not a valid STL file") != std::string::npos);
  // A binary STL cut short.
  write_stl_binary(scratch("cut.stl").string(), mesh::sphere(kC, kR, 12, 6));
  fs::resize_file(scratch("cut.stl"), fs::file_size(scratch("cut.stl")) - 70);
  const std::string cut = error_of(scratch("cut.stl").string());
  CHECK(cut.find("header announces 120 triangles") != std::string::npos);
  CHECK(cut.find("truncated or corrupt") != std::string::npos);
  std::ofstream(scratch("mesh.vtk")) << "x";
  CHECK(error_of(scratch("mesh.vtk").string()).find("unknown surface format '.vtk'") != std::string::npos);
  // An open tube (no end caps): closing it would add far more than 5 % to the area.
  const double base[3] = {0, 0, 0};
  std::vector<double> tube;
  const std::vector<double> c = mesh::cylinder_z(base, 0.5, 0.5, 32);
  for (std::size_t i = 0; i < c.size(); i += 36) tube.insert(tube.end(), c.begin() + i + 18, c.begin() + i + 36);
  write_stl_ascii(scratch("tube.stl").string(), tube);
  CHECK(error_of(scratch("tube.stl").string()).find("the surface is open: closing its 2 boundary loops") !=
        std::string::npos);
  fs::permissions(scratch("cut.stl"), fs::perms::none);
  if (::geteuid() != 0) CHECK(error_of(scratch("cut.stl").string()).find("cannot open") == 0);
}

TEST_CASE("surfaces in CSG and the batched query agree with the point query", "[geometry]") {
  const auto s = Surface::from_triangles(mesh::sphere(kC, kR, 40, 20));
  const Shape cut = Shape::surface(s) - Shape::box({-1, -1, -1}, {1, 1, 0.0});
  const std::vector<double> pts = lattice_points(cut, kD);
  CHECK(pts.size() > 1000);
  for (std::size_t i = 0; i < pts.size(); i += 3) REQUIRE(pts[i + 2] > 0);
  const LatticeBlock b = covering_block(s->bounding_box(), kD);
  const std::vector<std::uint8_t> flags = inside_flags(Shape::surface(s), b);
  std::size_t n = 0;
  for (long i = 0; i < b.count[0]; ++i)
    for (long j = 0; j < b.count[1]; ++j)
      for (long k = 0; k < b.count[2]; ++k) {
        REQUIRE(flags[b.at(i, j, k)] == s->contains(b.point(i, j, k)));
        n += flags[b.at(i, j, k)];
      }
  CHECK(n == inside(s, kD).size() / 3);
}
