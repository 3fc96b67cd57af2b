#pragma once
// NOSB peridynamics model (paper Section 2.1 and 3.6): a particle cloud on a lattice, bond families
// in CSR built once in the reference configuration, correspondence forces (8)-(10) with Li et al.
// stabilisation (11)-(13), bond damage (14)-(18), damped velocity Verlet (19)-(22) with
// sub-cycling, wall anchors with adhesive bonds (46)-(49), collision (50) and surface damage (52).
//
// Arrays are flat and interleaved: positions x0 y0 z0 x1 ..., tensors row-major 9 per particle.
// Units are whatever the caller uses consistently (SI in the project).
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "tfsi/pd/cell_list.hpp"
#include "tfsi/pd/material.hpp"
#include "tfsi/pd/shape.hpp"

namespace tfsi::pd {

// Influence function w(|xi|) of the bond weights: one w multiplies every bond term, in the shape tensor (9),
// the deformation gradient (10), the force state (8), the stabilisation (11)-(13) and the adhesive bonds
// (46)-(49), without renormalisation (the correspondence part (8) is invariant to a constant factor in w;
// the stabilisation and the adhesion scale with it).
enum class Influence : std::uint8_t {
  Constant,       // w = 1 (the default)
  InverseLength,  // w = delta / |xi|
  Conical,        // w = 1 - |xi| / delta
  Gaussian        // w = exp(-(2 |xi| / delta)^2), standard deviation delta / 2
};
double influence_weight(Influence w, double len, double delta);

// Form of the Li et al. stabilisation T_s (11)-(13), z = Y - F xi, c = 9 kappa / (pi delta^4):
//  Printed: (12) as printed, T_s = w c (xi.z) xi / |xi|^3. Neither frame-indifferent (for a non-affine
//           state) nor conservative: undamped energy grows (docs/pd.md).
//  Consistent (default): the exact derivative of E_s = sum_P V_P sum_N (c/2) w |z|^2 / |xi| V_N,
//           T_s = w c z / |xi| - w B_P K_P^-1 xi with B_P = sum_N w c (z x xi) / |xi| V_N.
//           Objective, conservative, momentum-conserving; vanishes for affine motion like (12).
enum class StabilisationForm : std::uint8_t { Consistent, Printed };

struct Options {
  double dp = 1.0;              // lattice spacing (particle size); default volume dp^3
  double horizon_factor = 3.0;  // delta = horizon_factor * dp
  Influence influence = Influence::Constant;
  bool stabilise = true;        // Li et al. term T_s (11)-(13)
  StabilisationForm stabilisation_form = StabilisationForm::Consistent;
  double stabilisation_scale = 1.0;  // factor on the coefficient 9 kappa / (pi delta^4) of (12)
  double damping = 0.0;         // theta in (19); gamma = theta dt / 2 (22)
  double courant = 0.01;        // sub-step limit on the particle Courant number max|v| dt / dp
  double stability = 0.25;      // sub-step limit on the elastic number c_P dt / dp
  bool stress_degradation = true;  // (17)-(18)
  double degradation_a = 1.7;   // a in (18)
  double degradation_m = 0.5;   // m in (18)
  double collision_radius_factor = 0.55;  // r_c / dp in (50)
  // Damping ratio zeta of the collision springs (50): a normal dashpot 2 zeta sqrt(k rho) per unit volume
  // (k: the spring's stiffness per unit volume), the contact force kept repulsive. 0: elastic contact.
  double contact_damping = 0.0;
};

// Velocity of a particle with prescribed motion at time t, given its reference position.
using VelocityLaw = std::function<Vec3(double t, const Vec3& x_ref)>;

// What a distributed run changes in the sub-cycling of Model::advance (the loop itself is the same):
// which particles' limits count, how a limit becomes the global one, and what one sub-step does.
struct SubcycleHooks {
  const std::uint8_t* only = nullptr;          // N flags: particles whose limits count (nullptr: all)
  std::function<double(double)> global_min;    // a rank's limit -> the minimum over all ranks (empty: itself)
  std::function<void(double)> step;            // one sub-step of size h (empty: Model::step)
};

class Model {
 public:
  // x_ref: 3N reference positions; volumes: N (empty = dp^3 each). Families are built here.
  Model(std::vector<double> x_ref, const Options& opt, const MaterialParams& material = {},
        std::vector<double> volumes = {});

  // ---- set-up -----------------------------------------------------------------------------
  std::size_t size() const { return n_; }
  double horizon() const { return delta_; }
  const Options& options() const { return opt_; }
  void set_damping(double theta) { opt_.damping = theta; }
  void set_stabilise(bool on) {
    opt_.stabilise = on;
    forces_stale_ = true;
  }

