#pragma once
// Small helpers shared by the pd tests.
#include <cmath>
#include <vector>

#include "tfsi/pd/model.hpp"

namespace pdtest {

inline tfsi::pd::Model make_box(int nx, int ny, int nz, double dp, const tfsi::pd::Options& opt0,
                                const tfsi::pd::MaterialParams& m = {}) {
  auto pts = tfsi::pd::lattice_points(tfsi::pd::Shape::box({0, 0, 0}, {nx * dp, ny * dp, nz * dp}), dp);
  tfsi::pd::Options opt = opt0;
  opt.dp = dp;
  return tfsi::pd::Model(pts, opt, m);
}

// Compressible neo-Hookean with unit density (the dynamics and heterogeneity tests).
inline tfsi::pd::MaterialParams nh(double mu, double kappa) {
  tfsi::pd::MaterialParams mp;
  mp.law = tfsi::pd::Law::NeoHookean;
  mp.mu = mu;
  mp.kappa = kappa;
  mp.rho = 1.0;
  return mp;
}

// True when particle i's family is complete (at least delta from every face of [0,L]).
inline bool interior(const double* x, double delta, const double L[3]) {
  for (int k = 0; k < 3; ++k)
    if (x[k] < delta || x[k] > L[k] - delta) return false;
  return true;
}

}  // namespace pdtest

#include "tfsi/pd/laws.hpp"

namespace pdtest {

// Analytic uniaxial tension (lateral faces traction-free) of the laws, nominal axial stress P(lambda).
// Ogden/NH: lateral stretch from tau_2 = 0 by bisection (peridynamics_verification.md section 3).
inline double uniaxial_P(tfsi::pd::Law law, double mu, double beta, double kappa, double lam, double* lt_out = nullptr) {
  using tfsi::pd::Law;
  if (law == Law::StVenantKirchhoff) {
    // S22 = l (E11 + 2 E22) + 2 mu E22 = 0, S11 = l (E11 + 2 E22) + 2 mu E11, P = lam S11.
    const double l = kappa - 2.0 * mu / 3.0;
    const double E11 = 0.5 * (lam * lam - 1.0);
    const double E22 = -l * E11 / (2.0 * l + 2.0 * mu);
    if (lt_out) *lt_out = std::sqrt(1.0 + 2.0 * E22);
    return lam * (l * (E11 + 2.0 * E22) + 2.0 * mu * E11);
  }
  if (law == Law::NeoHookean) beta = 2.0;
  auto tau2 = [&](double lt) {
    const double J = lam * lt * lt, c = std::pow(J, -1.0 / 3.0);
    const double b1 = std::pow(c * lam, beta), bt = std::pow(c * lt, beta);
    return mu / 3.0 * (bt - b1) + 0.5 * kappa * (J * J - 1.0);
  };
  double lo = 0.2, hi = 3.0;  // tau2 is increasing in lt for the positive-modulus parameters used here
  for (int it = 0; it < 200; ++it) {
    const double m = 0.5 * (lo + hi);
    ((tau2(m) > 0.0) == (tau2(hi) > 0.0) ? hi : lo) = m;
  }
  const double lt = 0.5 * (lo + hi);
  if (lt_out) *lt_out = lt;
  const double J = lam * lt * lt, c = std::pow(J, -1.0 / 3.0);
  return mu * (std::pow(c * lam, beta) - std::pow(c * lt, beta)) / lam;
}

}  // namespace pdtest
