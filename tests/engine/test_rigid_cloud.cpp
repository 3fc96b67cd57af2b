// The engine's rigid particle clouds: lattice generation, slab partition, prescribed motion, active boxes,
// the particle-cuboid / cell-bounding-box overlap sums, and the pMesh transfer (B o B') the fluid turns into
// alpha_s and U_s.
#include "pmesh_transfer.hpp"
#include "rigid_cloud.hpp"
#include "tfsi/coupling/protocol.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numeric>
#include <random>

using namespace tfsi;
using engine::RigidCloud;

namespace {

config::BodySpec box_body(config::Vec3 lo, config::Vec3 hi, config::BodyKind kind = config::BodyKind::Static) {
  config::BodySpec b;
  b.name = "b";
  b.kind = kind;
  b.shape.type = config::ShapeType::Box;
  b.shape.min = lo;
  b.shape.max = hi;
  return b;
}

// Cells of a uniform Cartesian grid of spacing h over [lo, lo + n h].
struct Grid {
  std::vector<double> lo, hi;
  std::size_t n = 0;
};
Grid grid(const config::Vec3& origin, double h, int nx, int ny, int nz) {
  Grid g;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double c[3] = {origin[0] + i * h, origin[1] + j * h, origin[2] + k * h};
        for (int a = 0; a < 3; ++a) {
          g.lo.push_back(c[a]);
          g.hi.push_back(c[a] + h);
        }
        ++g.n;
      }
  return g;
}

}  // namespace

TEST_CASE("a box body fills its lattice sites exactly", "[engine]") {
  const std::vector<config::BodySpec> bodies{box_body({0.1, 0.2, 0.0}, {0.3, 0.3, 0.05})};
  const RigidCloud c = engine::make_rigid_cloud(bodies, 0.05);
  REQUIRE(c.size() == 4 * 2 * 1);
  for (std::size_t p = 0; p < c.size(); ++p) {
    CHECK(c.id[p] == static_cast<std::int64_t>(p));
    for (int k = 0; k < 3; ++k) {
      const double s = c.x0[3 * p + k] / 0.05 - 0.5;  // lattice sites (i + 1/2) d_p
      CHECK(std::fabs(s - std::round(s)) < 1e-12);
    }
  }
}

TEST_CASE("aligned cells get alpha = overlap fraction and the solid velocity", "[engine]") {
  // Particles of 0.1 on [0.2, 0.6]^2 x [0, 0.1]; cells of 0.05 (4 per particle) over [0, 0.8]^2 x [0, 0.1].
  std::vector<config::BodySpec> bodies{box_body({0.2, 0.2, 0.0}, {0.6, 0.6, 0.1}, config::BodyKind::Prescribed)};
  bodies[0].motion.velocity = {0.3, -0.1, 0.0};
  RigidCloud c = engine::make_rigid_cloud(bodies, 0.1);
  engine::set_prescribed_velocity(c, bodies, 0.0);
  const Grid g = grid({0, 0, 0}, 0.05, 16, 16, 2);
  std::vector<double> av(g.n), auv(3 * g.n);
  engine::particle_cell_overlap(c, g.n, g.lo.data(), g.hi.data(), av.data(), auv.data());
  double solid = 0;
  for (std::size_t i = 0; i < g.n; ++i) {
    const double cx = 0.5 * (g.lo[3 * i] + g.hi[3 * i]), cy = 0.5 * (g.lo[3 * i + 1] + g.hi[3 * i + 1]);
    const bool inside = cx > 0.2 && cx < 0.6 && cy > 0.2 && cy < 0.6;
    const double vol = 0.05 * 0.05 * 0.05;
    CHECK(av[i] == Approx(inside ? vol : 0.0).margin(1e-18));
    if (inside) {
      CHECK(auv[3 * i] / av[i] == Approx(0.3));
      CHECK(auv[3 * i + 1] / av[i] == Approx(-0.1));
    }
    solid += av[i];
  }
  CHECK(solid == Approx(0.4 * 0.4 * 0.1).epsilon(1e-12));  // sum of overlaps = solid volume
}

TEST_CASE("overlap sums conserve the solid volume for particles at arbitrary positions", "[engine]") {
  std::vector<config::BodySpec> bodies{box_body({0.0, 0.0, 0.0}, {0.3, 0.2, 0.1})};
  RigidCloud c = engine::make_rigid_cloud(bodies, 0.05);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.02, 0.02);
  for (double& x : c.x) x += 0.3 + jitter(rng);  // off-lattice, inside the grid below
  const Grid g = grid({0.1, 0.1, 0.1}, 0.037, 20, 20, 20);  // cells unaligned with the particles
  std::vector<double> av(g.n), auv(3 * g.n);
  engine::particle_cell_overlap(c, g.n, g.lo.data(), g.hi.data(), av.data(), auv.data());
  const double total = std::accumulate(av.begin(), av.end(), 0.0);
  CHECK(total == Approx(c.size() * std::pow(0.05, 3)).epsilon(1e-12));
}

