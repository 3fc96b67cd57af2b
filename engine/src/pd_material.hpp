// The YAML material of a deformable body or region as the PD library's per-particle parameters.
#pragma once

#include "tfsi/config/run_config.hpp"
#include "tfsi/pd/material.hpp"
#include "tfsi/pd/model.hpp"

namespace tfsi::engine {

// Law, mu, beta, kappa, rho; damage (14) when damage_onset/break are given; adhesion (46)-(49) (k_a, or the
// strength sa from which the model sets k_a) and the collision constant k_b of (50).
pd::MaterialParams pd_material(const config::MaterialSpec& s);

// The PD options of a run: lattice (spacing, horizon_ratio) and the pd section (damping, Courant and elastic
// sub-step limits, collision, stabilisation scale, influence function).
pd::Options pd_options(const config::RunConfig& cfg);

}  // namespace tfsi::engine
