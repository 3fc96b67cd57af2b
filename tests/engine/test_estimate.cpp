// The scene estimate (engine/src/estimate): counts against what the engine builds from the same config
// (make_rigid_cloud, pd::Model's families, make_wall_anchors, add_anchors), and the memory model's algebra.
#include "estimate.hpp"
#include "rigid_cloud.hpp"
#include "tfsi/pd/model.hpp"
#include "wall_anchors.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace tfsi;

namespace {

config::RunConfig scene(double d) {
  config::RunConfig c;
  c.particles.spacing = d;
  c.coupling.active_margin = 2 * d;
  c.coupling.active_margin_derived = true;
  return c;
}

config::ShapeSpec box(config::Vec3 lo, config::Vec3 hi) {
  config::ShapeSpec s;
  s.type = config::ShapeType::Box;
  s.min = lo;
  s.max = hi;
  return s;
}

config::ShapeSpec sphere(config::Vec3 c, double r) {
  config::ShapeSpec s;
  s.type = config::ShapeType::Sphere;
  s.centre = c;
  s.radius = r;
  return s;
}

config::BodySpec body(const char* name, config::BodyKind kind, config::ShapeSpec shape) {
  config::BodySpec b;
  b.name = name;
  b.kind = kind;
  b.shape = std::move(shape);
  return b;
}

// What the engine builds: particles per body, PD bonds, anchors and adhesive bonds.
struct Built {
  double particles = 0, bonds = 0, anchors = 0, adhesive = 0;
};
Built build(const config::RunConfig& c) {
  Built r;
  const engine::RigidCloud all = engine::make_rigid_cloud(c.bodies, c.particles.spacing);
  r.particles = static_cast<double>(all.size());
  std::vector<double> x;
  for (std::size_t p = 0; p < all.size(); ++p)
    if (c.bodies[all.body[p]].kind == config::BodyKind::Deformable) x.insert(x.end(), &all.x0[3 * p], &all.x0[3 * p] + 3);
  if (x.empty()) return r;
  pd::Options opt;
  opt.dp = c.particles.spacing;
  opt.horizon_factor = c.particles.horizon_ratio;
  pd::Model m(x, opt);
  r.bonds = static_cast<double>(m.num_bonds());
  std::vector<double> anchors;
  for (const auto& w : c.walls) {
    const std::vector<double> a = engine::make_wall_anchors(w, c.particles.spacing);
    anchors.insert(anchors.end(), a.begin(), a.end());
  }
  r.anchors = static_cast<double>(anchors.size() / 3);
  if (!anchors.empty()) {
    m.add_anchors(anchors, std::pow(c.particles.spacing, 3));
    r.adhesive = static_cast<double>(m.num_adhesive_bonds());
  }
  return r;
}

}  // namespace

TEST_CASE("estimate: exact counts on small scenes equal what the engine builds", "[estimate]") {
  config::RunConfig c = scene(0.01);
  c.bodies.push_back(body("block", config::BodyKind::Deformable, box({0.1, 0.1, 0.0}, {0.3, 0.2, 0.02})));
  c.bodies.push_back(body("ball", config::BodyKind::Static, sphere({0.6, 0.5, 0.5}, 0.043)));
  config::ShapeSpec both;
  both.type = config::ShapeType::Union;
  both.children = {sphere({0.1, 0.5, 0.5}, 0.05), box({0.2, 0.45, 0.45}, {0.26, 0.55, 0.55})};
  c.bodies.push_back(body("knob", config::BodyKind::Deformable, both));
  // A tube wall around part of the scene, with the default layer (the horizon).
  config::WallSpec w;
  w.name = "tube";
  w.fluid_region.emplace();
  w.fluid_region->type = config::ShapeType::Cylinder;
  w.fluid_region->base = {0.0, 0.5, 0.5};
  w.fluid_region->axis = {0.4, 0.0, 0.0};
  w.fluid_region->radius = 0.08;
  w.thickness = c.particles.horizon();
  w.thickness_derived = true;
  c.walls.push_back(w);

  const engine::SceneEstimate e = engine::estimate_scene(c);
  const Built b = build(c);
  CHECK(e.exact);
  CHECK(e.particles == b.particles);
  CHECK(e.bodies[1].particles == engine::make_rigid_cloud({c.bodies[1]}, 0.01).size());
  CHECK(e.bonds == b.bonds);
  CHECK(e.anchors == b.anchors);
  CHECK(e.adhesive_bonds == b.adhesive);
  CHECK(b.adhesive > 0);  // the knob touches the tube's wall layer, so the comparison means something
  CHECK(e.family_size == 92);  // 0 < |o| < 3 on the cubic lattice
}

