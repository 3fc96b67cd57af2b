#include "tfsi/config/run_config.hpp"

#include "schema.hpp"
#include "tfsi/geometry/lattice.hpp"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace tfsi::config {

namespace fs = std::filesystem;
using detail::format_number;

namespace {

std::string what_text(const std::string& file, int line, int column, const std::string& key,
                      const std::string& message, const std::string& allowed) {
  std::string s = file;
  if (line > 0) s += ":" + std::to_string(line) + ":" + std::to_string(column);
  s += ": " + key + ": " + message;
  if (!allowed.empty()) s += " (allowed: " + allowed + ")";
  return s;
}

}  // namespace

ConfigError::ConfigError(std::string file_, int line_, int column_, std::string key_, std::string message_,
                         std::string allowed_)
    : std::runtime_error(what_text(file_, line_, column_, key_, message_, allowed_)),
      file(std::move(file_)),
      line(line_),
      column(column_),
      key(std::move(key_)),
      message(std::move(message_)),
      allowed(std::move(allowed_)) {}

std::string to_string(StopWhen w) {
  switch (w) {
    case StopWhen::EndTime: return "end_time";
    case StopWhen::BodiesLeft: return "bodies_left";
  }
  return "?";
}

std::string to_string(ProgressMode m) {
  switch (m) {
    case ProgressMode::Auto: return "auto";
    case ProgressMode::Tty: return "tty";
    case ProgressMode::Plain: return "plain";
    case ProgressMode::Off: return "off";
  }
  return "?";
}
std::string to_string(Influence w) {
  switch (w) {
    case Influence::Constant: return "constant";
    case Influence::Conical: return "conical";
    case Influence::Gaussian: return "gaussian";
  }
  return "?";
}
std::string to_string(InternalFluid f) {
  switch (f) {
    case InternalFluid::Rigid: return "rigid";
    case InternalFluid::Particle: return "particle";
    case InternalFluid::None: return "none";
  }
  return "?";
}

std::string to_string(SharpeningType t) {
  switch (t) {
    case SharpeningType::Power: return "power";
    case SharpeningType::Tanh: return "tanh";
    case SharpeningType::None: return "none";
  }
  return "?";
}
std::string to_string(BodyKind k) {
  switch (k) {
    case BodyKind::Static: return "static";
    case BodyKind::Prescribed: return "prescribed";
    case BodyKind::Deformable: return "deformable";
  }
  return "?";
}
std::string to_string(MaterialLaw l) {
  switch (l) {
    case MaterialLaw::Ogden: return "ogden";
    case MaterialLaw::NeoHookean: return "neo_hookean";
    case MaterialLaw::StVenantKirchhoff: return "st_venant_kirchhoff";
  }
  return "?";
}
double RampSpec::factor(double t) const {
  if (t < start) return 0.0;
  if (duration <= 0 || t >= start + duration) return 1.0;
  return 0.5 * (1.0 - std::cos(M_PI * (t - start) / duration));
}
std::string to_string(ShapeType t) {
  switch (t) {
    case ShapeType::Box: return "box";
    case ShapeType::Sphere: return "sphere";
    case ShapeType::Cylinder: return "cylinder";
    case ShapeType::Intersection: return "intersection";
    case ShapeType::Union: return "union";
    case ShapeType::Surface: return "surface";
  }
  return "?";
}

