#include "schema.hpp"

#include "tfsi/config/run_config.hpp"
#include "tfsi/geometry/surface.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

namespace tfsi::config::detail {

namespace {

const char* const kNamePattern = "[A-Za-z0-9_.-]+";
// Integer keys are read into an int: every one is declared with a range inside [kIntMin, kIntMax].
constexpr double kIntMax = 2147483647.0, kIntMin = -2147483648.0;

thread_local std::string g_file;  // file named in errors raised by fail_at
thread_local std::string g_inputs;  // folder that relative input files (surfaces) are read from; empty: g_file's
// Surfaces read while validating, taken by the builder: keyed by absolute file and placement.
thread_local std::map<std::string, std::shared_ptr<const geometry::Surface>> g_surfaces;

Entry key(std::string section, std::string name, ValueType type) {
  Entry e;
  e.section = std::move(section);
  e.name = std::move(name);
  e.type = type;
  return e;
}

using VT = ValueType;

// The material keys, declared for a body's material and for each region's (heterogeneous bodies).
void declare_material(const std::function<void(Entry)>& add, const std::string& section) {
  add(key(section, "law", VT::String).def("ogden").one_of({"ogden", "neo_hookean", "st_venant_kirchhoff"}).doc_("ogden: first-order Ogden (45); neo_hookean: compressible neo-Hookean; st_venant_kirchhoff."));
  add(key(section, "mu", VT::Number).required().gt(0).in("Pa").doc_("Ogden mu_c of (45) (small-strain shear modulus mu_c beta_c / 2); shear modulus for the other laws."));
  add(key(section, "beta", VT::Number).def("2").gt(0).le(50).only_when("law", {"ogden"}).doc_("Ogden exponent beta_c of (45)."));
  add(key(section, "kappa", VT::Number).required().gt(0).in("Pa").doc_("Bulk modulus kappa_c; also sets the stabilisation stiffness (12)."));
  add(key(section, "rho", VT::Number).required().gt(0).in("kg/m^3").doc_("Solid density rho_s of (6)."));
  add(key(section, "damage_onset", VT::Number).optional("no damage").gt(1).doc_("Bond stretch s1 at which damage starts (14); give with damage_break."));
  add(key(section, "damage_break", VT::Number).optional("no damage").gt(1).doc_("Bond stretch s2 at which a bond breaks (14); > damage_onset."));

  add(key(section, "adhesion", VT::Number).def("0").ge(0).in("Pa").doc_("Adhesive constant k_a of (46) to the anchors of `walls`; 0: no adhesive bonds, the body only collides with the wall (50)."));
  add(key(section, "adhesion_strength", VT::Number).optional("adhesion (k_a) as given").gt(0).in("Pa").doc_("Interface strength: the pull-off stress of a flat wall, as pull-off experiments report it; the alternative to `adhesion`. The PD model sets k_a = adhesion_strength / (sigma_n / k_a), with sigma_n / k_a the uniform flat-wall pull-off stress per unit k_a of its lattice (horizon_ratio, pd.influence, adhesion_onset/break; anchors to the horizon's depth): 0.0525 for horizon_ratio 3 and the constant influence, i.e. k_a = 19.05 adhesion_strength. `tfsi check` prints both; `tfsi calibrate adhesion` runs the virtual test (docs/pd.md, 'Interface strength')."));
  add(key(section, "adhesion_onset", VT::Number).def("1.03").gt(1).doc_("Stretch s_1a at which adhesive bonds start to soften (49)."));
  add(key(section, "adhesion_break", VT::Number).def("1.05").gt(1).doc_("Stretch s_2a at which an adhesive bond breaks (49); > adhesion_onset."));
  add(key(section, "collision_stiffness", VT::Number).optional("100 * kappa (the paper's k_b)").gt(0).in("Pa").doc_("Boundary collision constant k_b of (50)."));
}

// ---- The schema, v1. One statement per key. ---------------------------------------------------
std::vector<Entry> declare() {
  std::vector<Entry> s;
  auto add = [&s](Entry e) { s.push_back(std::move(e)); };

  add(key("", "version", VT::Integer).required().ge(1).le(1).doc_("Schema version of this file; must be 1."));
  add(key("", "run", VT::Map).def("{}").doc_("Run name, output location and progress reporting."));
  add(key("", "coupling", VT::Map).def("{}").doc_("Coupling between the engine and OpenFOAM."));
  add(key("", "fluid", VT::Map).required().doc_("Fluid properties."));
  add(key("", "particles", VT::Map).required().doc_("Peridynamic particle discretisation."));
  add(key("", "forcing", VT::Map).def("{}").doc_("Direct-forcing immersed-boundary options."));
  add(key("", "pd", VT::Map).def("{}").doc_("Peridynamics solver options (deformable bodies only)."));
  add(key("pd", "damping", VT::Number).def("0").ge(0).in("1/s").doc_("Damping theta of the damped velocity Verlet (19)-(22): gamma = theta dt / 2."));
  add(key("pd", "courant", VT::Number).def("0.01").gt(0).le(1).doc_("Limit of the particle Courant number max|v| dt / d_p for the PD sub-cycles."));
  add(key("pd", "kinetic_energy_growth", VT::Number).def("1000").gt(1).doc_("Run-time guard: the run ends when the kinetic energy of the deformable bodies grows by more than this factor within 10 fluid steps (counted from at least 0.5 M (1e-3 pd.max_speed)^2, M their mass): the signature of an unstable coupling or sub-cycling, caught before the speed guard."));
  add(key("pd", "max_kinetic_energy", VT::Number).optional("no bound").gt(0).in("J").doc_("Run-time guard: the run ends when the kinetic energy of the deformable bodies exceeds this."));
  add(key("pd", "max_speed", VT::Number).def("100").gt(0).in("m/s").doc_("Run-time guard: a particle faster than this ends the run with a message naming it (an unstable coupling or sub-cycling)."));
  add(key("", "refinement", VT::Map).optional("none: the fluid mesh stays as it is").doc_("Adaptive refinement of the fluid mesh around the bodies (OpenFOAM's dynamicRefineFvMesh, hexRef8; hexahedral meshes only). tfsi run writes the case's constant/dynamicMeshDict from these keys; the fluid refines the cells the coupling exchanges (the bodies grown by coupling.active_margin and by the lead ahead of their motion) and unrefines the others. Choose the base mesh so that its cells at the bodies, halved `levels` times, come to about particles.spacing (tfsi check tells). docs/refinement.md."));
  add(key("refinement", "levels", VT::Integer).def("2").ge(1).le(6).doc_("Refinement levels below the base cells (maxRefinement): the finest cells are the base cells halved this many times in every direction."));
  add(key("refinement", "interval", VT::Integer).def("2").ge(1).le(100000).doc_("Fluid steps between refinement passes (refineInterval); each pass refines by at most one level."));
  add(key("refinement", "buffer_layers", VT::Integer).def("2").ge(0).le(20).doc_("Cells kept refined around the refined region (nBufferLayers), so that levels change gradually (2:1)."));
  add(key("refinement", "lead_time", VT::Number).optional("2 (levels + 1) interval dt, with dt the fluid step").gt(0).in("s").doc_("How far ahead of its motion a body's refined region reaches, as a time: each particle's cuboid is also taken at x + v lead_time, and the region is announced again once a body's position half a lead ahead leaves it. The default leaves the levels the passes they need to refine before the body arrives."));
  add(key("refinement", "max_cells", VT::Integer).def("20000000").ge(1).le(2000000000).doc_("No refinement pass starts once the mesh has this many cells (maxCells); unrefinement goes on."));
  add(key("", "diagnostics", VT::Map).def("{}").doc_("Force diagnostics written every step (forces, power, Cd and Cl of eq. 43)."));
  add(key("", "bodies", VT::MapList).required().at_least(1).doc_("The immersed bodies (non-empty list)."));

  add(key("run", "name", VT::String).optional("the YAML file's stem (characters outside [A-Za-z0-9_.-] become _)").matches(kNamePattern).doc_("Run name; names the output files <name>.h5 and <name>.xdmf."));
  add(key("run", "output_dir", VT::String).def("output").doc_("Output folder; a relative path is relative to the YAML file's folder."));
  add(key("run", "output_interval", VT::Number).optional("the OpenFOAM case's write interval (filled in by the engine)").gt(0).in("s").doc_("Simulated time between particle outputs."));
  add(key("run", "checkpoint_interval", VT::Number).optional("every OpenFOAM write time").ge(0).in("s").doc_("Simulated time between engine checkpoints (HDF5, <output_dir>/checkpoints/), taken at the first OpenFOAM write time at or after each interval so that the fluid's fields and the engine's state are of the same instant; 0: none. Restart with `tfsi run --restart` (docs/checkpoint.md)."));
  add(key("run", "checkpoint_keep", VT::Integer).def("2").ge(1).le(1000000).doc_("Number of most recent checkpoints kept; older ones are deleted."));
  add(key("run", "stop_when", VT::String).def("end_time").one_of({"end_time", "bodies_left"}).doc_("When the run ends: at the OpenFOAM case's endTime, or (bodies_left) as soon as every deformable body has left the fluid domain through an exit patch (the embolized clot has gone through the outlet); either way the job exits 0 with the exits in the summary."));
  add(key("run", "exit_patches", VT::StringList).optional("every open boundary patch of the fluid mesh (not a wall, not a constraint such as empty or symmetry)").matches(kNamePattern).doc_("Boundary patches through which particles may leave the fluid domain: such a particle is taken out of the coupling and recorded (time, place, patch), the run goes on. A particle that leaves in any other way (through a wall) ends the run with an error naming it."));
  add(key("run", "max_memory_gb", VT::Number).optional("the memory available on the machine running tfsi (MemAvailable of /proc/meminfo)").gt(0).le(1e6).in("GB").doc_("Limit of the engine's estimated memory, summed over its ranks (GB = 1e9 bytes): `tfsi run` and `tfsi check` refuse a config whose estimate (`tfsi info`) exceeds it, before anything is allocated, and name the spacing that would fit."));
  add(key("run", "progress", VT::String).def("auto").one_of({"auto", "tty", "plain", "off"}).doc_("Progress display: auto (tty when stdout is a terminal, else plain), tty (live line), plain (log lines), off."));

  add(key("coupling", "timeout_s", VT::Number).def("600").gt(0).le(1e6).in("s").doc_("How long one side waits for the other before aborting the whole job."));
  add(key("coupling", "active_margin", VT::Number).optional("2 * particles.spacing").ge(0).in("m").doc_("Margin around the bodies' bounding boxes inside which CFD cells take part in the coupling."));
  add(key("coupling", "solid_force", VT::String).def("auto").one_of({"auto", "slip", "reaction"}).doc_("Fluid force (32) on the particles: reaction: minus the direct forcing (Uhlmann), less the inertia of the fluid inside the body (Kempe & Froehlich), under-relaxed by coupling.reaction_relaxation, so that particles feel what the fluid loses (validated on the beam of Section 3.5); slip: from the forced fluid velocity (only the slip in partly covered cells acts: particles feel 26-43 % of it); auto: reaction when a body is deformable, else slip (static and prescribed bodies do not move by the force). With reaction the tfsiDirectForcing fvOption caps g at 0.9 unless its gMax is given (0.95 and above are unstable: docs/stability.md; docs/architecture.md, Forcing)."));
  add(key("coupling", "reaction_relaxation", VT::Number).def("0.1").gt(0).le(1).doc_("solid_force reaction: under-relaxation weight w of the force target, d <- (1 - w) d + w d_new per fluid step (the steady force is unchanged). Larger w follows the fluid faster but lets the interior-pressure mode of a deforming body ring (w = 0.5: force fluctuations that peel a wall-attached clot, a very soft clot unstable; docs/stability.md). The force lags by about dt / w."));
  add(key("coupling", "reaction_time", VT::Number).optional("none: the weight coupling.reaction_relaxation per step").gt(0).in("s").doc_("solid_force reaction: the force target relaxed with a time constant instead of a weight per step, w = 1 - exp(-dt / reaction_time) at the fluid step dt, so that the force's lag does not depend on the step (a fixed w lags it by dt / w: the attached Tobin clot's drag moves by 17-23 % over dt 5e-5-5e-4 s with w, by up to 10 % with a time constant; the detachment time converges with neither: docs/performance.md, time step). The weight 0.1 at dt = 6e-4 s is reaction_time 5.7e-3 s. Takes the place of reaction_relaxation."));
  add(key("coupling", "internal_fluid", VT::String).def("rigid").one_of({"rigid", "particle", "none"}).doc_("solid_force reaction: the inertia of the fluid inside a body (Kempe & Froehlich 2012), rho_f (v^n - v^(n-1)) / dt per unit volume, is taken out of the force target as rigid: the body's rigid-body part of it (the same linear and angular momentum change; its deformation is not fed back), particle: per particle (the form before session 6: it made the very soft region of the heterogeneous clot, G 250 Pa at rho_s = rho_f, slowly unstable at w = 0.1, stable only at w <= 0.03 with a lag of ~dt / w), none: not at all (the body then moves as if it carried the inner fluid's mass as well). Steady forces do not depend on it (docs/validation.md, Tobin; docs/architecture.md, Forcing)."));

  add(key("fluid", "rho", VT::Number).required().gt(0).in("kg/m^3").doc_("Fluid density rho_f (eqs. 32, 43)."));

  add(key("particles", "spacing", VT::Number).required().gt(0).in("m").doc_("Particle spacing d_p (particles are cubes of this edge)."));
  add(key("particles", "horizon_ratio", VT::Number).def("3").ge(1.5).le(6).doc_("Horizon over spacing, delta / d_p (family radius, eq. 1)."));

  add(key("forcing", "ramp", VT::Map).def("{}").doc_("Ramp of the fluid force on deformable bodies: 0 before start, 0.5 (1 - cos(pi (t - start) / duration)) over duration, 1 after."));
  add(key("forcing.ramp", "start", VT::Number).def("0").ge(0).in("s").doc_("t_s: the fluid force is off before this time."));
  add(key("forcing.ramp", "duration", VT::Number).def("0").ge(0).in("s").doc_("Length of the raised-cosine ramp (0: a step at start)."));
  add(key("forcing", "sharpening", VT::Map).def("{}").doc_("Interface sharpening g(alpha_s), eq. (58)."));
  add(key("forcing.sharpening", "type", VT::String).def("power").one_of({"power", "tanh", "none"}).doc_("power: g = alpha^m; tanh: hyperbolic-tangent form of eq. (58); none: g = alpha."));
  add(key("forcing.sharpening", "exponent", VT::Number).def("1.2").ge(1).le(10).only_when("type", {"power"}).doc_("Exponent m of g = alpha^m (eq. 58 requires m >= 1; the paper uses m = 1.2)."));
  add(key("forcing.sharpening", "width", VT::Number).def("0.1").gt(0).le(1).only_when("type", {"tanh"}).doc_("Sharpening width l_w of the tanh form, in units of alpha (eq. 58)."));
  add(key("forcing.sharpening", "threshold", VT::Number).def("0.5").ge(0).le(1).only_when("type", {"tanh"}).doc_("Threshold alpha_st of the tanh form (eq. 58)."));

  add(key("diagnostics", "reference_velocity", VT::Number).optional("none: no Cd, Cl").gt(0).in("m/s").doc_("U0 of the force coefficients (43); with reference_area, Cd and Cl are written."));
  add(key("diagnostics", "reference_area", VT::Number).optional("none: no Cd, Cl").gt(0).in("m^2").doc_("Projected area A of the force coefficients (43); for a 2D case, D times the mesh depth."));
  add(key("diagnostics", "drag_direction", VT::Vector3).def("[1, 0, 0]").doc_("Direction u_hat of the drag (normalised; nonzero)."));
  add(key("diagnostics", "lift_direction", VT::Vector3).def("[0, 1, 0]").doc_("Direction of the lift (normalised; nonzero)."));

  add(key("bodies[]", "name", VT::String).required().matches(kNamePattern).doc_("Unique body name."));
  add(key("bodies[]", "kind", VT::String).required().one_of({"static", "prescribed", "deformable"}).doc_("static: fixed in place (no PD); prescribed: rigid with the velocity law of motion (no PD); deformable: NOSB peridynamics under the fluid force (32)."));
  add(key("bodies[]", "material", VT::Map).required().only_when("kind", {"deformable"}).doc_("Constitutive law and damage of a deformable body."));
  add(key("bodies[]", "shape", VT::Shape).required().doc_("The body's geometry (see Shapes)."));
  add(key("bodies[]", "motion", VT::Map).def("{}").only_when("kind", {"prescribed"}).doc_("Velocity law v(t) = velocity + amplitude * cos(2 pi frequency t + phase)."));

  declare_material(add, "bodies[].material");
  add(key("bodies[]", "clamp", VT::Shape).optional("nothing clamped").only_when("kind", {"deformable"}).doc_("Particles of the body whose reference position lies inside this shape are clamped: held at rest with no force evaluation, keeping their bonds to the rest of the body (e.g. the clamped foot of a beam)."));
  add(key("bodies[]", "regions", VT::MapList).optional("one material for the whole body").only_when("kind", {"deformable"}).doc_("Heterogeneous bodies: the particles whose reference position lies inside a region's shape take the region's material (a later region wins where regions overlap)."));
  add(key("bodies[].regions[]", "name", VT::String).required().matches(kNamePattern).doc_("Region name (reported in the output and the log)."));
  add(key("bodies[].regions[]", "shape", VT::Shape).required().doc_("Where the region's material applies (reference configuration)."));
  add(key("bodies[].regions[]", "material", VT::Map).required().doc_("The region's material: the same keys as the body's material."));
  declare_material(add, "bodies[].regions[].material");

  add(key("", "walls", VT::MapList).optional("no walls: no anchors, no adhesion or wall collision").doc_("Walls of the fluid domain that deformable bodies adhere to (46)-(49) and collide with (50): static anchor particles on the particle lattice just outside the fluid."));
  add(key("walls[]", "name", VT::String).required().matches(kNamePattern).doc_("Wall name."));
  add(key("walls[]", "fluid_region", VT::Shape).optional("given patches instead").doc_("The fluid side of the wall as a shape, e.g. the inside of a tube as a cylinder: anchors are the lattice points outside this shape within `thickness` of a lattice point inside it. Give this or patches."));
  add(key("walls[]", "patches", VT::StringList).optional("given fluid_region instead").matches(kNamePattern).doc_("The wall patches of the fluid mesh this wall is made of (e.g. [wall]): the fluid sends their faces at start-up and the anchors are the lattice points outside the fluid within `thickness` of those faces (openings between them are closed across their rims). Any mesh, any shape: no analytic region needed. Give this or fluid_region."));
  add(key("walls[]", "region", VT::Shape).optional("the whole wall").doc_("Anchors are made only inside this shape (e.g. near the clot, to save memory; bodies leaving it no longer collide with the wall)."));
  add(key("walls[]", "thickness", VT::Number).optional("the horizon delta").gt(0).in("m").doc_("Thickness of the anchor layer outside the fluid (fluid_region or the patches' faces)."));
  add(key("pd", "max_substeps", VT::Integer).def("100000").ge(1).le(kIntMax).doc_("Run-time guard: more PD sub-steps than this in one fluid step ends the run with a message (a stiffening or runaway body)."));
  add(key("pd", "stability", VT::Number).def("0.25").gt(0).le(4).doc_("Safety factor of the elastic sub-step limit dt <= stability d_p / c_P (c_P: the particle's wave speed from its tangent modulus, reduced for truncated families). 0.25 is conservative; thin bodies whose surface particles have small families run stably at larger values (docs/pd.md, 'Sub-step limit')."));
  add(key("pd", "stabilisation_scale", VT::Number).def("0.333").gt(0).le(10).doc_("Factor on the coefficient 9 kappa / (pi delta^4) of the Li et al. stabilisation (11)-(13) (consistent form). 1 is the paper's, which stiffens bending about 2x when the horizon is a large fraction of a body's thickness (PD-only cantilever at 4 particles across: 5.5 mm against the continuum's 12.0 mm); 1/3, the default, gives the elastic beam of Section 3.5 within 1 % of the references, converges in bending (-9.0 / -3.7 / -0.1 % against the continuum at 4 / 8 / 16 particles across) and still suppresses the zero-energy modes (docs/pd.md, 'Stabilisation and bending')."));
  add(key("pd", "influence", VT::String).def("constant").one_of({"constant", "conical", "gaussian"}).doc_("Influence function w(|xi|) of every bond sum: the shape tensor (9), the deformation gradient (10), the force state (8), the stabilisation (11)-(13) and the adhesion (46). constant: w = 1 (the default); conical: 1 - |xi| / delta; gaussian: exp(-(2 |xi| / delta)^2). Without renormalisation: the correspondence force does not depend on a constant factor in w, the stabilisation and the adhesion scale with it (a flat wall's strength per unit k_a: 0.0525 / 0.0130 / 0.0068 at horizon_ratio 3; docs/pd.md, 'Influence functions'). Honoured by pd::Options through engine::pd_options (tfsi calibrate); the coupled run takes it once its model set-up calls that function."));
  add(key("pd", "collision_radius", VT::Number).def("0.55").gt(0).le(2).doc_("Collision radius r_c of (50) over d_p (the paper: 0.55)."));
  add(key("pd", "contact_damping", VT::Number).def("0").ge(0).le(1).doc_("Damping ratio of the collision springs (50): a normal dashpot 2 zeta sqrt(k rho_s) per unit volume on a particle touching an anchor it holds no adhesive bond to (k: the spring's stiffness), the contact force kept repulsive. 0 (the paper's): elastic contact."));

  add(key("bodies[].motion", "velocity", VT::Vector3).def("[0, 0, 0]").in("m/s").doc_("Constant part of the velocity."));
  add(key("bodies[].motion", "amplitude", VT::Vector3).def("[0, 0, 0]").in("m/s").doc_("Amplitude of the oscillating part."));
  add(key("bodies[].motion", "frequency", VT::Number).def("0").ge(0).in("Hz").doc_("Frequency of the oscillating part."));
  add(key("bodies[].motion", "phase", VT::Number).def("0").in("rad").doc_("Phase of the oscillating part."));

  add(key("shape", "type", VT::String).required().one_of({"box", "sphere", "cylinder", "intersection", "union", "surface"}).doc_("Primitive, boolean combination, or a closed triangulated surface read from a file."));
  add(key("shape", "min", VT::Vector3).required().only_when("type", {"box"}).in("m").doc_("Lower corner of the box."));
  add(key("shape", "max", VT::Vector3).required().only_when("type", {"box"}).in("m").doc_("Upper corner of the box (greater than min in every component)."));
  add(key("shape", "centre", VT::Vector3).required().only_when("type", {"sphere"}).in("m").doc_("Centre of the sphere."));
  add(key("shape", "radius", VT::Number).required().gt(0).only_when("type", {"sphere", "cylinder"}).in("m").doc_("Radius of the sphere or cylinder."));
  add(key("shape", "base", VT::Vector3).required().only_when("type", {"cylinder"}).in("m").doc_("Centre of the cylinder's first end cap."));
  add(key("shape", "axis", VT::Vector3).required().only_when("type", {"cylinder"}).in("m").doc_("Vector from the first to the second end cap (nonzero; its length is the cylinder's length)."));
  add(key("shape", "file", VT::String).required().only_when("type", {"surface"}).doc_("Closed triangulated surface: STL (ASCII or binary), OBJ, OFF or PLY (by the extension); a relative path is relative to the YAML file's folder. Read once, when the config is read; the particles are the lattice points inside it. Repaired where a segmentation needs it (docs/architecture.md, 'Surfaces'): coincident vertices merged, duplicated and degenerate triangles removed, orientation made consistent and outward, non-manifold vertices split, holes closed when their patches add at most 5 % to the area (else an error); `tfsi check` reports each repair."));
  add(key("shape", "scale", VT::Number).def("1").gt(0).only_when("type", {"surface"}).doc_("Factor on the file's coordinates, applied first (1e-3 for a file in mm)."));
  add(key("shape", "rotate", VT::Map).optional("no rotation").only_when("type", {"surface"}).doc_("Rotation about the origin, applied after the scale."));
  add(key("shape.rotate", "axis", VT::Vector3).required().doc_("Axis of the rotation (nonzero; its length does not matter)."));
  add(key("shape.rotate", "angle", VT::Number).required().in("degrees").doc_("Angle of the right-handed rotation about axis."));
  add(key("shape", "translate", VT::Vector3).def("[0, 0, 0]").only_when("type", {"surface"}).in("m").doc_("Translation, applied last: x = R(axis, angle) (scale x_file) + translate."));
  add(key("shape", "of", VT::ShapeList).required().at_least(2).only_when("type", {"intersection", "union"}).doc_("The combined shapes (at least 2; each a shape, recursively)."));
  return s;
}

Vec3 vec_of(const YAML::Node& n) { return {n[0].as<double>(), n[1].as<double>(), n[2].as<double>()}; }

std::vector<Rule> declare_rules() {
  std::vector<Rule> r;
  r.push_back({"walls[]", "a wall is given either by fluid_region or by patches (exactly one of them).",
               [](const YAML::Node& in, const YAML::Node& res, const std::string& path) {
                 const bool region = res["fluid_region"].IsDefined(), patches = res["patches"].IsDefined();
                 if (region && patches)
                   fail_at(in["patches"], path + ".patches", "give fluid_region or patches, not both");
                 if (!region && !patches)
                   fail_at(in, path, "a wall needs fluid_region (a shape) or patches (wall patches of the mesh)");
                 if (patches && res["patches"].size() == 0) fail_at(in["patches"], path + ".patches", "names no patch");
               }});
  r.push_back({"shape", "box: min < max in every component.",
               [](const YAML::Node& in, const YAML::Node& res, const std::string& path) {
                 if (res["type"].as<std::string>() != "box") return;
                 const Vec3 lo = vec_of(res["min"]), hi = vec_of(res["max"]);
                 for (int i = 0; i < 3; ++i) {
                   if (!(lo[i] < hi[i])) {
                     fail_at(in["max"], path + ".max",
                             "max must be greater than min in every component (component " + std::to_string(i) +
                                 ": min " + format_number(lo[i]) + ", max " + format_number(hi[i]) + ")");
                   }
                 }
               }});
  r.push_back({"shape", "cylinder: axis is not the zero vector.",
               [](const YAML::Node& in, const YAML::Node& res, const std::string& path) {
                 if (res["type"].as<std::string>() != "cylinder") return;
                 const Vec3 a = vec_of(res["axis"]);
                 if (a[0] == 0.0 && a[1] == 0.0 && a[2] == 0.0) {
                   fail_at(in["axis"], path + ".axis", "axis must be nonzero (its length is the cylinder length)");
                 }
               }});
  r.push_back({"shape.rotate", "rotate: axis is not the zero vector.",
               [](const YAML::Node& in, const YAML::Node& res, const std::string& path) {
                 const Vec3 a = vec_of(res["axis"]);
                 if (a[0] == 0.0 && a[1] == 0.0 && a[2] == 0.0) fail_at(in["axis"], path + ".axis", "axis must be nonzero");
               }});
  r.push_back({"shape", "surface: the file is read, placed and repaired (else an error says what is wrong with it).",
               [](const YAML::Node& in, const YAML::Node& res, const std::string& path) {
                 if (res["type"].as<std::string>() != "surface") return;
                 try {
                   surface_of(res);
                 } catch (const geometry::SurfaceError& e) {
                   fail_at(in["file"], path + ".file", surface_file(res) + ": " + e.what());
                 }
               }});
  for (const char* section : {"bodies[].material", "bodies[].regions[].material"}) {
    r.push_back({section, "damage_onset and damage_break come together, onset < break.",
                 [](const YAML::Node& in, const YAML::Node& res, const std::string& path) {
                   const bool a = bool(res["damage_onset"]), b = bool(res["damage_break"]);
                   if (a != b)
                     fail_at(in[a ? "damage_onset" : "damage_break"], path + (a ? ".damage_onset" : ".damage_break"),
                             "damage_onset and damage_break must be given together");
                   if (a && !(res["damage_onset"].as<double>() < res["damage_break"].as<double>()))
                     fail_at(in["damage_break"], path + ".damage_break", "damage_break must be greater than damage_onset");
                 }});
    r.push_back({section, "adhesion and adhesion_strength are alternatives: give at most one.",
                 [](const YAML::Node& in, const YAML::Node&, const std::string& path) {
                   if (in["adhesion"] && in["adhesion_strength"])
                     fail_at(in["adhesion_strength"], path + ".adhesion_strength",
                             "give adhesion (k_a) or adhesion_strength (a pull-off stress), not both");
                 }});
    r.push_back({section, "adhesion_onset < adhesion_break.",
                 [](const YAML::Node& in, const YAML::Node& res, const std::string& path) {
                   if (!(res["adhesion_onset"].as<double>() < res["adhesion_break"].as<double>()))
                     fail_at(in["adhesion_break"] ? in["adhesion_break"] : in, path + ".adhesion_break",
                             "adhesion_break must be greater than adhesion_onset (" +
                                 res["adhesion_onset"].as<std::string>() + ")");
                 }});
  }
  r.push_back({"diagnostics", "drag and lift directions are not the zero vector.",
               [](const YAML::Node& in, const YAML::Node& res, const std::string& path) {
                 for (const char* k : {"drag_direction", "lift_direction"}) {
                   const Vec3 d = vec_of(res[k]);
                   if (d[0] == 0.0 && d[1] == 0.0 && d[2] == 0.0)
                     fail_at(in[k] ? in[k] : in, path + "." + k, std::string(k) + " must be nonzero");
                 }
               }});
  r.push_back({"", "bodies: names are unique.",
               [](const YAML::Node& in, const YAML::Node& res, const std::string&) {
                 std::map<std::string, std::size_t> seen;
                 const YAML::Node bodies = res["bodies"];
                 for (std::size_t i = 0; i < bodies.size(); ++i) {
                   const std::string name = bodies[i]["name"].as<std::string>();
                   const auto [it, fresh] = seen.emplace(name, i);
                   if (!fresh) {
                     fail_at(in["bodies"][i]["name"], "bodies[" + std::to_string(i) + "].name",
                             "duplicate body name '" + name + "' (already used by bodies[" +
                                 std::to_string(it->second) + "])");
                   }
                 }
               }});
  return r;
}

// ---- Validation ------------------------------------------------------------------------------

std::string join(const std::string& path, const std::string& name) { return path.empty() ? name : path + "." + name; }

std::string node_kind(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null: return "nothing";
    case YAML::NodeType::Scalar: return n.Tag() == "!" ? "the quoted string '" + n.Scalar() + "'" : "'" + n.Scalar() + "'";
    case YAML::NodeType::Sequence: return "a sequence";
    case YAML::NodeType::Map: return "a map";
    default: return "an undefined value";
  }
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string closest(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_d) { best_d = d; best = c; }
  }
  const std::size_t limit = std::max<std::size_t>(2, word.size() / 3);
  return best_d <= limit ? best : std::string{};
}

