// Checkpoint support of pd::Model: the time-evolving state out and back in (issue 8).
#include <stdexcept>
#include <string>

#include "tfsi/pd/model.hpp"

namespace tfsi::pd {

Model::State Model::state() const {
  State s;
  s.time = t_;
  s.y = y_;
  s.v = v_;
  s.a = a_;
  s.b = b_;
  s.drag_u = drag_u_;
  s.drag_c = drag_c_;
  s.bond_factor = mu_;
  s.adhesive_factor = a_mu_;
  return s;
}

void Model::restore(const State& s) {
  auto check = [](const char* what, std::size_t got, std::size_t want) {
    if (got != want)
      throw std::invalid_argument(std::string("pd::Model::restore: ") + what + " has " + std::to_string(got) +
                                  " values, the model needs " + std::to_string(want));
  };
  check("y", s.y.size(), 3 * n_);
  check("v", s.v.size(), 3 * n_);
  check("a", s.a.size(), 3 * n_);
  check("b", s.b.size(), 3 * n_);
  if (!s.drag_c.empty()) {
    check("drag_u", s.drag_u.size(), 3 * n_);
    check("drag_c", s.drag_c.size(), n_);
  }
  check("bond_factor", s.bond_factor.size(), mu_.size());
  check("adhesive_factor", s.adhesive_factor.size(), a_mu_.size());
  t_ = s.time;
  y_ = s.y;
  v_ = s.v;
  b_ = s.b;
  drag_u_ = s.drag_u;
  drag_c_ = s.drag_c;
  mu_ = s.bond_factor;
  a_mu_ = s.adhesive_factor;
  // Derived state from the restored bonds and positions: K^-1, d_P (every particle), F, stress, forces,
  // d_G. The bond factors are already at their minimum for these positions, so nothing breaks here.
  kdirty_.assign(n_, 1);
  compute_forces();
  // The accelerations of (21) as they were (with a drag, a = rest - c v/rho is not what a fresh
  // evaluation rounds to).
  a_ = s.a;
  accel_stale_ = false;
}

}  // namespace tfsi::pd
