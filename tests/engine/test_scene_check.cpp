// tfsi check's scene report: particle counts and volumes, and a deformable body's contact with a wall.
#include "scene_check.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace tfsi;

namespace {
// A tube of radius 5 mm along x (d_p 0.5 mm) and a clot box, |y| <= half_width, z_low <= z <= z_high.
config::RunConfig tube_with_clot(double z_low, double z_high, double half_width = 0.002) {
  const std::string text = "version: 1\nfluid: {rho: 1000}\nparticles: {spacing: 0.0005}\n"
                           "walls:\n  - {name: tube, fluid_region: {type: cylinder, base: [-0.01, 0, 0], axis: [0.02, 0, 0], radius: 0.005}}\n"
                           "bodies:\n  - name: clot\n    kind: deformable\n"
                           "    shape: {type: box, min: [-0.002, " + std::to_string(-half_width) + ", " + std::to_string(z_low) +
                           "], max: [0.002, " + std::to_string(half_width) + ", " + std::to_string(z_high) + "]}\n    material: {mu: 360, kappa: 1.0e4, rho: 1000}\n";
  return config::parse_run_config(text, "/tmp/scene.yaml");
}
}  // namespace

TEST_CASE("scene check: a clot on the wall touches it, with no warning", "[engine][check]") {
  // The lowest particles at z = -4.75 mm, y = +-0.25 mm (r = 4.76 mm); the wall at r = 5 mm: anchors from
  // z = -5.25 mm down, one spacing away.
  const engine::SceneCheck s = engine::check_scene(tube_with_clot(-0.0049, -0.003, 0.0005));
  REQUIRE(s.bodies.size() == 1);
  const engine::BodyCheck& b = s.bodies[0];
  CHECK(b.particles == 8 * 2 * 4);
  CHECK(b.particle_volume == Approx(64 * 0.0005 * 0.0005 * 0.0005));
  REQUIRE(b.shape_volume);
  CHECK(*b.shape_volume == Approx(0.004 * 0.001 * 0.0019));
  REQUIRE(b.walls.size() == 1);
  CHECK(b.walls[0].anchors > 0);
  CHECK(b.walls[0].nearest == Approx(0.0005));
  CHECK(b.walls[0].beyond_wall == 0);
  CHECK(s.warnings.empty());
  CHECK(engine::format_scene_check(s).find("64 particles") != std::string::npos);
}

TEST_CASE("scene check: a clot floating free of the wall gets a warning naming the gap", "[engine][check]") {
  const engine::SceneCheck s = engine::check_scene(tube_with_clot(-0.003, -0.001));
  REQUIRE(s.warnings.size() == 1);
  INFO(s.warnings[0]);
  // The corner particles (y = +-1.75 mm, z = -2.75 mm) are 3.26 mm from the axis, 1.74 mm from the wall; the
  // nearest anchor lies just beyond the wall, within a lattice diagonal of that.
  const double to_wall = 0.005 - std::hypot(0.00175, 0.00275);
  CHECK(s.bodies[0].walls[0].nearest > to_wall);
  CHECK(s.bodies[0].walls[0].nearest < to_wall + std::sqrt(3.0) * 0.0005);
  CHECK(s.warnings[0].find("body 'clot' floats free of wall 'tube': a gap of 0.0013 m (2.6 d_p)") == 0);
  CHECK(s.warnings[0].find("beyond the horizon") != std::string::npos);
}

TEST_CASE("scene check: a clot piercing the wall gets a warning naming the depth", "[engine][check]") {
  const engine::SceneCheck s = engine::check_scene(tube_with_clot(-0.0065, -0.003));
  REQUIRE(s.warnings.size() == 1);
  INFO(s.warnings[0]);
  CHECK(s.bodies[0].walls[0].beyond_wall > 0);
  CHECK(s.warnings[0].find("body 'clot' pierces wall 'tube'") == 0);
  // The deepest particle at z = -6.25 mm, under the wall at r = 5 mm: about 1.25 mm (the lattice rounds it).
  CHECK(s.bodies[0].walls[0].depth == Approx(0.00125).margin(0.0005));
}