namespace {

// ---- Resolved tree -> RunConfig (the tree is valid: no checks here) ----------------------------
Vec3 vec(const YAML::Node& n) { return {n[0].as<double>(), n[1].as<double>(), n[2].as<double>()}; }

// The value of `all` whose to_string is `name`: each enum's names are spelt once, in its to_string (and in the
// schema's one_of, which has already checked `name`).
template <class E>
E from_name(const std::string& name, std::initializer_list<E> all) {
  for (const E e : all)
    if (to_string(e) == name) return e;
  throw std::logic_error("config: '" + name + "' passed the schema but names no value of its key");
}

ShapeSpec build_shape(const YAML::Node& n) {
  ShapeSpec s;
  const std::string t = n["type"].as<std::string>();
  if (t == "box") {
    s.type = ShapeType::Box;
    s.min = vec(n["min"]);
    s.max = vec(n["max"]);
  } else if (t == "sphere") {
    s.type = ShapeType::Sphere;
    s.centre = vec(n["centre"]);
    s.radius = n["radius"].as<double>();
  } else if (t == "cylinder") {
    s.type = ShapeType::Cylinder;
    s.base = vec(n["base"]);
    s.axis = vec(n["axis"]);
    s.radius = n["radius"].as<double>();
  } else if (t == "surface") {
    s.type = ShapeType::Surface;
    s.file = n["file"].as<std::string>();
    s.path = detail::surface_file(n);
    const geometry::Placement p = detail::surface_placement(n);
    s.scale = p.scale;
    s.translate = p.translation;
    s.rotate_axis = p.rotation_axis;
    s.rotate_angle = p.rotation_angle_deg;
    s.surface = detail::surface_of(n);
  } else {
    s.type = from_name(t, {ShapeType::Intersection, ShapeType::Union});
    for (const auto& c : n["of"]) s.children.push_back(build_shape(c));
  }
  return s;
}

MaterialSpec build_material(const YAML::Node& m) {
  MaterialSpec mat;
  const std::string law = m["law"].as<std::string>();
  mat.law = from_name(law, {MaterialLaw::Ogden, MaterialLaw::NeoHookean, MaterialLaw::StVenantKirchhoff});
  mat.mu = m["mu"].as<double>();
  if (m["beta"]) mat.beta = m["beta"].as<double>();
  mat.kappa = m["kappa"].as<double>();
  mat.rho = m["rho"].as<double>();
  if (m["damage_onset"]) mat.damage_onset = m["damage_onset"].as<double>();
  if (m["damage_break"]) mat.damage_break = m["damage_break"].as<double>();
  mat.adhesion = m["adhesion"].as<double>();
  if (m["adhesion_strength"]) mat.adhesion_strength = m["adhesion_strength"].as<double>();
  mat.adhesion_onset = m["adhesion_onset"].as<double>();
  mat.adhesion_break = m["adhesion_break"].as<double>();
  if (m["collision_stiffness"]) mat.collision_stiffness = m["collision_stiffness"].as<double>();
  return mat;
}

std::string sanitize_name(const std::string& stem) {
  std::string s = stem.empty() ? std::string("run") : stem;
  for (char& c : s) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
                    c == '.' || c == '-';
    if (!ok) c = '_';
  }
  return s;
}

RunSection build_run(const YAML::Node& run, const fs::path& file) {
  RunSection r;
  r.name = run["name"] ? run["name"].as<std::string>() : sanitize_name(file.stem().string());
  const fs::path out = run["output_dir"].as<std::string>();
  r.output_dir = (out.is_absolute() ? out : file.parent_path() / out).lexically_normal().string();
  if (run["output_interval"]) r.output_interval = run["output_interval"].as<double>();
  if (run["checkpoint_interval"]) r.checkpoint_interval = run["checkpoint_interval"].as<double>();
  r.checkpoint_keep = run["checkpoint_keep"].as<int>();
  if (run["max_memory_gb"]) r.max_memory_gb = run["max_memory_gb"].as<double>();
  const std::string progress = run["progress"].as<std::string>();
  r.progress = from_name(progress, {ProgressMode::Auto, ProgressMode::Tty, ProgressMode::Plain, ProgressMode::Off});
  r.stop_when = from_name(run["stop_when"].as<std::string>(), {StopWhen::EndTime, StopWhen::BodiesLeft});
  if (run["exit_patches"])
    for (const auto& p : run["exit_patches"]) r.exit_patches.push_back(p.as<std::string>());
  return r;
}

// coupling.solid_force "auto" is resolved once the bodies are known (build).
CouplingSection build_coupling(const YAML::Node& coupling, double spacing) {
  CouplingSection c;
  c.timeout_s = coupling["timeout_s"].as<double>();
  c.reaction_force = coupling["solid_force"].as<std::string>() == "reaction";
  c.reaction_relaxation = coupling["reaction_relaxation"].as<double>();
  if (coupling["reaction_time"]) c.reaction_time = coupling["reaction_time"].as<double>();
  const std::string internal = coupling["internal_fluid"].as<std::string>();
  c.internal_fluid = from_name(internal, {InternalFluid::Rigid, InternalFluid::Particle, InternalFluid::None});
  c.active_margin_derived = !coupling["active_margin"];
  c.active_margin = c.active_margin_derived ? 2.0 * spacing : coupling["active_margin"].as<double>();
  return c;
}

