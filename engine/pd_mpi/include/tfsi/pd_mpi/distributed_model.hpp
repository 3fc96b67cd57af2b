#pragma once
// Distribution of one PD particle cloud over the ranks of a communicator (issue 3).
//
// Every rank is given the same global cloud. Particles are split into M slabs of equal count along one
// axis of the reference configuration; each rank runs a tfsi::pd::Model on its owned particles plus, as
// ghosts, every particle within 2 delta (along the axis) of them, in global-id order. Per step the
// owners send the ghosts' positions after the position update (20) and their velocities after (21).
// Ghosts within delta of an owned particle then have complete families and see the same positions as in
// a single-rank run, and all per-bond sums run in the same order, so owned results equal the M = 1 run
// to round-off (bit for bit in practice). Bond factors depend only on positions, so damage too.
#include <mpi.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "tfsi/pd/model.hpp"

namespace tfsi::pd_mpi {

// Concatenation of every rank's `local` on `root`, in rank order (MPI_Gather of the sizes, then
// MPI_Gatherv); empty on the other ranks. Collective over `comm`.
std::vector<double> gather_concat(MPI_Comm comm, const std::vector<double>& local, int root = 0);

class DistributedModel {
 public:
  // x_global: 3N reference positions (same on every rank); volumes: N or empty (dp^3).
  // axis: 0, 1, 2, or -1 for the longest extent of the cloud. comm is used, not duplicated.
  DistributedModel(MPI_Comm comm, const std::vector<double>& x_global, const pd::Options& opt,
                   const pd::MaterialParams& material = {}, const std::vector<double>& volumes = {}, int axis = -1);

  // The rank's model (owned + ghosts). Configure it like a serial Model (set_material by region,
  // add_anchors with all anchors, set_prescribed by region): identical calls on every rank.
  pd::Model& local() { return *model_; }
  const pd::Model& local() const { return *model_; }
  const std::vector<std::int64_t>& global_ids() const { return gid_; }  // local index -> global index
  const std::vector<std::uint8_t>& owned() const { return owned_; }     // 1 for owned particles
  std::size_t num_owned() const { return nowned_; }
  std::size_t num_global() const { return nglobal_; }

  // Global sub-step limit (minimum over ranks of the owned particles' limits).
  double stable_dt() const;
  // Advance by dt with body force density b over the local particles (3 * local size, or nullptr to
  // keep it), in equal sub-steps not above stable_dt(). Collective. Returns the number of sub-steps.
  int advance(double dt, const double* b_local = nullptr);
  void step(double dt);  // collective

  // Checkpoint: the state of pd::Model::State in global numbering, independent of the number of ranks.
  // Bond factors are stored per global particle (its owner's complete family, in CSR order) with the
  // global id of each neighbour; adhesive factors with the anchor index (anchors are the same on every
  // rank). drag_u/drag_c are empty when no drag is held.
  struct GlobalState {
    double time = 0.0;
    std::vector<double> y, v, a, b, drag_u, drag_c;           // 3N, 3N, 3N, 3N, 3N, N
    std::vector<std::int64_t> bond_offsets, bond_neighbour;   // N+1, B (global ids)
    std::vector<double> bond_factor;                          // B
    std::vector<std::int64_t> adhesive_offsets, adhesive_anchor;  // N+1, A
    std::vector<double> adhesive_factor;                      // A
  };
  // Collective; the full state on rank `root`, an empty one elsewhere.
  GlobalState gather_state(int root = 0) const;
  // Collective; every rank passes the full state (e.g. each read from the same checkpoint file). The model
  // must be set up as the one the state came from (any number of ranks). Throws std::invalid_argument
  // naming what does not match.
  void restore_state(const GlobalState& s);

  // Collective diagnostics.
  void gather_positions(std::vector<double>& y_global) const;  // 3N on every rank
  void gather_damage(std::vector<double>& d_global) const;     // N on every rank
  double kinetic_energy() const;
  double clot_surface_damage() const;  // normalised (52), as pd::Model::clot_surface_damage

 private:
  void exchange(double* field);  // owners -> ghosts, 3 doubles per particle
  static int longest_axis(const std::vector<double>& x);
  void assign_slabs(const std::vector<double>& x, int axis, std::vector<double>& slo, std::vector<double>& shi);
  void build_exchange_lists(const std::function<bool(std::size_t, int)>& in_local,
                            const std::vector<std::int64_t>& local_of);

  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  std::size_t nglobal_ = 0, nowned_ = 0;
  std::vector<std::int64_t> gid_;
  std::vector<std::uint8_t> owned_;
  std::vector<int> owner_;                       // global index -> rank
  std::vector<int> scount_, sdispl_, rcount_, rdispl_;  // in doubles
  std::vector<std::size_t> send_idx_, recv_idx_;  // local indices, grouped by peer rank
  std::vector<double> sbuf_, rbuf_;
  std::unique_ptr<pd::Model> model_;
};

}  // namespace tfsi::pd_mpi
