// Run-time guards: checks on the coupled particles that end the job with a message naming what went wrong
// (docs/architecture.md, failure handling). Each check is a pure function of plain data returning the
// failure, if any; the driver makes the ending collective (every engine rank writes a last output first).
#pragma once

#include "scene.hpp"
#include "tfsi/config/run_config.hpp"

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace tfsi::engine {

struct GuardFailure {
  std::string message;
  int code = 6;  // exit status of the job (docs/architecture.md)
};

// Where a step stands, for the messages.
struct StepStamp {
  long step = 0;
  double time = 0;
};

// A free deformable particle with no part of its cuboid on the pMesh (coverage[k] <= 0, 0..n of the view)
// that is not inside any received fluid cell either (`inside_fluid_cell`) has left the fluid domain.
// Returns the coupled indices of such particles (exits through an opening are sorted out by domain_exits.hpp).
std::vector<std::size_t> lost_particles(const Scene& scene, const std::vector<double>& coverage,
                                        const std::function<bool(const double*)>& inside_fluid_cell);
// A lost particle that did not leave through an exit patch (through a wall, or placed outside the mesh).
GuardFailure lost_particle_failure(const config::RunConfig& cfg, const SolidView& s, std::size_t k, StepStamp at,
                                   const std::string& exits);

// More PD sub-steps in one fluid step than pd.max_substeps (a stiffening or runaway body).
std::optional<GuardFailure> check_substeps(const config::RunConfig& cfg, int substeps, double fluid_dt, StepStamp at);

// A non-finite position or velocity, or a particle faster than pd.max_speed (first one found on this rank).
std::optional<GuardFailure> check_motion(const config::RunConfig& cfg, const SolidView& s, StepStamp at);

// The kinetic energy of the deformable bodies above pd.max_kinetic_energy, or grown by more than
// pd.kinetic_energy_growth within the last `window` fluid steps (from at least the floor
// 0.5 M (1e-3 pd.max_speed)^2): an unstable coupling or sub-cycling, caught while the state is still finite.
class KineticEnergyGuard {
 public:
  static constexpr std::size_t window = 10;
  // ke: the collective kinetic energy after the step; mass: of the deformable bodies.
  std::optional<GuardFailure> check(const config::RunConfig& cfg, double ke, double mass, StepStamp at);
  std::vector<double>& history() { return history_; }  // checkpointed
 private:
  std::vector<double> history_;
};

}  // namespace tfsi::engine