ForcingSection build_forcing(const YAML::Node& forcing) {
  ForcingSection f;
  const YAML::Node sh = forcing["sharpening"];
  auto& s = f.sharpening;
  s.type = from_name(sh["type"].as<std::string>(), {SharpeningType::Power, SharpeningType::Tanh, SharpeningType::None});
  if (sh["exponent"]) s.exponent = sh["exponent"].as<double>();
  if (sh["width"]) s.width = sh["width"].as<double>();
  if (sh["threshold"]) s.threshold = sh["threshold"].as<double>();
  f.ramp.start = forcing["ramp"]["start"].as<double>();
  f.ramp.duration = forcing["ramp"]["duration"].as<double>();
  return f;
}

PdSection build_pd(const YAML::Node& pd) {
  PdSection p;
  p.damping = pd["damping"].as<double>();
  p.courant = pd["courant"].as<double>();
  p.max_speed = pd["max_speed"].as<double>();
  p.kinetic_energy_growth = pd["kinetic_energy_growth"].as<double>();
  if (pd["max_kinetic_energy"]) p.max_kinetic_energy = pd["max_kinetic_energy"].as<double>();
  p.collision_radius = pd["collision_radius"].as<double>();
  p.contact_damping = pd["contact_damping"].as<double>();
  p.stability = pd["stability"].as<double>();
  p.max_substeps = pd["max_substeps"].as<int>();
  p.stabilisation_scale = pd["stabilisation_scale"].as<double>();
  p.influence = from_name(pd["influence"].as<std::string>(), {Influence::Constant, Influence::Conical, Influence::Gaussian});
  return p;
}

DiagnosticsSection build_diagnostics(const YAML::Node& dg) {
  DiagnosticsSection d;
  if (dg["reference_velocity"]) d.reference_velocity = dg["reference_velocity"].as<double>();
  if (dg["reference_area"]) d.reference_area = dg["reference_area"].as<double>();
  for (auto [key, out] : {std::pair{"drag_direction", &d.drag_direction}, std::pair{"lift_direction", &d.lift_direction}}) {
    const Vec3 v = vec(dg[key]);
    const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    *out = {v[0] / n, v[1] / n, v[2] / n};
  }
  return d;
}

BodySpec build_body(const YAML::Node& b) {
  BodySpec body;
  body.name = b["name"].as<std::string>();
  body.kind = from_name(b["kind"].as<std::string>(), {BodyKind::Static, BodyKind::Prescribed, BodyKind::Deformable});
  if (const YAML::Node m = b["material"]) body.material = build_material(m);
  if (const YAML::Node cl = b["clamp"]) body.clamp = build_shape(cl);
  for (const auto& rg : b["regions"])
    body.regions.push_back({rg["name"].as<std::string>(), build_shape(rg["shape"]), build_material(rg["material"])});
  body.shape = build_shape(b["shape"]);
  if (const YAML::Node m = b["motion"]) {
    body.motion.velocity = vec(m["velocity"]);
    body.motion.amplitude = vec(m["amplitude"]);
    body.motion.frequency = m["frequency"].as<double>();
    body.motion.phase = m["phase"].as<double>();
  }
  return body;
}

WallSpec build_wall(const YAML::Node& w, double horizon) {
  WallSpec wall;
  wall.name = w["name"].as<std::string>();
  if (w["fluid_region"]) wall.fluid_region = build_shape(w["fluid_region"]);
  if (w["patches"])
    for (const auto& p : w["patches"]) wall.patches.push_back(p.as<std::string>());
  if (w["region"]) wall.region = build_shape(w["region"]);
  wall.thickness_derived = !w["thickness"];
  wall.thickness = wall.thickness_derived ? horizon : w["thickness"].as<double>();
  return wall;
}

