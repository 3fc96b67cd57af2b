// The force (32) sums and the reaction filter (engine/src/fluid_force.hpp), and the run-time guards
// (engine/src/guards.hpp): pure functions on flat arrays, no MPI.
#include <catch2/catch.hpp>

#include "fluid_force.hpp"
#include "guards.hpp"

#include <cmath>
#include <limits>
#include <vector>

using namespace tfsi::engine;

TEST_CASE("force (32) summed per body and the interface power (A10)", "[fluid_force]") {
  // Two bodies: particles 0, 2 in body 0, particle 1 in body 1.
  const std::vector<double> target = {1, 0, 0, 0, 2, 0, 0, 0, 3};
  const std::vector<double> v = {0.5, 0, 0, 0, 0, 0, 0, 0, -1};
  const std::vector<int> body = {0, 1, 0};
  const double scale = 10.0;  // rho V / dt
  const auto s = local_force_sums(target.data(), v.data(), body.data(), 3, 2, scale);
  REQUIRE(s.size() == 7);
  CHECK(s[0] == Approx(5.0));   // 10 (1 - 0.5)
  CHECK(s[2] == Approx(40.0));  // 10 (3 + 1)
  CHECK(s[4] == Approx(20.0));  // body 1, y
  CHECK(s[6] == Approx(0.5 * 5.0 - 1.0 * 40.0));  // sum v . f
}

TEST_CASE("reaction filter: first exchange, relaxation toward the target, internal fluid", "[fluid_force]") {
  const double w = 0.25;
  ReactionFilter f(tfsi::config::InternalFluid::Particle, w);
  f.resize(2);
  const std::vector<double> v0 = {0, 0, 0, 1, 0, 0};
  std::vector<double> inc;
  std::vector<char> seen;
  // First exchange (nothing forced yet): d relaxes toward the increment alone, which is zero.
  std::vector<double> target = {5, 5, 5, 5, 5, 5};
  f.increments(v0.data(), inc, seen);
  CHECK(seen == std::vector<char>{0, 0});
  f.relax(v0.data(), inc, target.data(), 1e-3);
  CHECK(target == v0);
  // Then with v fixed and the fluid's target fixed, d -> (target - v) geometrically with factor (1 - w).
  const std::vector<double> u = {1, 0, 0, 1, 2, 0};
  double last_gap = 1e300;
  for (int n = 0; n < 40; ++n) {
    target = u;
    f.increments(v0.data(), inc, seen);
    CHECK(seen == std::vector<char>{1, 1});
    for (double x : inc) CHECK(x == 0.0);  // v did not change
    f.relax(v0.data(), inc, target.data(), 1e-3);
    const double gap = std::fabs(target[0] - u[0]) + std::fabs(target[4] - u[4]);
    CHECK(gap < last_gap);
    if (n > 0) CHECK(gap == Approx((1 - w) * last_gap).epsilon(1e-9));
    last_gap = gap;
  }
  CHECK(target[0] == Approx(1.0).margin(1e-4));
  CHECK(target[4] == Approx(2.0).margin(1e-4));
  // A velocity change enters as the inner fluid's increment v^n - v^(n-1).
  const std::vector<double> v1 = {0.1, 0, 0, 1, 0, -0.2};
  f.increments(v1.data(), inc, seen);
  CHECK(inc[0] == Approx(0.1));
  CHECK(inc[5] == Approx(-0.2));
}

TEST_CASE("reaction filter: internal fluid none ignores the increment, restore continues the state", "[fluid_force]") {
  ReactionFilter a(tfsi::config::InternalFluid::None, 0.5), b(tfsi::config::InternalFluid::None, 0.5);
  a.resize(1);
  b.resize(1);
  std::vector<double> inc;
  std::vector<char> seen;
  std::vector<double> v = {0, 0, 0}, t = {0, 0, 0};
  a.increments(v.data(), inc, seen);
  a.relax(v.data(), inc, t.data(), 1e-3);
  v = {1, 0, 0};
  t = {2, 0, 0};
  a.increments(v.data(), inc, seen);
  CHECK(inc == std::vector<double>{0, 0, 0});
  a.relax(v.data(), inc, t.data(), 1e-3);
  b.restore(0, a.v_prev().data(), a.relaxed().data());
  std::vector<double> ta = {3, 0, 0}, tb = ta;
  a.increments(v.data(), inc, seen);
  a.relax(v.data(), inc, ta.data(), 1e-3);
  b.increments(v.data(), inc, seen);
  b.relax(v.data(), inc, tb.data(), 1e-3);
  CHECK(ta == tb);
}

