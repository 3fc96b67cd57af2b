// Step 9: the distributed model (engine/pd_mpi) on M ranks reproduces the single-rank Model.
#define CATCH_CONFIG_RUNNER
#include <mpi.h>

#include <catch2/catch.hpp>
#include <cmath>

#include "tfsi/pd/model.hpp"
#include "tfsi/pd_mpi/distributed_model.hpp"

using namespace tfsi;

namespace {
// Same set-up calls on a serial Model and on a rank's local Model.
void configure(pd::Model& m) {
  pd::MaterialParams soft;
  soft.law = pd::Law::Ogden;
  soft.mu = 0.5;
  soft.beta = 4.0;
  soft.kappa = 5.0;
  soft.rho = 1.0;
  soft.s1 = 1.02;
  soft.s2 = 1.04;
  soft.ka = 2.0;
  soft.kb = 100.0 * soft.kappa;
  m.set_material(pd::Shape::box({12.0, -1, -1}, {30, 30, 30}), soft);
  m.add_anchors(pd::lattice_points(pd::Shape::box({4, -3, -3}, {20, 9, 0}), 1.0), 1.0);
  m.set_prescribed(pd::Shape::box({-1, -1, -1}, {2.0, 30, 30}), [](double, const pd::Vec3&) { return pd::Vec3{-0.02, 0, 0}; });
  m.set_prescribed(pd::Shape::box({22.0, -1, -1}, {30, 30, 30}), [](double t, const pd::Vec3&) {
    return pd::Vec3{0.02, 0.01 * std::cos(0.05 * t), 0};
  });
}
// The 24 x 6 x 6 bar of both cases, its options and its (damageable, adhering) material.
std::vector<double> bar() { return pd::lattice_points(pd::Shape::box({0, 0, 0}, {24, 6, 6}), 1.0); }
pd::Options bar_options() {
  pd::Options opt;
  opt.damping = 0.05;
  return opt;
}
pd::MaterialParams bar_material() {
  pd::MaterialParams mp;
  mp.law = pd::Law::NeoHookean;
  mp.mu = 1.0;
  mp.kappa = 5.0;
  mp.rho = 1.0;
  mp.s1 = 1.02;
  mp.s2 = 1.04;
  mp.ka = 2.0;
  mp.kb = 100.0 * mp.kappa;
  return mp;
}
}  // namespace

TEST_CASE("M ranks reproduce the single-rank model to round-off", "[pd][mpi]") {
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const auto x = bar();
  const pd::Options opt = bar_options();
  const pd::MaterialParams mp = bar_material();

  pd::Model serial(x, opt, mp);
  configure(serial);
  pd_mpi::DistributedModel dist(MPI_COMM_WORLD, x, opt, mp);
  configure(dist.local());
  std::size_t owned = dist.num_owned(), total = 0;
  MPI_Allreduce(&owned, &total, 1, MPI_UNSIGNED_LONG, MPI_SUM, MPI_COMM_WORLD);
  REQUIRE(total == serial.size());

  std::vector<double> b(3 * serial.size(), 0.0), bl(3 * dist.local().size(), 0.0);
  for (std::size_t i = 0; i < serial.size(); ++i) b[3 * i + 2] = -0.02;  // press onto the anchors
  for (std::size_t i = 0; i < dist.local().size(); ++i) bl[3 * i + 2] = -0.02;
  for (int n = 0; n < 15; ++n) {
    const int ns = serial.advance(2.0, b.data());
    const int nd = dist.advance(2.0, bl.data());
    REQUIRE(ns == nd);
  }
  std::vector<double> y, d;
  dist.gather_positions(y);
  dist.gather_damage(d);
  double dy = 0.0, dd = 0.0, dmax = 0.0;
  for (std::size_t k = 0; k < y.size(); ++k) dy = std::max(dy, std::fabs(y[k] - serial.positions()[k]));
  for (std::size_t i = 0; i < d.size(); ++i) {
    dd = std::max(dd, std::fabs(d[i] - serial.damage()[i]));
    dmax = std::max(dmax, serial.damage()[i]);
  }
  INFO("ranks " << size << " sub-steps " << serial.time() << " max |dy| " << dy << " max |dd| " << dd
                << " max damage " << dmax << " clot d_G " << serial.clot_surface_damage());
  bool finite = true;
  for (std::size_t k = 0; k < y.size(); ++k) finite = finite && std::isfinite(serial.positions()[k]);
  REQUIRE(finite);
  CHECK(dmax > 0.05);  // the run exercises damage
  CHECK(dy == 0.0);  // bit for bit (one sub-cycling loop, same sums in the same order)
  CHECK(dd == 0.0);
  CHECK(dist.clot_surface_damage() == Approx(serial.clot_surface_damage()).margin(1e-12));
  CHECK(dist.kinetic_energy() == Approx(serial.kinetic_energy()).epsilon(1e-12));
}

