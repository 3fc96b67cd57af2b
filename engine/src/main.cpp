// tfsi-engine: the PD + pMesh engine, the second program of the MPMD job
//   mpirun -np N pimpleFoam -parallel : -np M tfsi-engine run run.yaml
// (normally launched through bin/tfsi, which also validates the config before starting any MPI job).
#include "adhesion_calibration.hpp"
#include "coupled_run.hpp"
#include "inspect.hpp"
#include "tfsi/config/run_config.hpp"
#include "tfsi/coupling/protocol.hpp"

#include <mpi.h>

#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

namespace {

const char* const usage =
    "usage: tfsi-engine run CONFIG.yaml [--restart]\n"
    "                                       run as the engine of a coupled MPMD job; --restart: continue\n"
    "                                       from the checkpoint at the fluid's start time (docs/checkpoint.md)\n"
    "       tfsi-engine check CONFIG.yaml [-m M] [--run-dir DIR]\n"
    "                                       validate the config and its memory estimate on M engine ranks (no MPI);\n"
    "                                       exit 0 if valid, 2 if not; --run-dir: as tfsi run -o DIR places it\n"
    "       tfsi-engine info CONFIG.yaml [-m M] [--run-dir DIR]\n"
    "                                       what the scene will compute, estimated without building it\n"
    "       tfsi-engine paths CONFIG.yaml [--run-dir DIR]   name=<run name>, output_dir=<output folder>\n"
    "       tfsi-engine calibrate adhesion CONFIG.yaml [--out DIR] ...\n"
    "                                       virtual pull-off test of the adhesive materials (PD only)\n"
    "       tfsi-engine schema              print the config reference (docs/config.md)\n"
    "       tfsi-engine --version | --help\n";

int run(const std::string& path, bool restart) {
  MPI_Init(nullptr, nullptr);
  tfsi::config::RunConfig cfg;
  try {
    cfg = tfsi::config::load_run_config(path);
  } catch (const tfsi::config::ConfigError& e) {
    tfsi::coupling::abort_job("tfsi engine", e.what(), 2);
  }
  // Collective over the real world, in the same order as the adapter: split, then connect.
  MPI_Comm app = tfsi::coupling::split_app_world();
  MPI_Comm inter = tfsi::coupling::connect(app, tfsi::coupling::engine_app);
  int status = 0;
  try {
    status = tfsi::engine::run_coupled(cfg, app, inter, restart);
  } catch (const std::exception& e) {
    tfsi::coupling::abort_job("tfsi engine", e.what(), 1);
  }
  MPI_Comm_free(&inter);
  MPI_Comm_free(&app);
  MPI_Finalize();
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string cmd = argc > 1 ? argv[1] : "";
  if (cmd == "--help" || cmd == "-h") {
    std::fputs(usage, stdout);
    return 0;
  }
  if (cmd == "--version") {
    std::printf("tfsi-engine %s (protocol %d)\n", TFSI_VERSION, tfsi::coupling::protocol_version);
    return 0;
  }
  if (cmd == "schema" && argc == 2) {
    std::fputs(tfsi::config::config_reference_markdown().c_str(), stdout);
    return 0;
  }
  if (cmd == "check" || cmd == "info" || cmd == "paths") {
    tfsi::engine::InspectArgs a;
    if (!tfsi::engine::parse_inspect_args(std::vector<std::string>(argv + 2, argv + argc), a)) return 2;
    return cmd == "check" ? tfsi::engine::check_command(a)
           : cmd == "info" ? tfsi::engine::info_command(a)
                           : tfsi::engine::paths_command(a);
  }
  if (cmd == "calibrate") return tfsi::engine::calibrate_adhesion(std::vector<std::string>(argv + 2, argv + argc));
  const bool restart = argc > 2 && std::string(argv[argc - 1]) == "--restart";
  const int nargs = argc - (restart ? 1 : 0);
  if (cmd == "run" && nargs == 3) return run(argv[2], restart);
  if (nargs == 2 && cmd.size() > 5 && (cmd.rfind(".yaml") == cmd.size() - 5 || cmd.rfind(".yml") == cmd.size() - 4))
    return run(cmd, restart);
  std::fputs(usage, stderr);
  return 2;
}