TEST_CASE("estimate: a sampled body stays within 2 % of its lattice count", "[estimate]") {
  // 4.2e6 lattice points in the sphere's bounding box: above a budget of 2e5, so the walk samples.
  config::RunConfig c = scene(0.0125);
  c.bodies.push_back(body("ball", config::BodyKind::Static, sphere({0.0, 0.0, 0.0}, 1.0)));
  engine::EstimateOptions opt;
  opt.scan_points = 2e5;
  const engine::SceneEstimate sampled = engine::estimate_scene(c, opt);
  CHECK_FALSE(sampled.exact);
  const double exact = static_cast<double>(engine::make_rigid_cloud(c.bodies, 0.0125).size());
  CHECK(std::fabs(sampled.particles / exact - 1) < 0.02);
  CHECK(std::fabs(exact / (4.0 / 3.0 * M_PI / std::pow(0.0125, 3)) - 1) < 0.01);
}

TEST_CASE("estimate: pMesh voxels over the active boxes, clipped by the mesh and the walls", "[estimate]") {
  // One static cube of 4 x 4 x 4 particles: centres 0.005 .. 0.035, active box +- (d/2 + 2 d + d/2) = 3 d.
  config::RunConfig c = scene(0.01);
  c.bodies.push_back(body("cube", config::BodyKind::Static, box({0.0, 0.0, 0.0}, {0.04, 0.04, 0.04})));
  const engine::SceneEstimate free = engine::estimate_scene(c);
  CHECK(free.voxels == 10 * 10 * 10);  // centres -0.025 .. 0.065 in each direction
  engine::EstimateOptions opt;
  config::Aabb mesh;
  mesh.min = {0.0, -1.0, -1.0};
  mesh.max = {1.0, 1.0, 0.02};
  opt.domain = mesh;
  CHECK(engine::estimate_scene(c, opt).voxels == 7 * 10 * 5);  // x from 0; z -0.025 .. 0.015
}

TEST_CASE("estimate: memory grows with the scene, and the suggested spacing fits", "[estimate]") {
  config::RunConfig c = scene(0.002);
  c.bodies.push_back(body("block", config::BodyKind::Deformable, box({0.0, 0.0, 0.0}, {0.2, 0.2, 0.2})));
  const engine::SceneEstimate s = engine::estimate_scene(c);
  const engine::MemoryEstimate one = engine::estimate_memory(s, 1), four = engine::estimate_memory(s, 4);
  CHECK(one.per_rank > 1e9);  // 1e6 particles, 9e7 bonds
  CHECK(four.per_rank < one.per_rank);
  CHECK(four.total > one.total);  // the replicated part counts on every rank
  CHECK(one.total == Approx(one.per_rank));
  const double limit = 0.25 * one.total;
  const double d = engine::spacing_that_fits(c, limit);
  REQUIRE(d > 0.002);
  CHECK(engine::estimate_memory(engine::estimate_scene(engine::with_spacing(c, d)), 1).total <= limit);
  // ... and is not far too coarse: 5 % finer no longer fits.
  CHECK(engine::estimate_memory(engine::estimate_scene(engine::with_spacing(c, d / 1.05)), 1).total > limit);
  CHECK(engine::with_spacing(c, d).coupling.active_margin == 2 * d);
}
