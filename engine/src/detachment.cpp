#include "detachment.hpp"

#include <algorithm>
#include <cstdio>

namespace tfsi::engine {

void Detachment::update(const Scene& scene, double t, MPI_Comm app) {
  const pd_mpi::DistributedModel* pd = scene.pd();
  if (!pd) return;
  const SolidView& s = scene.solid();
  double dmax = 0.0;
  for (double d : s.damage) dmax = std::max(dmax, d);
  MPI_Allreduce(&dmax, &max_damage, 1, MPI_DOUBLE, MPI_MAX, app);
  if (!scene.has_walls()) return;
  clot_dg = pd->clot_surface_damage();
  const std::size_t n0 = scene.rigid_count();
  for (std::size_t k = 0; k < scene.pd_index().size(); ++k) {
    const std::size_t i = scene.pd_index()[k];
    if (particle_time[i] < 0 && s.surface_damage[n0 + k] >= threshold) particle_time[i] = t;
  }
  if (clot_time < 0 && clot_dg >= threshold) {
    clot_time = t;
    int rank = 0;
    MPI_Comm_rank(app, &rank);
    if (rank == 0)
      std::printf("[tfsi engine] clot detached: surface damage d_G = %.3f >= %.1f at t = %.6g s\n", clot_dg, threshold,
                  t);
  }
}

}  // namespace tfsi::engine
