// The engine's commands that run no MPI job: check, info and paths (tfsi check / info / run use them).
#pragma once

#include "tfsi/config/run_config.hpp"

#include <optional>
#include <string>
#include <vector>

namespace tfsi::engine {

// Options shared by check, info and paths: CONFIG [-m M] [--run-dir DIR] [--domain X0,Y0,Z0,X1,Y1,Z1]
// [--cell-size H].
struct InspectArgs {
  std::string config;
  int engine_ranks = 1;
  std::string run_dir;  // as tfsi run places the config: DIR/<config file name>; empty: where it is
  std::optional<config::Aabb> domain;  // the fluid mesh's bounding box, when the caller knows the case
  double cell_size = 0;                // its mean cell size (0: unknown, d_p is assumed)
};
// Parses the arguments after the command word; returns false (and prints why) on a bad one.
bool parse_inspect_args(const std::vector<std::string>& args, InspectArgs& out);

// Validates the config and checks the memory estimate against run.max_memory_gb (or the available memory):
// 0 valid, 2 invalid or too large.
int check_command(const InspectArgs& a);
// What the scene will compute, estimated without building it: 0, or 2 for an invalid config.
int info_command(const InspectArgs& a);
// Two lines for the launcher: name=<run name> and output_dir=<absolute output folder>.
int paths_command(const InspectArgs& a);

}  // namespace tfsi::engine