std::string join_list(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

bool in_range(double v, const Range& r) {
  if (r.has_lo && (r.lo_open ? !(v > r.lo) : !(v >= r.lo))) return false;
  if (r.has_hi && (r.hi_open ? !(v < r.hi) : !(v <= r.hi))) return false;
  return true;
}

std::string range_requirement(const Range& r) {
  if (r.has_lo && r.has_hi && !r.lo_open && !r.hi_open && r.lo == r.hi) return "must be " + format_number(r.lo);
  if (r.has_lo && !r.has_hi) return std::string("must be ") + (r.lo_open ? "> " : ">= ") + format_number(r.lo);
  if (!r.has_lo && r.has_hi) return std::string("must be ") + (r.hi_open ? "< " : "<= ") + format_number(r.hi);
  return "must be in " + format_range(r);
}

// Parses a plain scalar as a finite number; errors name the key.
double parse_number(const YAML::Node& n, const std::string& path, bool integer) {
  const char* what = integer ? "an integer" : "a number";
  if (!n.IsScalar() || n.Tag() == "!") fail_at(n, path, std::string("expected ") + what + ", got " + node_kind(n));
  const std::string& text = n.Scalar();
  std::string lower = text;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (lower == ".nan" || lower == ".inf" || lower == "+.inf" || lower == "-.inf" || lower == "nan" ||
      lower == "inf" || lower == "-inf" || lower == "+inf" || lower == "infinity" || lower == "-infinity") {
    fail_at(n, path, std::string("must be a finite number, got '") + text + "'");
  }
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size()) {
    fail_at(n, path, std::string("expected ") + what + ", got " + node_kind(n));
  }
  if (!std::isfinite(v) || errno == ERANGE) fail_at(n, path, "must be a finite number, got '" + text + "'");
  if (integer && (v != std::floor(v) || text.find_first_of(".eE") != std::string::npos)) {
    fail_at(n, path, "expected an integer, got '" + text + "'");
  }
  return v;
}