  // Per-particle parameters (heterogeneity).
  void set_material(std::size_t i, const MaterialParams& m);
  void set_material(const MaterialParams& m);                      // all particles
  void set_material(const Shape& region, const MaterialParams& m);  // particles whose x_ref is inside
  MaterialParams material(std::size_t i) const;

  // Prescribed motion (static when law returns zero): these particles skip the force computation and
  // follow v = law(t, x_ref). Returns the number of particles selected.
  std::size_t set_prescribed(const Shape& region, VelocityLaw law);
  void set_prescribed(const std::vector<std::size_t>& ids, VelocityLaw law);
  bool is_prescribed(std::size_t i) const { return motion_[i] >= 0; }

  // Wall anchors (static particles, e.g. just outside the CFD wall): xa 3*Na, volume each.
  // Adhesive bonds (46)-(49) are made to every cloud particle P with |x_a - x_P| < delta; particles
  // holding at least one such bond (and k_a > 0) form the clot's wall set B_cb of (52). A particle with
  // k_a = 0 has no adhesive bonds in effect and collides with the anchors (50) instead.
  void add_anchors(const std::vector<double>& xa, double volume);
  std::size_t num_anchors() const { return va_.size(); }
  std::size_t num_adhesive_bonds() const { return a_nbr_.size(); }

  // Pre-crack: break (mu = 0) every bond whose reference segment satisfies cut(x_P, x_N).
  std::size_t cut_bonds(const std::function<bool(const Vec3&, const Vec3&)>& cut);

  // ---- time stepping ------------------------------------------------------------------------
  // External body force density b (force per volume), 3N, held until changed. nullptr clears it.
  void set_body_force(const double* b);
  double* body_force() { return b_.data(); }  // direct write access; call body_force_changed() after
  // Linear drag toward a target velocity, b_d = c (u - v) per unit volume (c: N s / m^4), evaluated with
  // the particle's current velocity at every sub-step and implicitly in the velocity update (21), so it
  // is stable for any c (the fluid force (32) with c = rho_f / dt_fluid and u = I_f->s[u_f]).
  // u: 3N, c: N, held until changed; nullptr clears the drag.
  void set_drag(const double* u, const double* c);
  void body_force_changed() { accel_stale_ = true; }

  // Largest sub-step allowed now = min(elastic_dt, courant_dt). elastic_dt: stability dp / c per
  // particle, c from the larger of the small-strain and the current tangent modulus, shortened for
  // truncated families and by the wall springs; courant_dt: courant dp / max |v|.
  // only: optional N flags; particles with 0 are ignored (e.g. ghosts of a distributed run).
  double stable_dt(const std::uint8_t* only = nullptr) const;
  double elastic_dt(const std::uint8_t* only = nullptr) const;
  double courant_dt(const std::uint8_t* only = nullptr) const;
  // Advance by dt with body force b (3N, or nullptr to keep the current one), sub-cycled in equal
  // steps not above stable_dt(). Returns the number of sub-steps.
  int advance(double dt, const double* b = nullptr);
  // The same with the hooks of a distributed run (pd_mpi::DistributedModel::advance): the one sub-cycling loop.
  int advance(double dt, const double* b, const SubcycleHooks& hooks);
  // One damped velocity-Verlet step (20)-(21) of size dt = begin_step (positions (20)) followed by
  // end_step (forces at the new positions, velocities (21)). Between the two a caller may overwrite
  // positions (ghost particles of a distributed run) through positions_mut().
  void step(double dt);
  void begin_step(double dt);
  void end_step(double dt);
  double time() const { return t_; }

