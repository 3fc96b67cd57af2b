// The clot's detachment record (paper Section 3.6): the largest point damage, the normalised surface damage
// d_G (52), the first time each wall particle's d_G(x_P) reached 0.9 (Fig. 13(b)) and the clot's detachment
// time (d_G >= 0.9).
#pragma once

#include "scene.hpp"

#include <mpi.h>

#include <vector>

namespace tfsi::engine {

struct Detachment {
  static constexpr double threshold = 0.9;  // detachment criterion of Section 3.6
  std::vector<double> particle_time;        // per local PD particle: d_G(x_P) >= threshold since (-1: not yet)
  double max_damage = 0;                    // over all particles (all ranks)
  double clot_dg = 0;                       // d_G (52), normalised
  double clot_time = -1;                    // first time clot_dg >= threshold (-1: attached)

  // Sizes the per-particle record (before a restart restores it).
  void reset(const Scene& scene) { particle_time.assign(scene.pd() ? scene.pd()->local().size() : 0, -1.0); }
  // After a step to time t (collective). Prints the clot's detachment once, on rank 0.
  void update(const Scene& scene, double t, MPI_Comm app);
};

}  // namespace tfsi::engine