YAML::Node validate_map(const YAML::Node& node, const std::string& section, const std::string& path);

YAML::Node validate_number(const Entry& e, const YAML::Node& v, const std::string& path) {
  const double x = parse_number(v, path, e.type == VT::Integer);
  if (e.range && !in_range(x, *e.range)) fail_at(v, path, range_requirement(*e.range) + ", got " + v.Scalar(), format_range(*e.range));
  if (e.type == VT::Integer) return YAML::Node(std::to_string(static_cast<long long>(x)));
  return YAML::Node(format_number(x));
}

YAML::Node validate_string(const Entry& e, const YAML::Node& v, const std::string& path) {
  if (!v.IsScalar()) fail_at(v, path, "expected a string, got " + node_kind(v));
  const std::string s = v.Scalar();
  for (const auto& [choice, why] : e.reserved) {
    if (s == choice) fail_at(v, path, why, join_list(e.choices));
  }
  if (!e.choices.empty() && std::find(e.choices.begin(), e.choices.end(), s) == e.choices.end()) {
    const std::string near = closest(s, e.choices);
    fail_at(v, path, "unknown value '" + s + "'" + (near.empty() ? "" : "; did you mean '" + near + "'?"),
            join_list(e.choices));
  }
  if (!e.pattern.empty() && !std::regex_match(s, std::regex(e.pattern))) {
    fail_at(v, path, "invalid name '" + s + "': use letters, digits, '_', '.' and '-' only", e.pattern);
  }
  return YAML::Node(s);
}

