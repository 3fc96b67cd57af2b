// Step 2b: uniaxial stretch of a bar with each law (dynamic relaxation) against the analytic curve;
// objectivity of the NOSB forces.
#include <catch2/catch.hpp>
#include <random>

#include "pd_test_util.hpp"
#include "tfsi/pd/mat3.hpp"

using namespace tfsi::pd;

namespace {
struct BarResult {
  double lam;      // axial stretch measured between two planes in the middle of the bar
  double P_app;    // applied nominal stress
  double P_exact;  // analytic nominal stress at the measured stretch
  double ke;       // final kinetic energy / strain energy (equilibrium check)
};

// Bar nx x ny x nz (dp = 1), end layers loaded by a body force whose resultant is P_app * A0.
BarResult pull_bar(const MaterialParams& mp, double P_app, int nx, int ny, int nz, double cp_transits) {
  Options opt;
  opt.damping = 0.0;
  auto m = pdtest::make_box(nx, ny, nz, 1.0, opt, mp);
  const double G = shear_modulus(mp.law, mp.mu, mp.beta);
  const double c0 = std::sqrt(9.0 * mp.kappa * G / (3.0 * mp.kappa + G) / mp.rho);
  m.set_damping(2.0 * M_PI * c0 / (2.0 * nx));  // ~ critical for the fundamental axial mode
  const double* x = m.reference_positions();
  std::vector<double> b(3 * m.size(), 0.0);
  auto load = [&](double s) {
    for (std::size_t i = 0; i < m.size(); ++i) {
      if (x[3 * i] < 1.0) b[3 * i] = -s * P_app;  // one layer of volume A0 dp: b = P A0 / (A0 dp)
      if (x[3 * i] > nx - 1.0) b[3 * i] = s * P_app;
    }
    m.set_body_force(b.data());
  };
  const double dt = m.stable_dt();
  const double cp = std::sqrt((mp.kappa + 4.0 * G / 3.0) / mp.rho);
  const int nsteps = static_cast<int>(std::ceil(cp_transits * nx / cp / dt));
  for (int n = 0; n < nsteps; ++n) {
    load(std::min(1.0, n / (0.3 * nsteps)));  // ramp over the first 30 %
    m.step(dt);
  }
  const double xa = std::floor(nx * 0.3) + 0.5, xb = std::floor(nx * 0.7) + 0.5;
  double ya = 0, yb = 0;
  int na = 0, nb = 0;
  for (std::size_t i = 0; i < m.size(); ++i) {
    if (x[3 * i] == xa) { ya += m.positions()[3 * i]; ++na; }
    if (x[3 * i] == xb) { yb += m.positions()[3 * i]; ++nb; }
  }
  BarResult r{};
  r.lam = (yb / nb - ya / na) / (xb - xa);
  r.P_app = P_app;
  r.P_exact = pdtest::uniaxial_P(mp.law, mp.mu, mp.beta, mp.kappa, r.lam);
  r.ke = m.kinetic_energy() / std::max(1e-300, m.strain_energy());
  return r;
}
}  // namespace

TEST_CASE("uniaxial stretch of a bar follows the analytic stress-stretch curve", "[pd][uniaxial]") {
  struct Case {
    Law law;
    double mu, beta, kappa, P;
  };
  const Case cases[] = {
      {Law::Ogden, 1.0, 7.0, 10.0, 1.2},           // clot-like exponent, lambda ~ 1.12
      {Law::NeoHookean, 1.0, 2.0, 10.0, 0.6},      // lambda ~ 1.25
      {Law::StVenantKirchhoff, 1.0, 0.0, 10.0, 0.3},  // lambda ~ 1.1
  };
  for (const Case& c : cases) {
    MaterialParams mp;
    mp.law = c.law;
    mp.mu = c.mu;
    mp.beta = c.beta;
    mp.kappa = c.kappa;
    mp.rho = 1.0;
    const BarResult r = pull_bar(mp, c.P, 24, 8, 8, 10.0);  // 10 transit times of the P wave
    INFO("law " << static_cast<int>(c.law) << " lambda " << r.lam << " P_applied " << r.P_app << " P_exact "
                << r.P_exact << " KE/W " << r.ke);
    CHECK(r.lam > 1.05);
    CHECK(r.ke < 1e-3);
    CHECK(std::fabs(r.P_app - r.P_exact) < 0.02 * r.P_exact);
  }
}

