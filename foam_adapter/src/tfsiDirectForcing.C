#include "tfsiDirectForcing.H"
#include "tfsiAdapterState.H"
#include "fvMatrices.H"
#include "volFields.H"
#include "addToRunTimeSelectionTable.H"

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
    gMax_(-1)
{
    read(dict);
    fieldNames_ = coeffs_.lookupOrDefault<wordList>("fields", wordList(1, word("U")));
    applied_.setSize(fieldNames_.size(), false);
}


void Foam::fv::tfsiDirectForcing::constrain(fvMatrix<vector>& eqn, const label)
{
    if
    (
        !mesh_.foundObject<volScalarField>("g_s")
     || !mesh_.foundObject<volVectorField>("U_s")
     || !mesh_.foundObject<volScalarField>("tfsi_c")
    )
    {
        FatalErrorInFunction
            << "fvOption " << name_ << " needs the fields g_s and U_s of the tfsiCoupling function object: "
            << "add it to system/controlDict (see docs/coupling-your-case.md)"
            << exit(FatalError);
    }
    const volScalarField& g = mesh_.lookupObject<volScalarField>("g_s");
    const volVectorField& Us = mesh_.lookupObject<volVectorField>("U_s");
    volScalarField& cOut = const_cast<volScalarField&>(mesh_.lookupObject<volScalarField>("tfsi_c"));

    // Eq. (35) through the assembled row: c = g/(1-g) A_P V (see the class description).
    const scalarField A(eqn.A()().primitiveField());
    const scalarField& V = mesh_.V();
    // gMax not given: 1 - 1e-6 (the solid holds the fluid to ~1e-6 of the slip) with the slip force; 0.9 with
    // the reaction force, where a higher cap makes the interior pressure of a deforming body a growing mode.
    const scalar gMax = gMax_ > 0 ? gMax_ : (tfsi::adapter::solidForceMode() == 1 ? 0.9 : 1 - 1e-6);
    scalarField& diag = eqn.diag();
    vectorField& source = eqn.source();
    forAll(g, i)
    {
        const scalar gi = min(g[i], gMax);
        cOut[i] = 0;
        if (gi <= 0) continue;
        const scalar c = gi/(1 - gi)*A[i]*V[i];
        diag[i] += c;
        source[i] += c*Us[i];
        cOut[i] = c/V[i];   // read back by tfsiCoupling for the force and power diagnostics
    }
}


bool Foam::fv::tfsiDirectForcing::read(const dictionary& dict)
{
    if (option::read(dict))
    {
        gMax_ = coeffs_.lookupOrDefault<scalar>("gMax", -1);  // -1: chosen by the solid force mode
        if (coeffs_.found("gMax") && (gMax_ <= 0 || gMax_ >= 1))
        {
            FatalIOErrorInFunction(coeffs_)
                << "gMax = " << gMax_ << " must lie in (0, 1)" << exit(FatalIOError);
        }
        return true;
    }
    return false;
}
