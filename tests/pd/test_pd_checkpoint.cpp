// Checkpoint of pd::Model (issue 8): state() / restore() continues bit for bit.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>

#include "pd_test_util.hpp"

using namespace tfsi::pd;

namespace {

// A clot-like block on an anchor slab, pulled up and sideways by a ramped force against a drag toward a
// moving target, with weak bonds so that internal and adhesive bonds break during the run; one corner
// column is prescribed (moving), so every kind of state is exercised.
struct Scene {
  Model m;
  std::vector<double> b, u, c;
  Scene() : m(make()) {
    m.add_anchors(lattice_points(Shape::box({-3, -3, -3}, {9, 8, 0}), 1.0), 1.0);
    m.set_prescribed(Shape::box({-0.5, -0.5, -0.5}, {0.5, 0.5, 3.5}),
                     [](double t, const Vec3&) { return Vec3{0.01 * t, 0.0, 0.0}; });
    m.set_damping(0.05);
    b.assign(3 * m.size(), 0.0);
    u.assign(3 * m.size(), 0.0);
    c.assign(m.size(), 0.5);
  }
  static Model make() {
    Options opt;
    MaterialParams mp = pdtest::nh(50.0, 150.0);
    mp.rho = 1.0;
    mp.s1 = 1.02;
    mp.s2 = 1.06;
    mp.ka = 40.0;
    mp.kb = 100.0 * mp.kappa;
    return pdtest::make_box(6, 5, 3, 1.0, opt, mp);
  }
  // One "fluid step": new loads (as the engine sets them), then advance (sub-cycled).
  void fluid_step(double dt) {
    const double t = m.time();
    for (std::size_t i = 0; i < m.size(); ++i) {
      // Loading and unloading: bonds damaged in a peak come back below their onset stretch, so only the
      // stored (irreversible) bond factors remember them.
      const double load = 0.1 * t * std::sin(0.8 * t);
      b[3 * i] = 2.0 * load;
      b[3 * i + 2] = 6.0 * load * (m.reference_positions()[3 * i] / 6.0);
      u[3 * i + 1] = 0.1 * t;
    }
    m.set_body_force(b.data());
    m.set_drag(u.data(), c.data());
    m.advance(dt);
  }
};

bool same_bits(const std::vector<double>& a, const double* b) {
  return std::memcmp(a.data(), b, a.size() * sizeof(double)) == 0;
}

std::size_t broken(const std::vector<double>& mu) {
  std::size_t n = 0;
  for (double x : mu) n += x < 1.0 ? 1 : 0;
  return n;
}

}  // namespace

TEST_CASE("checkpoint: a restored model continues bit for bit", "[pd][checkpoint]") {
  const double dt = 0.05;
  const int half = 120;
  Scene ref;
  Model::State mid;
  for (int s = 0; s < 2 * half; ++s) {
    if (s == half) mid = ref.m.state();
    ref.fluid_step(dt);
  }
  // The checkpoint sits in the middle of the damage process, so the second half has bonds to break.
  const std::size_t internal_mid = broken(mid.bond_factor), adhesive_mid = broken(mid.adhesive_factor);
  const auto end = ref.m.state();
  INFO("broken internal bonds " << internal_mid << " -> " << broken(end.bond_factor) << ", adhesive "
                                << adhesive_mid << " -> " << broken(end.adhesive_factor));
  REQUIRE(adhesive_mid > 0);
  REQUIRE(broken(end.adhesive_factor) > adhesive_mid);
  REQUIRE(broken(end.bond_factor) > internal_mid);

  Scene again;  // the same set-up, then the checkpoint
  again.m.restore(mid);
  CHECK(again.m.time() == mid.time);
  for (int s = half; s < 2 * half; ++s) again.fluid_step(dt);
  const auto got = again.m.state();
  CHECK(got.time == end.time);
  CHECK(same_bits(end.y, got.y.data()));
  CHECK(same_bits(end.v, got.v.data()));
  CHECK(same_bits(end.a, got.a.data()));
  CHECK(same_bits(end.bond_factor, got.bond_factor.data()));
  CHECK(same_bits(end.adhesive_factor, got.adhesive_factor.data()));
  std::vector<double> dref(ref.m.damage(), ref.m.damage() + ref.m.size());
  CHECK(same_bits(dref, again.m.damage()));
  CHECK(ref.m.clot_surface_damage() == again.m.clot_surface_damage());
}

TEST_CASE("checkpoint: restore rejects a state of another model", "[pd][checkpoint]") {
  Scene s;
  Model::State st = s.m.state();
  st.bond_factor.pop_back();
  CHECK_THROWS_WITH(s.m.restore(st), Catch::Contains("bond_factor"));
  st = s.m.state();
  st.y.resize(3);
  CHECK_THROWS_WITH(s.m.restore(st), Catch::Contains("y has 3 values"));
}
