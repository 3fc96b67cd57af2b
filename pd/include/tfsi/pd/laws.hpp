#pragma once
// Constitutive-law dispatch: one switch per particle (never per bond). A new law is one header in
// laws/ with static pk1() and energy(), plus one enum value in material.hpp and one case below.
#include "tfsi/pd/laws/neo_hookean.hpp"
#include "tfsi/pd/laws/ogden.hpp"
#include "tfsi/pd/laws/st_venant_kirchhoff.hpp"
#include "tfsi/pd/material.hpp"

namespace tfsi::pd {

inline void first_piola(Law law, const double F[9], double mu, double beta, double kappa, double P[9]) {
  switch (law) {
    case Law::Ogden: laws::Ogden::pk1(F, mu, beta, kappa, P); return;
    case Law::NeoHookean: laws::NeoHookean::pk1(F, mu, beta, kappa, P); return;
    case Law::StVenantKirchhoff: laws::StVenantKirchhoff::pk1(F, mu, beta, kappa, P); return;
  }
}

inline double strain_energy_density(Law law, const double F[9], double mu, double beta, double kappa) {
  switch (law) {
    case Law::Ogden: return laws::Ogden::energy(F, mu, beta, kappa);
    case Law::NeoHookean: return laws::NeoHookean::energy(F, mu, beta, kappa);
    case Law::StVenantKirchhoff: return laws::StVenantKirchhoff::energy(F, mu, beta, kappa);
  }
  return 0.0;
}

// Small-strain shear modulus of a law with these parameters (used for wave speeds / time steps).
inline double shear_modulus(Law law, double mu, double beta) {
  return law == Law::Ogden ? 0.5 * mu * beta : mu;
}

}  // namespace tfsi::pd