TEST_CASE("a checkpoint taken on M ranks continues bit for bit on M ranks and on one", "[pd][mpi][checkpoint]") {
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const auto x = bar();
  const pd::Options opt = bar_options();
  const pd::MaterialParams mp = bar_material();
  // Press onto the anchors, then pull off: damage made in the first half is remembered in the second.
  auto load = [](double t) { return t < 30.0 ? -0.02 : 0.03; };
  auto run = [&](pd_mpi::DistributedModel& m, int from, int to) {
    std::vector<double> bl(3 * m.local().size(), 0.0);
    for (int n = from; n < to; ++n) {
      for (std::size_t i = 0; i < m.local().size(); ++i) bl[3 * i + 2] = load(2.0 * n);
      m.advance(2.0, bl.data());
    }
  };
  pd_mpi::DistributedModel ref(MPI_COMM_WORLD, x, opt, mp);
  configure(ref.local());
  run(ref, 0, 10);
  pd_mpi::DistributedModel::GlobalState mid = ref.gather_state(0);
  run(ref, 10, 25);
  std::vector<double> y_ref, d_ref;
  ref.gather_positions(y_ref);
  ref.gather_damage(d_ref);
  // Every rank reads the same file in the engine: here rank 0 broadcasts what it gathered.
  auto bcast = [&](auto& v, MPI_Datatype type) {
    long n = static_cast<long>(v.size());
    MPI_Bcast(&n, 1, MPI_LONG, 0, MPI_COMM_WORLD);
    v.resize(static_cast<std::size_t>(n));
    MPI_Bcast(v.data(), static_cast<int>(n), type, 0, MPI_COMM_WORLD);
  };
  MPI_Bcast(&mid.time, 1, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  for (auto* f : {&mid.y, &mid.v, &mid.a, &mid.b, &mid.drag_u, &mid.drag_c, &mid.bond_factor, &mid.adhesive_factor})
    bcast(*f, MPI_DOUBLE);
  for (auto* f : {&mid.bond_offsets, &mid.bond_neighbour, &mid.adhesive_offsets, &mid.adhesive_anchor})
    bcast(*f, MPI_INT64_T);

  pd_mpi::DistributedModel again(MPI_COMM_WORLD, x, opt, mp);
  configure(again.local());
  again.restore_state(mid);
  run(again, 10, 25);
  std::vector<double> y, d;
  again.gather_positions(y);
  again.gather_damage(d);
  double dmax = 0.0;
  for (double v : d_ref) dmax = std::max(dmax, v);
  INFO("ranks " << size << " max damage " << dmax);
  CHECK(dmax > 0.05);
  CHECK(y == y_ref);  // bit for bit
  CHECK(d == d_ref);

  // The same checkpoint on a single rank (another decomposition).
  if (rank == 0) {
    pd_mpi::DistributedModel one(MPI_COMM_SELF, x, opt, mp);
    configure(one.local());
    one.restore_state(mid);
    run(one, 10, 25);
    std::vector<double> y1;
    one.gather_positions(y1);
    CHECK(y1 == y_ref);
  }
  // A checkpoint of another scene is refused with a reason.
  pd_mpi::DistributedModel::GlobalState bad = mid;
  bad.y.resize(3);
  CHECK_THROWS_WITH(again.restore_state(bad), Catch::Contains("particles"));
}

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  Catch::Session session;
  if (rank != 0) session.configData().outputFilename = "%debug";  // only rank 0 reports
  int rc = session.applyCommandLine(argc, argv);
  if (rc == 0) rc = session.run();
  int all = 0;
  MPI_Allreduce(&rc, &all, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  MPI_Finalize();
  return all;
}
