#pragma once
// The engine's run configuration (YAML schema v1): plain data, a validating loader, the resolved
// config writer and the generated reference (docs/config.md). All values are SI.

#include "tfsi/geometry/shape.hpp"

#include <array>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace tfsi::config {

using Vec3 = geometry::Vec3;

// Thrown by load_run_config / parse_run_config for every problem in the user's file.
// what() == "FILE:LINE:COL: KEY: message (allowed: ...)"; the "(allowed: ...)" part only when known.
// line/column are 1-based; 0 when there is no position (missing file).
// key is the dotted path of the offending entry ("bodies[0].shape.min"), "(syntax)" for YAML syntax
// errors, "(root)" for the document itself, "(file)" for a file that cannot be read.
class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string file, int line, int column, std::string key, std::string message,
              std::string allowed = {});
  std::string file;
  int line = 0;
  int column = 0;
  std::string key;
  std::string message;  // without location, key and allowed part
  std::string allowed;  // e.g. "static, prescribed" or "(0, 10]"; may be empty
};

enum class ProgressMode { Auto, Tty, Plain, Off };
// run.stop_when: at the case's end time, or once every deformable body has left the fluid domain.
enum class StopWhen { EndTime, BodiesLeft };
enum class SharpeningType { Power, Tanh, None };
enum class BodyKind { Static, Prescribed, Deformable };
enum class MaterialLaw { Ogden, NeoHookean, StVenantKirchhoff };
enum class ShapeType { Box, Sphere, Cylinder, Intersection, Union, Surface };

// A body's geometry as written in the config: a recursive CSG tree of primitives and closed surfaces.
struct ShapeSpec {
  ShapeType type = ShapeType::Box;
  Vec3 min{};    // box: lower corner
  Vec3 max{};    // box: upper corner (min < max componentwise)
  Vec3 centre{}; // sphere
  double radius = 0.0;  // sphere, cylinder
  Vec3 base{};   // cylinder: centre of the first end cap
  Vec3 axis{};   // cylinder: vector from the first to the second end cap (its length is the length)
  std::vector<ShapeSpec> children;  // intersection, union (>= 2)
  // surface: x = R(rotate_axis, rotate_angle) (scale x_file) + translate
  std::string file;            // as written
  std::string path;            // absolute (a relative file is relative to the YAML file's folder)
  double scale = 1.0;
  Vec3 translate{};
  Vec3 rotate_axis{0, 0, 1};
  double rotate_angle = 0.0;   // degrees
  std::shared_ptr<const geometry::Surface> surface;  // loaded, repaired and indexed once, when the config is read
};

using Aabb = geometry::Aabb;

// The shape as the geometry library evaluates it (build it once where many points are tested).
geometry::Shape to_shape(const ShapeSpec& shape);
// Is p inside the shape (boundary included)? Thin wrapper of to_shape(shape).contains(p).
bool contains(const ShapeSpec& shape, const Vec3& p);
// Smallest axis-aligned box holding the shape (exact for box, sphere, cylinder and surface; for intersection
// the intersection of the children's boxes, for union their hull).
Aabb bounding_box(const ShapeSpec& shape);
// Does the shape hold a surface somewhere in its tree?
bool has_surface(const ShapeSpec& shape);

// The particle lattice points (i + 1/2) d of a box, indexed as make_rigid_cloud indexes them. The walk
// visits all of them when there are at most max_points; otherwise the axes with the fewest points are
// kept whole (as far as max_points allows) and the others visited at evenly spread lattice points, each
// visited point standing for weight() lattice points. All counts are doubles: no index can overflow.
struct LatticeWalk {
  double spacing = 0;
  double lo[3] = {0, 0, 0};  // first lattice index per axis
  double n[3] = {0, 0, 0};   // lattice points per axis
  double m[3] = {0, 0, 0};   // points visited per axis, 1 <= m <= n (all 0 for an empty box)
  bool empty() const { return n[0] * n[1] * n[2] == 0; }
  bool exact() const { return m[0] == n[0] && m[1] == n[1] && m[2] == n[2]; }
  double points() const { return n[0] * n[1] * n[2]; }
  double visited() const { return m[0] * m[1] * m[2]; }
  double weight() const { return empty() ? 0.0 : points() / visited(); }
  Vec3 point(double j0, double j1, double j2) const;  // the visited point (j0, j1, j2), 0 <= j_k < m_k
};
LatticeWalk lattice_walk(const Aabb& box, double spacing, double max_points);

