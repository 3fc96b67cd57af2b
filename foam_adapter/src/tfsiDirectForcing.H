/*---------------------------------------------------------------------------*\
    ThrombusFSI OpenFOAM adapter: the direct-forcing momentum source.

Class
    Foam::fv::tfsiDirectForcing

Description
    Applies the immersed-body direct forcing of the paper, eq. (35),
        f_P = g(alpha_s) a_P (U_s - U*),
    to the assembled momentum matrix in the fvOptions constrain hook, before the momentum predictor and the
    pressure equation. It adds c_P = g/(1 - g) A_P V_P to the diagonal and c_P U_s to the source, where A_P is
    the assembled diagonal per unit volume (eqn.A()). Solving the row gives
        U_P = (1 - g) U*_P + g U_s,P,   i.e.   f_P = g A_P (U_s - U*)  exactly (35) with a_P = A_P,
    and a_P -> 1/dt as dt -> 0 since A_P = 1/dt + (convection + diffusion). Because the coefficient sits in
    the matrix, rAU = 1/A used by the pressure equation sees it, and a fully solid cell (g -> 1) keeps
    U = U_s through the pressure correction (derivation: docs/architecture.md, "Forcing").

    g_s and U_s are filled by the tfsiCoupling function object every time step; this option owns the field
    tfsi_c = c_P/V_P that the function object reads back for the force, power and reaction velocity.

Usage
    constant/fvOptions:
    \verbatim
    tfsiForcing
    {
        type            tfsiDirectForcing;
        libs            ("libtfsiFoamAdapter.so");
        fields          (U);        // default (U)
        gMax            0.999999;   // cap of g in the coefficient g/(1-g); default: the engine's,
                                    // 1 - 1e-6 with coupling.solid_force slip, 0.9 with reaction
    }
    \endverbatim

\*---------------------------------------------------------------------------*/

#ifndef fv_tfsiDirectForcing_H
#define fv_tfsiDirectForcing_H

#include "fvOption.H"
#include "volFields.H"

namespace Foam
{
namespace fv
{

class tfsiDirectForcing
:
    public option
{
    scalar gMax_;
    volScalarField coefficient_;

public:

    TypeName("tfsiDirectForcing");

    tfsiDirectForcing
    (
        const word& name,
        const word& modelType,
        const dictionary& dict,
        const fvMesh& mesh
    );

    virtual ~tfsiDirectForcing() = default;

    virtual void constrain(fvMatrix<vector>& eqn, const label fieldi);

    virtual bool read(const dictionary& dict);
};

} // End namespace fv
} // End namespace Foam

#endif