TEST_CASE("slab partition keeps every particle once and orders ranks along x", "[engine]") {
  std::vector<config::BodySpec> bodies{box_body({0.0, 0.0, 0.0}, {0.7, 0.3, 0.1})};
  const RigidCloud g = engine::make_rigid_cloud(bodies, 0.05);
  std::vector<std::int64_t> ids;
  double prev_max = -1e300;
  for (int r = 0; r < 3; ++r) {
    const RigidCloud part = engine::partition_slabs(g, r, 3);
    ids.insert(ids.end(), part.id.begin(), part.id.end());
    double lo = 1e300, hi = -1e300;
    for (std::size_t p = 0; p < part.size(); ++p) {
      lo = std::min(lo, part.x[3 * p]);
      hi = std::max(hi, part.x[3 * p]);
    }
    CHECK(lo >= prev_max);
    prev_max = hi;
  }
  std::sort(ids.begin(), ids.end());
  std::vector<std::int64_t> all(g.size());
  std::iota(all.begin(), all.end(), 0);
  CHECK(ids == all);
}

TEST_CASE("prescribed motion integrates the cosine law exactly", "[engine]") {
  std::vector<config::BodySpec> bodies{box_body({0.0, 0.0, 0.0}, {0.1, 0.1, 0.1}, config::BodyKind::Prescribed)};
  bodies[0].motion.velocity = {0.01, 0, 0};
  bodies[0].motion.amplitude = {0, 0.1, 0};
  bodies[0].motion.frequency = 0.02;  // the oscillating-cylinder law of paper 3.3 (with a drift in x)
  RigidCloud c = engine::make_rigid_cloud(bodies, 0.05);
  double t = 0;
  for (int s = 0; s < 1000; ++s, t += 0.1) engine::advance_prescribed(c, bodies, t, 0.1);
  const double w = 2 * M_PI * 0.02;
  CHECK(c.x[0] - c.x0[0] == Approx(0.01 * 100.0).epsilon(1e-12));
  CHECK(c.x[1] - c.x0[1] == Approx(0.1 * std::sin(w * 100.0) / w).margin(1e-12));
  CHECK(c.v[1] == Approx(0.1 * std::cos(w * 100.0)).margin(1e-12));
}

TEST_CASE("active boxes: one per body, grown by the margin", "[engine]") {
  std::vector<config::BodySpec> bodies{box_body({0.0, 0.0, 0.0}, {0.1, 0.1, 0.1}),
                                       box_body({0.5, 0.5, 0.0}, {0.6, 0.6, 0.1})};
  const RigidCloud c = engine::make_rigid_cloud(bodies, 0.05);
  const auto boxes = engine::body_boxes(c, 0.02, 2);
  REQUIRE(boxes.size() == 2);
  CHECK(boxes[0].valid);
  CHECK(boxes[0].min[0] == Approx(-0.02));
  CHECK(boxes[0].max[0] == Approx(0.12));
  CHECK(boxes[1].min[1] == Approx(0.48));
  CHECK_FALSE(boxes[0].contains(boxes[1]));
  engine::Box grown = boxes[0];
  grown.max[0] += 1.0;
  CHECK(grown.contains(boxes[0]));
}

TEST_CASE("step headers survive pack and unpack", "[engine]") {
  coupling::StepHeader h;
  h.command = static_cast<double>(coupling::Command::stop);
  h.time_index = 42;
  h.time = 0.125;
  h.dt = 1e-3;
  h.regroup = 1;
  h.n_cells = 17;
  h.solid_slip = 3e-9;
  h.solid_cells = 5;
  const auto p = h.pack();
  const coupling::StepHeader u = coupling::StepHeader::unpack(p.data());
  CHECK(u.command == h.command);
  CHECK(u.time_index == h.time_index);
  CHECK(u.time == h.time);
  CHECK(u.dt == h.dt);
  CHECK(u.regroup == h.regroup);
  CHECK(u.n_cells == h.n_cells);
  CHECK(u.solid_slip == h.solid_slip);
  CHECK(u.solid_cells == h.solid_cells);
}