YAML::Node validate_names(const Entry& e, const YAML::Node& v, const std::string& path) {
  if (!v.IsSequence()) fail_at(v, path, "expected a list of names, got " + node_kind(v));
  YAML::Node out(YAML::NodeType::Sequence);
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string item = path + "[" + std::to_string(i) + "]";
    if (!v[i].IsScalar()) fail_at(v[i], item, "expected a name, got " + node_kind(v[i]));
    if (!e.pattern.empty() && !std::regex_match(v[i].Scalar(), std::regex(e.pattern))) {
      fail_at(v[i], item, "invalid name '" + v[i].Scalar() + "': use letters, digits, '_', '.' and '-' only", e.pattern);
    }
    out.push_back(v[i].Scalar());
  }
  out.SetStyle(YAML::EmitterStyle::Flow);
  return out;
}

YAML::Node validate_vector(const YAML::Node& v, const std::string& path) {
  if (!v.IsSequence() || v.size() != 3) {
    const std::string got = v.IsSequence() ? "a sequence of " + std::to_string(v.size()) : node_kind(v);
    fail_at(v, path, "expected a vector of exactly 3 numbers [x, y, z], got " + got);
  }
  YAML::Node out(YAML::NodeType::Sequence);
  for (std::size_t i = 0; i < 3; ++i) out.push_back(format_number(parse_number(v[i], path + "[" + std::to_string(i) + "]", false)));
  out.SetStyle(YAML::EmitterStyle::Flow);
  return out;
}

