// Step 5: bond damage (14)-(18): a pre-notched plate under tension cracks from the notch; bonds never heal.
#include <catch2/catch.hpp>

#include "pd_test_util.hpp"

using namespace tfsi::pd;

TEST_CASE("bilinear bond factor and stress degradation of a single stretched bond family", "[pd][damage]") {
  // two-particle-wide check through the public API: stretch a small block uniformly beyond s1, s2
  MaterialParams mp;
  mp.law = Law::NeoHookean;
  mp.mu = 1.0;
  mp.kappa = 3.0;
  mp.s1 = 1.02;
  mp.s2 = 1.04;
  Options opt;
  auto m = pdtest::make_box(7, 7, 7, 1.0, opt, mp);
  auto stretch = [&](double s) {
    double* y = m.positions_mut();
    for (std::size_t k = 0; k < 3 * m.size(); ++k) y[k] = s * m.reference_positions()[k];
    m.compute_forces();
  };
  stretch(1.01);
  for (double mu : m.bond_factor()) REQUIRE(mu == 1.0);
  stretch(1.03);  // every bond at s = 1.03: mu = (1.04 - 1.03) / 0.02 = 0.5
  for (double mu : m.bond_factor()) REQUIRE(mu == Approx(0.5).epsilon(1e-9));
  for (std::size_t i = 0; i < m.size(); ++i) REQUIRE(m.damage()[i] == Approx(0.5).epsilon(1e-9));  // (16)
  // (17)-(18): P scaled by 1 - alpha(0.5); F is unaffected by a uniform mu
  const double alpha = (1.0 - std::exp(-1.7 * std::sqrt(0.5))) / (1.0 - std::exp(-1.7));
  const double F[9] = {1.03, 0, 0, 0, 1.03, 0, 0, 0, 1.03};
  double P[9];
  first_piola(Law::NeoHookean, F, 1.0, 2.0, 3.0, P);
  CHECK(m.stress()[0] == Approx((1.0 - alpha) * P[0]).epsilon(1e-10));
  CHECK(m.deformation_gradient()[0] == Approx(1.03).epsilon(1e-12));
  stretch(1.0);  // unloading does not heal (15)
  for (double mu : m.bond_factor()) REQUIRE(mu == Approx(0.5).epsilon(1e-9));
  stretch(1.05);
  for (double mu : m.bond_factor()) REQUIRE(mu == 0.0);
  for (std::size_t i = 0; i < m.size(); ++i) REQUIRE(m.damage()[i] == 1.0);
}

namespace {
// A neo-Hookean plate (mu 1, kappa 3, rho 1) of nx x ny x nz particles with bond damage (14) (s1 1.02, s2 1.04)
// and a notch: every bond crossing the plane y = y0 left of x = tip is cut. `cut`: the number of bonds cut.
Model notched_plate(int nx, int ny, int nz, double y0, double tip, const Options& opt, std::size_t* cut = nullptr) {
  MaterialParams mp;
  mp.law = Law::NeoHookean;
  mp.mu = 1.0;
  mp.kappa = 3.0;
  mp.rho = 1.0;
  mp.s1 = 1.02;
  mp.s2 = 1.04;
  auto m = pdtest::make_box(nx, ny, nz, 1.0, opt, mp);
  const std::size_t n = m.cut_bonds([&](const Vec3& a, const Vec3& b) {
    if ((a[1] - y0) * (b[1] - y0) >= 0.0) return false;
    const double t = (y0 - a[1]) / (b[1] - a[1]);
    return a[0] + t * (b[0] - a[0]) < tip;
  });
  if (cut) *cut = n;
  return m;
}
}  // namespace

TEST_CASE("pre-notched plate under tension cracks from the notch tip; bonds never heal", "[pd][fracture]") {
  const int nx = 40, ny = 40, nz = 3;
  const double y0 = 20.0, tip = 12.0;
  std::size_t cut = 0;
  auto m = notched_plate(nx, ny, nz, y0, tip, Options{}, &cut);
  REQUIRE(cut > 0);
  const double v = 0.01;
  m.set_prescribed(Shape::box({-1, -1, -1}, {nx + 1.0, 3.0, nz + 1.0}), [v](double, const Vec3&) { return Vec3{0, -v, 0}; });
  m.set_prescribed(Shape::box({-1, ny - 3.0, -1}, {nx + 1.0, ny + 1.0, nz + 1.0}),
                   [v](double, const Vec3&) { return Vec3{0, v, 0}; });
  std::vector<double> mu_prev = m.bond_factor();
  const auto& off = m.bond_offsets();
  const auto& nbr = m.bond_neighbours();
  const double* x = m.reference_positions();
  bool onset_seen = false, healed = false;
  double onset_dist = 0.0;
  double crack_front = 0.0, max_offset = 0.0;
  std::size_t cracked = 0;
  auto survey = [&] {
    crack_front = max_offset = 0.0;
    cracked = 0;
    for (std::size_t i = 0; i < m.size(); ++i)
      if (m.damage()[i] > 0.3 && x[3 * i] > tip) {
        ++cracked;
        crack_front = std::max(crack_front, x[3 * i]);
        max_offset = std::max(max_offset, std::fabs(x[3 * i + 1] - y0));
      }
  };
  const double dt = m.stable_dt();
  const int nsteps = static_cast<int>(180.0 / dt);
  for (int n = 0; n < nsteps; ++n) {
    m.step(dt);
    const auto& mu = m.bond_factor();
    std::size_t newly = 0;
    double dmax = 0.0;
    for (std::size_t i = 0; i < m.size(); ++i)
      for (std::size_t b = off[i]; b < off[i + 1]; ++b) {
        if (mu[b] > mu_prev[b]) healed = true;
        if (!onset_seen && mu[b] < mu_prev[b]) {
          const std::size_t j = static_cast<std::size_t>(nbr[b]);
          const double mx = 0.5 * (x[3 * i] + x[3 * j]) - tip, my = 0.5 * (x[3 * i + 1] + x[3 * j + 1]) - y0;
          dmax = std::max(dmax, std::sqrt(mx * mx + my * my));
          ++newly;
        }
      }
    if (!onset_seen && newly > 0) {
      onset_seen = true;
      onset_dist = dmax;
    }
    mu_prev = mu;
    if (n % 20 == 0) {
      survey();
      if (crack_front > 30.0) break;  // judge the path before the crack reaches the far edge
    }
  }
  survey();
  INFO("onset distance from tip " << onset_dist << " crack front x " << crack_front << " max |y - y0| "
                                  << max_offset << " cracked particles " << cracked);
  CHECK_FALSE(healed);
  REQUIRE(onset_seen);
  CHECK(onset_dist < 2.0 * m.horizon());  // first bonds to soften are at the notch tip
  CHECK(crack_front > tip + 10.0);        // the crack has run from the notch
  CHECK(max_offset < 4.0);                // along the notch plane (mode I)
}

