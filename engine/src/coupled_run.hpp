// The engine's side of the coupled MPMD job: handshake, regroup, the per-step exchange, output, stop.
#pragma once

#include "tfsi/config/run_config.hpp"

#include <mpi.h>

namespace tfsi::engine {

// Runs the coupled job on the engine's app communicator `app` joined to the fluid by `inter`.
// restart: continue from the engine checkpoint taken at the fluid's start time (docs/checkpoint.md).
// Returns the process exit status (0 on a clean stop); fatal problems end the whole job (abort_job).
int run_coupled(const config::RunConfig& cfg, MPI_Comm app, MPI_Comm inter, bool restart = false);

}  // namespace tfsi::engine
