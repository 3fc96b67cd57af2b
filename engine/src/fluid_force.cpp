#include "fluid_force.hpp"

#include <algorithm>

namespace tfsi::engine {

std::vector<double> local_force_sums(const double* target, const double* v, const int* body, std::size_t n,
                                     std::size_t n_bodies, double scale) {
  std::vector<double> sums(3 * n_bodies + 1, 0.0);
  for (std::size_t p = 0; p < n; ++p)
    for (int k = 0; k < 3; ++k) {
      const double fk = scale * (target[3 * p + k] - v[3 * p + k]);  // (32) times V_p
      sums[3 * static_cast<std::size_t>(body[p]) + k] += fk;
      sums.back() += v[3 * p + k] * fk;
    }
  return sums;
}

void ReactionFilter::resize(std::size_t n) {
  v_prev_.assign(3 * n, 0.0);
  d_.assign(3 * n, 0.0);
  seen_.assign(n, 0);
  any_seen_ = false;
}

void ReactionFilter::increments(const double* v, std::vector<double>& inc, std::vector<char>& seen) const {
  const std::size_t n = seen_.size();
  inc.assign(3 * n, 0.0);
  seen.assign(n, 0);
  if (internal_ == config::InternalFluid::None) return;
  for (std::size_t p = 0; p < n; ++p) {
    if (!seen_[p]) continue;
    seen[p] = 1;
    for (int k = 0; k < 3; ++k) inc[3 * p + k] = v[3 * p + k] - v_prev_[3 * p + k];
  }
}

std::vector<RigidMoments> ReactionFilter::moments(const double* x, const int* body, std::size_t n_bodies,
                                                  const std::vector<double>& inc, const std::vector<char>& seen) {
  std::vector<RigidMoments> m(n_bodies);
  for (std::size_t p = 0; p < seen.size(); ++p)
    if (seen[p]) m[static_cast<std::size_t>(body[p])].add(&x[3 * p], &inc[3 * p]);
  return m;
}

void ReactionFilter::project(const double* x, const int* body, const std::vector<RigidIncrement>& fits,
                             std::vector<double>& inc, const std::vector<char>& seen) {
  for (std::size_t p = 0; p < seen.size(); ++p)
    if (seen[p]) {
      const auto r = fits[static_cast<std::size_t>(body[p])].at(&x[3 * p]);
      std::copy(r.begin(), r.end(), inc.begin() + 3 * p);
    }
}

void ReactionFilter::relax(const double* v, const std::vector<double>& inc, double* target, double dt) {
  const bool first = !any_seen_;  // the exchange before the first solve: no forcing applied yet
  const double w = weight(dt);
  for (std::size_t p = 0; p < seen_.size(); ++p) {
    for (int k = 0; k < 3; ++k) {
      double& d = d_[3 * p + k];
      const double dk = (first ? 0.0 : target[3 * p + k] - v[3 * p + k]) + inc[3 * p + k];  // + the inner fluid's
      d = (1 - w) * d + w * dk;
      target[3 * p + k] = v[3 * p + k] + d;
      v_prev_[3 * p + k] = v[3 * p + k];
    }
    seen_[p] = 1;
  }
  any_seen_ = any_seen_ || !seen_.empty();
}

void ReactionFilter::keep(const std::vector<char>& keep) {
  std::size_t w = 0;
  for (std::size_t p = 0; p < seen_.size(); ++p) {
    if (!keep[p]) continue;
    for (int k = 0; k < 3; ++k) {
      v_prev_[3 * w + k] = v_prev_[3 * p + k];
      d_[3 * w + k] = d_[3 * p + k];
    }
    seen_[w++] = seen_[p];
  }
  v_prev_.resize(3 * w);
  d_.resize(3 * w);
  seen_.resize(w);
}

void ReactionFilter::restore(std::size_t k, const double* v_prev, const double* d) {
  std::copy(v_prev, v_prev + 3, v_prev_.begin() + 3 * k);
  std::copy(d, d + 3, d_.begin() + 3 * k);
  seen_[k] = 1;
  any_seen_ = true;
}

}  // namespace tfsi::engine
