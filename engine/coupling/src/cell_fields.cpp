#include "tfsi/coupling/cell_fields.hpp"

#include <algorithm>
#include <cmath>

namespace tfsi::coupling {

double SharpeningLaw::operator()(double a) const {
  switch (type) {
    case Sharpening::power: return std::pow(a, parameter);
    case Sharpening::tanh: {
      const double at = threshold, lw = parameter;
      return (std::tanh((a - at) / lw) + std::tanh(at / lw)) / (std::tanh((1 - at) / lw) + std::tanh(at / lw));
    }
    case Sharpening::none: break;
  }
  return a;
}

SharpeningLaw sharpening_law(const EngineHello& e) {
  return {e.sharpening, e.sharpening_parameter, e.sharpening_threshold};
}

SolidSums::SolidSums(std::size_t n) : n_(n), alpha_n_(n, 0.0), mom_n_(3 * n, 0.0), denom_(n, 0.0) {}

void SolidSums::add(const long* cells, std::size_t n, const double* q) {
  for (std::size_t k = 0; k < n; ++k, q += solid_stride) {
    const std::size_t i = static_cast<std::size_t>(cells[k]);
    alpha_n_[i] += q[0];
    for (int a = 0; a < 3; ++a) mom_n_[3 * i + a] += q[1 + a];
    denom_[i] = std::max(denom_[i], q[4]);
  }
}

void SolidSums::finish(const SharpeningLaw& law, double* alpha, double* us, double* g) const {
  for (std::size_t i = 0; i < n_; ++i) {
    const double a = denom_[i] > 0 ? std::min(std::max(alpha_n_[i] / denom_[i], 0.0), 1.0) : 0.0;
    alpha[i] = a;
    g[i] = law(a);
    const bool solid = alpha_n_[i] > small_fraction * denom_[i];
    for (int k = 0; k < 3; ++k) us[3 * i + k] = solid ? mom_n_[3 * i + k] / alpha_n_[i] : 0.0;
  }
}

void reaction_velocity(std::size_t n, const double* U, const double* Us, const double* c, const double* alpha,
                       double dt, double* u) {
  for (std::size_t i = 0; i < n; ++i) {
    if (alpha[i] <= small_fraction || c[i] <= 0) {
      for (int k = 0; k < 3; ++k) u[3 * i + k] = U[3 * i + k];
      continue;
    }
    const double s = c[i] * dt / alpha[i];
    for (int k = 0; k < 3; ++k) u[3 * i + k] = Us[3 * i + k] + s * (U[3 * i + k] - Us[3 * i + k]);
  }
}

ForcingSums forcing_sums(std::size_t n, const double* U, const double* Us, const double* c, const double* alpha,
                         const double* V) {
  ForcingSums out;
  for (std::size_t i = 0; i < n; ++i) {
    const double* u = U + 3 * i;
    const double* us = Us + 3 * i;
    if (alpha[i] >= 0.999) {
      const double d[3] = {u[0] - us[0], u[1] - us[1], u[2] - us[2]};
      out.slip = std::max(out.slip, std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]));
      ++out.solid_cells;
    }
    out.solid_volume += alpha[i] * V[i];
    if (c[i] > 0) {
      const double f[3] = {c[i] * (us[0] - u[0]), c[i] * (us[1] - u[1]), c[i] * (us[2] - u[2])};
      for (int k = 0; k < 3; ++k) out.force[k] += f[k] * V[i];
      out.power += (u[0] * f[0] + u[1] * f[1] + u[2] * f[2]) * V[i];
    }
  }
  return out;
}

}  // namespace tfsi::coupling
