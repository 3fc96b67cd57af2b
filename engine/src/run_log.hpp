// What a run tells its user as it goes (rank 0 of the engine): the per-step coupling CSV, the progress line,
// the cost split of the loop, and the summary JSON at the end.
#pragma once

#include "tfsi/config/run_config.hpp"
#include "tfsi/coupling/protocol.hpp"

#include <chrono>
#include <fstream>
#include <string>
#include <vector>

namespace tfsi::engine {

// Engine rank 0's wall time per phase of the loop (docs/architecture.md, "Cost split"): waiting for the
// fluid's step, transfer (F, F', B', B, the force (32), sends, regroups), the PD solve, the rest.
struct CostSplit {
  enum Phase { wait, transfer, pd, other, n_phases };
  double seconds[n_phases] = {0, 0, 0, 0};

  // Adds the time since the last lap (or construction) to `phase`.
  class Clock {
   public:
    explicit Clock(CostSplit& c) : cost_(c), t0_(std::chrono::steady_clock::now()) {}
    void lap(Phase p) {
      const auto t1 = std::chrono::steady_clock::now();
      cost_.seconds[p] += std::chrono::duration<double>(t1 - t0_).count();
      t0_ = t1;
    }
   private:
    CostSplit& cost_;
    std::chrono::steady_clock::time_point t0_;
  };
};

// One row of the coupling CSV.
struct StepRow {
  long step = 0;
  double time = 0, dt = 0;
  long exchanged_cells = 0;
  double fluid_cells = 0;  // the fluid mesh's cells at the last regroup (changes with adaptive refinement)
  std::size_t particles = 0;
  const coupling::StepHeader* header = nullptr;  // the fluid's diagnostics of the step
  const double* body_forces = nullptr;           // (32) summed per body, 3 per body
  double solid_power = 0;                        // v . b_h V summed (A10)
  int pd_substeps = 0;
  double max_damage = 0, surface_damage = 0;
};

// <name>_coupling.csv, kept open on rank 0 and flushed every row (readable up to the last step if the job dies).
class CouplingCsv {
 public:
  // Creates the file with its header, or on a restart at `restart_step` keeps the rows before that step.
  void open(const std::string& path, const config::RunConfig& cfg, bool restart, long restart_step);
  void write(const config::RunConfig& cfg, const StepRow& row);
 private:
  std::ofstream csv_;
};

// The progress line, at most once a second.
class Progress {
 public:
  Progress(const config::RunConfig& cfg, long first_step, double end_time);
  bool due();
  // rest: the PD part of the line (empty without deformable bodies).
  void print(long step, double t, double dt, long cells, double slip, const std::string& rest);
 private:
  bool on_;
  long first_step_;
  double end_time_;
  std::chrono::steady_clock::time_point start_, last_;
};

// stencils: particle stencils built (pmesh_transfer), per step in the line.
void print_cost(const CostSplit& cost, long steps, long stencils);

struct RunSummary {
  std::string run;
  int fluid_ranks = 0, engine_ranks = 0;
  double fluid_cells = 0, fluid_volume = 0;
  long exchanged_cells = 0;
  std::size_t particles = 0;
  long steps = 0;
  double end_time = 0;
  int regroups = 0;
  long remeshes = 0;  // of the regroups: those because the fluid's mesh changed (adaptive refinement)
  double solid_slip = 0, solid_cells = 0;
  std::size_t outputs = 0;
  double surface_damage = 0, detach_time = -1, max_damage = 0;
  CostSplit cost;
  double wall_s = 0;
  std::string stopped_by = "end_time";  // what ended the run: end_time or bodies_left (run.stop_when)
  std::string exits_json;               // the "exits" and "fragments" members (domain_exits.hpp)
};
void write_summary(const std::string& path, const RunSummary& s);

}  // namespace tfsi::engine