YAML::Node validate_list(const Entry& e, const YAML::Node& v, const std::string& path) {
  if (!v.IsSequence()) fail_at(v, path, "expected a list, got " + node_kind(v));
  if (v.size() < e.min_items) {
    fail_at(v, path, "needs at least " + std::to_string(e.min_items) + " entr" + (e.min_items == 1 ? "y" : "ies") +
                         ", got " + std::to_string(v.size()));
  }
  YAML::Node out(YAML::NodeType::Sequence);
  for (std::size_t i = 0; i < v.size(); ++i) out.push_back(validate_map(v[i], e.child_section(), path + "[" + std::to_string(i) + "]"));
  return out;
}

YAML::Node validate_value(const Entry& e, const YAML::Node& v, const std::string& path) {
  switch (e.type) {
    case VT::Integer:
    case VT::Number: return validate_number(e, v, path);
    case VT::String: return validate_string(e, v, path);
    case VT::StringList: return validate_names(e, v, path);
    case VT::Vector3: return validate_vector(v, path);
    case VT::Map:
    case VT::Shape: return validate_map(v, e.child_section(), path);
    case VT::MapList:
    case VT::ShapeList: return validate_list(e, v, path);
  }
  return {};
}

bool condition_holds(const Condition& c, const YAML::Node& resolved) {
  const YAML::Node k = resolved[c.key];
  if (!k || !k.IsScalar()) return false;
  return std::find(c.values.begin(), c.values.end(), k.Scalar()) != c.values.end();
}

