#include "tfsiCoupling.H"
#include "tfsiAdapterState.H"
#include "addToRunTimeSelectionTable.H"
#include "Pstream.H"

#include "tfsi/coupling/protocol.hpp"

#include <dlfcn.h>
#include <cmath>
#include <cstdlib>
#include <cstring>

namespace Foam
{
namespace functionObjects
{
    defineTypeNameAndDebug(tfsiCoupling, 0);
    addToRunTimeSelectionTable(functionObject, tfsiCoupling, dictionary);
}
}

namespace cpl = tfsi::coupling;

namespace
{

const char* const side = "tfsi adapter";

// The app-world communicator of the rebuilt libPstream (foam_adapter/pstream_appworld), if it is loaded.
typedef MPI_Comm (*appWorldFn)();
appWorldFn findAppWorld()
{
    return reinterpret_cast<appWorldFn>(dlsym(RTLD_DEFAULT, "tfsi_app_world"));
}

Foam::volScalarField& storeScalar(const Foam::fvMesh& mesh, const Foam::word& name, bool writeIt)
{
    using namespace Foam;
    auto* f = new volScalarField
    (
        IOobject
        (
            name, mesh.time().timeName(), mesh, IOobject::READ_IF_PRESENT,
            writeIt ? IOobject::AUTO_WRITE : IOobject::NO_WRITE
        ),
        mesh,
        dimensionedScalar(dimless, Zero)
    );
    f->store();
    return *f;
}

} // namespace


int& tfsi::adapter::solidForceMode()
{
    static int mode = -1;
    return mode;
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::functionObjects::tfsiCoupling::tfsiCoupling
(
    const word& name,
    const Time& runTime,
    const dictionary& dict
)
:
    fvMeshFunctionObject(name, runTime, dict),
    UName_(dict.lookupOrDefault<word>("U", "U")),
    app_(MPI_COMM_NULL),
    inter_(MPI_COMM_NULL),
    ownMpi_(false),
    nEngineRanks_(0),
    sharpening_(0),
    sharpeningParameter_(1),
    sharpeningThreshold_(0.5),
    timeout_(600),
    reactionForce_(false),
    staticSolid_(false),
    haveSolid_(false),
    lastExchange_(-1),
    regroupNext_(false),
    stopped_(false),
    solidSlip_(0),
    solidCells_(0),
    forcingForce_(Zero),
    forcingPower_(0)
{
    storeScalar(mesh_, "alpha_s", true);
    storeScalar(mesh_, "g_s", true);  // the sharpened forcing weight g(alpha_s) of (58), written for inspection
    // forcing coefficient c_P/V_P (1/s), set by tfsiDirectForcing; written so that a restart sends the
    // same forcing diagnostics (and reaction velocity) as the uninterrupted run
    storeScalar(mesh_, "tfsi_c", true);
    auto* Us = new volVectorField
    (
        IOobject("U_s", mesh_.time().timeName(), mesh_, IOobject::READ_IF_PRESENT, IOobject::AUTO_WRITE),
        mesh_,
        dimensionedVector(dimVelocity, Zero)
    );
    Us->store();

    // On a restart alpha_s, U_s and tfsi_c of the written time are read back (READ_IF_PRESENT): the first
    // message then carries the same forcing diagnostics and, for solid_force reaction, the same u_r as
    // the uninterrupted run sent at that time.
    connect();
    measureForcing();
    computeCellBoxes();
    regroup();
    // The forcing of the first time step needs alpha_s and U_s now: Time calls execute() only from the
    // second step on (functionObjectList::start() only reads).
    exchange();
}


Foam::functionObjects::tfsiCoupling::~tfsiCoupling()
{}


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

void Foam::functionObjects::tfsiCoupling::connect()
{
    int initialised = 0;
    MPI_Initialized(&initialised);
    appWorldFn appWorld = findAppWorld();

    if (Pstream::parRun())
    {
        if (!appWorld)
        {
            FatalErrorInFunction
                << "parallel OpenFOAM in a coupled job needs the app-world libPstream built by setup.sh "
                << "first on LD_LIBRARY_PATH; launch the job with `tfsi run` (bin/tfsi)"
                << exit(FatalError);
        }
        app_ = appWorld();
    }
    else
    {
        // Serial OpenFOAM never initialises MPI.
        if (!initialised)
        {
            int provided = 0;
            MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SINGLE, &provided);
            ownMpi_ = true;
        }
        app_ = appWorld ? appWorld() : cpl::split_app_world();
    }

    inter_ = cpl::connect(app_, cpl::fluid_app);

    const Time& t = mesh_.time();
    cpl::FluidHello hello;
    MPI_Comm_size(app_, &hello.n_fluid_ranks);
    hello.start_time = t.startTime().value();
    hello.end_time = t.endTime().value();
    hello.dt = t.deltaTValue();
    const word wc = t.controlDict().lookupOrDefault<word>("writeControl", "timeStep");
    const scalar wi = t.controlDict().lookupOrDefault<scalar>("writeInterval", 1);
    if (wc == "runTime" || wc == "adjustableRunTime" || wc == "adjustable") hello.write_interval = wi;
    else if (wc == "timeStep") hello.write_interval = wi*t.deltaTValue();
    const std::string dir = t.rootPath()/t.globalCaseName();
    std::strncpy(hello.case_dir, dir.c_str(), sizeof(hello.case_dir) - 1);

    cpl::send_to_remote_leader(inter_, app_, &hello, sizeof hello, cpl::tag_hello, 600, "the engine (hello)");
    cpl::EngineHello engine;
    cpl::recv_from_remote_leader
    (
        inter_, app_, &engine, sizeof engine, cpl::tag_engine_hello, 600, "the engine's hello"
    );
    if (engine.version != cpl::protocol_version)
    {
        cpl::abort_job
        (
            side, "protocol version mismatch: adapter " + std::to_string(cpl::protocol_version)
          + ", engine " + std::to_string(engine.version) + " (rebuild both with setup.sh)", 3
        );
    }
    nEngineRanks_ = engine.n_engine_ranks;
    sharpening_ = engine.sharpening;
    sharpeningParameter_ = engine.sharpening_parameter;
    sharpeningThreshold_ = engine.sharpening_threshold;
    timeout_ = engine.timeout_s;
    reactionForce_ = engine.solid_force == 1;
    tfsi::adapter::solidForceMode() = engine.solid_force;
    staticSolid_ = engine.static_solid == 1;

    Info<< "tfsiCoupling: connected to engine run '" << engine.run_name << "' on " << nEngineRanks_
        << " rank(s), " << hello.n_fluid_ranks << " fluid rank(s), solid force "
        << (reactionForce_ ? "reaction" : "slip") << endl;
}


