#pragma once
// Compressible neo-Hookean law with the same volumetric part as (45) (solids4foam's neoHookeanElastic):
//   W = (mu/2)(J^(-2/3) tr C - 3) + (kappa/2)((J^2 - 1)/2 - ln J),
//   tau = mu J^(-2/3) dev(F F^T) + (kappa/2)(J^2 - 1) I,  P = tau F^-T.
// Identical to the Ogden law with beta = 2 (shear modulus mu).
#include <cmath>

#include "tfsi/pd/mat3.hpp"

namespace tfsi::pd::laws {

struct NeoHookean {
  static void pk1(const double F[9], double mu, double /*beta*/, double kappa, double P[9]) {
    double b[9], Finv[9];
    m3::mul_abt(F, F, b);
    const double J = m3::inverse(F, Finv);
    const double Jm23 = std::pow(J, -2.0 / 3.0);
    const double tr3 = (b[0] + b[4] + b[8]) / 3.0;
    const double pv = 0.5 * kappa * (J * J - 1.0);
    double tau[9];
    for (int k = 0; k < 9; ++k) tau[k] = mu * Jm23 * b[k];
    tau[0] += pv - mu * Jm23 * tr3;
    tau[4] += pv - mu * Jm23 * tr3;
    tau[8] += pv - mu * Jm23 * tr3;
    m3::mul_abt(tau, Finv, P);
  }
  static double energy(const double F[9], double mu, double /*beta*/, double kappa) {
    const double J = m3::det(F);
    double trC = 0.0;
    for (int k = 0; k < 9; ++k) trC += F[k] * F[k];
    return 0.5 * mu * (std::pow(J, -2.0 / 3.0) * trC - 3.0) + 0.5 * kappa * (0.5 * (J * J - 1.0) - std::log(J));
  }
};

}  // namespace tfsi::pd::laws
