// How conservative is the elastic sub-step limit? For the first deformable body of a run config, with its
// first material and no fluid: random small velocities (1 mm/s), no damping, 20,000 velocity-Verlet steps
// at dt = s * (the limit for pd.stability = 1), for several s; prints the total-energy drift. A limit that
// is too generous shows as a blow-up (drift >> 1). Usage: substep_limit RUN.yaml [s ...]
#include "pd_material.hpp"
#include "tfsi/config/run_config.hpp"
#include "tfsi/geometry/lattice.hpp"
#include "tfsi/pd/model.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

using namespace tfsi;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: substep_limit RUN.yaml [stability ...]\n");
    return 2;
  }
  const config::RunConfig cfg = config::load_run_config(argv[1]);
  const config::BodySpec* body = nullptr;
  for (const auto& b : cfg.bodies)
    if (b.kind == config::BodyKind::Deformable && !body) body = &b;
  if (!body) {
    std::fprintf(stderr, "%s: no deformable body\n", argv[1]);
    return 2;
  }
  const double dp = cfg.particles.spacing;
  // The body's particles as the engine makes them (the one lattice generator, the engine's order).
  const std::vector<double> x =
      geometry::lattice_points(config::to_shape(body->shape), dp, {0, 0, 0}, geometry::LatticeOrder::Lexicographic);
  const config::MaterialSpec& ms = body->material;
  const pd::MaterialParams m = engine::pd_material(ms);  // the engine's own mapping (damage, adhesion too)
  std::vector<double> factors;
  for (int a = 2; a < argc; ++a) factors.push_back(std::atof(argv[a]));
  if (factors.empty()) factors = {0.25, 1, 2, 4, 8};
  std::printf("%s: %zu particles of %g m, horizon %g d_p\n", argv[1], x.size() / 3, dp, cfg.particles.horizon_ratio);
  std::printf("%10s %12s %10s %14s\n", "stability", "sub-step s", "steps", "energy drift");
  for (double s : factors) {
    pd::Options o;
    o.dp = dp;
    o.horizon_factor = cfg.particles.horizon_ratio;
    o.stability = s;
    o.courant = 1e9;  // elastic limit only
    pd::Model model(x, o, m);
    std::mt19937 gen(1);
    std::normal_distribution<double> n(0.0, 1e-3);
    for (std::size_t i = 0; i < 3 * model.size(); ++i) model.velocities_mut()[i] = n(gen);
    model.compute_forces();
    const auto energy = [&] { return model.kinetic_energy() + model.strain_energy() + model.stabilisation_energy(); };
    const double e0 = energy(), dt = model.stable_dt();
    const int steps = 20000;
    for (int k = 0; k < steps; ++k) model.step(dt);
    std::printf("%10g %12.3g %10d %14.3g\n", s, dt, steps, energy() / e0 - 1.0);
  }
  return 0;
}
