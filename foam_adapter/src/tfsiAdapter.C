#include "tfsiAdapter.H"
#include "fvOptions.H"
#include "tfsiDirectForcing.H"
#include "uniformDimensionedFields.H"
#include "wallPolyPatch.H"

#include "tfsi/coupling/cell_fields.hpp"
#include "tfsi/coupling/protocol.hpp"

#include <dlfcn.h>
#include <cstdlib>
#include <cstring>
#include <map>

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

template<class FieldType, class Value>
void storeField(const Foam::fvMesh& mesh, const Foam::word& name, const Value& zero)
{
    using namespace Foam;
    auto* f = new FieldType
    (
        IOobject(name, mesh.time().timeName(), mesh, IOobject::READ_IF_PRESENT, IOobject::AUTO_WRITE),
        mesh,
        zero
    );
    f->store();
}

// The adapter of each mesh (one tfsiCoupling function object per mesh), for the forcing fvOption's refresh.
std::map<const Foam::fvMesh*, Foam::tfsiAdapter*>& adapters()
{
    static std::map<const Foam::fvMesh*, Foam::tfsiAdapter*> all;
    return all;
}

} // namespace


static_assert(sizeof(Foam::vector) == 3*sizeof(double), "a vector is three contiguous doubles");

const double* Foam::tfsiAdapter::buffer(const vectorField& f)
{
    return reinterpret_cast<const double*>(f.cdata());
}


Foam::tfsiAdapter::tfsiAdapter(const fvMesh& mesh, const word& UName)
:
    mesh_(mesh),
    UName_(UName),
    app_(MPI_COMM_NULL),
    inter_(MPI_COMM_NULL),
    ownMpi_(false),
    lastExchange_(-1),
    stopped_(false),
    stopRequested_(false),
    meshChanged_(false)
{
    checkCase();
    adapters()[&mesh_] = this;
    storeField<volScalarField>(mesh_, "alpha_s", dimensionedScalar(dimless, Zero));
    // The sharpened forcing weight g(alpha_s) of (58), read by tfsiDirectForcing and written for inspection.
    storeField<volScalarField>(mesh_, "g_s", dimensionedScalar(dimless, Zero));
    storeField<volVectorField>(mesh_, "U_s", dimensionedVector(dimVelocity, Zero));
    if (mesh_.dynamic())
    {
        // What dynamicRefineFvMesh refines on (field tfsi_refine; in the dynamicMeshDict tfsi run writes).
        auto* refine = new volScalarField
        (
            IOobject("tfsi_refine", mesh_.time().timeName(), mesh_, IOobject::NO_READ, IOobject::NO_WRITE),
            mesh_,
            dimensionedScalar(dimless, Zero)
        );
        refine->store();
    }
    // On a restart alpha_s, U_s and the forcing coefficient tfsi_c (of tfsiDirectForcing) of the written time
    // are read back (READ_IF_PRESENT): the first message then carries the same forcing diagnostics and, for
    // the reaction force, the same u_r as the uninterrupted run sent at that time.
    connect();
    auto* gMax = new uniformDimensionedScalarField
    (
        IOobject("tfsi_gMax", mesh_.time().constant(), mesh_, IOobject::NO_READ, IOobject::NO_WRITE),
        dimensionedScalar("tfsi_gMax", dimless, endpoint_->engine().g_max)
    );
    gMax->store();
    computeCells();
    sendBoundary();
    measureForcing();
    endpoint_->regroup(cells_);
    execute();
}


Foam::tfsiAdapter::~tfsiAdapter()
{
    adapters().erase(&mesh_);
}


Foam::tfsiAdapter* Foam::tfsiAdapter::find(const fvMesh& mesh)
{
    const auto it = adapters().find(&mesh);
    return it == adapters().end() ? nullptr : it->second;
}


bool Foam::tfsiAdapter::listCellsIfChanged()
{
    if (!meshChanged_) return false;
    computeCells();
    meshChanged_ = false;
    return true;
}


void Foam::tfsiAdapter::refresh()
{
    if (stopped_ || !listCellsIfChanged()) return;
    endpoint_->remesh(header(), cells_, solid_);
    storeSolid();
    markRefinement();
}


void Foam::tfsiAdapter::markRefinement()
{
    if (!mesh_.foundObject<volScalarField>("tfsi_refine")) return;
    volScalarField& refine = mesh_.lookupObjectRef<volScalarField>("tfsi_refine");
    static_assert(sizeof(label) == sizeof(int), "labels are ints");
    endpoint_->mark_exchanged
    (
        refine.primitiveFieldRef().data(), refine.size(), mesh_.owner().cdata(), mesh_.neighbour().cdata(),
        mesh_.nInternalFaces()
    );
    refine.correctBoundaryConditions();
}


