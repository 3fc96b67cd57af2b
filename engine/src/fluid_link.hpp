// The engine's end of the wire protocol (tfsi/coupling/protocol.hpp): every message the engine exchanges
// with the fluid goes through here. No physics: hellos, the regroup phase (active boxes out, cell geometry
// in), the per-step velocity in and solid fields out, and the stop.
#pragma once

#include "pmesh_transfer.hpp"
#include "rigid_cloud.hpp"
#include "tfsi/coupling/protocol.hpp"

#include <mpi.h>

#include <string>
#include <vector>

namespace tfsi::engine {

// The fluid mesh's boundary patches and the faces of the open ones (from every fluid rank).
struct FluidBoundary {
  std::vector<std::string> patch_names;
  std::vector<coupling::PatchKind> patch_kinds;
  std::vector<double> open_faces;  // face_stride doubles per face, all fluid ranks' concatenated
  std::vector<double> wall_triangles;  // triangle_stride doubles per triangle (when asked for), all ranks'
  // The triangles of the named wall patches, 9 doubles each; empty names: none. Unknown names or patches that
  // are no walls go to `unknown`.
  std::vector<double> triangles_of(const std::vector<std::string>& names, std::vector<std::string>& unknown) const;
  std::string wall_patch_list() const;
};

// Totals of the whole fluid mesh, as the fluid ranks report them at each regroup.
struct MeshTotals {
  double cells = 0;
  double volume = 0;
};

class FluidLink {
 public:
  FluidLink(MPI_Comm app, MPI_Comm inter, double timeout_s);

  int fluid_ranks() const { return n_fluid_; }
  double timeout() const { return timeout_; }

  // Start-up: receives the fluid's hello, sends ours; aborts on a protocol or rank-count mismatch.
  coupling::FluidHello exchange_hellos(const coupling::EngineHello& mine);

  // Start-up, after the hellos: the boundary patches and the open patches' faces.
  FluidBoundary receive_boundary(bool with_wall_faces);

  // Regroup phase: this rank's active boxes (invalid ones are skipped) to every fluid rank; back the
  // geometry of the cells overlapping them, per fluid rank, and the mesh totals.
  std::vector<FluidCells> regroup(const std::vector<Box>& boxes, MeshTotals& totals);

  // Step phase, fluid -> engine: the header and the velocity of the cells of the last regroup (cells[f]
  // of fluid rank f). A stop message carries the header only. Aborts on disagreeing or non-finite data.
  coupling::StepHeader receive_step(const std::vector<FluidCells>& cells);
  // The velocities of the last receive_step, 3 per cell, per fluid rank.
  std::vector<const double*> velocities() const;

  // Step phase, engine -> fluid: partial sums of B (37) per received cell (5 per cell, per fluid rank).
  // stop_request: ask the fluid to end the run after its next step.
  void send_solid(const std::vector<std::vector<double>>& partial_sums, bool regroup_next, bool stop_request);
  void acknowledge_stop();

 private:
  MPI_Comm app_, inter_;
  double timeout_;
  int n_fluid_ = 0;
  std::vector<std::vector<double>> velocity_msg_;  // the last step message of each fluid rank
};

}  // namespace tfsi::engine