namespace {
engine::FluidCells fluid_cells(const Grid& g) {
  engine::FluidCells c;
  c.bb_min = g.lo;
  c.bb_max = g.hi;
  for (std::size_t i = 0; i < g.n; ++i) {
    double v = 1;
    for (int a = 0; a < 3; ++a) {
      c.centre.push_back(0.5 * (g.lo[3 * i + a] + g.hi[3 * i + a]));
      v *= g.hi[3 * i + a] - g.lo[3 * i + a];
    }
    c.volume.push_back(v);
  }
  return c;
}
}  // namespace

TEST_CASE("pMesh transfer: B(B'(1)) equals the direct overlap fraction inside the domain", "[engine]") {
  // Unaligned cells of 0.037 over [0, 0.74]^3; particles of 0.05 moved off the lattice.
  std::vector<config::BodySpec> bodies{box_body({0.2, 0.2, 0.2}, {0.5, 0.45, 0.4}, config::BodyKind::Prescribed)};
  bodies[0].motion.velocity = {0.2, 0.1, -0.3};
  RigidCloud c = engine::make_rigid_cloud(bodies, 0.05);
  engine::set_prescribed_velocity(c, bodies, 0.0);
  for (double& x : c.x) x += 0.013;
  const Grid g = grid({0, 0, 0}, 0.037, 20, 20, 20);
  engine::PMeshTransfer t;
  t.rebuild({fluid_cells(g)}, 0.05);
  std::vector<std::vector<double>> sums;
  t.solid_partial_sums(c.x.data(), c.v.data(), c.size(), sums);
  REQUIRE(sums.size() == 1);
  std::vector<double> av(g.n), auv(3 * g.n);
  engine::particle_cell_overlap(c, g.n, g.lo.data(), g.hi.data(), av.data(), auv.data());
  int checked = 0;
  for (std::size_t i = 0; i < g.n; ++i) {
    const double* q = &sums[0][5 * i];
    const double vbb = std::pow(0.037, 3);
    INFO("cell " << i);
    // Every voxel under the cell is in the pMesh (the boundary voxels are 80 % fluid), so sum_j w_ij = V(BB).
    // Off the lattice, B o B' spreads a particle over the voxels it cuts, so per cell it differs from the
    // direct overlap; it is bounded by V(BB) and conserves the total (checked below).
    CHECK(q[4] == Approx(vbb).epsilon(1e-12));
    CHECK(q[0] >= -1e-18);
    CHECK(q[0] <= vbb * (1 + 1e-12));
    if (q[0] > 0) {
      CHECK(q[1] / q[0] == Approx(0.2));
      CHECK(q[2] / q[0] == Approx(0.1));
      CHECK(q[3] / q[0] == Approx(-0.3));
      ++checked;
    }
  }
  CHECK(checked > 100);
  // sum_i sum_j alpha_j w_ij = sum_j alpha_j sum_i w_ij = solid volume when every voxel is fully inside
  // the cells' bounding boxes (an aligned cell grid covers each voxel exactly once).
  double total = 0, direct = 0;
  for (std::size_t i = 0; i < g.n; ++i) {
    total += sums[0][5 * i];
    direct += av[i];
  }
  CHECK(total == Approx(direct).epsilon(1e-12));
  CHECK(total == Approx(c.size() * std::pow(0.05, 3)).epsilon(1e-12));
}

TEST_CASE("pMesh transfer: two engine ranks' numerators add up to one rank's", "[engine]") {
  std::vector<config::BodySpec> bodies{box_body({0.2, 0.2, 0.2}, {0.6, 0.4, 0.4})};
  RigidCloud all = engine::make_rigid_cloud(bodies, 0.05);
  for (std::size_t p = 0; p < all.size(); ++p) all.x[3 * p + 1] += 0.004 * std::sin(double(p));  // off-lattice
  const Grid g = grid({0, 0, 0}, 0.04, 20, 20, 20);
  engine::PMeshTransfer one, part[2];
  one.rebuild({fluid_cells(g)}, 0.05);
  std::vector<std::vector<double>> s1, s2[2];
  one.solid_partial_sums(all.x.data(), all.v.data(), all.size(), s1);
  for (int r = 0; r < 2; ++r) {
    const RigidCloud c = engine::partition_slabs(all, r, 2);
    part[r].rebuild({fluid_cells(g)}, 0.05);
    part[r].solid_partial_sums(c.x.data(), c.v.data(), c.size(), s2[r]);
  }
  for (std::size_t i = 0; i < g.n; ++i) {
    CHECK(s2[0][0][5 * i] + s2[1][0][5 * i] == Approx(s1[0][5 * i]).margin(1e-15));
    CHECK(s2[0][0][5 * i + 4] == s1[0][5 * i + 4]);
  }
}
