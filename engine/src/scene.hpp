// The particle set of a run on one engine rank: the static and prescribed particles (a slab of equal
// count per rank, no PD) and the deformable bodies (one distributed NOSB-PD model over all ranks), built
// from the config once, and the coupled view of them that the transfer, the force (32), the guards and
// the output read.
#pragma once

#include "fluid_link.hpp"
#include "rigid_cloud.hpp"
#include "tfsi/config/run_config.hpp"
#include "tfsi/pd_mpi/distributed_model.hpp"

#include <mpi.h>

#include <cstdint>
#include <memory>
#include <vector>

namespace tfsi::engine {

// The particles this rank couples to the fluid: its static/prescribed slab, then its owned PD particles.
// Order and membership are fixed from set-up on (particles never change rank), so per-particle state
// kept by other stages can be indexed like this view.
struct SolidView {
  std::vector<std::int64_t> id;     // output id
  std::vector<int> body;            // index into the config's bodies
  std::vector<double> x, v;         // current position and velocity, 3 per particle
  std::vector<double> damage;       // point damage (16); 0 for rigid particles
  std::vector<double> surface_damage;  // d_G(x_P) (52) over its full value f_P; 0 off the wall
  std::size_t size() const { return id.size(); }
};

class Scene {
 public:
  // Builds every particle of the config's bodies, the PD model of the deformable ones with its materials,
  // clamps and wall anchors, and the coupled view; prints what it made on rank 0. Collective over app.
  // boundary: the fluid mesh's patches, for walls made of patches (walls[].patches).
  Scene(const config::RunConfig& cfg, MPI_Comm app, double start_time, const FluidBoundary& boundary);

  const SolidView& solid() const { return solid_; }
  std::size_t global_particles() const { return n_global_; }
  // Every body is static: the solid never moves.
  bool all_static() const { return all_static_; }

  // Copies positions, velocities and damage from the clouds into the coupled view.
  void refresh();

  // Prescribed bodies: velocity at t and the exact displacement to t + dt (no PD).
  void advance_prescribed(double t, double dt);
  // Deformable bodies: the fluid force (32) as an implicit drag toward `target` (3 per coupled particle,
  // I_f->s[u_f] at the view's positions) with coefficient `coeff` = ramp rho_f / dt, sub-cycled to t + dt.
  // Returns the number of PD sub-steps (0 without deformable bodies). Collective.
  int advance_pd(const double* target, double coeff, double dt);

  // ---- the deformable part (all empty / null without deformable bodies) ---------------------
  pd_mpi::DistributedModel* pd() { return pd_.get(); }
  const pd_mpi::DistributedModel* pd() const { return pd_.get(); }
  std::size_t rigid_count() const { return cloud_.size(); }  // coupled index of the first PD particle
  // Local PD index of coupled particle rigid_count() + k.
  const std::vector<std::size_t>& pd_index() const { return pd_index_; }
  // Per local PD particle: 0 = the body's material, r = its regions[r - 1].
  const std::vector<double>& region() const { return region_; }
  // Some deformable particle holds adhesive bonds (the clot surface damage (52) is defined).
  bool has_walls() const { return has_walls_; }
  double pd_mass() const { return pd_mass_; }  // total mass of the deformable bodies (all ranks)
  // The wall anchors (the same on every rank), 3 per anchor, in the order of the walls.
  const std::vector<double>& anchors() const { return anchors_; }
  // Per body: its free (not clamped) PD particles over all ranks (0 for static and prescribed bodies).
  const std::vector<long>& free_particles() const { return free_per_body_; }
  // Is coupled particle k free (a PD particle that is not clamped)?
  bool is_free(std::size_t k) const;
  // Per global PD particle: its body and its output id.
  const std::vector<int>& pd_body() const { return def_body_; }
  const std::vector<std::int64_t>& pd_output_id() const { return def_id_; }
  double spacing() const { return cfg_.particles.spacing; }

  // Takes coupled particles out of the coupling (they left the fluid domain): they drop out of the view, their
  // fluid force is zero from now on, and the PD model carries them on with the rest of their body. keep: per
  // coupled particle before the call, 1 = stays. Returns the local PD indices taken out.
  std::vector<std::size_t> retire(const std::vector<char>& keep);
  // The local PD particles taken out so far (checkpointed), and their restore.
  const std::vector<std::size_t>& retired() const { return retired_; }
  void retire_local(const std::vector<std::size_t>& pd_local);

  // ---- the static/prescribed part --------------------------------------------------------------
  RigidCloud& rigid() { return cloud_; }
  const RigidCloud& rigid() const { return cloud_; }
  // Reference position of coupled particle k.
  const double* reference_position(std::size_t k) const;

 private:
  void make_pd_model(const std::vector<double>& x_def, const FluidBoundary& boundary);
  void assign_materials();
  std::vector<double> make_anchors(const std::vector<double>& x_def, const FluidBoundary& boundary) const;
  void tally();
  std::vector<double> anchors_of(const config::WallSpec& wall, const FluidBoundary& boundary) const;

  const config::RunConfig& cfg_;
  MPI_Comm app_;
  int rank_ = 0;
  std::size_t n_global_ = 0;
  bool all_static_ = false;
  RigidCloud cloud_;                               // this rank's static and prescribed particles
  std::unique_ptr<pd_mpi::DistributedModel> pd_;   // the deformable particles (all ranks), or none
  std::vector<int> def_body_;                      // per global PD particle: its body
  std::vector<std::int64_t> def_id_;               // per global PD particle: its output id
  std::vector<std::size_t> pd_index_;
  std::vector<double> region_;
  bool has_walls_ = false;
  double pd_mass_ = 0;
  std::vector<long> free_per_body_;
  std::vector<double> anchors_;
  std::vector<std::size_t> retired_;               // local PD indices out of the coupling
  std::vector<double> drag_target_, drag_coeff_;   // advance_pd's buffers over the local PD particles
  SolidView solid_;
};

}  // namespace tfsi::engine