TEST_CASE("sub-step limit after fracture: no collapse, and the fractured plate is stable at it", "[pd][fracture][substep]") {
  // Issue 8: once bonds break, the elastic limit used to fall 10-3000x (docs/stability.md). A notched plate is
  // pulled until it cracks, stepped at dt = stable_dt() throughout (Courant limit off); then the grips stop
  // and the fractured, ringing plate is stepped on, undamped, at the same kind of step.
  const int nx = 24, ny = 24, nz = 3;
  const double y0 = 12.0, tip = 7.0;
  Options opt;
  opt.courant = 1e9;  // the elastic limit alone
  auto m = notched_plate(nx, ny, nz, y0, tip, opt);
  const double cP = std::sqrt(3.0 + 4.0 / 3.0);
  double vg = 0.02 * cP;
  m.set_prescribed(Shape::box({-1, -1, -1}, {nx + 1.0, 3.0, nz + 1.0}), [&vg](double, const Vec3&) { return Vec3{0, -vg, 0}; });
  m.set_prescribed(Shape::box({-1, ny - 3.0, -1}, {nx + 1.0, ny + 1.0, nz + 1.0}),
                   [&vg](double, const Vec3&) { return Vec3{0, vg, 0}; });
  m.compute_forces();
  const double dt0 = m.elastic_dt();
  double dt_min = dt0, dmax = 0.0, vmax = 0.0;
  long steps = 0;
  auto speed_max = [&] {
    double v2 = 0.0;
    for (std::size_t k = 0; k < 3 * m.size(); k += 3) {
      const double* v = m.velocities() + k;
      v2 = std::max(v2, v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    }
    return std::sqrt(v2);
  };
  auto cracked_through = [&] {  // a damaged particle near the notch plane close to the far edge
    for (std::size_t i = 0; i < m.size(); ++i)
      if (m.damage()[i] > 0.3 && m.reference_positions()[3 * i] > nx - 4.0 &&
          std::fabs(m.reference_positions()[3 * i + 1] - y0) < 3.0)
        return true;
    return false;
  };
  // phase 1: pull to a nominal strain 2 vg t / ny of 8 % (the crack runs across at about 3 %)
  while (m.time() < 0.04 * ny / vg && steps < 20000) {
    const double dt = m.stable_dt();
    dt_min = std::min(dt_min, dt);
    m.step(dt);
    ++steps;
  }
  for (std::size_t i = 0; i < m.size(); ++i) dmax = std::max(dmax, m.damage()[i]);
  INFO("phase 1: " << steps << " steps, t " << m.time() << ", dt0 " << dt0 << ", dt_min " << dt_min << ", max d " << dmax);
  REQUIRE(cracked_through());
  REQUIRE(dmax > 0.45);  // crack faces: about half of each family broken
  // the limit stays within a small factor of the intact plate's (the tangent modulus at the stretches
  // reached, s <= s2 = 1.04, accounts for a few per cent)
  CHECK(dt_min > dt0 / 2.0);
  // phase 2: grips hold, no damping; 3000 more steps at dt = stable_dt(). Nothing does work on the plate now
  // and damage only dissipates, so the kinetic energy stays below the total energy it starts with; a step
  // above the stable one grows it exponentially instead. (strain_energy() counts W(F) undegraded, so the
  // total itself is not conserved once particles are damaged: the same run at a quarter of the step shows
  // the same rise and fall.)
  vg = 0.0;
  const double e0 = m.kinetic_energy() + m.strain_energy() + m.stabilisation_energy();
  double kmax = 0.0, dt2_min = 1e300;
  for (int n = 0; n < 3000; ++n) {
    const double dt = m.stable_dt();
    dt2_min = std::min(dt2_min, dt);
    m.step(dt);
    kmax = std::max(kmax, m.kinetic_energy());
    vmax = std::max(vmax, speed_max());
    REQUIRE(std::isfinite(vmax));
  }
  INFO("phase 2: t " << m.time() << ", E0 " << e0 << ", KE max " << kmax << ", v max / c_P " << vmax / cP
                     << ", dt min " << dt2_min);
  CHECK(dt2_min > dt0 / 2.0);
  CHECK(kmax < e0);
  CHECK(vmax < 0.5 * cP);  // fragments snap back at a fraction of the wave speed
}
