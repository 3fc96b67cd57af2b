#include "tfsiDirectForcing.H"
#include "tfsiAdapter.H"
#include "fvMatrices.H"
#include "uniformDimensionedFields.H"
#include "addToRunTimeSelectionTable.H"

#include "tfsi/coupling/cell_fields.hpp"

namespace Foam
{
namespace fv
{
    defineTypeNameAndDebug(tfsiDirectForcing, 0);
    addToRunTimeSelectionTable(option, tfsiDirectForcing, dictionary);
}
}


Foam::fv::tfsiDirectForcing::tfsiDirectForcing
(
    const word& name,
    const word& modelType,
    const dictionary& dict,
    const fvMesh& mesh
)
:
    option(name, modelType, dict, mesh),
    gMax_(-1),
    // The coefficient c_P/V_P (1/s) of the last constrain, read by tfsiCoupling for the force, power and reaction
    // velocity; written so that a restart sends the same forcing diagnostics as the uninterrupted run.
    coefficient_
    (
        IOobject("tfsi_c", mesh.time().timeName(), mesh, IOobject::READ_IF_PRESENT, IOobject::AUTO_WRITE),
        mesh,
        dimensionedScalar(dimless/dimTime, Zero)
    )
{
    read(dict);
    fieldNames_ = coeffs_.lookupOrDefault<wordList>("fields", wordList(1, word("U")));
    applied_.setSize(fieldNames_.size(), false);
}


void Foam::fv::tfsiDirectForcing::constrain(fvMatrix<vector>& eqn, const label)
{
    // The mesh changed in this step (adaptive refinement): g_s and U_s on the new cells, from the engine.
    if (tfsiAdapter* adapter = tfsiAdapter::find(mesh_)) adapter->refresh();
    if
    (
        !mesh_.foundObject<volScalarField>("g_s")
     || !mesh_.foundObject<volVectorField>("U_s")
     || !mesh_.foundObject<uniformDimensionedScalarField>("tfsi_gMax")
    )
    {
        FatalErrorInFunction
            << "fvOption " << name_ << " needs the fields g_s and U_s of the tfsiCoupling function object: "
            << "add it to system/controlDict (see docs/coupling-your-case.md)"
            << exit(FatalError);
    }
    const volScalarField& g = mesh_.lookupObject<volScalarField>("g_s");
    const volVectorField& Us = mesh_.lookupObject<volVectorField>("U_s");
    // gMax not given here: the engine's cap (EngineHello::g_max).
    const scalar gMax =
        gMax_ > 0 ? gMax_ : mesh_.lookupObject<uniformDimensionedScalarField>("tfsi_gMax").value();

    // Eq. (35) through the assembled row (see the class description).
    const scalarField A(eqn.A()().primitiveField());
    const scalarField& V = mesh_.V();
    scalarField& diag = eqn.diag();
    vectorField& source = eqn.source();
    forAll(g, i)
    {
        const scalar gi = min(g[i], gMax);
        coefficient_[i] = 0;
        if (gi <= 0) continue;
        const scalar c = tfsi::coupling::forcing_coefficient(gi, A[i], V[i]);
        diag[i] += c;
        source[i] += c*Us[i];
        coefficient_[i] = c/V[i];
    }
}


bool Foam::fv::tfsiDirectForcing::read(const dictionary& dict)
{
    if (option::read(dict))
    {
        gMax_ = coeffs_.lookupOrDefault<scalar>("gMax", -1);  // -1: the engine's cap
        if (coeffs_.found("gMax") && (gMax_ <= 0 || gMax_ >= 1))
        {
            FatalIOErrorInFunction(coeffs_)
                << "gMax = " << gMax_ << " must lie in (0, 1)" << exit(FatalIOError);
        }
        return true;
    }
    return false;
}