TEST_CASE("reaction filter: a time constant gives the same lag in time at any step", "[fluid_force]") {
  // d(t) toward a fixed target: with w = 1 - exp(-dt / tau) the gap after time T is exp(-T / tau) for every dt;
  // a fixed weight per step would give (1 - w)^(T / dt), which depends on dt.
  const double tau = 5e-3, T = 0.01;
  for (double dt : {5e-5, 2e-4, 1e-3}) {
    ReactionFilter f(tfsi::config::InternalFluid::None, 0.1, tau);
    CHECK(f.weight(dt) == Approx(1 - std::exp(-dt / tau)).epsilon(1e-12));
    f.resize(1);
    std::vector<double> inc;
    std::vector<char> seen;
    const std::vector<double> v = {0, 0, 0};
    std::vector<double> t = {0, 0, 0};
    f.increments(v.data(), inc, seen);
    f.relax(v.data(), inc, t.data(), dt);  // the first exchange
    const int steps = static_cast<int>(std::lround(T / dt));
    for (int n = 0; n < steps; ++n) {
      t = {1, 0, 0};
      f.increments(v.data(), inc, seen);
      f.relax(v.data(), inc, t.data(), dt);
    }
    CHECK(1 - t[0] == Approx(std::exp(-T / tau)).epsilon(1e-9));
  }
  // Without a time constant the weight is the per-step relaxation.
  CHECK(ReactionFilter(tfsi::config::InternalFluid::None, 0.1).weight(1e-3) == 0.1);
}

namespace {
tfsi::config::RunConfig guard_config() {
  tfsi::config::RunConfig c;
  c.bodies.resize(1);
  c.bodies[0].name = "clot";
  c.pd.max_speed = 1.0;
  c.pd.max_substeps = 10;
  c.pd.kinetic_energy_growth = 100.0;
  return c;
}
SolidView view(std::vector<double> x, std::vector<double> v) {
  SolidView s;
  s.x = std::move(x);
  s.v = std::move(v);
  s.id = {7};
  s.body = {0};
  return s;
}
}  // namespace

TEST_CASE("guards: speed, non-finite state, sub-steps, kinetic energy", "[guards]") {
  const auto cfg = guard_config();
  CHECK_FALSE(check_motion(cfg, view({0, 0, 0}, {0.5, 0, 0}), {3, 0.1}));
  const auto fast = check_motion(cfg, view({0, 0, 0}, {2.0, 0, 0}), {3, 0.1});
  REQUIRE(fast);
  CHECK(fast->code == 6);
  CHECK_THAT(fast->message, Catch::Contains("particle 7 (body 'clot')") && Catch::Contains("pd.max_speed"));
  const auto nan = check_motion(cfg, view({std::numeric_limits<double>::quiet_NaN(), 0, 0}, {0, 0, 0}), {3, 0.1});
  REQUIRE(nan);
  CHECK_THAT(nan->message, Catch::Contains("non-finite position"));
  CHECK_FALSE(check_substeps(cfg, 10, 1e-3, {1, 1e-3}));
  const auto sub = check_substeps(cfg, 11, 1e-3, {1, 1e-3});
  REQUIRE(sub);
  CHECK_THAT(sub->message, Catch::Contains("pd.max_substeps = 10"));
  // Kinetic energy growing 10x per step trips the growth guard within the window, not before 100x.
  KineticEnergyGuard ke;
  const double mass = 1.0, floor = 0.5 * mass * 1e-6;  // 0.5 M (1e-3 max_speed)^2
  std::optional<GuardFailure> hit;
  int step = 0;
  for (double e = floor; !hit && step < 20; e *= 10, ++step) hit = ke.check(cfg, e, mass, {step, 0.0});
  REQUIRE(hit);
  CHECK(step == 4);  // 1, 10, 100, 1000 x floor: the fourth exceeds 100 x the oldest
  CHECK_THAT(hit->message, Catch::Contains("pd.kinetic_energy_growth"));
}
