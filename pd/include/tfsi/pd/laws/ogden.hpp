#pragma once
// First-order compressible Ogden law, paper eq. (45):
//   W = (mu/beta) (lb1^beta + lb2^beta + lb3^beta - 3) + (kappa/2) ((J^2 - 1)/2 - ln J),
//   lb_i = J^(-1/3) lambda_i. Small-strain shear modulus mu*beta/2, bulk modulus kappa.
// Principal Kirchhoff stress tau_i = mu (lb_i^beta - (1/3) sum_j lb_j^beta) + (kappa/2)(J^2 - 1);
// P = tau F^-T (tau in the eigenbasis of b = F F^T).
#include <cmath>

#include "tfsi/pd/mat3.hpp"

namespace tfsi::pd::laws {

// x^e (x >= 0) for the exponent e = beta / 2 of (45): a square root and multiplications when 2 e is a
// positive integer up to 16 (the clot's beta = 7: x^3.5 = x^3 sqrt(x), within a few ulp of std::pow and
// 7 times faster), std::pow otherwise.
inline double ogden_power(double x, double e) {
  const double n2 = 2.0 * e;
  if (n2 > 0.0 && n2 <= 16.0 && n2 == std::floor(n2)) {
    const int n = static_cast<int>(n2);
    double r = (n & 1) ? std::sqrt(x) : 1.0, p = x;
    for (int k = n >> 1; k; k >>= 1) {
      if (k & 1) r *= p;
      p *= p;
    }
    return r;
  }
  return std::pow(x, e);
}

struct Ogden {
  static void pk1(const double F[9], double mu, double beta, double kappa, double P[9]) {
    double b[9], lam2[3], Q[9];
    m3::mul_abt(F, F, b);
    m3::sym_eig(b, lam2, Q);
    pk1_from_eig(F, lam2, Q, mu, beta, kappa, P);
  }
  // pk1 given the eigen-decomposition b = F F^T = Q diag(lam2) Q^T (the model computes it for four
  // particles at a time).
  static void pk1_from_eig(const double F[9], const double lam2[3], const double Q[9], double mu, double beta,
                           double kappa, double P[9]) {
    double Finv[9];
    const double J = m3::inverse(F, Finv);
    const double Jm23 = std::pow(J, -2.0 / 3.0);
    double lbb[3];
    for (int i = 0; i < 3; ++i) lbb[i] = ogden_power(std::fmax(lam2[i] * Jm23, 0.0), 0.5 * beta);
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
    for (int i = 0; i < 3; ++i) s += ogden_power(std::fmax(lam2[i] * Jm23, 0.0), 0.5 * beta);
    return mu / beta * (s - 3.0) + 0.5 * kappa * (0.5 * (J * J - 1.0) - std::log(J));
  }
};

}  // namespace tfsi::pd::laws