std::string section_title(const std::string& section) { return section.empty() ? "the top level" : section; }

// The keys of a map, each a plain, declared name given once: name -> (key node, value node).
std::map<std::string, std::pair<YAML::Node, YAML::Node>> given_keys(const YAML::Node& node, const std::string& section,
                                                                     const std::string& path,
                                                                     const std::vector<std::string>& names) {
  const std::string here = path.empty() ? "(root)" : path;
  std::map<std::string, std::pair<YAML::Node, YAML::Node>> given;
  for (const auto& kv : node) {
    const YAML::Node k = kv.first;
    if (!k.IsScalar()) fail_at(k, here, "map keys must be plain names, got " + node_kind(k), join_list(names));
    const std::string name = k.Scalar();
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      std::string hint;
      const std::string near = closest(name, names);
      if (!near.empty()) {
        hint = "; did you mean '" + near + "'?";
      } else {
        for (const auto& e : entries()) {
          if (e.name == name && e.section != section) {
            hint = "; '" + name + "' belongs in " + section_title(e.section);
            break;
          }
        }
      }
      fail_at(k, join(path, name), "unknown key '" + name + "' in " + section_title(section) + hint, join_list(names));
    }
    if (given.count(name)) fail_at(k, join(path, name), "duplicate key '" + name + "'");
    given.emplace(name, std::make_pair(k, kv.second));
  }

  return given;
}

