#include "pd_material.hpp"

namespace tfsi::engine {

pd::MaterialParams pd_material(const config::MaterialSpec& s) {
  pd::MaterialParams m;
  m.law = s.law == config::MaterialLaw::NeoHookean          ? pd::Law::NeoHookean
          : s.law == config::MaterialLaw::StVenantKirchhoff ? pd::Law::StVenantKirchhoff
                                                            : pd::Law::Ogden;
  m.mu = s.mu;
  m.beta = s.beta;
  m.kappa = s.kappa;
  m.rho = s.rho;
  if (s.damage_onset) m.s1 = *s.damage_onset;
  if (s.damage_break) m.s2 = *s.damage_break;
  m.ka = s.adhesion;
  m.s1a = s.adhesion_onset;
  m.s2a = s.adhesion_break;
  m.kb = s.collision();
  return m;
}

}  // namespace tfsi::engine