void Foam::functionObjects::tfsiCoupling::computeCellBoxes()
{
    // Cell bounding boxes from the faces (no per-cell allocation).
    const pointField& pts = mesh_.points();
    const faceList& faces = mesh_.faces();
    const labelList& own = mesh_.faceOwner();
    const labelList& nei = mesh_.faceNeighbour();

    cellBoxes_.setSize(mesh_.nCells());
    forAll(cellBoxes_, i)
    {
        cellBoxes_[i] = boundBox::invertedBox;
    }
    forAll(faces, fi)
    {
        const face& f = faces[fi];
        forAll(f, k)
        {
            cellBoxes_[own[fi]].add(pts[f[k]]);
            if (fi < nei.size())
            {
                cellBoxes_[nei[fi]].add(pts[f[k]]);
            }
        }
    }
}


void Foam::functionObjects::tfsiCoupling::regroup()
{
    // Engine -> fluid: every engine rank's active boxes (count, then min and max of each).
    std::vector<std::vector<double>> boxes;
    cpl::recv_all_sized(inter_, boxes, cpl::tag_boxes, timeout_, "the engine's active boxes");

    // Fluid -> engine: totals of this rank's mesh, then the geometry of the cells in each box.
    const vectorField& C = mesh_.C();
    const scalarField& V = mesh_.V();
    cellLists_.assign(nEngineRanks_, {});
    std::vector<std::vector<double>> sends(nEngineRanks_);
    for (int e = 0; e < nEngineRanks_; ++e)
    {
        const std::vector<double>& b = boxes[e];
        std::vector<label>& list = cellLists_[e];
        List<boundBox> active(static_cast<label>(b[0]));
        forAll(active, k)
        {
            const double* q = &b[1 + 6*k];
            active[k] = boundBox(point(q[0], q[1], q[2]), point(q[3], q[4], q[5]));
        }
        forAll(cellBoxes_, i)
        {
            forAll(active, k)
            {
                if (active[k].overlaps(cellBoxes_[i]))
                {
                    list.push_back(i);
                    break;
                }
            }
        }
        std::vector<double>& s = sends[e];
        s.reserve(3 + cpl::geometry_stride*list.size());
        s.push_back(mesh_.nCells());
        s.push_back(sum(V));
        s.push_back(list.size());
        for (const label i : list)
        {
            const boundBox& bb = cellBoxes_[i];
            s.insert(s.end(), {C[i].x(), C[i].y(), C[i].z(), V[i],
                               bb.min().x(), bb.min().y(), bb.min().z(),
                               bb.max().x(), bb.max().y(), bb.max().z()});
        }
    }
    cpl::send_all_sized(inter_, sends, cpl::tag_geometry, timeout_, "the engine (cell geometry)");
    regroupNext_ = false;
}


