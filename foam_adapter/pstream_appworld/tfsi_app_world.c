// Definition of tfsi_app_world(): the world communicator split by MPI_APPNUM (the MPMD application context).
// The engine performs exactly the same split (engine/coupling), so the collective sequence over the real
// world matches on both programs: split, leader exchange, MPI_Intercomm_create.
#define TFSI_APP_WORLD_IMPL 1
#include "tfsi_app_world.h"

#include <stdlib.h>

static MPI_Comm app_world = MPI_COMM_NULL;

MPI_Comm tfsi_app_world(void)
{
    int initialised = 0, finalised = 0;
    MPI_Initialized(&initialised);
    MPI_Finalized(&finalised);
    if (!initialised || finalised) return MPI_COMM_WORLD;
    if (app_world == MPI_COMM_NULL)
    {
        int* appnum = NULL;
        int found = 0, rank = 0;
        MPI_Comm_get_attr(MPI_COMM_WORLD, MPI_APPNUM, &appnum, &found);
        MPI_Comm_rank(MPI_COMM_WORLD, &rank);
        int colour = found ? *appnum : 0;
        /* Launchers without MPMD application contexts (srun --multi-prog) set TFSI_APPNUM per rank. */
        const char* env = getenv("TFSI_APPNUM");
        if (env) colour = atoi(env);
        MPI_Comm_split(MPI_COMM_WORLD, colour, rank, &app_world);
    }
    return app_world;
}
