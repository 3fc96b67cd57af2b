// The fluid's force on the particles, eq. (32): b_h = rho_f (I_f->s[u_f] - v) / dt per unit volume, and the
// two corrections of the reaction form (coupling.solid_force = reaction). Pure functions and plain state on
// flat arrays indexed like the coupled view (scene.hpp); no MPI: the caller reduces the per-rank sums.
#pragma once

#include "rigid_projection.hpp"
#include "tfsi/config/run_config.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace tfsi::engine {

// Per-rank sums of (32) times V_p over the particles of each body, 3 per body, followed by the solid-side
// interface power sum v . b_h V, eq. (A10): 3 n_bodies + 1 doubles. scale = rho_f V_p / dt.
std::vector<double> local_force_sums(const double* target, const double* v, const int* body, std::size_t n,
                                     std::size_t n_bodies, double scale);

// coupling.solid_force = reaction: the fluid sent u_r, whose (32) is minus the direct forcing (Uhlmann 2005).
// Two corrections make it usable at rho_s ~ rho_f (the beam of Section 3.5 blew up without them):
//  * internal fluid: the forcing of the last step also accelerated the fluid inside the body with it,
//    rho_f (v^n - v^(n-1))/dt per unit volume, which is no force of the fluid on the body (Kempe & Froehlich
//    2012, the terms rho_f d/dt int_body u dV and rho_f d/dt int_body r x u dV): coupling.internal_fluid
//    rigid (default) adds the rigid-body part of v^n - v^(n-1) over the body (rigid_projection.hpp) to the
//    target of (32), particle adds each particle's own. Fed back per particle, the one-step-old increment of a
//    very soft body (the heterogeneous clot's G 250 Pa region) drove a slowly growing deformation; the rigid
//    part carries the whole-body inertia the term is for and none of the deformation;
//  * under-relaxation of the force: the target's excess over v, d = u_r - v, is relaxed in time,
//    d <- (1 - w) d_prev + w d with w = coupling.reaction_relaxation (or 1 - exp(-dt / coupling.reaction_time)). Explicitly fed back, the interior
//    pressure of a deforming body (rAU -> 0 in fully solid cells) gives a mode that flips sign every step and
//    grows about 1.6 times per step (measured); relaxed, its factor is 1 - 2.6 w (-0.3 for w = 0.5; w = 0.7
//    was marginal on the coarse beam). The steady force is unchanged. w = 0.5 still let the mode ring on a
//    wall-attached clot as the flow grew (force fluctuations 2-5x the mean lift, which peeled the adhesion)
//    and made the very soft region of the heterogeneous clot unstable at 0.19 s; w = 0.1 (default) keeps the
//    attached clot's force smooth and leaves the beam's steady deflection unchanged (docs/validation.md,
//    stability.md).
class ReactionFilter {
 public:
  // relaxation: the weight w per step; time_constant > 0 instead: w = 1 - exp(-dt / time_constant) at the step
  // dt (coupling.reaction_time), a lag independent of the step.
  ReactionFilter(config::InternalFluid internal, double relaxation, double time_constant = 0)
      : internal_(internal), w_(relaxation), tau_(time_constant) {}
  double weight(double dt) const { return tau_ > 0 ? -std::expm1(-dt / tau_) : w_; }

  // Sizes the state for n coupled particles, none seen yet.
  void resize(std::size_t n);
  std::size_t size() const { return seen_.size(); }

  // Step 1: v^n - v^(n-1) of every particle seen at the last exchange (zero, and not counted, for one not seen;
  // zero for all with internal_fluid none), 3 per particle, into `increment`; `seen` flags which count.
  void increments(const double* v, std::vector<double>& increment, std::vector<char>& seen) const;
  // internal_fluid rigid: this rank's moments of the increments per body (the caller sums them over ranks).
  static std::vector<RigidMoments> moments(const double* x, const int* body, std::size_t n_bodies,
                                           const std::vector<double>& increment, const std::vector<char>& seen);
  // internal_fluid rigid: replace each counted increment by its body's rigid part (fits of the summed moments).
  static void project(const double* x, const int* body, const std::vector<RigidIncrement>& fits,
                      std::vector<double>& increment, const std::vector<char>& seen);
  // Step 2: target <- v + d, with d relaxed toward (target - v) + increment, and v remembered. The first call
  // after resize() relaxes toward the increment alone (no forcing applied to the fluid yet).
  void relax(const double* v, const std::vector<double>& increment, double* target, double dt);

  config::InternalFluid internal() const { return internal_; }

  // The coupled view lost particles: keep[k] = 1 for those that stay (in order).
  void keep(const std::vector<char>& keep);

  // Checkpoint: per particle v_prev(3) and the relaxed difference d(3), and whether it was seen.
  const std::vector<double>& v_prev() const { return v_prev_; }
  const std::vector<double>& relaxed() const { return d_; }
  const std::vector<char>& seen() const { return seen_; }
  void restore(std::size_t k, const double* v_prev, const double* d);

 private:
  config::InternalFluid internal_;
  double w_, tau_;
  std::vector<double> v_prev_, d_;  // 3 per particle
  std::vector<char> seen_;
  bool any_seen_ = false;           // some particle of this rank was seen (else: the first exchange)
};

}  // namespace tfsi::engine