tfsi::coupling::StepHeader Foam::functionObjects::tfsiCoupling::header(const int command) const
{
    const Time& t = mesh_.time();
    cpl::StepHeader h;
    h.command = command;
    h.time_index = t.timeIndex();
    h.time = t.value();
    h.dt = t.deltaTValue();
    h.solid_slip = solidSlip_;
    h.solid_cells = solidCells_;
    for (int k = 0; k < 3; ++k) h.fluid_force[k] = forcingForce_[k];
    h.fluid_power = forcingPower_;
    h.write_time = t.writeTime() ? 1 : 0;
    return h;
}


void Foam::functionObjects::tfsiCoupling::exchange()
{
    const Time& t = mesh_.time();
    if (t.timeIndex() == lastExchange_ || stopped_) return;
    lastExchange_ = t.timeIndex();

    if (regroupNext_) regroup();

    cpl::StepHeader h = header(static_cast<int>(cpl::Command::step));
    const tmp<vectorField> tu = sentVelocity();
    const vectorField& u = tu();

    std::vector<std::vector<double>> sends(nEngineRanks_), recvs(nEngineRanks_);
    for (int e = 0; e < nEngineRanks_; ++e)
    {
        const std::vector<label>& list = cellLists_[e];
        h.n_cells = list.size();
        const auto head = h.pack();
        std::vector<double>& s = sends[e];
        s.assign(head.begin(), head.end());
        s.reserve(cpl::header_size + cpl::velocity_stride*list.size());
        for (const label i : list)
        {
            s.insert(s.end(), {u[i].x(), u[i].y(), u[i].z()});
        }
        recvs[e].resize(cpl::header_size + cpl::solid_stride*list.size());
    }
    // Static scene (EngineHello::static_solid): the first answer holds for the whole run. The velocity still
    // goes to the engine for its force diagnostics, but the fluid waits neither for the engine's step nor for
    // the message to be taken: it stays in flight while the fluid solves the next step.
    if (staticSolid_ && haveSolid_)
    {
        waitPending();  // the previous step's message, long delivered by now
        pendingSends_ = std::move(sends);
        pendingRequests_ = cpl::post_all(inter_, pendingSends_, cpl::tag_velocity);
        return;
    }
    cpl::send_all(inter_, sends, cpl::tag_velocity, timeout_, "the engine (velocity)");
    cpl::recv_all(inter_, recvs, cpl::tag_solid, timeout_, "the engine's solid fields");
    haveSolid_ = true;

    // Add the engine ranks' numerators of B (37); the denominator sum_j w_ij is the largest one reported.
    scalarField alphaN(mesh_.nCells(), Zero), denom(mesh_.nCells(), Zero);
    vectorField momN(mesh_.nCells(), Zero);
    for (int e = 0; e < nEngineRanks_; ++e)
    {
        const cpl::StepHeader r = cpl::StepHeader::unpack(recvs[e].data());
        if (r.regroup > 0) regroupNext_ = true;
        const double* body = recvs[e].data() + cpl::header_size;
        const std::vector<label>& list = cellLists_[e];
        forAll(list, k)
        {
            const label i = list[k];
            const double* q = body + cpl::solid_stride*k;
            alphaN[i] += q[0];
            momN[i] += vector(q[1], q[2], q[3]);
            denom[i] = max(denom[i], q[4]);
        }
    }

    volScalarField& alpha = mesh_.lookupObjectRef<volScalarField>("alpha_s");
    volScalarField& g = mesh_.lookupObjectRef<volScalarField>("g_s");
    volVectorField& Us = mesh_.lookupObjectRef<volVectorField>("U_s");
    forAll(alpha, i)
    {
        const scalar a = denom[i] > 0 ? min(max(alphaN[i]/denom[i], 0), 1) : 0;
        alpha[i] = a;
        g[i] = sharpen(a);
        // U_s: the solid's volume-weighted mean velocity in the cell, B(B'(v))/B(B'(1)) (docs/architecture.md)
        Us[i] = alphaN[i] > SMALL*denom[i] ? momN[i]/alphaN[i] : vector::zero;
    }
    alpha.correctBoundaryConditions();
    g.correctBoundaryConditions();
    Us.correctBoundaryConditions();
}


