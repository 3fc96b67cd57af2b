// tfsi-engine: the PD + pMesh engine, the second program of the MPMD job
//   mpirun -np N pimpleFoam -parallel : -np M tfsi-engine run run.yaml
// (normally launched through bin/tfsi, which also validates the config before starting any MPI job).
#include "adhesion_calibration.hpp"
#include "coupled_run.hpp"
#include "rigid_cloud.hpp"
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
    "       tfsi-engine check CONFIG.yaml   validate the config (no MPI); exit 0 if valid, 2 if not\n"
    "       tfsi-engine info CONFIG.yaml    what the scene will compute: bodies, particles, work, memory\n"
    "       tfsi-engine calibrate adhesion CONFIG.yaml [--out DIR] ...\n"
    "                                       virtual pull-off test of the adhesive materials (PD only)\n"
    "       tfsi-engine schema              print the config reference (docs/config.md)\n"
    "       tfsi-engine --version | --help\n";

int check(const std::string& path) {
  try {
    const tfsi::config::RunConfig cfg = tfsi::config::load_run_config(path);
    std::printf("%s: valid (run '%s', %zu bod%s, d_p = %g m, output in %s)\n", path.c_str(), cfg.run.name.c_str(),
                cfg.bodies.size(), cfg.bodies.size() == 1 ? "y" : "ies", cfg.particles.spacing,
                cfg.run.output_dir.c_str());
    tfsi::engine::print_adhesion_in_force(cfg, stdout);  // k_a and the interface strength in force
    return 0;
  } catch (const tfsi::config::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
}

int info(const std::string& path) {
  tfsi::config::RunConfig cfg;
  try {
    cfg = tfsi::config::load_run_config(path);
  } catch (const tfsi::config::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  const tfsi::engine::RigidCloud cloud = tfsi::engine::make_rigid_cloud(cfg.bodies, cfg.particles.spacing);
  std::vector<std::size_t> per_body(cfg.bodies.size(), 0);
  for (int b : cloud.body) ++per_body[static_cast<std::size_t>(b)];
  std::printf("run '%s' (%s)\n  d_p = %g m, horizon %g m (%g d_p), fluid rho = %g kg/m^3\n", cfg.run.name.c_str(),
              path.c_str(), cfg.particles.spacing, cfg.particles.horizon(), cfg.particles.horizon_ratio,
              cfg.fluid.rho);
  std::printf("  %-16s %-11s %10s  %s\n", "body", "kind", "particles", "work per step");
  for (std::size_t b = 0; b < cfg.bodies.size(); ++b)
    std::printf("  %-16s %-11s %10zu  %s\n", cfg.bodies[b].name.c_str(), tfsi::config::to_string(cfg.bodies[b].kind).c_str(),
                per_body[b],
                cfg.bodies[b].kind == tfsi::config::BodyKind::Static       ? "transfer only (no PD, no motion)"
                : cfg.bodies[b].kind == tfsi::config::BodyKind::Prescribed ? "transfer + prescribed motion (no PD)"
                                                                           : "transfer + NOSB-PD (sub-cycled)");
  // Memory: positions, reference positions, velocities (9 doubles), id and body (12 bytes) per particle.
  const double mib = cloud.size() * (9 * 8 + 12) / 1048576.0;
  std::printf("  total %zu particles, about %.2f MiB of particle data; cells exchanged: those within %g m of a "
              "body (coupling.active_margin)\n",
              cloud.size(), mib, cfg.coupling.active_margin);
  return 0;
}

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
  int app_rank = 0;
  MPI_Comm_rank(app, &app_rank);
  if (app_rank == 0 && cfg.pd.influence != tfsi::config::Influence::Constant)  // issue 16: not yet in make_pd_model
    std::printf("[tfsi engine] warning: pd.influence '%s' is used by tfsi calibrate, not yet by the coupled run "
                "(constant w; its model set-up does not call engine::pd_options yet)\n",
                tfsi::config::to_string(cfg.pd.influence).c_str());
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
  if (cmd == "info" && argc == 3) return info(argv[2]);
  if (cmd == "check" && argc == 3) return check(argv[2]);
  if (cmd == "calibrate") return tfsi::engine::calibrate_adhesion(std::vector<std::string>(argv + 2, argv + argc));
  const bool restart = argc > 2 && std::string(argv[argc - 1]) == "--restart";
  const int nargs = argc - (restart ? 1 : 0);
  if (cmd == "run" && nargs == 3) return run(argv[2], restart);
  if (nargs == 2 && cmd.size() > 5 && (cmd.rfind(".yaml") == cmd.size() - 5 || cmd.rfind(".yml") == cmd.size() - 4))
    return run(cmd, restart);
  std::fputs(usage, stderr);
  return 2;
}
