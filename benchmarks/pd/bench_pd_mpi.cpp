// Benchmark: time per PD step of the distributed model (slabs + 2 delta ghosts) on M ranks.
// Usage: mpiexec -np M bench_pd_mpi [n_side ...]   (default 27 and 58)
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "tfsi/pd_mpi/distributed_model.hpp"

using namespace tfsi;

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  std::vector<int> sides;
  for (int a = 1; a < argc; ++a) sides.push_back(std::atoi(argv[a]));
  if (sides.empty()) sides = {27, 58};
  if (rank == 0)
    std::printf("%6s %10s %12s %12s %16s %16s\n", "ranks", "particles", "ghosts/rank", "step_ms_min", "bond_upd/s",
                "upd/s/core");
  for (int n : sides) {
    const double dp = 2e-4;
    auto x = pd::lattice_points(pd::Shape::box({0, 0, 0}, {n * dp, n * dp, n * dp}), dp);
    pd::Options opt;
    opt.dp = dp;
    pd::MaterialParams mp;
    mp.s1 = 1.5;
    mp.s2 = 2.0;
    pd_mpi::DistributedModel dm(MPI_COMM_WORLD, x, opt, mp);
    double* v = dm.local().velocities_mut();
    for (std::size_t i = 0; i < dm.local().size(); ++i)
      v[3 * i] = 1e-3 * std::sin(1e3 * dm.local().reference_positions()[3 * i + 1]);
    const double dt = dm.stable_dt();
    dm.step(dt);
    const int reps = x.size() > 300000 ? 6 : 20;
    double best = 1e300;
    for (int r = 0; r < reps; ++r) {
      MPI_Barrier(MPI_COMM_WORLD);
      const double t0 = MPI_Wtime();
      dm.step(dt);
      double t = MPI_Wtime() - t0, tmax = 0.0;
      MPI_Allreduce(&t, &tmax, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
      best = std::min(best, tmax);
    }
    // owned bonds only (the useful work); ghosts are extra work
    std::size_t nb = 0;
    for (std::size_t i = 0; i < dm.local().size(); ++i)
      if (dm.owned()[i]) nb += dm.local().bond_offsets()[i + 1] - dm.local().bond_offsets()[i];
    std::size_t nbt = 0, ghosts = dm.local().size() - dm.num_owned(), gmax = 0;
    MPI_Allreduce(&nb, &nbt, 1, MPI_UNSIGNED_LONG, MPI_SUM, MPI_COMM_WORLD);
    MPI_Allreduce(&ghosts, &gmax, 1, MPI_UNSIGNED_LONG, MPI_MAX, MPI_COMM_WORLD);
    if (rank == 0)
      std::printf("%6d %10zu %12zu %12.3f %16.3e %16.3e\n", size, dm.num_global(), gmax, 1e3 * best, nbt / best,
                  nbt / best / size);
  }
  MPI_Finalize();
  return 0;
}