RunConfig build(const YAML::Node& r, const fs::path& file) {
  RunConfig c;
  c.version = r["version"].as<int>();
  c.source_file = file.string();
  c.run = build_run(r["run"], file);
  c.fluid.rho = r["fluid"]["rho"].as<double>();
  c.particles.spacing = r["particles"]["spacing"].as<double>();
  c.particles.horizon_ratio = r["particles"]["horizon_ratio"].as<double>();
  c.coupling = build_coupling(r["coupling"], c.particles.spacing);
  c.forcing = build_forcing(r["forcing"]);
  c.pd = build_pd(r["pd"]);
  c.diagnostics = build_diagnostics(r["diagnostics"]);
  if (const YAML::Node rf = r["refinement"]) {
    RefinementSection f;
    f.levels = rf["levels"].as<int>();
    f.interval = rf["interval"].as<int>();
    f.buffer_layers = rf["buffer_layers"].as<int>();
    if (rf["lead_time"]) f.lead_time = rf["lead_time"].as<double>();
    f.max_cells = rf["max_cells"].as<long>();
    c.refinement = f;
  }
  for (const auto& b : r["bodies"]) c.bodies.push_back(build_body(b));
  if (r["coupling"]["solid_force"].as<std::string>() == "auto")
    for (const auto& b : c.bodies) c.coupling.reaction_force = c.coupling.reaction_force || b.kind == BodyKind::Deformable;
  for (const auto& w : r["walls"]) c.walls.push_back(build_wall(w, c.particles.horizon()));
  return c;
}

// ---- RunConfig -> YAML ---------------------------------------------------------------------------
void emit_num(YAML::Emitter& e, const char* k, double v) { e << YAML::Key << k << YAML::Value << format_number(v); }
void emit_vec(YAML::Emitter& e, const char* k, const Vec3& v) {
  e << YAML::Key << k << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (double x : v) e << format_number(x);
  e << YAML::EndSeq;
}

void emit_shape(YAML::Emitter& e, const ShapeSpec& s) {
  e << YAML::BeginMap << YAML::Key << "type" << YAML::Value << to_string(s.type);
  switch (s.type) {
    case ShapeType::Box: emit_vec(e, "min", s.min); emit_vec(e, "max", s.max); break;
    case ShapeType::Sphere: emit_vec(e, "centre", s.centre); emit_num(e, "radius", s.radius); break;
    case ShapeType::Cylinder:
      emit_vec(e, "base", s.base);
      emit_vec(e, "axis", s.axis);
      emit_num(e, "radius", s.radius);
      break;
    case ShapeType::Surface:
      e << YAML::Key << "file" << YAML::Value << s.path;
      emit_num(e, "scale", s.scale);
      if (s.rotate_angle != 0.0) {
        e << YAML::Key << "rotate" << YAML::Value << YAML::Flow << YAML::BeginMap;
        emit_vec(e, "axis", s.rotate_axis);
        emit_num(e, "angle", s.rotate_angle);
        e << YAML::EndMap;
      }
      emit_vec(e, "translate", s.translate);
      break;
    case ShapeType::Intersection:
    case ShapeType::Union:
      e << YAML::Key << "of" << YAML::Value << YAML::BeginSeq;
      for (const auto& c : s.children) emit_shape(e, c);
      e << YAML::EndSeq;
      break;
  }
  e << YAML::EndMap;
}

void emit_material(YAML::Emitter& e, const MaterialSpec& m) {
  e << YAML::BeginMap;
  e << YAML::Key << "law" << YAML::Value << to_string(m.law);
  emit_num(e, "mu", m.mu);
  if (m.law == MaterialLaw::Ogden) emit_num(e, "beta", m.beta);
  emit_num(e, "kappa", m.kappa);
  emit_num(e, "rho", m.rho);
  if (m.damage_onset) emit_num(e, "damage_onset", *m.damage_onset);
  if (m.damage_break) emit_num(e, "damage_break", *m.damage_break);
  if (m.adhesion_strength)
    emit_num(e, "adhesion_strength", *m.adhesion_strength);
  else
    emit_num(e, "adhesion", m.adhesion);
  emit_num(e, "adhesion_onset", m.adhesion_onset);
  emit_num(e, "adhesion_break", m.adhesion_break);
  emit_num(e, "collision_stiffness", m.collision());
  e << YAML::EndMap;
}

