// Step 3-4: damped velocity Verlet (19)-(22): elastic wave speed, energy conservation, stabilisation.
#include <catch2/catch.hpp>

#include "pd_test_util.hpp"

using namespace tfsi::pd;

namespace {
using pdtest::nh;
double total_energy(const Model& m) { return m.kinetic_energy() + m.strain_energy() + m.stabilisation_energy(); }
}  // namespace

TEST_CASE("longitudinal wave speed of a free-free bar", "[pd][wave]") {
  const int nx = 60, ny = 6, nz = 6;
  const MaterialParams mp = nh(1.0, 10.0);
  Options opt;
  auto m = pdtest::make_box(nx, ny, nz, 1.0, opt, mp);
  const double L = nx, E = 9.0 * mp.kappa * mp.mu / (3.0 * mp.kappa + mp.mu);
  const double nu = (3.0 * mp.kappa - 2.0 * mp.mu) / (2.0 * (3.0 * mp.kappa + mp.mu));
  const double k = M_PI / L, rg2 = (ny * ny + nz * nz) / 12.0;
  const double c_exact = std::sqrt(E / mp.rho) * (1.0 - 0.5 * nu * nu * k * k * rg2);  // thin bar + Rayleigh-Love
  // first free-free mode: v = v0 cos(pi x / L); modal coordinate q = sum u_x cos(pi x / L)
  const double v0 = 1e-4;
  const double* x = m.reference_positions();
  double* v = m.velocities_mut();
  for (std::size_t i = 0; i < m.size(); ++i) v[3 * i] = v0 * std::cos(k * x[3 * i]);
  const double dt = m.stable_dt();
  double q_prev = 0.0, t_prev = 0.0;
  std::vector<double> crossings;
  for (int n = 0; n < 40000 && crossings.size() < 3; ++n) {
    m.step(dt);
    double q = 0.0;
    for (std::size_t i = 0; i < m.size(); ++i) q += (m.positions()[3 * i] - x[3 * i]) * std::cos(k * x[3 * i]);
    if (n > 0 && q_prev * q < 0.0) crossings.push_back(t_prev + dt * q_prev / (q_prev - q));
    q_prev = q;
    t_prev = m.time();
  }
  REQUIRE(crossings.size() == 3);
  const double period = crossings[2] - crossings[0];
  const double c = 2.0 * L / period;
  INFO("measured c " << c << " analytic " << c_exact << " rel " << c / c_exact - 1.0);
  CHECK(std::fabs(c / c_exact - 1.0) < 0.03);
}

TEST_CASE("energy is conserved without damping", "[pd][energy]") {
  const MaterialParams mp = nh(1.0, 5.0);
  // 0: no T_s, 1: consistent T_s (default), 2: T_s exactly as printed in (12)
  for (int variant : {0, 1, 2}) {
    const bool stab = variant > 0;
    Options opt;
    opt.stabilise = stab;
    opt.stabilisation_form = variant == 2 ? StabilisationForm::Printed : StabilisationForm::Consistent;
    auto m = pdtest::make_box(6, 6, 6, 1.0, opt, mp);
    const double* x = m.reference_positions();
    double* v = m.velocities_mut();
    for (std::size_t i = 0; i < m.size(); ++i) {  // bending + breathing vibration
      v[3 * i] = 0.02 * std::sin(M_PI * x[3 * i + 1] / 6.0);
      v[3 * i + 2] = 0.01 * std::cos(M_PI * x[3 * i + 2] / 6.0);
    }
    const double dt = 0.05 / std::sqrt((mp.kappa + 4.0 * mp.mu / 3.0) / mp.rho);
    m.compute_forces();
    const double e0 = total_energy(m);
    double early = 0.0, late = 0.0, dev = 0.0;
    const int nsteps = 10000, win = 1000;
    for (int n = 0; n < nsteps; ++n) {
      m.step(dt);
      const double e = total_energy(m);
      dev = std::max(dev, std::fabs(e - e0) / e0);
      if (n < win) early += e / win;
      if (n >= nsteps - win) late += e / win;
    }
    const double drift = std::fabs(late - early) / e0;
    INFO("variant " << variant << " drift " << drift << " max deviation " << dev);
    if (variant < 2) {
      CHECK(drift < 1e-4);
      CHECK(dev < 1e-4);
    } else {
      CHECK(drift > 1e-2);  // (12) as printed is not the derivative of an energy: it feeds the vibration
    }
  }
}

