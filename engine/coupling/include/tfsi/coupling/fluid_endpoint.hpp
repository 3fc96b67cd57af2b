// The fluid's end of the wire protocol (protocol.hpp), for any fluid program: the OpenFOAM adapter
// (foam_adapter/) and the fluid dummy (tests/fluid_dummy) both drive it with flat buffers. It holds the
// engine's hello, the cells each engine rank asked for, and the regroup and static-scene schedule; the
// formulas it applies to the engine's answer are those of cell_fields.hpp.
#pragma once

#include "tfsi/coupling/cell_fields.hpp"
#include "tfsi/coupling/protocol.hpp"

#include <mpi.h>

#include <cstddef>
#include <vector>

namespace tfsi::coupling {

// This fluid rank's cells (n of them): centre and bounding box (3 doubles each, interleaved) and volume.
struct LocalCells {
  std::size_t n = 0;
  const double* centre = nullptr;
  const double* volume = nullptr;
  const double* bb_min = nullptr;
  const double* bb_max = nullptr;
  double total_volume = 0;  // sum of this rank's cell volumes
};

// The solid fields of every local cell from the engine's last answer.
struct SolidCellFields {
  std::vector<double> alpha;  // B(B'(1)) (37), (40), in [0, 1]
  std::vector<double> us;     // U_s, 3 per cell
  std::vector<double> g;      // the sharpened forcing weight g(alpha) (58), not capped
};

class FluidEndpoint {
 public:
  // Start-up, collective over the fluid's app communicator: sends `hello` (leader), receives the engine's
  // hello (broadcast to every fluid rank), aborts the job on a protocol version mismatch.
  FluidEndpoint(MPI_Comm app, MPI_Comm inter, const FluidHello& hello);

  const EngineHello& engine() const { return engine_; }
  int engine_ranks() const { return engine_.n_engine_ranks; }
  double timeout() const { return engine_.timeout_s; }
  bool reaction_force() const { return engine_.solid_force == SolidForce::reaction; }

  // Start-up, after the hellos: the table of this mesh's boundary patches (the same on every fluid rank; the
  // leader sends it), this rank's faces of the open ones (face_stride doubles each, the patch as its index in the
  // table) and, when the engine asks (EngineHello::wall_faces), its wall faces as triangles (triangle_stride).
  void send_boundary(const std::vector<PatchRecord>& patches, const std::vector<double>& open_faces,
                     const std::vector<double>& wall_triangles);
  bool wants_wall_faces() const { return engine_.wall_faces == 1; }

  // The regroup phase: receives every engine rank's active boxes, sends back the geometry of the local
  // cells whose bounding box overlaps any of that rank's boxes. Called once at start-up; later ones happen
  // inside exchange() and stop() when the engine asked for them.
  void regroup(const LocalCells& cells);

  // One step, before the fluid solves it: sends the header and u (3 per local cell: the cell velocity, or the
  // reaction velocity with the reaction force) to the engine ranks and receives their solid fields into
  // `out` (sized to the local cells). Returns false when nothing new arrived: a static scene is answered only
  // once, after which u goes to the engine for its diagnostics while the fluid goes on.
  // mesh_changed (collective: the same on every fluid rank): the mesh changed since the last exchange and remesh()
  // has not been called for it: that comes first.
  bool exchange(StepHeader h, const double* u, const LocalCells& cells, SolidCellFields& out,
                bool mesh_changed = false);

  // The mesh changed (adaptive refinement, collective over the fluid ranks): the engine is told (Command::remesh),
  // both sides regroup on the new `cells`, and the engine answers with the solid fields of its particles as they
  // are now (at the end of the step being solved) on the new cells, into `out`. So the step solved on a new mesh
  // uses fields computed on it, not fields mapped from the old one.
  void remesh(StepHeader h, const LocalCells& cells, SolidCellFields& out);

  // The field the mesh refines on (n = the local cells of the last regroup): refine_exchanged (1) for every
  // local cell some engine rank exchanges (it overlaps an active box: the bodies grown by the active margin and,
  // with refinement, by the lead ahead of their motion), refine_keep (0.5) for their face neighbours (the
  // n_faces interior faces owner[f] | neighbour[f]), 0 elsewhere. dynamicRefineFvMesh refines above 0.75 and
  // unrefines where every cell around a split point is below 0.25 (the dynamicMeshDict tfsi run writes): the
  // layer kept stops a cell at the edge of a box from being split and merged on alternate passes.
  void mark_exchanged(double* flag, std::size_t n, const int* owner, const int* neighbour, std::size_t n_faces) const;

  // The engine asked to end the run after the next step (run.stop_when: bodies_left).
  bool stop_requested() const { return stop_requested_; }

  // The end of the run: the stop message and the engine's acknowledgement (answering a regroup first). With
  // mesh_changed (not yet told with remesh()) the engine regroups on the new cells first, so that its last
  // checkpoint holds the region the uninterrupted run would have announced on this mesh.
  void stop(StepHeader h, const LocalCells& cells, bool mesh_changed = false);

 private:
  void wait_pending();
  void receive_solid(const LocalCells& cells, SolidCellFields& out);

  MPI_Comm app_, inter_;
  EngineHello engine_;
  std::vector<std::vector<long>> cell_lists_;  // per engine rank: the local cells it asked for
  bool regroup_next_ = false;
  bool have_solid_ = false;
  bool stop_requested_ = false;
  std::vector<std::vector<double>> pending_sends_;  // static scene: the last velocity message, in flight
  std::vector<MPI_Request> pending_requests_;
};

}  // namespace tfsi::coupling
