#include "rigid_projection.hpp"

#include <cmath>

namespace tfsi::engine {

void RigidMoments::add(const double* x, const double* dv) {
  n += 1;
  for (int k = 0; k < 3; ++k) {
    sx[k] += x[k];
    sdv[k] += dv[k];
  }
  sx_dv[0] += x[1] * dv[2] - x[2] * dv[1];
  sx_dv[1] += x[2] * dv[0] - x[0] * dv[2];
  sx_dv[2] += x[0] * dv[1] - x[1] * dv[0];
  sxx[0] += x[0] * x[0];
  sxx[1] += x[0] * x[1];
  sxx[2] += x[0] * x[2];
  sxx[3] += x[1] * x[1];
  sxx[4] += x[1] * x[2];
  sxx[5] += x[2] * x[2];
}

std::array<double, 3> RigidIncrement::at(const double* x) const {
  const double r[3] = {x[0] - centre[0], x[1] - centre[1], x[2] - centre[2]};
  return {dv[0] + dw[1] * r[2] - dw[2] * r[1], dv[1] + dw[2] * r[0] - dw[0] * r[2],
          dv[2] + dw[0] * r[1] - dw[1] * r[0]};
}

RigidIncrement rigid_fit(const RigidMoments& m) {
  RigidIncrement out;
  if (m.n <= 0) return out;
  const auto& c = out.centre;
  for (int k = 0; k < 3; ++k) {
    out.centre[k] = m.sx[k] / m.n;
    out.dv[k] = m.sdv[k] / m.n;
  }
  // About the centre: S = sum r r^T = sum x x^T - n c c^T, inertia J = tr(S) I - S, L = sum r x dv.
  const double S[6] = {m.sxx[0] - m.n * c[0] * c[0], m.sxx[1] - m.n * c[0] * c[1], m.sxx[2] - m.n * c[0] * c[2],
                       m.sxx[3] - m.n * c[1] * c[1], m.sxx[4] - m.n * c[1] * c[2], m.sxx[5] - m.n * c[2] * c[2]};
  const double tr = S[0] + S[3] + S[5];
  if (!(tr > 0)) return out;  // one particle (or all at one point): translation only
  const double L[3] = {m.sx_dv[0] - (c[1] * m.sdv[2] - c[2] * m.sdv[1]),
                       m.sx_dv[1] - (c[2] * m.sdv[0] - c[0] * m.sdv[2]),
                       m.sx_dv[2] - (c[0] * m.sdv[1] - c[1] * m.sdv[0])};
  // J, regularised by a tiny multiple of its trace so a line of particles (J singular about the line) gets
  // no spin about it (L has no component there either).
  const double eps = 1e-12 * tr;
  const double a = tr - S[0] + eps, b = -S[1], d = -S[2], e = tr - S[3] + eps, f = -S[4], g = tr - S[5] + eps;
  // Symmetric [[a b d] [b e f] [d f g]]: inverse by cofactors.
  const double c00 = e * g - f * f, c01 = d * f - b * g, c02 = b * f - d * e;
  const double c11 = a * g - d * d, c12 = b * d - a * f, c22 = a * e - b * b;
  const double det = a * c00 + b * c01 + d * c02;
  if (!(std::fabs(det) > 0)) return out;
  out.dw = {(c00 * L[0] + c01 * L[1] + c02 * L[2]) / det, (c01 * L[0] + c11 * L[1] + c12 * L[2]) / det,
            (c02 * L[0] + c12 * L[1] + c22 * L[2]) / det};
  return out;
}

}  // namespace tfsi::engine
