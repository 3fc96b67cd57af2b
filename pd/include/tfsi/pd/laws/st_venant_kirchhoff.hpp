#pragma once
// St. Venant-Kirchhoff law (verification): S = lambda tr(E) I + 2 mu E, E = (C - I)/2, P = F S,
// with Lame lambda = kappa - 2 mu / 3 (kappa bulk, mu shear modulus).
#include "tfsi/pd/mat3.hpp"

namespace tfsi::pd::laws {

struct StVenantKirchhoff {
  static void pk1(const double F[9], double mu, double /*beta*/, double kappa, double P[9]) {
    double C[9], S[9];
    m3::mul_atb(F, F, C);
    const double lam = kappa - 2.0 * mu / 3.0;
    const double trE = 0.5 * (C[0] + C[4] + C[8] - 3.0);
    for (int k = 0; k < 9; ++k) S[k] = mu * C[k];  // 2 mu E = mu (C - I)
    S[0] += lam * trE - mu;
    S[4] += lam * trE - mu;
    S[8] += lam * trE - mu;
    m3::mul(F, S, P);
  }
  static double energy(const double F[9], double mu, double /*beta*/, double kappa) {
    double C[9];
    m3::mul_atb(F, F, C);
    const double lam = kappa - 2.0 * mu / 3.0;
    double E[9];
    for (int k = 0; k < 9; ++k) E[k] = 0.5 * C[k];
    E[0] -= 0.5;
    E[4] -= 0.5;
    E[8] -= 0.5;
    const double trE = E[0] + E[4] + E[8];
    double EE = 0.0;
    for (int k = 0; k < 9; ++k) EE += E[k] * E[k];
    return 0.5 * lam * trE * trE + mu * EE;
  }
};

}  // namespace tfsi::pd::laws