YAML::Node validate_map(const YAML::Node& node, const std::string& section, const std::string& path) {
  std::vector<const Entry*> decl;
  std::vector<std::string> names;
  for (const auto& e : entries()) {
    if (e.section == section) { decl.push_back(&e); names.push_back(e.name); }
  }
  const std::string here = path.empty() ? "(root)" : path;
  if (!node.IsMap()) {
    fail_at(node, here, "expected a map, got " + node_kind(node), join_list(names));
  }

  const std::map<std::string, std::pair<YAML::Node, YAML::Node>> given = given_keys(node, section, path, names);

  YAML::Node out(YAML::NodeType::Map);
  auto handle = [&](const Entry& e) {
    const std::string p = join(path, e.name);
    const auto it = given.find(e.name);
    if (e.when && !condition_holds(*e.when, out)) {
      if (it != given.end()) {
        const YAML::Node cur = out[e.when->key];
        fail_at(it->second.first, p,
                "'" + e.name + "' is only allowed when " + e.when->key + " is " + join_list(e.when->values) +
                    (cur ? " (here " + e.when->key + " is " + cur.Scalar() + ")" : ""));
      }
      return;
    }
    if (it != given.end()) {
      const YAML::Node v = it->second.second;
      if (v.IsNull()) fail_at(it->second.first, p, "has no value");
      out[e.name] = validate_value(e, v, p);
    } else if (e.presence == Presence::Required) {
      fail_at(node, p, "missing required key '" + e.name + "' in " + section_title(path.empty() ? section : path));
    } else if (e.presence == Presence::Default) {
      out[e.name] = validate_value(e, YAML::Load(e.default_yaml), p);
    }
  };
  for (const Entry* e : decl) if (!e->when) handle(*e);
  for (const Entry* e : decl) if (e->when) handle(*e);

  for (const auto& r : rules()) {
    if (r.section == section) r.check(node, out, path);
  }
  return out;
}

}  // namespace

