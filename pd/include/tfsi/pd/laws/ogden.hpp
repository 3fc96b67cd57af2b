#pragma once
// First-order compressible Ogden law, paper eq. (45):
//   W = (mu/beta) (lb1^beta + lb2^beta + lb3^beta - 3) + (kappa/2) ((J^2 - 1)/2 - ln J),
//   lb_i = J^(-1/3) lambda_i. Small-strain shear modulus mu*beta/2, bulk modulus kappa.
// Principal Kirchhoff stress tau_i = mu (lb_i^beta - (1/3) sum_j lb_j^beta) + (kappa/2)(J^2 - 1);
// P = tau F^-T (tau in the eigenbasis of b = F F^T).
#include <cmath>

#include "tfsi/pd/mat3.hpp"

namespace tfsi::pd::laws {

struct Ogden {
  static void pk1(const double F[9], double mu, double beta, double kappa, double P[9]) {
    double b[9], lam2[3], Q[9], Finv[9];
    m3::mul_abt(F, F, b);
    m3::sym_eig(b, lam2, Q);
    const double J = m3::inverse(F, Finv);
    const double Jm23 = std::pow(J, -2.0 / 3.0);
    double lbb[3];
    for (int i = 0; i < 3; ++i) lbb[i] = std::pow(std::fmax(lam2[i] * Jm23, 0.0), 0.5 * beta);
    const double mean = (lbb[0] + lbb[1] + lbb[2]) / 3.0;
    const double pv = 0.5 * kappa * (J * J - 1.0);
    double tau[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    for (int k = 0; k < 3; ++k) {
      const double tk = mu * (lbb[k] - mean);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) tau[3 * i + j] += tk * Q[3 * i + k] * Q[3 * j + k];
    }
    tau[0] += pv;
    tau[4] += pv;
    tau[8] += pv;
    m3::mul_abt(tau, Finv, P);  // P = tau F^-T
  }
  static double energy(const double F[9], double mu, double beta, double kappa) {
    double b[9], lam2[3], Q[9];
    m3::mul_abt(F, F, b);
    m3::sym_eig(b, lam2, Q);
    const double J = m3::det(F);
    const double Jm23 = std::pow(J, -2.0 / 3.0);
    double s = 0.0;
    for (int i = 0; i < 3; ++i) s += std::pow(std::fmax(lam2[i] * Jm23, 0.0), 0.5 * beta);
    return mu / beta * (s - 3.0) + 0.5 * kappa * (0.5 * (J * J - 1.0) - std::log(J));
  }
};

}  // namespace tfsi::pd::laws
