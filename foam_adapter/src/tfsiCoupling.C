#include "tfsiCoupling.H"
#include "addToRunTimeSelectionTable.H"

#include <cstdlib>

namespace Foam
{
namespace functionObjects
{
    defineTypeNameAndDebug(tfsiCoupling, 0);
    addToRunTimeSelectionTable(functionObject, tfsiCoupling, dictionary);
}
}


Foam::functionObjects::tfsiCoupling::tfsiCoupling
(
    const word& name,
    const Time& runTime,
    const dictionary& dict
)
:
    fvMeshFunctionObject(name, runTime, dict),
    adapter_(new tfsiAdapter(mesh_, dict.lookupOrDefault<word>("U", "U")))
{}


bool Foam::functionObjects::tfsiCoupling::read(const dictionary& dict)
{
    return fvMeshFunctionObject::read(dict);
}


bool Foam::functionObjects::tfsiCoupling::execute()
{
    const Time& t = mesh_.time();
    // Time calls execute() once more after the last step (before end()): nothing to advance then.
    if (t.value() >= t.endTime().value() - 0.5*t.deltaTValue()) return true;
    // Fault injection for the failure tests: an OpenFOAM FatalError at this time index.
    if (const char* f = std::getenv("TFSI_FAULT_FLUID_STEP"))
    {
        if (t.timeIndex() == std::atol(f))
        {
            FatalErrorInFunction
                << "fault injected by TFSI_FAULT_FLUID_STEP=" << f << " at t = " << t.value()
                << exit(FatalError);
        }
    }
    adapter_->execute();
    return true;
}


bool Foam::functionObjects::tfsiCoupling::write()
{
    return true;
}


bool Foam::functionObjects::tfsiCoupling::end()
{
    adapter_->end();
    return true;
}


void Foam::functionObjects::tfsiCoupling::updateMesh(const mapPolyMesh&)
{
    adapter_->meshChanged();
}


void Foam::functionObjects::tfsiCoupling::movePoints(const polyMesh&)
{
    adapter_->meshChanged();
}
