// The YAML material of a deformable body or region as the PD library's per-particle parameters.
#pragma once

#include "tfsi/config/run_config.hpp"
#include "tfsi/pd/material.hpp"

namespace tfsi::engine {

// Law, mu, beta, kappa, rho; damage (14) when damage_onset/break are given; adhesion (46)-(49) and the
// collision constant k_b of (50).
pd::MaterialParams pd_material(const config::MaterialSpec& s);

}  // namespace tfsi::engine
