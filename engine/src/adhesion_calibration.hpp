// The interface strength of a config's adhesive materials (issue 16): the flat-wall strength of the law
// (46)-(49) on the run's lattice (pd/pull_off.hpp), the k_a and strength in force for each material, and the
// virtual pull-off test `tfsi-engine calibrate adhesion CONFIG` (PD only, seconds).
#pragma once

#include "tfsi/config/run_config.hpp"

#include <cstdio>
#include <string>
#include <vector>

namespace tfsi::engine {

// One adhesive material of the config (a deformable body's, or a region's).
struct AdhesionInForce {
  std::string where;          // "body 'clot'" or "body 'clot', region 'stiff'"
  const config::MaterialSpec* material = nullptr;
  bool from_strength = false;  // adhesion_strength given (k_a derived) or adhesion (k_a) given
  double ka = 0.0;             // k_a in force, Pa
  double per_ka_normal = 0.0, per_ka_shear = 0.0;  // flat-wall strengths per unit k_a on this lattice
  double normal = 0.0, shear = 0.0;                // the same in Pa
  double anchor_depth = 0.0;                       // anchor layer used / d_p
};

// Every material with adhesion > 0 or adhesion_strength, evaluated on the config's lattice (horizon_ratio,
// pd.influence; anchors to the depth of the thinnest wall, at most the horizon).
std::vector<AdhesionInForce> adhesion_in_force(const config::RunConfig& cfg);

// Lines for `tfsi check`: k_a and the interface strength (normal, shear; Pa, and N per d_p^2 of contact).
void print_adhesion_in_force(const config::RunConfig& cfg, std::FILE* out);

// `tfsi-engine calibrate adhesion CONFIG [--out DIR] [--patch N] [--height N] [--plot SCRIPT]`: for each
// adhesive material, the lattice strengths and the virtual test on a deformable patch (pulled off normal to a
// flat wall, then a fresh patch sheared), printed and written to DIR/adhesion_<material>.csv; with --plot the
// script is run as `/usr/bin/python3 SCRIPT DIR` (PNG beside each CSV). Returns the exit status.
int calibrate_adhesion(const std::vector<std::string>& args);

}  // namespace tfsi::engine
