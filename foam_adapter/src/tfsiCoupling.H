/*---------------------------------------------------------------------------*\
    ThrombusFSI OpenFOAM adapter: the coupling function object.

Class
    Foam::functionObjects::tfsiCoupling

Description
    Joins an unchanged OpenFOAM solver (pimpleFoam) to the tfsi engine running as the second program of the
    same MPMD job. At start it sends the engine the geometry of the cells the engine asks for (those whose
    bounding box overlaps an engine rank's active box); before every time step it sends the cell velocity
    of those cells and receives the solid volume fraction alpha_s, the forcing weight g_s and the solid
    velocity U_s, stored on the mesh for the tfsiDirectForcing fvOption. At the end of the run it sends the
    stop message.

    Every method forwards to Foam::tfsiAdapter; the wire formats and the formulas live in engine/coupling.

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
#include "tfsiAdapter.H"

#include <memory>

namespace Foam
{
namespace functionObjects
{

class tfsiCoupling
:
    public fvMeshFunctionObject
{
    std::unique_ptr<tfsiAdapter> adapter_;

    tfsiCoupling(const tfsiCoupling&) = delete;
    void operator=(const tfsiCoupling&) = delete;

public:

    TypeName("tfsiCoupling");

    tfsiCoupling(const word& name, const Time& runTime, const dictionary& dict);

    virtual ~tfsiCoupling() = default;

    virtual bool read(const dictionary& dict);
    virtual bool execute();
    virtual bool write();
    virtual bool end();

    //- The mesh changed (adaptive refinement, or motion): the exchanged cells are listed again before the next step
    virtual void updateMesh(const mapPolyMesh& map);
    virtual void movePoints(const polyMesh& mesh);
};

} // End namespace functionObjects
} // End namespace Foam

#endif