TEST_CASE("objectivity: a rigid rotation rotates forces and leaves stresses unchanged", "[pd][objectivity]") {
  Options opt;
  MaterialParams mp;
  mp.mu = 1.0;
  mp.beta = 7.0;
  mp.kappa = 10.0;
  auto m = pdtest::make_box(9, 8, 7, 1.0, opt, mp);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.04, 0.04);
  std::vector<double> y0(m.positions(), m.positions() + 3 * m.size());
  const double* x = m.reference_positions();
  for (std::size_t i = 0; i < m.size(); ++i) {  // stretch + shear + non-affine noise
    y0[3 * i] = 1.2 * x[3 * i] + 0.1 * x[3 * i + 1] + u(rng);
    y0[3 * i + 1] = 0.95 * x[3 * i + 1] + u(rng);
    y0[3 * i + 2] = x[3 * i + 2] + 0.05 * x[3 * i] + u(rng);
  }
  const double a = 1.1, cth = std::cos(a), sth = std::sin(a);
  const double Q[9] = {cth, -sth, 0, sth * 0.6, cth * 0.6, -0.8, sth * 0.8, cth * 0.8, 0.6};
  for (auto form : {StabilisationForm::Consistent, StabilisationForm::Printed}) {
    Options o = opt;
    o.stabilisation_form = form;
    auto m1 = pdtest::make_box(9, 8, 7, 1.0, o, mp);
    auto m2 = pdtest::make_box(9, 8, 7, 1.0, o, mp);
    std::copy(y0.begin(), y0.end(), m1.positions_mut());
    double* y2 = m2.positions_mut();
    for (std::size_t i = 0; i < m.size(); ++i)
      for (int r = 0; r < 3; ++r)
        y2[3 * i + r] = Q[3 * r] * y0[3 * i] + Q[3 * r + 1] * y0[3 * i + 1] + Q[3 * r + 2] * y0[3 * i + 2] + 5.0 * r;
    m1.compute_forces();
    m2.compute_forces();
    double ferr = 0, fmax = 0, serr = 0, smax = 0;
    for (std::size_t i = 0; i < m.size(); ++i) {
      const double* f1 = m1.force_density() + 3 * i;
      const double* f2 = m2.force_density() + 3 * i;
      for (int r = 0; r < 3; ++r) {
        const double qf = Q[3 * r] * f1[0] + Q[3 * r + 1] * f1[1] + Q[3 * r + 2] * f1[2];
        ferr = std::max(ferr, std::fabs(qf - f2[r]));
        fmax = std::max(fmax, std::fabs(f1[r]));
      }
      // second Piola-Kirchhoff S = F^-1 P is frame-indifferent
      double Fi1[9], Fi2[9], S1[9], S2[9];
      m3::inverse(m1.deformation_gradient() + 9 * i, Fi1);
      m3::inverse(m2.deformation_gradient() + 9 * i, Fi2);
      m3::mul(Fi1, m1.stress() + 9 * i, S1);
      m3::mul(Fi2, m2.stress() + 9 * i, S2);
      for (int k = 0; k < 9; ++k) {
        serr = std::max(serr, std::fabs(S1[k] - S2[k]));
        smax = std::max(smax, std::fabs(S1[k]));
      }
    }
    INFO("form " << static_cast<int>(form) << " force error " << ferr / fmax << " stress error " << serr / smax);
    CHECK(serr < 1e-11 * smax);
    if (form == StabilisationForm::Consistent)
      CHECK(ferr < 1e-10 * fmax);
    else
      CHECK(ferr > 1e-4 * fmax);  // (12) as printed projects on the reference bond: not objective
  }
}
