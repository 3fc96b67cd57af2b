/*---------------------------------------------------------------------------*\
    ThrombusFSI OpenFOAM adapter: OpenFOAM fields <-> the coupling library.

Class
    Foam::tfsiAdapter

Description
    What the tfsiCoupling function object does, behind its forwarding methods: joins the MPMD job, owns the
    fields the coupling adds to the mesh (alpha_s, g_s, U_s, the engine's cap tfsi_gMax of the forcing
    weight and, on a dynamic mesh, tfsi_refine: 1 on the cells the engine exchanges, which
    dynamicRefineFvMesh refines on) and turns OpenFOAM's fields into flat buffers for tfsi::coupling::FluidEndpoint (the protocol) and
    tfsi/coupling/cell_fields.hpp (every formula the fluid side applies). It holds no formula of the method.

\*---------------------------------------------------------------------------*/

#ifndef tfsiAdapter_H
#define tfsiAdapter_H

#include "fvMesh.H"
#include "volFields.H"

#include "tfsi/coupling/fluid_endpoint.hpp"

#include <mpi.h>
#include <memory>
#include <vector>

namespace Foam
{

class tfsiAdapter
{
    // Private data

        const fvMesh& mesh_;
        const word UName_;

        //- Communicators: this program's own (app) and the one to the engine (intercommunicator)
        MPI_Comm app_;
        MPI_Comm inter_;
        bool ownMpi_;   // MPI was initialised here (serial OpenFOAM never calls MPI_Init)

        std::unique_ptr<tfsi::coupling::FluidEndpoint> endpoint_;

        //- This rank's cells as flat buffers (centres, volumes, bounding boxes): what the engine's pMesh reads
        std::vector<double> bbMin_, bbMax_;
        tfsi::coupling::LocalCells cells_;

        tfsi::coupling::SolidCellFields solid_;
        std::vector<double> sent_;     // the velocity sent (U, or the reaction velocity)

        //- The forcing's diagnostics of the last solve, summed over the fluid ranks
        tfsi::coupling::ForcingSums forcing_;

        label lastExchange_;
        bool stopped_;
        bool stopRequested_;
        bool meshChanged_;   // since the last exchange: cells and their geometry are new


    // Private Member Functions

        void connect();
        void checkCase() const;
        void computeCells();
        //- After a change of the mesh: its cells as buffers again (computeCells); false when it did not change
        bool listCellsIfChanged();
        void sendBoundary();
        void measureForcing();
        void storeSolid();
        void markRefinement();
        tfsi::coupling::StepHeader header() const;

        static const double* buffer(const vectorField& f);

        tfsiAdapter(const tfsiAdapter&) = delete;
        void operator=(const tfsiAdapter&) = delete;

public:

    //- Connects to the engine and answers the first regroup and exchange (the forcing of the first time step
    //  needs alpha_s and U_s before Time calls execute()).
    tfsiAdapter(const fvMesh& mesh, const word& UName);

    //- Before each time step: the exchange of the current time (once per time index)
    void execute();

    //- The end of the run: the stop message
    void end();

    ~tfsiAdapter();

    //- OpenFOAM changed the mesh (refinement or motion): the cells are listed again before the forcing uses
    //  the solid fields (refresh), or at the latest at the next exchange
    void meshChanged() { meshChanged_ = true; }

    //- After a change of the mesh, before the forcing of the step: the engine's solid fields on the new cells
    //  (the particles at the end of the step), instead of OpenFOAM's mapping of the old ones. Collective.
    void refresh();

    //- The adapter of this mesh's tfsiCoupling function object, or nullptr
    static tfsiAdapter* find(const fvMesh& mesh);
};

} // End namespace Foam

#endif