// A body whose shape holds no lattice point would only be caught when the engine builds its particles (a surface
// in mm read without scale: 1e-3 shrinks to nothing, an intersection of disjoint parts is empty). Certain only when
// the whole bounding box is scanned (at most kScanPoints points); a body whose box is larger is left to the
// estimate (tfsi info), which samples it.
constexpr double kScanPoints = 4e6;

void check_bodies_hold_particles(const RunConfig& c, const YAML::Node& root, const std::string& path) {
  for (std::size_t b = 0; b < c.bodies.size(); ++b) {
    const ShapeSpec& shape = c.bodies[b].shape;
    const Aabb box = bounding_box(shape);
    const LatticeWalk w = lattice_walk(box, c.particles.spacing, kScanPoints);
    if (!w.empty() && !w.exact()) continue;
    if (!box.empty() && geometry::holds_lattice_point(to_shape(shape), c.particles.spacing)) continue;
    const YAML::Mark m = root["bodies"][b]["shape"].Mark();
    const std::string why =
        box.empty() ? "its shape is empty (the parts of an intersection do not overlap)"
                    : "no lattice point (i + 1/2) d_p of its bounding box [" + format_number(box.min[0]) + ", " +
                          format_number(box.max[0]) + "] x [" + format_number(box.min[1]) + ", " +
                          format_number(box.max[1]) + "] x [" + format_number(box.min[2]) + ", " +
                          format_number(box.max[2]) + "] m lies inside it" +
                          (has_surface(shape) ? " (a surface in mm needs scale: 1e-3)" : "");
    throw ConfigError(path, m.is_null() ? 1 : m.line + 1, m.is_null() ? 1 : m.column + 1,
                      "bodies[" + std::to_string(b) + "].shape",
                      "body '" + c.bodies[b].name + "' holds no particle at particles.spacing = " +
                          format_number(c.particles.spacing) + " m: " + why);
  }
}

}  // namespace

RunConfig parse_run_config(const std::string& yaml_text, const std::string& path, const std::string& inputs_dir) {
  YAML::Node root;
  try {
    const std::vector<YAML::Node> docs = YAML::LoadAll(yaml_text);
    if (docs.size() > 1) {
      const YAML::Mark m = docs[1].Mark();
      throw ConfigError(path, m.is_null() ? 1 : m.line + 1, m.is_null() ? 1 : m.column + 1, "(root)",
                        "the file holds " + std::to_string(docs.size()) + " YAML documents; expected one");
    }
    if (!docs.empty()) root = docs[0];
  } catch (const YAML::Exception& ex) {
    const int line = ex.mark.is_null() ? 1 : ex.mark.line + 1;
    const int col = ex.mark.is_null() ? 1 : ex.mark.column + 1;
    throw ConfigError(path, line, col, "(syntax)", "YAML syntax error: " + ex.msg);
  }
  const YAML::Node resolved = detail::validate(root, path, inputs_dir);
  RunConfig config = build(resolved, fs::absolute(fs::path(path)).lexically_normal());
  detail::forget_surfaces();
  check_bodies_hold_particles(config, root, path);
  return config;
}

RunConfig load_run_config(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    throw ConfigError(path, 0, 0, "(file)",
                      fs::exists(path, ec) ? "is not a regular file" : "config file not found");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path, 0, 0, "(file)", std::string("cannot open: ") + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  return parse_run_config(text.str(), path);
}

void emit_run(YAML::Emitter& e, const RunConfig& c) {
  e << YAML::Key << "run" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "name" << YAML::Value << c.run.name;
  e << YAML::Key << "output_dir" << YAML::Value << c.run.output_dir;
  if (c.run.output_interval) emit_num(e, "output_interval", *c.run.output_interval);
  if (c.run.checkpoint_interval) emit_num(e, "checkpoint_interval", *c.run.checkpoint_interval);
  e << YAML::Key << "checkpoint_keep" << YAML::Value << c.run.checkpoint_keep;
  if (c.run.max_memory_gb) emit_num(e, "max_memory_gb", *c.run.max_memory_gb);
  e << YAML::Key << "progress" << YAML::Value << to_string(c.run.progress);
  e << YAML::Key << "stop_when" << YAML::Value << to_string(c.run.stop_when);
  if (!c.run.exit_patches.empty()) e << YAML::Key << "exit_patches" << YAML::Value << YAML::Flow << c.run.exit_patches;
  e << YAML::EndMap;

}