// Prescribed rigid-body velocity law v(t) = velocity + amplitude * cos(2 pi frequency t + phase).
struct MotionSpec {
  Vec3 velocity{};   // m/s
  Vec3 amplitude{};  // m/s
  double frequency = 0.0;  // Hz
  double phase = 0.0;      // rad
  Vec3 velocity_at(double t) const;
};

// Material of a deformable body (SI).
struct MaterialSpec {
  MaterialLaw law = MaterialLaw::Ogden;
  double mu = 0, beta = 2, kappa = 0, rho = 0;
  std::optional<double> damage_onset, damage_break;  // s1, s2 of (14); unset: no damage
  double adhesion = 0;                       // k_a of (46); 0: no adhesion
  std::optional<double> adhesion_strength;   // pull-off stress (Pa), the alternative to adhesion: the PD model
                                             // sets k_a from it with the flat-wall strength of its lattice
  double adhesion_onset = 1.03, adhesion_break = 1.05;  // s_1a, s_2a of (49)
  std::optional<double> collision_stiffness;  // k_b of (50); unset: 100 kappa
  double collision() const { return collision_stiffness ? *collision_stiffness : 100.0 * kappa; }
};

// A region of a heterogeneous body with its own material.
struct RegionSpec {
  std::string name;
  ShapeSpec shape;
  MaterialSpec material;
};

struct BodySpec {
  std::string name;
  BodyKind kind = BodyKind::Static;
  ShapeSpec shape;
  MotionSpec motion;      // zero for static bodies
  MaterialSpec material;  // deformable bodies only
  std::optional<ShapeSpec> clamp;   // deformable: particles inside are held at rest
  std::vector<RegionSpec> regions;  // deformable: per-region materials (later regions win)
};

// A wall: anchors are the lattice points outside fluid_region within thickness of a point inside it.
struct WallSpec {
  std::string name;
  std::optional<ShapeSpec> fluid_region;  // the fluid side as a shape, or
  std::vector<std::string> patches;       // the wall patches of the fluid mesh (exactly one of the two is given)
  std::optional<ShapeSpec> region;  // anchors only inside (unset: everywhere)
  double thickness = 0;             // m; resolved (the horizon when not given)
  bool thickness_derived = false;   // true when the default rule filled it in
};

struct RunSection {
  std::string name;                      // defaults to the YAML file stem (invalid characters -> '_')
  std::string output_dir;                // absolute path (relative input resolved against the YAML's folder)
  std::optional<double> output_interval; // s; unset: the engine takes the OpenFOAM case's write interval
  ProgressMode progress = ProgressMode::Auto;
  std::optional<double> checkpoint_interval;  // s; unset: every OpenFOAM write time; 0: no checkpoints
  int checkpoint_keep = 2;
  StopWhen stop_when = StopWhen::EndTime;
  std::vector<std::string> exit_patches;  // empty: every open patch of the fluid mesh
  std::optional<double> max_memory_gb;  // GB; unset: the machine's available memory (decided by the caller)
};

// coupling.internal_fluid: the inertia of the fluid inside a body, rho_f (v^n - v^(n-1)) / dt per unit volume,
// taken out of the reaction force as the body's rigid motion (rigid), per particle (particle), or not (none).
enum class InternalFluid { Rigid, Particle, None };

struct CouplingSection {
  double timeout_s = 600.0;
  double active_margin = 0.0;          // m; resolved (2 * particles.spacing when not given)
  bool active_margin_derived = false;  // true when the default rule filled it in
  bool reaction_force = false;         // solid_force resolved: reaction (true) or slip (false)
  double reaction_relaxation = 0.1;    // reaction: under-relaxation weight of the force target
  double reaction_time = 0;            // > 0: the weight is 1 - exp(-dt / reaction_time) at each fluid step dt
  InternalFluid internal_fluid = InternalFluid::Rigid;  // reaction: how the inner fluid's inertia is removed
};

