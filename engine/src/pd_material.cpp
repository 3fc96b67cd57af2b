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
  if (s.adhesion_strength) m.sa = *s.adhesion_strength;  // the model sets k_a from it (pd/pull_off.hpp)
  m.s1a = s.adhesion_onset;
  m.s2a = s.adhesion_break;
  m.kb = s.collision();
  return m;
}

pd::Options pd_options(const config::RunConfig& cfg) {
  pd::Options opt;
  opt.dp = cfg.particles.spacing;
  opt.horizon_factor = cfg.particles.horizon_ratio;
  opt.damping = cfg.pd.damping;
  opt.courant = cfg.pd.courant;
  opt.collision_radius_factor = cfg.pd.collision_radius;
  opt.contact_damping = cfg.pd.contact_damping;
  opt.stability = cfg.pd.stability;
  opt.stabilisation_scale = cfg.pd.stabilisation_scale;
  opt.influence = cfg.pd.influence == config::Influence::Conical    ? pd::Influence::Conical
                  : cfg.pd.influence == config::Influence::Gaussian ? pd::Influence::Gaussian
                                                                    : pd::Influence::Constant;
  return opt;
}

}  // namespace tfsi::engine
