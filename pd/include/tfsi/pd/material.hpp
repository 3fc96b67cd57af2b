#pragma once
// Per-particle material and adhesion parameters (every one may vary per particle).
#include <cstdint>
#include <limits>

namespace tfsi::pd {

enum class Law : std::uint8_t { Ogden = 0, NeoHookean = 1, StVenantKirchhoff = 2 };

struct MaterialParams {
  Law law = Law::Ogden;
  double mu = 360.0;       // Ogden mu_c (small-strain shear modulus is mu*beta/2); NH/SVK: shear modulus G
  double beta = 7.0;       // Ogden exponent (unused by NH/SVK)
  double kappa = 1.0e4;    // bulk modulus; also sets the stabilisation stiffness (12)
  double rho = 1000.0;     // density
  double s1 = std::numeric_limits<double>::infinity();  // bond damage onset stretch (14)
  double s2 = std::numeric_limits<double>::infinity();  // bond break stretch (14)
  double ka = 0.0;         // adhesive constant k_a (46)
  double sa = 0.0;         // adhesive strength (a pull-off stress): when > 0 it replaces ka, which the Model sets so
                           // that a flat wall's uniform pull-off stress on its lattice is sa (pull_off.hpp)
  double kb = 1.0e6;       // collision constant k_b (50) (paper: 100 kappa_c)
  double s1a = 1.03;       // adhesive damage onset (49)
  double s2a = 1.05;       // adhesive break (49)
};

}  // namespace tfsi::pd