void Foam::tfsiAdapter::checkCase() const
{
    // The fixed step of the protocol: the engine's sub-cycling, the reaction force and the checkpoint times
    // all assume the step OpenFOAM announces is the step it takes.
    const Time& t = mesh_.time();
    if (t.controlDict().lookupOrDefault<Switch>("adjustTimeStep", false))
    {
        FatalErrorInFunction
            << "system/controlDict sets adjustTimeStep yes: the coupling needs a fixed time step (set "
            << "adjustTimeStep no and choose deltaT for the Courant number; docs/coupling-your-case.md)"
            << exit(FatalError);
    }
    // Without the forcing fvOption the fluid would ignore the bodies while the run looks normal.
    bool forced = false;
    if (mesh_.foundObject<fv::options>(fv::options::typeName))
    {
        const fv::optionList& opts = mesh_.lookupObject<fv::options>(fv::options::typeName);
        forAll(opts, i)
        {
            forced = forced || (isA<fv::tfsiDirectForcing>(opts[i]) && opts[i].applyToField(UName_) >= 0);
        }
    }
    if (!forced)
    {
        FatalErrorInFunction
            << "no tfsiDirectForcing fvOption applies to " << UName_ << ": add it to constant/fvOptions "
            << "(type tfsiDirectForcing; fields (" << UName_ << ");) and use a solver that applies fvOptions "
            << "(pimpleFoam; docs/coupling-your-case.md). Without it the fluid ignores the bodies."
            << exit(FatalError);
    }
}


void Foam::tfsiAdapter::connect()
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

    endpoint_.reset(new cpl::FluidEndpoint(app_, inter_, hello));
    const cpl::EngineHello& engine = endpoint_->engine();
    Info<< "tfsiCoupling: connected to engine run '" << engine.run_name << "' on " << engine.n_engine_ranks
        << " rank(s), " << hello.n_fluid_ranks << " fluid rank(s), solid force "
        << (endpoint_->reaction_force() ? "reaction" : "slip") << endl;
}


void Foam::tfsiAdapter::sendBoundary()
{
    // The patch table (walls and openings; constraint patches such as empty, symmetry, wedge, cyclic and
    // processor are no boundary a particle can leave through), this rank's faces of the openings and, when the
    // engine asks for them (walls made of mesh patches), its wall faces as triangles.
    const polyBoundaryMesh& bm = mesh_.boundaryMesh();
    const pointField& pts = mesh_.points();
    std::vector<cpl::PatchRecord> table;
    std::vector<double> faces, walls;
    forAll(bm, pi)
    {
        const polyPatch& pp = bm[pi];
        if (polyPatch::constraintType(pp.type())) continue;
        cpl::PatchRecord r;
        std::strncpy(r.name, pp.name().c_str(), sizeof(r.name) - 1);
        r.kind = isA<wallPolyPatch>(pp) ? cpl::PatchKind::wall : cpl::PatchKind::open;
        const double index = table.size();
        table.push_back(r);
        if (r.kind == cpl::PatchKind::wall)
        {
            if (!endpoint_->wants_wall_faces()) continue;
            // The wall's faces as triangles, fanned from each face's first point.
            forAll(pp, fi)
            {
                const face& f = pp[fi];
                for (label k = 1; k + 1 < f.size(); ++k)
                {
                    const point& a = pts[f[0]];
                    const point& b = pts[f[k]];
                    const point& c = pts[f[k + 1]];
                    walls.insert(walls.end(), {index, a.x(), a.y(), a.z(), b.x(), b.y(), b.z(), c.x(), c.y(), c.z()});
                }
            }
            continue;
        }
        const vectorField& Cf = pp.faceCentres();
        const vectorField& Sf = pp.faceAreas();
        forAll(pp, fi)
        {
            const face& f = pp[fi];
            scalar radius = 0;
            forAll(f, k) radius = max(radius, mag(pts[f[k]] - Cf[fi]));
            const vector n = Sf[fi]/mag(Sf[fi]);
            faces.insert(faces.end(), {index, Cf[fi].x(), Cf[fi].y(), Cf[fi].z(), n.x(), n.y(), n.z(), radius});
        }
    }
    endpoint_->send_boundary(table, faces, walls);
}


void Foam::tfsiAdapter::computeCells()
{
    // Cell bounding boxes from the faces (no per-cell allocation).
    const pointField& pts = mesh_.points();
    const faceList& faces = mesh_.faces();
    const labelList& own = mesh_.faceOwner();
    const labelList& nei = mesh_.faceNeighbour();
    List<boundBox> boxes(mesh_.nCells(), boundBox::invertedBox);
    forAll(faces, fi)
    {
        const face& f = faces[fi];
        forAll(f, k)
        {
            boxes[own[fi]].add(pts[f[k]]);
            if (fi < nei.size())
            {
                boxes[nei[fi]].add(pts[f[k]]);
            }
        }
    }
    bbMin_.resize(3*boxes.size());
    bbMax_.resize(3*boxes.size());
    forAll(boxes, i)
    {
        for (direction k = 0; k < 3; ++k)
        {
            bbMin_[3*i + k] = boxes[i].min()[k];
            bbMax_[3*i + k] = boxes[i].max()[k];
        }
    }
    cells_.n = mesh_.nCells();
    cells_.centre = buffer(mesh_.C().primitiveField());
    cells_.volume = mesh_.V().cdata();
    cells_.bb_min = bbMin_.data();
    cells_.bb_max = bbMax_.data();
    const scalarField& V = mesh_.V();
    cells_.total_volume = sum(V);
}


