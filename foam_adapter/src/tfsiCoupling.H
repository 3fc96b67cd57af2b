/*---------------------------------------------------------------------------*\
    ThrombusFSI OpenFOAM adapter: the coupling function object.

Class
    Foam::functionObjects::tfsiCoupling

Description
    Joins an unchanged OpenFOAM solver (pimpleFoam) to the tfsi engine running as the second program of the
    same MPMD job. At start it sends the engine the geometry of the cells the engine asks for (those whose
    bounding box overlaps an engine rank's active box); before every time step it sends the cell velocity
    of those cells and receives the solid volume fraction alpha_s and the solid velocity U_s, stored on the
    mesh for the tfsiDirectForcing fvOption. At the end of the run it sends the stop message.

    All wire formats live in engine/coupling (tfsi/coupling/protocol.hpp): this class only turns OpenFOAM
    fields into flat double buffers and back.

Usage
    system/controlDict:
    \verbatim
    libs ("libtfsiFoamAdapter.so");
    functions
    {
        tfsi
        {
            type    tfsiCoupling;
            libs    ("libtfsiFoamAdapter.so");
            U       U;          // velocity field name (default U)
        }
    }
    \endverbatim

\*---------------------------------------------------------------------------*/

#ifndef functionObjects_tfsiCoupling_H
#define functionObjects_tfsiCoupling_H

#include "fvMeshFunctionObject.H"
#include "volFields.H"

#include "tfsi/coupling/protocol.hpp"

#include <mpi.h>
#include <vector>

namespace Foam
{
namespace functionObjects
{

class tfsiCoupling
:
    public fvMeshFunctionObject
{
    // Private data

        word UName_;

        //- Communicators: this program's own (app) and the one to the engine (intercommunicator)
        MPI_Comm app_;
        MPI_Comm inter_;

        //- MPI was initialised by us (serial OpenFOAM never calls MPI_Init)
        bool ownMpi_;

        //- The engine's side of the handshake
        int nEngineRanks_;
        int sharpening_;
        scalar sharpeningParameter_;
        scalar sharpeningThreshold_;
        scalar timeout_;
        bool reactionForce_;
        bool staticSolid_;     // every body static: after the first answer, send u without waiting
        bool haveSolid_;       // alpha_s, U_s of an engine answer are in place
        //- Static scene: the last velocity message, in flight while the fluid solves the next step
        std::vector<std::vector<double>> pendingSends_;
        std::vector<MPI_Request> pendingRequests_;
        void waitPending();   // coupling.solid_force: reaction (send u_r instead of U)

        //- Local cell lists per engine rank (cells overlapping that rank's active box)
        std::vector<std::vector<label>> cellLists_;

        //- Bounding box of every local cell (what the pMesh weights (38) use)
        List<boundBox> cellBoxes_;

        //- Time index of the last exchange (one exchange per time step)
        label lastExchange_;
        bool regroupNext_;
        bool stopped_;

        //- Max |U - U_s| over cells with alpha_s >= 0.999 and their count, sent with the next step
        scalar solidSlip_;
        label solidCells_;

        //- Force and power of the direct forcing on the fluid in the last step (per unit density)
        vector forcingForce_;
        scalar forcingPower_;


    // Private Member Functions

        void connect();
        void computeCellBoxes();
        void regroup();
        void exchange();
        void stop();
        void measureForcing();

        //- What the engine's (32) reads per cell: U, or with solid_force = reaction the velocity u_r whose
        //  (32) over the solid part of the cell is minus the direct forcing there (docs/architecture.md)
        tmp<vectorField> sentVelocity() const;

        //- Header of a step or stop message about the current time
        tfsi::coupling::StepHeader header(const int command) const;

        tfsiCoupling(const tfsiCoupling&) = delete;
        void operator=(const tfsiCoupling&) = delete;

public:

    TypeName("tfsiCoupling");

    tfsiCoupling(const word& name, const Time& runTime, const dictionary& dict);

    virtual ~tfsiCoupling();

    virtual bool read(const dictionary& dict);
    virtual bool execute();
    virtual bool write();
    virtual bool end();

    //- Sharpening g(alpha) of eq. (58) as configured by the engine
    scalar sharpen(const scalar alpha) const;
};

} // End namespace functionObjects
} // End namespace Foam

#endif