  // ---- state ------------------------------------------------------------------------------
  const double* reference_positions() const { return x_.data(); }
  const double* positions() const { return y_.data(); }
  double* positions_mut() { forces_stale_ = true; return y_.data(); }
  const double* velocities() const { return v_.data(); }
  double* velocities_mut() { return v_.data(); }
  const double* volumes() const { return vol_.data(); }
  const double* damage() const { return d_.data(); }                 // point damage d_P (16)
  const double* surface_damage() const { return dg_.data(); }        // d_G(x_P) (52)
  double clot_surface_damage() const;        // d_G of (52), normalised so full detachment gives 1
  double clot_surface_damage_paper() const;  // d_G of (52) with the printed factor 2 / N_bc
  bool detached(double threshold = 0.9) const { return clot_surface_damage() >= threshold; }
  std::size_t num_wall_particles() const;    // N_bc
  // f_P: the value d_G(x_P) takes once all adhesive bonds of P are broken (0 for non-wall particles).
  double wall_fraction(std::size_t i) const;
  const double* deformation_gradient() const { return F_.data(); }  // F_P (10), 9N
  const double* stress() const { return P_.data(); }                // degraded first PK stress, 9N
  const double* force_density() const { return f_.data(); }         // internal+adhesion+collision, 3N
  // The wall's part of it, adhesion (46) + collision (50), 3N; the adhesion also on prescribed particles
  // (which receive no force): sum V_P of it is the force the walls exert on the body.
  const double* wall_force_density() const { return fw_.data(); }
  // Recompute forces/F/stress at the current positions (also done by step()); ensure_forces() only
  // when positions, materials or bonds changed since the last evaluation.
  void compute_forces();
  void ensure_forces() {
    if (forces_stale_) compute_forces();
  }

  double kinetic_energy() const;
  double strain_energy() const;         // sum_P W(F_P) V_P (correspondence part)
  double stabilisation_energy() const;  // E_s of StabilisationForm::Consistent (0 when off)

  // ---- checkpoint ---------------------------------------------------------------------------
  // Everything that evolves in time (plus the held inputs b and drag), in this model's numbering and
  // CSR order. restore() on a model built from the same reference configuration, options, materials,
  // prescribed motions and anchors continues bit for bit like the model the state was taken from.
  struct State {
    double time = 0.0;
    std::vector<double> y, v, a;           // 3N positions, velocities, accelerations
    std::vector<double> b;                 // 3N held body force density
    std::vector<double> drag_u, drag_c;    // held drag (empty: none)
    std::vector<double> bond_factor;       // mu of (14)-(15), per CSR bond
    std::vector<double> adhesive_factor;   // mu^a of (49), per adhesive bond
  };
  State state() const;
  // Throws std::invalid_argument when the sizes do not match this model.
  void restore(const State& s);

  // ---- bond data (CSR over particles) -------------------------------------------------------
  const std::vector<std::size_t>& bond_offsets() const { return off_; }
  const std::vector<std::int32_t>& bond_neighbours() const { return nbr_; }
  const std::vector<double>& bond_factor() const { return mu_; }   // mu of (14)-(15)
  const std::vector<double>& adhesive_factor() const { return a_mu_; }
  const std::vector<std::size_t>& adhesive_offsets() const { return a_off_; }
  const std::vector<std::int32_t>& adhesive_neighbours() const { return a_nbr_; }  // anchor indices
  std::size_t num_bonds() const { return nbr_.size(); }
  std::size_t memory_bytes() const;

 private:
  void build_families();
  double resolve_ka(const MaterialParams& m);  // m.ka, or k_a from the strength m.sa (cached per s1a, s2a)
  void update_shape_tensor(std::size_t i);
  void refresh_accelerations();

  Options opt_;
  std::size_t n_ = 0;
  double delta_ = 0.0;
  double kfull_ = 1.0;
  double t_ = 0.0;
  bool forces_stale_ = true, accel_stale_ = true;

  // particles (SoA)
  std::vector<double> x_, y_, v_, a_, f_, fw_, b_, vol_;
  std::vector<double> drag_u_, drag_c_;  // empty: no drag
  std::vector<Law> law_;
  std::vector<double> mu_c_, beta_, kappa_, rho_, s1_, s2_, ka_, kb_, s1a_, s2a_;
  std::vector<int> motion_;  // -1 free, else index into laws_
  std::vector<VelocityLaw> motion_laws_;

  // per-particle derived state
  std::vector<double> Kinv_, kmin_, Kl_, Nl_, F_, P_, G_, d_, dg_, sumv_;
  std::vector<std::uint8_t> kdirty_, kbad_;

  // bonds (CSR)
  std::vector<std::size_t> off_;
  std::vector<std::int32_t> nbr_;
  std::vector<double> wv_, w_, ilen_, mu_;  // w V_N, w (empty for w = 1), 1/|xi|, mu

  // anchors and adhesive bonds (CSR over particles)
  std::vector<double> xa_, va_;
  std::vector<std::size_t> a_off_;
  std::vector<std::int32_t> a_nbr_;
  std::vector<double> a_wv_, a_ilen_, a_mu_;
  std::vector<double> sumva_;
  CellList anchor_cells_;  // anchors binned by r_c for the collision search (50)
  std::vector<std::array<double, 3>> strength_cache_;  // (s1a, s2a, flat-wall pull-off stress per unit k_a)
};

}  // namespace tfsi::pd
