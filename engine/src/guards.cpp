#include "guards.hpp"

#include <cmath>
#include <cstdio>

namespace tfsi::engine {

std::vector<std::size_t> lost_particles(const Scene& scene, const std::vector<double>& coverage,
                                        const std::function<bool(const double*)>& inside_fluid_cell) {
  const SolidView& s = scene.solid();
  std::vector<std::size_t> lost;
  for (std::size_t k = scene.rigid_count(); k < s.size(); ++k)
    if (scene.is_free(k) && coverage[k] <= 0.0 && !inside_fluid_cell(&s.x[3 * k])) lost.push_back(k);
  return lost;
}

GuardFailure lost_particle_failure(const config::RunConfig& cfg, const SolidView& s, std::size_t k, StepStamp at,
                                   const std::string& exits) {
  char buf[768];
  std::snprintf(buf, sizeof buf,
                "particle %lld (body '%s') at (%.6g, %.6g, %.6g) m has left the fluid domain (no fluid cell "
                "under it) at step %ld, t = %.9g s, not through an exit patch (%s): it went through a wall or "
                "started outside the mesh; a last output was written",
                static_cast<long long>(s.id[k]), cfg.bodies[s.body[k]].name.c_str(), s.x[3 * k], s.x[3 * k + 1],
                s.x[3 * k + 2], at.step, at.time, exits.empty() ? "the mesh has none" : ("exits: " + exits).c_str());
  return {buf, 7};
}

std::optional<GuardFailure> check_substeps(const config::RunConfig& cfg, int substeps, double fluid_dt, StepStamp at) {
  if (substeps <= cfg.pd.max_substeps) return std::nullopt;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%d PD sub-steps in one fluid step > pd.max_substeps = %d at step %ld, t = %.9g s (sub-step %.3g s): "
                "the body stiffened or moves too fast for the particle Courant limit; a last output was written",
                substeps, cfg.pd.max_substeps, at.step, at.time, (at.time > 0 ? fluid_dt : 0.0) / substeps);
  return GuardFailure{buf, 6};
}

std::optional<GuardFailure> check_motion(const config::RunConfig& cfg, const SolidView& s, StepStamp at) {
  const double vmax2 = cfg.pd.max_speed * cfg.pd.max_speed;
  char buf[512];
  for (std::size_t p = 0; p < s.size(); ++p) {
    const double* v = &s.v[3 * p];
    const double v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    if (std::isfinite(v2) && v2 > vmax2) {
      std::snprintf(buf, sizeof buf,
                    "particle %lld (body '%s') moves at %.3g m/s > pd.max_speed = %g m/s at step %ld, t = %.9g s: "
                    "the PD sub-cycling or the coupling is unstable (see docs/architecture.md, 'Current limits')",
                    static_cast<long long>(s.id[p]), cfg.bodies[s.body[p]].name.c_str(), std::sqrt(v2),
                    cfg.pd.max_speed, at.step, at.time);
      return GuardFailure{buf, 6};
    }
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(s.x[3 * p + k]) || !std::isfinite(s.v[3 * p + k])) {
        std::snprintf(buf, sizeof buf,
                      "non-finite %s of particle %lld (body '%s') at step %ld, t = %.9g s: the PD sub-cycling or "
                      "the coupling is unstable (see docs/architecture.md, 'Current limits')",
                      std::isfinite(s.x[3 * p + k]) ? "velocity" : "position", static_cast<long long>(s.id[p]),
                      cfg.bodies[s.body[p]].name.c_str(), at.step, at.time);
        return GuardFailure{buf, 6};
      }
  }
  return std::nullopt;
}

std::optional<GuardFailure> KineticEnergyGuard::check(const config::RunConfig& cfg, double ke, double mass,
                                                      StepStamp at) {
  const double floor = 0.5 * mass * std::pow(1e-3 * cfg.pd.max_speed, 2);
  if (history_.size() == window) history_.erase(history_.begin());
  const double oldest = history_.empty() ? floor : std::max(history_.front(), floor);
  history_.push_back(ke);
  char buf[512];
  if (cfg.pd.max_kinetic_energy && ke > *cfg.pd.max_kinetic_energy) {
    std::snprintf(buf, sizeof buf,
                  "kinetic energy of the deformable bodies %.4g J > pd.max_kinetic_energy = %g J at step %ld, "
                  "t = %.9g s; a last output was written",
                  ke, *cfg.pd.max_kinetic_energy, at.step, at.time);
    return GuardFailure{buf, 6};
  }
  if (std::isfinite(ke) && ke > cfg.pd.kinetic_energy_growth * oldest) {
    std::snprintf(buf, sizeof buf,
                  "kinetic energy of the deformable bodies grew from %.4g J to %.4g J within %zu fluid steps "
                  "(> pd.kinetic_energy_growth = %g) at step %ld, t = %.9g s: the coupling or the PD sub-cycling "
                  "is unstable (docs/stability.md); a last output was written",
                  oldest, ke, history_.size() - 1, cfg.pd.kinetic_energy_growth, at.step, at.time);
    return GuardFailure{buf, 6};
  }
  return std::nullopt;
}

}  // namespace tfsi::engine