tfsi::coupling::StepHeader Foam::tfsiAdapter::header() const
{
    const Time& t = mesh_.time();
    cpl::StepHeader h;
    h.time_index = t.timeIndex();
    h.time = t.value();
    h.dt = t.deltaTValue();
    h.solid_slip = forcing_.slip;
    h.solid_cells = forcing_.solid_cells;
    for (int k = 0; k < 3; ++k) h.fluid_force[k] = forcing_.force[k];
    h.fluid_power = forcing_.power;
    h.solid_volume = forcing_.solid_volume;
    h.write_time = t.writeTime() ? 1 : 0;
    return h;
}


void Foam::tfsiAdapter::measureForcing()
{
    const volVectorField& U = mesh_.lookupObject<volVectorField>(UName_);
    const volScalarField& alpha = mesh_.lookupObject<volScalarField>("alpha_s");
    const volVectorField& Us = mesh_.lookupObject<volVectorField>("U_s");
    const volScalarField& c = mesh_.lookupObject<volScalarField>("tfsi_c");
    cpl::ForcingSums f = cpl::forcing_sums
    (
        mesh_.nCells(), buffer(U.primitiveField()), buffer(Us.primitiveField()), c.primitiveField().cdata(),
        alpha.primitiveField().cdata(), mesh_.V().cdata()
    );
    vector force(f.force[0], f.force[1], f.force[2]);
    forcing_.slip = returnReduce(f.slip, maxOp<scalar>());
    forcing_.solid_cells = returnReduce(label(f.solid_cells), sumOp<label>());
    force = returnReduce(force, sumOp<vector>());
    for (direction k = 0; k < 3; ++k) forcing_.force[k] = force[k];
    forcing_.power = returnReduce(f.power, sumOp<scalar>());
    forcing_.solid_volume = returnReduce(f.solid_volume, sumOp<scalar>());
}


void Foam::tfsiAdapter::execute()
{
    const Time& t = mesh_.time();
    if (t.timeIndex() == lastExchange_ || stopped_) return;
    lastExchange_ = t.timeIndex();
    // A change of the mesh since the last step that the forcing did not refresh (refresh()): new cells, volumes and
    // bounding boxes, which the engine is told of first.
    const bool changed = listCellsIfChanged();
    measureForcing();
    const volVectorField& U = mesh_.lookupObject<volVectorField>(UName_);
    const double* u = buffer(U.primitiveField());
    if (endpoint_->reaction_force())
    {
        const volScalarField& alpha = mesh_.lookupObject<volScalarField>("alpha_s");
        const volVectorField& Us = mesh_.lookupObject<volVectorField>("U_s");
        const volScalarField& c = mesh_.lookupObject<volScalarField>("tfsi_c");
        sent_.resize(3*mesh_.nCells());
        cpl::reaction_velocity
        (
            mesh_.nCells(), u, buffer(Us.primitiveField()), c.primitiveField().cdata(),
            alpha.primitiveField().cdata(), t.deltaTValue(), sent_.data()
        );
        u = sent_.data();
    }
    if (endpoint_->exchange(header(), u, cells_, solid_, changed)) storeSolid();
    markRefinement();
    if (endpoint_->stop_requested() && !stopRequested_)
    {
        // run.stop_when bodies_left: one more step with these solid fields, then write and end.
        stopRequested_ = true;
        Info<< "tfsiCoupling: the engine reports every deformable body gone from the domain; ending the run "
            << "after this step" << endl;
        t.stopAt(Time::stopAtControls::saWriteNow);
    }
}


void Foam::tfsiAdapter::storeSolid()
{
    volScalarField& alpha = mesh_.lookupObjectRef<volScalarField>("alpha_s");
    volScalarField& g = mesh_.lookupObjectRef<volScalarField>("g_s");
    volVectorField& Us = mesh_.lookupObjectRef<volVectorField>("U_s");
    forAll(alpha, i)
    {
        alpha[i] = solid_.alpha[i];
        g[i] = solid_.g[i];
        Us[i] = vector(solid_.us[3*i], solid_.us[3*i + 1], solid_.us[3*i + 2]);
    }
    alpha.correctBoundaryConditions();
    g.correctBoundaryConditions();
    Us.correctBoundaryConditions();
}


void Foam::tfsiAdapter::end()
{
    if (stopped_ || inter_ == MPI_COMM_NULL) return;
    const bool changed = listCellsIfChanged();
    measureForcing();
    endpoint_->stop(header(), cells_, changed);
    stopped_ = true;
    MPI_Comm_free(&inter_);
    Info<< "tfsiCoupling: engine stopped cleanly at t = " << mesh_.time().value() << endl;
    if (ownMpi_)
    {
        MPI_Comm_free(&app_);
        MPI_Finalize();
    }
}