// coupling, fluid, diagnostics, particles, forcing, pd.
void emit_sections(YAML::Emitter& e, const RunConfig& c) {
  e << YAML::Key << "coupling" << YAML::Value << YAML::BeginMap;
  emit_num(e, "timeout_s", c.coupling.timeout_s);
  emit_num(e, "active_margin", c.coupling.active_margin);
  e << YAML::Key << "solid_force" << YAML::Value << (c.coupling.reaction_force ? "reaction" : "slip");
  emit_num(e, "reaction_relaxation", c.coupling.reaction_relaxation);
  if (c.coupling.reaction_time > 0) emit_num(e, "reaction_time", c.coupling.reaction_time);
  e << YAML::Key << "internal_fluid" << YAML::Value << to_string(c.coupling.internal_fluid);
  e << YAML::EndMap;

  e << YAML::Key << "fluid" << YAML::Value << YAML::BeginMap;
  emit_num(e, "rho", c.fluid.rho);
  e << YAML::EndMap;

  if (c.refinement) {
    const RefinementSection& f = *c.refinement;
    e << YAML::Key << "refinement" << YAML::Value << YAML::BeginMap;
    e << YAML::Key << "levels" << YAML::Value << f.levels;
    e << YAML::Key << "interval" << YAML::Value << f.interval;
    e << YAML::Key << "buffer_layers" << YAML::Value << f.buffer_layers;
    if (f.lead_time > 0) emit_num(e, "lead_time", f.lead_time);
    e << YAML::Key << "max_cells" << YAML::Value << f.max_cells;
    e << YAML::EndMap;
  }

  e << YAML::Key << "diagnostics" << YAML::Value << YAML::BeginMap;
  if (c.diagnostics.reference_velocity) emit_num(e, "reference_velocity", *c.diagnostics.reference_velocity);
  if (c.diagnostics.reference_area) emit_num(e, "reference_area", *c.diagnostics.reference_area);
  emit_vec(e, "drag_direction", c.diagnostics.drag_direction);
  emit_vec(e, "lift_direction", c.diagnostics.lift_direction);
  e << YAML::EndMap;

  e << YAML::Key << "particles" << YAML::Value << YAML::BeginMap;
  emit_num(e, "spacing", c.particles.spacing);
  emit_num(e, "horizon_ratio", c.particles.horizon_ratio);
  e << YAML::EndMap;

  const auto& s = c.forcing.sharpening;
  e << YAML::Key << "forcing" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "sharpening" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "type" << YAML::Value << to_string(s.type);
  if (s.type == SharpeningType::Power) emit_num(e, "exponent", s.exponent);
  if (s.type == SharpeningType::Tanh) {
    emit_num(e, "width", s.width);
    emit_num(e, "threshold", s.threshold);
  }
  e << YAML::EndMap;
  e << YAML::Key << "ramp" << YAML::Value << YAML::BeginMap;
  emit_num(e, "start", c.forcing.ramp.start);
  emit_num(e, "duration", c.forcing.ramp.duration);
  e << YAML::EndMap << YAML::EndMap;

  e << YAML::Key << "pd" << YAML::Value << YAML::BeginMap;
  emit_num(e, "damping", c.pd.damping);
  emit_num(e, "courant", c.pd.courant);
  emit_num(e, "max_speed", c.pd.max_speed);
  emit_num(e, "kinetic_energy_growth", c.pd.kinetic_energy_growth);
  if (c.pd.max_kinetic_energy) emit_num(e, "max_kinetic_energy", *c.pd.max_kinetic_energy);
  emit_num(e, "collision_radius", c.pd.collision_radius);
  emit_num(e, "contact_damping", c.pd.contact_damping);
  emit_num(e, "stability", c.pd.stability);
  e << YAML::Key << "max_substeps" << YAML::Value << c.pd.max_substeps;
  emit_num(e, "stabilisation_scale", c.pd.stabilisation_scale);
  e << YAML::Key << "influence" << YAML::Value << to_string(c.pd.influence);
  e << YAML::EndMap;

}