std::string Entry::child_section() const {
  switch (type) {
    case VT::Map: return section.empty() ? name : section + "." + name;
    case VT::MapList: return (section.empty() ? name : section + "." + name) + "[]";
    case VT::Shape:
    case VT::ShapeList: return "shape";
    default: return {};
  }
}

// The declarations' own invariants: an Integer key without a range inside int would wrap when read.
static std::vector<Entry> checked(std::vector<Entry> s) {
  for (const Entry& e : s) {
    if (e.type != VT::Integer) continue;
    if (!e.range || !e.range->has_lo || !e.range->has_hi || e.range->lo < kIntMin || e.range->hi > kIntMax)
      throw std::logic_error("schema: integer key " + e.section + "." + e.name + " needs a range inside int");
  }
  return s;
}

const std::vector<Entry>& entries() {
  static const std::vector<Entry> s = checked(declare());
  return s;
}

const std::vector<Rule>& rules() {
  static const std::vector<Rule> r = declare_rules();
  return r;
}

void fail_at(const YAML::Node& node, const std::string& key, const std::string& message, const std::string& allowed) {
  YAML::Mark m = node.IsDefined() ? node.Mark() : YAML::Mark::null_mark();
  const int line = m.is_null() ? 1 : m.line + 1;
  const int col = m.is_null() ? 1 : m.column + 1;
  throw ConfigError(g_file, line, col, key, message, allowed);
}

std::string surface_file(const YAML::Node& shape) {
  const std::filesystem::path f = shape["file"].as<std::string>();
  const std::filesystem::path dir = std::filesystem::absolute(
      g_inputs.empty() ? std::filesystem::path(g_file).parent_path() : std::filesystem::path(g_inputs));
  return (f.is_absolute() ? f : dir / f).lexically_normal().string();
}

geometry::Placement surface_placement(const YAML::Node& shape) {
  geometry::Placement p;
  p.scale = shape["scale"].as<double>();
  p.translation = vec_of(shape["translate"]);
  if (const YAML::Node r = shape["rotate"]) {
    p.rotation_axis = vec_of(r["axis"]);
    p.rotation_angle_deg = r["angle"].as<double>();
  }
  return p;
}

std::shared_ptr<const geometry::Surface> surface_of(const YAML::Node& shape) {
  const geometry::Placement p = surface_placement(shape);
  std::string key = surface_file(shape) + "|" + format_number(p.scale) + "|" + format_number(p.rotation_angle_deg);
  for (int k = 0; k < 3; ++k) key += "|" + format_number(p.translation[k]) + "|" + format_number(p.rotation_axis[k]);
  auto it = g_surfaces.find(key);
  if (it == g_surfaces.end()) it = g_surfaces.emplace(key, geometry::Surface::from_file(surface_file(shape), p)).first;
  return it->second;
}

void forget_surfaces() { g_surfaces.clear(); }

YAML::Node validate(const YAML::Node& root, const std::string& file, const std::string& inputs_dir) {
  g_file = file;
  g_inputs = inputs_dir;
  g_surfaces.clear();
  if (!root.IsDefined() || root.IsNull()) {
    throw ConfigError(file, 1, 1, "(root)", "the file is empty; expected a map with at least version, fluid, particles and bodies");
  }
  return validate_map(root, "", "");
}

std::string format_number(double v) {
  // Shortest %g text that reads back to exactly v.
  std::string best;
  char buf[64];
  for (int prec = 1; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v && (best.empty() || std::strlen(buf) < best.size())) best = buf;
  }
  if (best.empty()) best = buf;
  // 1e+06 -> 1e6, 2.5e-05 -> 2.5e-5 (still exact for strtod and YAML).
  const auto e = best.find('e');
  if (e != std::string::npos) {
    std::string mant = best.substr(0, e), ex = best.substr(e + 1);
    const bool neg = !ex.empty() && ex[0] == '-';
    if (!ex.empty() && (ex[0] == '+' || ex[0] == '-')) ex.erase(0, 1);
    while (ex.size() > 1 && ex[0] == '0') ex.erase(0, 1);
    best = mant + "e" + (neg ? "-" : "") + ex;
  }
  return best;
}

std::string format_range(const Range& r) {
  if (r.has_lo && r.has_hi && !r.lo_open && !r.hi_open && r.lo == r.hi) return format_number(r.lo);
  if (r.has_lo && !r.has_hi) return std::string(r.lo_open ? "> " : ">= ") + format_number(r.lo);
  if (!r.has_lo && r.has_hi) return std::string(r.hi_open ? "< " : "<= ") + format_number(r.hi);
  return std::string(r.lo_open ? "(" : "[") + format_number(r.lo) + ", " + format_number(r.hi) + (r.hi_open ? ")" : "]");
}

}  // namespace tfsi::config::detail
