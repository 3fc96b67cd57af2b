// Writes 3 outputs of the fixture particles to argv[1], then kills itself with SIGKILL without
// closing the file: check_output.py verifies all 3 outputs survive intact.
#include "particle_fixture.hpp"

#include <mpi.h>

#include <csignal>
#include <cstdio>

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT.h5\n", argv[0]);
    MPI_Abort(MPI_COMM_WORLD, 2);
  }
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  auto* writer = new tfsi::output::ParticleWriter(MPI_COMM_WORLD, argv[1]);  // never closed on purpose
  for (int k = 0; k < 3; ++k) {
    const auto p = tfsi::test::fixture(rank, k);
    writer->write(tfsi::test::fixture_time(k), tfsi::test::fixture_step(k), p.view());
  }
  MPI_Barrier(MPI_COMM_WORLD);
  std::raise(SIGKILL);
  return 0;  // not reached
}