void emit_bodies(YAML::Emitter& e, const RunConfig& c) {
  e << YAML::Key << "bodies" << YAML::Value << YAML::BeginSeq;
  for (const auto& b : c.bodies) {
    e << YAML::BeginMap;
    e << YAML::Key << "name" << YAML::Value << b.name;
    e << YAML::Key << "kind" << YAML::Value << to_string(b.kind);
    e << YAML::Key << "shape" << YAML::Value;
    emit_shape(e, b.shape);
    if (b.kind == BodyKind::Prescribed) {
      e << YAML::Key << "motion" << YAML::Value << YAML::BeginMap;
      emit_vec(e, "velocity", b.motion.velocity);
      emit_vec(e, "amplitude", b.motion.amplitude);
      emit_num(e, "frequency", b.motion.frequency);
      emit_num(e, "phase", b.motion.phase);
      e << YAML::EndMap;
    }
    if (b.kind == BodyKind::Deformable) {
      e << YAML::Key << "material" << YAML::Value;
      emit_material(e, b.material);
      if (b.clamp) {
        e << YAML::Key << "clamp" << YAML::Value;
        emit_shape(e, *b.clamp);
      }
      if (!b.regions.empty()) {
        e << YAML::Key << "regions" << YAML::Value << YAML::BeginSeq;
        for (const auto& rg : b.regions) {
          e << YAML::BeginMap << YAML::Key << "name" << YAML::Value << rg.name << YAML::Key << "shape" << YAML::Value;
          emit_shape(e, rg.shape);
          e << YAML::Key << "material" << YAML::Value;
          emit_material(e, rg.material);
          e << YAML::EndMap;
        }
        e << YAML::EndSeq;
      }
    }
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;

}

void emit_walls(YAML::Emitter& e, const RunConfig& c) {
  if (!c.walls.empty()) {
    e << YAML::Key << "walls" << YAML::Value << YAML::BeginSeq;
    for (const auto& w : c.walls) {
      e << YAML::BeginMap << YAML::Key << "name" << YAML::Value << w.name;
      if (w.fluid_region) {
        e << YAML::Key << "fluid_region" << YAML::Value;
        emit_shape(e, *w.fluid_region);
      } else {
        e << YAML::Key << "patches" << YAML::Value << YAML::Flow << w.patches;
      }
      if (w.region) {
        e << YAML::Key << "region" << YAML::Value;
        emit_shape(e, *w.region);
      }
      emit_num(e, "thickness", w.thickness);
      e << YAML::EndMap;
    }
    e << YAML::EndSeq;
  }

  // Derived values (not read back: recomputed from the keys above).
  e << YAML::Key << "derived" << YAML::Value << YAML::BeginMap;
  emit_num(e, "horizon", c.particles.horizon());
  e << YAML::Key << "active_margin_from" << YAML::Value
    << (c.coupling.active_margin_derived ? "2 * particles.spacing" : "coupling.active_margin");
  e << YAML::Key << "bodies" << YAML::Value << YAML::BeginSeq;
  for (const auto& b : c.bodies) {
    const Aabb box = bounding_box(b.shape);
    e << YAML::BeginMap << YAML::Key << "name" << YAML::Value << b.name;
    emit_vec(e, "bounding_box_min", box.min);
    emit_vec(e, "bounding_box_max", box.max);
    e << YAML::EndMap;
  }
  e << YAML::EndSeq << YAML::EndMap;

}

std::string resolved_yaml(const RunConfig& c) {
  YAML::Emitter e;
  e << YAML::Comment("Resolved run config (defaults filled in) of " + c.source_file);
  e << YAML::BeginMap;
  e << YAML::Key << "version" << YAML::Value << c.version;
  emit_run(e, c);
  emit_sections(e, c);
  emit_bodies(e, c);
  emit_walls(e, c);
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

}  // namespace tfsi::config
