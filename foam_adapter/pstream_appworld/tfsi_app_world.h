// Force-included (-include) into every translation unit of the rebuilt libPstream.
//
// OpenFOAM v1912's Pstream uses MPI_COMM_WORLD directly, so in an MPMD job (pimpleFoam : engine) a parallel
// pimpleFoam would take the engine's ranks for its own. Rebuilding Debian's libPstream from the same source
// with MPI_COMM_WORLD redefined to the communicator of OpenFOAM's own application context (the world split
// by MPI_APPNUM) fixes that without touching any OpenFOAM solver. See docs/architecture.md, "Launch".
#ifndef TFSI_APP_WORLD_H
#define TFSI_APP_WORLD_H
#ifndef OMPI_SKIP_MPICXX
#define OMPI_SKIP_MPICXX 1
#endif
#include <mpi.h>
#ifdef __cplusplus
extern "C" {
#endif
// The application-context communicator; created (collectively over the real world) on first use after
// MPI_Init. Returns the real world before MPI_Init or after MPI_Finalize.
MPI_Comm tfsi_app_world(void);
#ifdef __cplusplus
}
#endif
#ifndef TFSI_APP_WORLD_IMPL
#undef MPI_COMM_WORLD
#define MPI_COMM_WORLD tfsi_app_world()
#endif
#endif
