#pragma once
// Small 3x3 matrix helpers on row-major double[9] (no Eigen in the public headers).
#include <cmath>

namespace tfsi::pd::m3 {

inline void identity(double A[9]) {
  for (int k = 0; k < 9; ++k) A[k] = 0.0;
  A[0] = A[4] = A[8] = 1.0;
}

inline double det(const double A[9]) {
  return A[0] * (A[4] * A[8] - A[5] * A[7]) - A[1] * (A[3] * A[8] - A[5] * A[6]) +
         A[2] * (A[3] * A[7] - A[4] * A[6]);
}

// Inverse; returns the determinant (the caller decides what "singular" means).
inline double inverse(const double A[9], double B[9]) {
  const double c0 = A[4] * A[8] - A[5] * A[7];
  const double c1 = A[5] * A[6] - A[3] * A[8];
  const double c2 = A[3] * A[7] - A[4] * A[6];
  const double d = A[0] * c0 + A[1] * c1 + A[2] * c2;
  const double id = 1.0 / d;
  B[0] = c0 * id;
  B[1] = (A[2] * A[7] - A[1] * A[8]) * id;
  B[2] = (A[1] * A[5] - A[2] * A[4]) * id;
  B[3] = c1 * id;
  B[4] = (A[0] * A[8] - A[2] * A[6]) * id;
  B[5] = (A[2] * A[3] - A[0] * A[5]) * id;
  B[6] = c2 * id;
  B[7] = (A[1] * A[6] - A[0] * A[7]) * id;
  B[8] = (A[0] * A[4] - A[1] * A[3]) * id;
  return d;
}

// C = A B
inline void mul(const double A[9], const double B[9], double C[9]) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      C[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
}
// C = A B^T
inline void mul_abt(const double A[9], const double B[9], double C[9]) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      C[3 * i + j] = A[3 * i] * B[3 * j] + A[3 * i + 1] * B[3 * j + 1] + A[3 * i + 2] * B[3 * j + 2];
}
// C = A^T B
inline void mul_atb(const double A[9], const double B[9], double C[9]) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      C[3 * i + j] = A[i] * B[j] + A[3 + i] * B[3 + j] + A[6 + i] * B[6 + j];
}
inline void transpose(const double A[9], double B[9]) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) B[3 * i + j] = A[3 * j + i];
}

// Symmetric eigen-decomposition by cyclic Jacobi (accurate to round-off, also for repeated
// eigenvalues). A is symmetric; on return lam holds the eigenvalues and the columns of Q the
// eigenvectors: A = Q diag(lam) Q^T.
inline void sym_eig(const double A[9], double lam[3], double Q[9]) {
  double a[3][3] = {{A[0], A[1], A[2]}, {A[3], A[4], A[5]}, {A[6], A[7], A[8]}};
  double q[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int sweep = 0; sweep < 30; ++sweep) {
    const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    const double diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
    if (off <= 1e-32 * diag || off == 0.0) break;
    for (int p = 0; p < 2; ++p)
      for (int r = p + 1; r < 3; ++r) {
        const double apr = a[p][r];
        if (apr == 0.0) continue;
        // Rotation annihilating a[p][r]: theta = d / apr with d = (a_rr - a_pp) / 2,
        // t = sgn(theta) / (|theta| + sqrt(theta^2 + 1)) = sgn(theta) |apr| / h with h = |d| + sqrt(d^2 + apr^2),
        // c = 1 / sqrt(t^2 + 1) = h / sqrt(h^2 + apr^2), s = t c: two square roots and one division in
        // sequence instead of two of each plus a third division (the Jacobi sweeps are latency-bound).
        const double d = 0.5 * (a[r][r] - a[p][p]);
        const double h = std::fabs(d) + std::sqrt(d * d + apr * apr);
        const double inv = 1.0 / std::sqrt(h * h + apr * apr);
        const double c = h * inv, s = (d >= 0 ? apr : -apr) * inv;
        for (int k = 0; k < 3; ++k) {  // A <- A J (columns p, r)
          const double akp = a[k][p], akr = a[k][r];
          a[k][p] = c * akp - s * akr;
          a[k][r] = s * akp + c * akr;
        }
        for (int k = 0; k < 3; ++k) {  // A <- J^T A (rows p, r)
          const double apk = a[p][k], ark = a[r][k];
          a[p][k] = c * apk - s * ark;
          a[r][k] = s * apk + c * ark;
        }
        for (int k = 0; k < 3; ++k) {
          const double qkp = q[k][p], qkr = q[k][r];
          q[k][p] = c * qkp - s * qkr;
          q[k][r] = s * qkp + c * qkr;
        }
      }
  }
  for (int i = 0; i < 3; ++i) {
    lam[i] = a[i][i];
    for (int j = 0; j < 3; ++j) Q[3 * i + j] = q[i][j];
  }
}

}  // namespace tfsi::pd::m3