TEST_CASE("stabilisation: a zero-energy mode grows without T_s and stays bounded with it", "[pd][stabilisation]") {
  // Checkerboard velocity (-1)^(i+j+k) e_x: F = I at every particle with a complete family, so the
  // correspondence forces (8) vanish there: a zero-energy mode.
  const int nb = 16;
  const MaterialParams mp = nh(1.0, 10.0);
  // s = 0: no T_s; 1: the paper's coefficient; 2: a third of it (the engine's default pd.stabilisation_scale).
  double amp[3] = {0, 0, 0}, amp_max[3] = {0, 0, 0};
  const double v0 = 1e-3;
  double T = 0.0;
  for (int s = 0; s < 3; ++s) {
    Options opt;
    opt.stabilise = s >= 1;
    opt.stabilisation_scale = s == 2 ? 0.333 : 1.0;
    auto m = pdtest::make_box(nb, nb, nb, 1.0, opt, mp);
    const double* x = m.reference_positions();
    double* v = m.velocities_mut();
    std::vector<double> sign(m.size());
    std::vector<std::size_t> inner;
    const double L[3] = {double(nb), double(nb), double(nb)};
    for (std::size_t i = 0; i < m.size(); ++i) {
      const long p = std::lround(x[3 * i] - 0.5) + std::lround(x[3 * i + 1] - 0.5) + std::lround(x[3 * i + 2] - 0.5);
      sign[i] = p % 2 == 0 ? 1.0 : -1.0;
      v[3 * i] = v0 * sign[i];
      if (pdtest::interior(x + 3 * i, 2.0 * m.horizon(), L)) inner.push_back(i);
    }
    REQUIRE(!inner.empty());
    const double dt = m.stable_dt();
    const int nsteps = 300;
    for (int n = 0; n < nsteps; ++n) {
      m.step(dt);
      double a = 0.0;
      for (std::size_t i : inner) a += sign[i] * (m.positions()[3 * i] - x[3 * i]);
      a /= static_cast<double>(inner.size());
      amp_max[s] = std::max(amp_max[s], std::fabs(a));
      amp[s] = a;
    }
    T = nsteps * dt;
  }
  INFO("no T_s: amplitude " << amp[0] << " (v0 T = " << v0 * T << "); with T_s: max " << amp_max[1]
                             << ", with T_s / 3: max " << amp_max[2]);
  CHECK(amp[0] > 0.9 * v0 * T);      // grows linearly, unresisted
  CHECK(amp_max[1] < 0.05 * v0 * T);  // bounded oscillation
  CHECK(amp_max[2] < 0.05 * v0 * T);  // still bounded with a third of the coefficient
}

