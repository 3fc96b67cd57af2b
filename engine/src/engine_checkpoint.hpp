// The engine's checkpoint (docs/checkpoint.md): everything the time loop carries from one step to the next,
// gathered to engine rank 0 and written there atomically (tfsi/output/checkpoint.hpp), and read back by every
// rank on a restart. Every dataset is named in one place: the tables in engine_checkpoint.cpp.
#pragma once

#include "detachment.hpp"
#include "domain_exits.hpp"
#include "fluid_force.hpp"
#include "guards.hpp"
#include "rigid_cloud.hpp"
#include "scene.hpp"
#include "tfsi/output/checkpoint.hpp"

#include <mpi.h>

#include <string>
#include <vector>

namespace tfsi::engine {

// The loop's scalars (the same on every rank).
struct EngineScalars {
  double clot_detach_time = -1;
  double clot_surface_damage = 0;
  double max_damage = 0;
  double next_output_time = 0;
  double last_output_time = -1;
  double regroups = 0;
  double next_checkpoint_time = -1;
  double last_pd_substeps = 0;
};

// The live state a checkpoint holds, by reference.
struct EngineState {
  Scene& scene;
  Detachment& detachment;
  ReactionFilter& reaction;
  KineticEnergyGuard& kinetic_energy;
  std::vector<Box>& announced_boxes;  // this rank's active boxes of the last regroup
  std::vector<ExitRecord>& exits;      // this rank's particles that left the fluid domain
  EngineScalars& scalars;
};

class EngineCheckpoints {
 public:
  // dir: <output_dir>/checkpoints; keep: how many to keep (run.checkpoint_keep).
  EngineCheckpoints(MPI_Comm app, std::string dir, std::string run, int keep);

  // Collective: gathers the state at time t (before the step from t) and writes it on rank 0; older ones
  // beyond `keep` are removed. Aborts the job (code 5) when the file cannot be written.
  void write(double t, long step, const EngineState& state) const;
  // Collective: restores the checkpoint taken at the fluid's start time t0 and returns its step; aborts the
  // job (code 2) with what is available when there is none, or when it holds another scene.
  // restored_boxes: this rank's announced boxes when the engine rank count is the checkpoint's, else empty.
  long restore(double t0, const EngineState& state, std::vector<Box>& restored_boxes) const;

  const std::string& dir() const { return dir_; }

 private:
  // The checkpoint at the fluid's start time t0 and its path; aborts the job (code 2) when there is none.
  output::Checkpoint read(double t0, std::string& path) const;
  MPI_Comm app_;
  int rank_ = 0, size_ = 1;
  std::string dir_, run_;
  int keep_;
};

}  // namespace tfsi::engine