// refinement: adaptive refinement of the fluid mesh around the bodies (dynamicRefineFvMesh).
struct RefinementSection {
  int levels = 2;          // maxRefinement below the base cells
  int interval = 2;        // fluid steps between refinement passes
  int buffer_layers = 2;   // nBufferLayers
  double lead_time = 0;    // s; 0: derived, 2 (levels + 1) interval dt (needs the fluid's dt: lead(dt))
  long max_cells = 20000000;
  double lead(double dt) const { return lead_time > 0 ? lead_time : 2.0 * (levels + 1) * interval * dt; }
};

struct FluidSection {
  double rho = 0.0;  // kg/m^3
};

struct ParticleSection {
  double spacing = 0.0;        // d_p, m
  double horizon_ratio = 3.0;  // delta / d_p
  double horizon() const { return horizon_ratio * spacing; }  // delta, m
};

// Interface sharpening g(alpha_s), paper eq. (58).
struct SharpeningSpec {
  SharpeningType type = SharpeningType::Power;
  double exponent = 1.2;   // power: g = alpha^m
  double width = 0.1;      // tanh: l_w
  double threshold = 0.5;  // tanh: alpha_st
};

// Ramp of the fluid force on deformable bodies: 0 before start, raised cosine over duration, then 1.
struct RampSpec {
  double start = 0, duration = 0;
  double factor(double t) const;
};

struct ForcingSection {
  SharpeningSpec sharpening;
  RampSpec ramp;
};

// pd.influence: the influence function w(|xi|) of (8)-(13) and (46) (pd::Influence).
enum class Influence { Constant, Conical, Gaussian };

struct PdSection {
  double damping = 0;    // theta of (19)-(22), 1/s
  double courant = 0.01; // particle Courant limit of the sub-cycles
  double max_speed = 100; // run-time guard, m/s
  double kinetic_energy_growth = 1000;          // run-time guard: KE factor within 10 fluid steps
  std::optional<double> max_kinetic_energy;     // run-time guard, J
  double collision_radius = 0.55;  // r_c / d_p of (50)
  double contact_damping = 0.0;    // damping ratio of the collision springs (50)
  double stability = 0.25;         // safety factor of the elastic sub-step limit
  int max_substeps = 100000;       // run-time guard on the sub-steps per fluid step
  double stabilisation_scale = 0.333;  // factor on the stabilisation coefficient of (12)
  Influence influence = Influence::Constant;  // w of (8)-(13), (46)
};

// Force diagnostics; Cd and Cl (43) when both reference values are given.
struct DiagnosticsSection {
  std::optional<double> reference_velocity;  // U0, m/s
  std::optional<double> reference_area;      // A, m^2
  Vec3 drag_direction{1, 0, 0};              // normalised
  Vec3 lift_direction{0, 1, 0};              // normalised
  bool coefficients() const { return reference_velocity && reference_area; }
};

struct RunConfig {
  int version = 1;
  std::string source_file;  // absolute path of the YAML file it was read from
  RunSection run;
  CouplingSection coupling;
  FluidSection fluid;
  ParticleSection particles;
  ForcingSection forcing;
  PdSection pd;
  DiagnosticsSection diagnostics;
  std::optional<RefinementSection> refinement;  // none: the fluid mesh does not change
  std::vector<BodySpec> bodies;
  std::vector<WallSpec> walls;
};

// Reads and validates the file; throws ConfigError on the first problem. Touches nothing on disk.
RunConfig load_run_config(const std::string& path);
// Same on text already in memory (e.g. read by rank 0 and broadcast); `path` names the file for
// messages, the default run name and the folder that relative output_dir is resolved against.
// inputs_dir: where relative input files (surfaces) are read from, when the text is not at `path` yet (tfsi check
// of the config as it will be copied into a run folder); empty: the folder of `path`.
RunConfig parse_run_config(const std::string& yaml_text, const std::string& path, const std::string& inputs_dir = "");

// The fully resolved config as YAML (defaults filled in; a `derived:` map holds derived values).
// Without the `derived:` map it loads back to an equal RunConfig.
std::string resolved_yaml(const RunConfig& config);

// The reference of every key, generated from the schema declarations (the text of docs/config.md).
std::string config_reference_markdown();

std::string to_string(ProgressMode m);
std::string to_string(StopWhen s);
std::string to_string(SharpeningType t);
std::string to_string(BodyKind k);
std::string to_string(MaterialLaw l);
std::string to_string(ShapeType t);
std::string to_string(InternalFluid f);
std::string to_string(Influence w);

}  // namespace tfsi::config