TEST_CASE("advance sub-cycles against the Courant and elastic limits; prescribed cosine motion", "[pd][verlet]") {
  Options opt;
  opt.courant = 0.01;
  const MaterialParams mp = nh(1.0, 10.0);
  auto m = pdtest::make_box(6, 6, 6, 1.0, opt, mp);
  // a rigid drift of 0.5 dp per unit time: Courant limit 0.01 dp / 0.5 = 0.02 per sub-step
  double* v = m.velocities_mut();
  for (std::size_t i = 0; i < m.size(); ++i) v[3 * i] = 0.5;
  CHECK(m.stable_dt() == Approx(0.02).epsilon(1e-12));
  const int n = m.advance(1.0);
  CHECK(n == 50);
  CHECK(m.time() == Approx(1.0).epsilon(1e-14));
  for (std::size_t i = 0; i < m.size(); ++i) {  // rigid drift is exact in (20)-(21)
    REQUIRE(m.positions()[3 * i] - m.reference_positions()[3 * i] == Approx(0.5).epsilon(1e-12));
    REQUIRE(m.velocities()[3 * i] == Approx(0.5).epsilon(1e-12));
  }
  // at rest only the elastic limit applies: stability dp / c_P shortened for the truncated families
  auto r = pdtest::make_box(6, 6, 6, 1.0, opt, mp);
  const double cp = std::sqrt(10.0 + 4.0 / 3.0);
  CHECK(r.stable_dt() < 0.25 / cp);
  CHECK(r.stable_dt() > 0.25 / cp * 0.3);

  // the elastic limit follows the tangent modulus: the clot's Ogden law (beta = 7) stiffens in tension
  MaterialParams og;
  og.mu = 1.0;
  og.beta = 7.0;
  og.kappa = 10.0;
  og.rho = 1.0;
  auto s = pdtest::make_box(6, 6, 6, 1.0, opt, og);
  s.compute_forces();
  const double dt_rest = s.elastic_dt();
  double* ys = s.positions_mut();
  for (std::size_t k = 0; k < 3 * s.size(); k += 3) ys[k] *= 1.5;
  s.compute_forces();
  double M15 = 0.0;  // largest dP_kk / dF_kk at F = diag(1.5, 1, 1)
  for (int k = 0; k < 3; ++k) {
    double Fp[9] = {1.5, 0, 0, 0, 1, 0, 0, 0, 1}, Fm[9] = {1.5, 0, 0, 0, 1, 0, 0, 0, 1}, Pp[9], Pm[9];
    Fp[4 * k] += 1e-4;
    Fm[4 * k] -= 1e-4;
    first_piola(Law::Ogden, Fp, 1.0, 7.0, 10.0, Pp);
    first_piola(Law::Ogden, Fm, 1.0, 7.0, 10.0, Pm);
    M15 = std::max(M15, (Pp[4 * k] - Pm[4 * k]) / 2e-4);
  }
  const double M0 = 10.0 + 4.0 * 3.5 / 3.0;
  INFO("tangent modulus at 1.5: " << M15 << " small strain " << M0);
  CHECK(M15 > 1.5 * M0);  // 25.0 vs 14.7
  CHECK(s.elastic_dt() == Approx(dt_rest * std::sqrt(M0 / M15)).epsilon(1e-3));

  // prescribed motion u_m cos(2 pi f t) (oscillating cylinder): particles follow the law's integral and
  // are not moved by forces
  auto c = pdtest::make_box(6, 6, 6, 1.0, opt, mp);
  const double um = 0.1, f = 0.02;
  const std::size_t np = c.set_prescribed(Shape::box({-1, -1, -1}, {7, 7, 2.0}),
                                          [=](double t, const Vec3&) { return Vec3{um * std::cos(2 * M_PI * f * t), 0, 0}; });
  CHECK(np == 72);
  for (int k = 0; k < 200; ++k) c.advance(0.5);
  const double t = c.time(), u_exact = um / (2 * M_PI * f) * std::sin(2 * M_PI * f * t);
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c.is_prescribed(i)) {
      REQUIRE(c.positions()[3 * i] - c.reference_positions()[3 * i] == Approx(u_exact).margin(1e-6));
      REQUIRE(c.positions()[3 * i + 2] == c.reference_positions()[3 * i + 2]);
    }
}

TEST_CASE("drag toward a target velocity: exact relaxation for small steps, stable for any coefficient",
          "[pd][drag]") {
  // Isolated particles (no bonds): dv/dt = (c/rho)(u - v), v(t) = u + (v0 - u) exp(-c t / rho).
  const std::vector<double> x{0, 0, 0, 10, 0, 0};
  Options opt;
  opt.dp = 1.0;
  MaterialParams mp = nh(1.0, 1.0);  // rho = 1
  const double u[6] = {1.0, -2.0, 0.5, 1.0, -2.0, 0.5};
  SECTION("accuracy: c dt / rho = 0.01") {
    Model m(x, opt, mp);
    const double c[2] = {1.0, 1.0};
    m.set_drag(u, c);
    for (int s = 0; s < 200; ++s) m.step(0.01);
    const double e = std::exp(-2.0);
    for (int k = 0; k < 3; ++k) CHECK(m.velocities()[k] == Approx(u[k] * (1 - e)).epsilon(1e-4));
  }
  SECTION("stability: c dt / rho = 50, the error to u shrinks every step") {
    Model m(x, opt, mp);
    const double c[2] = {5000.0, 5000.0};
    m.set_drag(u, c);
    double prev = 1e300;
    for (int s = 0; s < 100; ++s) {
      m.step(0.01);
      const double err = std::fabs(m.velocities()[0] - u[0]);
      CHECK(err < prev);
      prev = err;
    }
    CHECK(prev < 1e-3);
  }
}