Foam::tmp<Foam::vectorField> Foam::functionObjects::tfsiCoupling::sentVelocity() const
{
    const volVectorField& U = mesh_.lookupObject<volVectorField>(UName_);
    tmp<vectorField> tu(new vectorField(U.primitiveField()));
    if (!reactionForce_) return tu;
    // The forcing put f_i = c_i (U_s - U) (per unit density) into the fluid of cell i. The engine's (32),
    // rho (I_f->s[u] - v)/dt, summed over the particles in the cell gives rho alpha V (u - U_s)/dt (F' o F
    // and B o B' are conservative on the aligned pMesh), so u_r = U_s + c dt (U - U_s)/alpha makes the
    // particles feel minus the forcing, -rho f V: Uhlmann's (2005) force on the body. Cells without solid
    // or not forced yet (before the first solve) send U.
    const volScalarField& alpha = mesh_.lookupObject<volScalarField>("alpha_s");
    const volScalarField& c = mesh_.lookupObject<volScalarField>("tfsi_c");
    const volVectorField& Us = mesh_.lookupObject<volVectorField>("U_s");
    const scalar dt = mesh_.time().deltaTValue();
    vectorField& u = tu.ref();
    forAll(u, i)
    {
        if (alpha[i] <= SMALL || c[i] <= 0) continue;
        u[i] = Us[i] + (c[i]*dt/alpha[i])*(U[i] - Us[i]);
    }
    return tu;
}


void Foam::functionObjects::tfsiCoupling::measureForcing()
{
    // After the solve: the slip inside the solid, and the force and power the direct forcing put into the
    // fluid, f_P = (c_P/V_P)(U_s - U) with the coefficient of tfsiDirectForcing (per unit density).
    const volVectorField& U = mesh_.lookupObject<volVectorField>(UName_);
    const volScalarField& alpha = mesh_.lookupObject<volScalarField>("alpha_s");
    const volVectorField& Us = mesh_.lookupObject<volVectorField>("U_s");
    const volScalarField& c = mesh_.lookupObject<volScalarField>("tfsi_c");
    const scalarField& V = mesh_.V();
    scalar slip = 0, power = 0;
    label n = 0;
    vector force = Zero;
    forAll(alpha, i)
    {
        if (alpha[i] >= 0.999)
        {
            slip = max(slip, mag(U[i] - Us[i]));
            ++n;
        }
        if (c[i] > 0)
        {
            const vector f = c[i]*(Us[i] - U[i]);
            force += f*V[i];
            power += (U[i] & f)*V[i];
        }
    }
    solidSlip_ = returnReduce(slip, maxOp<scalar>());
    solidCells_ = returnReduce(n, sumOp<label>());
    forcingForce_ = returnReduce(force, sumOp<vector>());
    forcingPower_ = returnReduce(power, sumOp<scalar>());
}


void Foam::functionObjects::tfsiCoupling::waitPending()
{
    if (pendingRequests_.empty()) return;
    cpl::wait_all(pendingRequests_, timeout_, "the engine to take the velocity");
    pendingRequests_.clear();
    pendingSends_.clear();
}


void Foam::functionObjects::tfsiCoupling::stop()
{
    if (stopped_ || inter_ == MPI_COMM_NULL) return;
    waitPending();
    // The engine regroups right after flagging it, also after the last step: answer that phase first.
    if (regroupNext_) regroup();
    measureForcing();
    const Time& t = mesh_.time();
    const auto head = header(static_cast<int>(cpl::Command::stop)).pack();
    std::vector<std::vector<double>> sends(nEngineRanks_, std::vector<double>(head.begin(), head.end()));
    std::vector<std::vector<double>> recvs(nEngineRanks_, std::vector<double>(cpl::header_size));
    cpl::send_all(inter_, sends, cpl::tag_velocity, timeout_, "the engine (stop)");
    cpl::recv_all(inter_, recvs, cpl::tag_solid, timeout_, "the engine's stop acknowledgement");
    stopped_ = true;
    MPI_Comm_free(&inter_);
    Info<< "tfsiCoupling: engine stopped cleanly at t = " << t.value() << endl;
    if (ownMpi_)
    {
        MPI_Comm_free(&app_);
        MPI_Finalize();
    }
}


Foam::scalar Foam::functionObjects::tfsiCoupling::sharpen(const scalar a) const
{
    // Eq. (58): g = alpha^m, or the tanh form with threshold alpha_t and width l_w; g(0) = 0, g(1) = 1.
    switch (sharpening_)
    {
        case 1: return std::pow(a, sharpeningParameter_);
        case 2:
        {
            const scalar at = sharpeningThreshold_, lw = sharpeningParameter_;
            return (std::tanh((a - at)/lw) + std::tanh(at/lw))/(std::tanh((1 - at)/lw) + std::tanh(at/lw));
        }
        default: return a;
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

bool Foam::functionObjects::tfsiCoupling::read(const dictionary& dict)
{
    fvMeshFunctionObject::read(dict);
    UName_ = dict.lookupOrDefault<word>("U", "U");
    return true;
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
    measureForcing();
    exchange();
    return true;
}


bool Foam::functionObjects::tfsiCoupling::write()
{
    return true;
}


bool Foam::functionObjects::tfsiCoupling::end()
{
    stop();
    return true;
}
