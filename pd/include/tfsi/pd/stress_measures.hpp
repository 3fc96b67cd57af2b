#pragma once
// Stress measures derived from a particle's first Piola-Kirchhoff stress P and deformation gradient F (10),
// row-major double[9] each, for output.
#include <cmath>

#include "tfsi/pd/mat3.hpp"

namespace tfsi::pd {

// von Mises stress of the Cauchy stress sigma = P F^T / J; 0 where J = det F is not positive.
inline double von_mises_stress(const double P[9], const double F[9]) {
  const double J = m3::det(F);
  if (!(J > 0.0)) return 0.0;
  double sg[9];
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      sg[3 * a + b] = (P[3 * a] * F[3 * b] + P[3 * a + 1] * F[3 * b + 1] + P[3 * a + 2] * F[3 * b + 2]) / J;
  const double tr = (sg[0] + sg[4] + sg[8]) / 3.0;
  double ss = 0.0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      const double d = sg[3 * a + b] - (a == b ? tr : 0.0);
      ss += d * d;
    }
  return std::sqrt(1.5 * ss);
}

}  // namespace tfsi::pd
