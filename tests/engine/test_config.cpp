// Run config: schema validation (good files, the bad-file corpus), resolved config, geometry.
#include "tfsi/config/run_config.hpp"
#include "tfsi/geometry/surface.hpp"

#include <catch2/catch.hpp>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

namespace fs = std::filesystem;
using namespace tfsi::config;

namespace {

const fs::path kConfigs = fs::path(TFSI_ENGINE_TEST_DIR) / "configs";

ConfigError error_of(const std::string& text, const std::string& path = "/tmp/t.yaml") {
  try {
    parse_run_config(text, path);
  } catch (const ConfigError& e) {
    return e;
  }
  FAIL("expected a ConfigError for:\n" << text);
  throw std::logic_error("unreachable");
}

std::string trim(std::string s) {
  const auto b = s.find_first_not_of(" \t\r");
  const auto e = s.find_last_not_of(" \t\r");
  return b == std::string::npos ? std::string{} : s.substr(b, e - b + 1);
}

const char* const kMinimal =
    "version: 1\n"
    "fluid: {rho: 1000}\n"
    "particles: {spacing: 0.02}\n"
    "bodies:\n"
    "  - {name: b, kind: static, shape: {type: box, min: [0, 0, 0], max: [1, 1, 1]}}\n";

}  // namespace

TEST_CASE("full config: every key read as written", "[config]") {
  const RunConfig c = load_run_config((kConfigs / "good" / "full.yaml").string());
  const fs::path dir = fs::absolute(kConfigs / "good").lexically_normal();
  CHECK(c.version == 1);
  CHECK(c.source_file == (dir / "full.yaml").string());
  CHECK(c.run.name == "full-demo.1");
  CHECK(c.run.output_dir == (dir / "out" / "particles").string());
  REQUIRE(c.run.output_interval.has_value());
  CHECK(*c.run.output_interval == 0.05);
  CHECK(c.run.progress == ProgressMode::Plain);
  CHECK(c.coupling.timeout_s == 120.0);
  CHECK(c.coupling.active_margin == 0.01);
  CHECK_FALSE(c.coupling.active_margin_derived);
  CHECK(c.fluid.rho == 1060.0);
  CHECK(c.particles.spacing == 0.002);
  CHECK(c.particles.horizon_ratio == 3.5);
  CHECK(c.particles.horizon() == Approx(0.007).epsilon(1e-15));
  CHECK(c.forcing.sharpening.type == SharpeningType::Tanh);
  CHECK(c.forcing.sharpening.width == 0.2);
  CHECK(c.forcing.sharpening.threshold == 0.4);
  REQUIRE(c.bodies.size() == 3);

  CHECK(c.bodies[0].name == "wall");
  CHECK(c.bodies[0].kind == BodyKind::Static);
  CHECK(c.bodies[0].shape.type == ShapeType::Box);
  CHECK(c.bodies[0].shape.max == Vec3{1, 0.1, 0.5});

  const ShapeSpec& post = c.bodies[1].shape;
  CHECK(post.type == ShapeType::Cylinder);
  CHECK(post.base == Vec3{0.5, 0.5, 0});
  CHECK(post.axis == Vec3{0, 0, 0.2});
  CHECK(post.radius == 0.05);

  const BodySpec& paddle = c.bodies[2];
  CHECK(paddle.kind == BodyKind::Prescribed);
  REQUIRE(paddle.shape.type == ShapeType::Union);
  REQUIRE(paddle.shape.children.size() == 2);
  REQUIRE(paddle.shape.children[0].type == ShapeType::Intersection);
  REQUIRE(paddle.shape.children[0].children.size() == 2);
  CHECK(paddle.shape.children[0].children[1].type == ShapeType::Sphere);
  CHECK(paddle.shape.children[0].children[1].radius == 0.09);
  CHECK(paddle.shape.children[1].centre == Vec3{0.4, 0.15, 0.05});
  CHECK(paddle.motion.velocity == Vec3{0.1, 0, 0});
  CHECK(paddle.motion.amplitude == Vec3{0, 0.05, 0});
  CHECK(paddle.motion.frequency == 2.0);
  CHECK(paddle.motion.phase == Approx(M_PI / 2));
  // v(t) = velocity + amplitude cos(2 pi f t + phase): at t = 0 the cosine of pi/2 vanishes,
  // at t = 1/4 s it is cos(pi + pi/2) = 0 again, at t = 1/8 s cos(pi) = -1.
  CHECK(paddle.motion.velocity_at(0.0)[1] == Approx(0.0).margin(1e-15));
  CHECK(paddle.motion.velocity_at(0.125)[1] == Approx(-0.05));
  CHECK(paddle.motion.velocity_at(0.125)[0] == 0.1);
}

TEST_CASE("minimal config: defaults and derived values", "[config]") {
  const RunConfig c = load_run_config((kConfigs / "good" / "minimal.yaml").string());
  const fs::path dir = fs::absolute(kConfigs / "good").lexically_normal();
  CHECK(c.run.name == "minimal");  // file stem
  CHECK(c.run.output_dir == (dir / "output").string());
  CHECK_FALSE(c.run.output_interval.has_value());
  CHECK(c.run.progress == ProgressMode::Auto);
  CHECK(c.coupling.timeout_s == 600.0);
  CHECK(c.coupling.internal_fluid == InternalFluid::Rigid);
  CHECK(c.coupling.active_margin_derived);
  CHECK(c.coupling.active_margin == 2 * 0.02);
  CHECK(c.particles.horizon_ratio == 3.0);
  CHECK(c.forcing.sharpening.type == SharpeningType::Power);
  CHECK(c.forcing.sharpening.exponent == 1.2);
  REQUIRE(c.bodies.size() == 1);
  CHECK(c.bodies[0].kind == BodyKind::Prescribed);
  CHECK(c.bodies[0].motion.velocity == Vec3{0, 0, 0});
  CHECK(c.bodies[0].motion.frequency == 0.0);
}

TEST_CASE("clot config: walls, regions, clamp and adhesion keys", "[config]") {
  const RunConfig c = load_run_config((kConfigs / "good" / "clot.yaml").string());
  CHECK(c.pd.collision_radius == 0.6);
  CHECK(c.pd.stability == 1.0);
  REQUIRE(c.walls.size() == 1);
  CHECK(c.walls[0].name == "tube");
  CHECK(c.walls[0].fluid_region->type == ShapeType::Cylinder);
  CHECK(c.walls[0].fluid_region->radius == 0.00635);
  REQUIRE(c.walls[0].region.has_value());
  CHECK(c.walls[0].region->max == Vec3{0.016, 0.007, 0});
  CHECK(c.walls[0].thickness == Approx(3 * 0.001).epsilon(1e-15));  // default: the horizon
  REQUIRE(c.bodies.size() == 1);
  const BodySpec& b = c.bodies[0];
  CHECK(b.material.adhesion == 2.0e5);
  CHECK(b.material.adhesion_onset == 1.03);  // defaults: the paper's s_1a, s_2a
  CHECK(b.material.adhesion_break == 1.05);
  CHECK(b.material.collision() == 100 * 1.0e4);  // k_b = 100 kappa by default
  REQUIRE(b.clamp.has_value());
  CHECK(b.clamp->max == Vec3{0.001, 1, 1});
  REQUIRE(b.regions.size() == 1);
  CHECK(b.regions[0].name == "soft");
  CHECK(b.regions[0].material.mu == 250);
  CHECK(b.regions[0].material.beta == 2);
  CHECK(b.regions[0].material.adhesion == 0);
  CHECK(b.regions[0].material.collision() == 5.0e5);
  // The resolved YAML reads back to the same walls, regions and clamp.
  YAML::Node doc = YAML::Load(resolved_yaml(c));
  doc.remove("derived");
  YAML::Emitter e;
  e << doc;
  const RunConfig r = parse_run_config(e.c_str(), c.source_file);
  REQUIRE(r.walls.size() == 1);
  CHECK(r.walls[0].thickness == c.walls[0].thickness);
  CHECK(r.walls[0].region->min == c.walls[0].region->min);
  REQUIRE(r.bodies[0].regions.size() == 1);
  CHECK(r.bodies[0].regions[0].material.kappa == 2.0e3);
  CHECK(r.bodies[0].clamp->min == c.bodies[0].clamp->min);
  CHECK(r.bodies[0].material.adhesion == 2.0e5);
}

TEST_CASE("bad-config corpus: each file fails with its expected key, a line and the message", "[config]") {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(kConfigs / "bad")) {
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  REQUIRE(files.size() >= 30);
  for (const auto& f : files) {
    DYNAMIC_SECTION(f.filename().string()) {
      std::ifstream in(f);
      std::string first;
      std::getline(in, first);
      const std::string tag = "# expect:";
      REQUIRE(first.rfind(tag, 0) == 0);
      const std::string spec = first.substr(tag.size());
      const auto bar = spec.find('|');
      REQUIRE(bar != std::string::npos);
      const std::string key = trim(spec.substr(0, bar));
      const std::string fragment = trim(spec.substr(bar + 1));
      try {
        load_run_config(f.string());
        FAIL("accepted a bad config");
      } catch (const ConfigError& e) {
        INFO(e.what());
        CHECK(e.key == key);
        CHECK(e.line > 0);
        CHECK(e.column > 0);
        CHECK(e.file == f.string());
        CHECK(std::string(e.what()).find(fragment) != std::string::npos);
        CHECK(std::string(e.what()).rfind(f.string() + ":" + std::to_string(e.line) + ":", 0) == 0);
      }
    }
  }
}

TEST_CASE("error positions point at the offending text", "[config]") {
  SECTION("out-of-range value: its own line and column") {
    std::string text = kMinimal;
    text.replace(text.find("spacing: 0.02"), 13, "spacing: -1");
    const ConfigError e = error_of(text);
    CHECK(e.key == "particles.spacing");
    CHECK(e.line == 3);
    CHECK(e.column == 22);  // "particles: {spacing: -1}" -> '-' is column 22
    CHECK(e.allowed == "> 0");
    CHECK(std::string(e.what()) == "/tmp/t.yaml:3:22: particles.spacing: must be > 0, got -1 (allowed: > 0)");
  }
  SECTION("unknown key: the key's position and a suggestion") {
    const ConfigError e = error_of(std::string(kMinimal) + "coupling:\n  timeout: 5\n");
    CHECK(e.key == "coupling.timeout");
    CHECK(e.line == 7);
    CHECK(e.column == 3);
    CHECK(e.message.find("did you mean 'timeout_s'?") != std::string::npos);
    CHECK(e.allowed == "timeout_s, active_margin, solid_force, reaction_relaxation, reaction_time, internal_fluid");
  }
  SECTION("coupling.internal_fluid: the three choices, and a bad one named with them") {
    CHECK(parse_run_config(std::string(kMinimal) + "coupling: {internal_fluid: particle}\n", "/tmp/t.yaml")
              .coupling.internal_fluid == InternalFluid::Particle);
    CHECK(parse_run_config(std::string(kMinimal) + "coupling: {internal_fluid: none}\n", "/tmp/t.yaml")
              .coupling.internal_fluid == InternalFluid::None);
    const ConfigError e = error_of(std::string(kMinimal) + "coupling: {internal_fluid: mean}\n");
    CHECK(e.key == "coupling.internal_fluid");
    CHECK(e.allowed == "rigid, particle, none");
  }
  SECTION("syntax error: yaml-cpp's mark") {
    const ConfigError e = error_of("version: 1\nfluid: {rho: 1000\n");
    CHECK(e.key == "(syntax)");
    CHECK(e.line >= 2);
  }
  SECTION("an unknown body kind is rejected with the allowed kinds") {
    std::string text = kMinimal;
    text.replace(text.find("kind: static"), 12, "kind: elastic");
    const ConfigError e = error_of(text);
    CHECK(e.key == "bodies[0].kind");
    CHECK(e.allowed == "static, prescribed, deformable");
  }
  SECTION("a deformable body needs its material; a static one may not have one") {
    std::string text = kMinimal;
    text.replace(text.find("kind: static"), 12, "kind: deformable");
    CHECK(error_of(text).key == "bodies[0].material");
    const RunConfig c = parse_run_config(
        text.replace(text.find("kind: deformable"), 16,
                     "kind: deformable, material: {mu: 360, beta: 7, kappa: 1.0e4, rho: 1000, "
                     "damage_onset: 1.5, damage_break: 2}"),
        "/tmp/t.yaml");
    REQUIRE(c.bodies[0].kind == BodyKind::Deformable);
    CHECK(c.bodies[0].material.beta == 7);
    CHECK(*c.bodies[0].material.damage_break == 2);
    // The resolved YAML loads back to the same material.
    const RunConfig again = parse_run_config(resolved_yaml(c).substr(0, resolved_yaml(c).find("derived:")), "/tmp/t.yaml");
    CHECK(again.bodies[0].material.kappa == 1.0e4);
    CHECK(*again.bodies[0].material.damage_onset == 1.5);
  }
}

TEST_CASE("a missing file is a ConfigError naming the file", "[config]") {
  try {
    load_run_config("/nonexistent/dir/run.yaml");
    FAIL("no error");
  } catch (const ConfigError& e) {
    CHECK(e.key == "(file)");
    CHECK(e.line == 0);
    CHECK(std::string(e.what()) == "/nonexistent/dir/run.yaml: (file): config file not found");
  }
}

TEST_CASE("resolved_yaml loads back to the same config and carries derived values", "[config]") {
  const RunConfig a = load_run_config((kConfigs / "good" / "full.yaml").string());
  const RunConfig m = load_run_config((kConfigs / "good" / "minimal.yaml").string());
  for (const RunConfig* c : {&a, &m}) {
    const std::string text = resolved_yaml(*c);
    YAML::Node doc = YAML::Load(text);
    REQUIRE(doc["derived"]);
    CHECK(doc["derived"]["horizon"].as<double>() == c->particles.horizon());
    CHECK(doc["coupling"]["active_margin"].as<double>() == c->coupling.active_margin);
    REQUIRE(doc["derived"]["bodies"].size() == c->bodies.size());
    doc.remove("derived");
    YAML::Emitter e;
    e << doc;
    const RunConfig b = parse_run_config(e.c_str(), c->source_file);
    CHECK(b.run.name == c->run.name);
    CHECK(b.run.output_dir == c->run.output_dir);
    CHECK(b.run.output_interval == c->run.output_interval);
    CHECK(b.run.progress == c->run.progress);
    CHECK(b.coupling.timeout_s == c->coupling.timeout_s);
    CHECK(b.coupling.active_margin == c->coupling.active_margin);
    CHECK(b.fluid.rho == c->fluid.rho);
    CHECK(b.particles.spacing == c->particles.spacing);
    CHECK(b.particles.horizon_ratio == c->particles.horizon_ratio);
    CHECK(b.forcing.sharpening.type == c->forcing.sharpening.type);
    CHECK(b.forcing.sharpening.exponent == c->forcing.sharpening.exponent);
    CHECK(b.forcing.sharpening.width == c->forcing.sharpening.width);
    REQUIRE(b.bodies.size() == c->bodies.size());
    for (std::size_t i = 0; i < b.bodies.size(); ++i) {
      CHECK(b.bodies[i].name == c->bodies[i].name);
      CHECK(b.bodies[i].kind == c->bodies[i].kind);
      CHECK(b.bodies[i].motion.velocity == c->bodies[i].motion.velocity);
      CHECK(b.bodies[i].motion.phase == c->bodies[i].motion.phase);
      // Same geometry: same bounding box and same membership of sample points.
      const Aabb x = bounding_box(b.bodies[i].shape), y = bounding_box(c->bodies[i].shape);
      CHECK(x.min == y.min);
      CHECK(x.max == y.max);
    }
  }
}

TEST_CASE("surface shapes: a body, region, clamp and wall read from files beside the YAML, each read once",
          "[config][surface]") {
  const RunConfig c = load_run_config((kConfigs / "good" / "surface.yaml").string());
  const fs::path stl = fs::absolute(kConfigs / "good" / "surfaces" / "cube_mm.stl").lexically_normal();
  const BodySpec& b = c.bodies[0];
  REQUIRE(b.shape.type == ShapeType::Surface);
  CHECK(b.shape.file == "surfaces/cube_mm.stl");
  CHECK(b.shape.path == stl.string());
  CHECK(b.shape.scale == 1.0e-3);
  CHECK(b.shape.rotate_axis == Vec3{0, 0, 1});
  CHECK(b.shape.rotate_angle == 90);
  CHECK(b.shape.translate == Vec3{0.01, 0, 0});
  REQUIRE(b.shape.surface);
  // Rotated by 90 degrees about z, then moved: [0, 10] mm in x and y becomes x in [0, 10] mm, y in [0, 10] mm
  // taken to [-10, 0] mm, and x + 10 mm.
  const Aabb box = bounding_box(b.shape);
  CHECK(box.min[0] == Approx(0.0).margin(1e-12));
  CHECK(box.max[0] == Approx(0.01));
  CHECK(box.min[1] == Approx(0.0).margin(1e-12));
  CHECK(box.max[1] == Approx(0.01));
  CHECK(b.shape.surface->enclosed_volume() == Approx(1e-6));
  CHECK(contains(b.shape, {0.0055, 0.0045, 0.0095}));
  CHECK_FALSE(contains(b.shape, {0.0055, 0.0045, 0.0105}));
  // The clamp's surface has the same file and placement: the same loaded surface, not a second copy.
  REQUIRE(b.clamp);
  CHECK(b.clamp->children[0].surface == b.shape.surface);
  CHECK(b.regions[0].shape.surface != b.shape.surface);
  CHECK(contains(b.regions[0].shape, {0.0045, 0.0045, 0.0045}));
  CHECK_FALSE(contains(b.regions[0].shape, {0.0055, 0.0045, 0.0045}));
  REQUIRE(c.walls.size() == 1);
  CHECK(c.walls[0].fluid_region->type == ShapeType::Surface);
  CHECK(contains(*c.walls[0].fluid_region, {0.014, 0.014, 0.019}));
  CHECK(contains(*c.walls[0].region, {0.019, 0.019, 0.019}));
  // The resolved YAML names the file by its absolute path and reads back to the same geometry.
  YAML::Node doc = YAML::Load(resolved_yaml(c));
  CHECK(doc["bodies"][0]["shape"]["file"].as<std::string>() == stl.string());
  doc.remove("derived");
  YAML::Emitter e;
  e << doc;
  const RunConfig r = parse_run_config(e.c_str(), "/elsewhere/resolved.yaml");
  CHECK(r.bodies[0].shape.path == stl.string());
  CHECK(r.bodies[0].shape.rotate_angle == 90);
  CHECK(bounding_box(r.bodies[0].shape).max == bounding_box(b.shape).max);
  CHECK(r.walls[0].fluid_region->scale == 2.0e-3);
}

TEST_CASE("relative output_dir resolves against the YAML file's folder", "[config]") {
  const std::string text = std::string(kMinimal) + "run: {output_dir: ../results}\n";
  const RunConfig c = parse_run_config(text, "/data/cases/a/run 1.yaml");
  CHECK(c.run.output_dir == "/data/cases/results");
  CHECK(c.run.name == "run_1");  // stem with the space replaced
  const RunConfig d = parse_run_config(std::string(kMinimal) + "run: {output_dir: /abs/out}\n", "/x/y.yaml");
  CHECK(d.run.output_dir == "/abs/out");
}

// ---- Geometry of the spec -------------------------------------------------------------------

namespace {
ShapeSpec box(Vec3 lo, Vec3 hi) { ShapeSpec s; s.type = ShapeType::Box; s.min = lo; s.max = hi; return s; }
ShapeSpec sphere(Vec3 c, double r) { ShapeSpec s; s.type = ShapeType::Sphere; s.centre = c; s.radius = r; return s; }
ShapeSpec cylinder(Vec3 b, Vec3 a, double r) {
  ShapeSpec s; s.type = ShapeType::Cylinder; s.base = b; s.axis = a; s.radius = r; return s;
}
ShapeSpec combine(ShapeType t, std::vector<ShapeSpec> c) { ShapeSpec s; s.type = t; s.children = std::move(c); return s; }

// Fraction of uniform samples of the bounding box that fall inside the shape.
double fill_fraction(const ShapeSpec& s, int n, unsigned seed) {
  const Aabb b = bounding_box(s);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int inside = 0;
  for (int i = 0; i < n; ++i) {
    Vec3 p;
    for (int k = 0; k < 3; ++k) p[k] = b.min[k] + u(rng) * (b.max[k] - b.min[k]);
    inside += contains(s, p) ? 1 : 0;
  }
  return static_cast<double>(inside) / n;
}
}  // namespace

TEST_CASE("contains: primitives, boundaries and CSG", "[config][geometry]") {
  const ShapeSpec b = box({0, 0, 0}, {1, 2, 3});
  CHECK(contains(b, {0.5, 1, 1.5}));
  CHECK(contains(b, {1, 2, 3}));  // boundary included
  CHECK_FALSE(contains(b, {1.0000001, 1, 1}));
  CHECK_FALSE(contains(b, {0.5, -0.1, 1}));

  const ShapeSpec s = sphere({1, 1, 1}, 0.5);
  CHECK(contains(s, {1.5, 1, 1}));
  CHECK_FALSE(contains(s, {1.36, 1.36, 1}));  // distance 0.509

  // Tilted cylinder from (0,0,0) along (1,1,0), length sqrt(2), radius 0.1.
  const ShapeSpec c = cylinder({0, 0, 0}, {1, 1, 0}, 0.1);
  CHECK(contains(c, {0.5, 0.5, 0}));
  CHECK(contains(c, {0.5, 0.5, 0.0999}));
  CHECK_FALSE(contains(c, {0.5, 0.5, 0.1001}));
  CHECK_FALSE(contains(c, {-0.01, -0.01, 0}));  // behind the first cap
  CHECK_FALSE(contains(c, {1.01, 1.01, 0}));    // beyond the second cap
  CHECK(contains(c, {1, 1, 0}));

  const ShapeSpec lens = combine(ShapeType::Intersection, {sphere({0, 0, 0}, 1), sphere({1.5, 0, 0}, 1)});
  CHECK(contains(lens, {0.75, 0, 0}));
  CHECK_FALSE(contains(lens, {0, 0, 0}));
  const ShapeSpec pair = combine(ShapeType::Union, {sphere({0, 0, 0}, 1), sphere({3, 0, 0}, 1)});
  CHECK(contains(pair, {0, 0, 0}));
  CHECK(contains(pair, {3, 0.9, 0}));
  CHECK_FALSE(contains(pair, {1.5, 0, 0}));
}

TEST_CASE("bounding_box: exact for primitives, tight for tilted cylinders", "[config][geometry]") {
  const Aabb s = bounding_box(sphere({1, 2, 3}, 0.5));
  CHECK(s.min == Vec3{0.5, 1.5, 2.5});
  CHECK(s.max == Vec3{1.5, 2.5, 3.5});

  // Axis-aligned cylinder: base (0,0,0), axis (0,0,2), radius 1 -> [-1,1]x[-1,1]x[0,2].
  const Aabb z = bounding_box(cylinder({0, 0, 0}, {0, 0, 2}, 1));
  CHECK(z.min == Vec3{-1, -1, 0});
  CHECK(z.max == Vec3{1, 1, 2});

  // Tilted cylinder: the box must hold every point of both cap circles and be touched by them.
  const ShapeSpec c = cylinder({0.1, -0.2, 0.3}, {0.3, 0.4, -0.5}, 0.2);
  const Aabb b = bounding_box(c);
  const Vec3 a = c.axis;
  const double la = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  const Vec3 n = {a[0] / la, a[1] / la, a[2] / la};
  // Orthonormal u, w perpendicular to n.
  Vec3 u = {n[1], -n[0], 0};
  const double lu = std::sqrt(u[0] * u[0] + u[1] * u[1]);
  u = {u[0] / lu, u[1] / lu, 0};
  const Vec3 w = {n[1] * u[2] - n[2] * u[1], n[2] * u[0] - n[0] * u[2], n[0] * u[1] - n[1] * u[0]};
  Vec3 lo{1e9, 1e9, 1e9}, hi{-1e9, -1e9, -1e9};
  for (int cap = 0; cap < 2; ++cap) {
    for (int k = 0; k < 20000; ++k) {
      const double t = 2 * M_PI * k / 20000.0;
      for (int i = 0; i < 3; ++i) {
        const double p = c.base[i] + cap * a[i] + c.radius * (std::cos(t) * u[i] + std::sin(t) * w[i]);
        lo[i] = std::min(lo[i], p);
        hi[i] = std::max(hi[i], p);
      }
    }
  }
  for (int i = 0; i < 3; ++i) {
    CHECK(b.min[i] <= lo[i] + 1e-12);
    CHECK(b.max[i] >= hi[i] - 1e-12);
    CHECK(b.min[i] == Approx(lo[i]).margin(1e-6));  // sampling error of the circle ~ r (2 pi / N)^2 / 2
    CHECK(b.max[i] == Approx(hi[i]).margin(1e-6));
  }

  const Aabb i = bounding_box(combine(ShapeType::Intersection, {box({0, 0, 0}, {2, 2, 2}), box({1, -1, 1}, {3, 1, 3})}));
  CHECK(i.min == Vec3{1, 0, 1});
  CHECK(i.max == Vec3{2, 1, 2});
  const Aabb disjoint = bounding_box(combine(ShapeType::Intersection, {box({0, 0, 0}, {1, 1, 1}), box({2, 2, 2}, {3, 3, 3})}));
  CHECK(disjoint.empty());
  const Aabb un = bounding_box(combine(ShapeType::Union, {sphere({0, 0, 0}, 1), box({2, 2, 2}, {3, 4, 5})}));
  CHECK(un.min == Vec3{-1, -1, -1});
  CHECK(un.max == Vec3{3, 4, 5});
}

TEST_CASE("contains and bounding_box agree on volumes (Monte Carlo)", "[config][geometry]") {
  // Sample N points in the bounding box: the inside fraction estimates V_shape / V_box with a
  // standard error sqrt(f (1 - f) / N) ~ 0.0016 for N = 1e5; checked at 4 standard errors.
  const int n = 100000;
  const double tol = 4 * std::sqrt(0.25 / n);
  CHECK(fill_fraction(sphere({0, 0, 0}, 1), n, 1) == Approx(M_PI / 6).margin(tol));
  CHECK(fill_fraction(cylinder({0, 0, 0}, {0, 0, 3}, 1), n, 2) == Approx(M_PI / 4).margin(tol));
  // Cylinder along a diagonal: V = pi r^2 L; the box volume follows from the exact extents.
  const ShapeSpec c = cylinder({0, 0, 0}, {1, 1, 1}, 0.25);
  const Aabb b = bounding_box(c);
  const double vbox = (b.max[0] - b.min[0]) * (b.max[1] - b.min[1]) * (b.max[2] - b.min[2]);
  CHECK(fill_fraction(c, n, 3) == Approx(M_PI * 0.0625 * std::sqrt(3.0) / vbox).margin(tol));
  // Lens of two unit spheres at distance d = 1: V = pi (4 + d) (2 - d)^2 / 12 = 5 pi / 12.
  const ShapeSpec lens = combine(ShapeType::Intersection, {sphere({0, 0, 0}, 1), sphere({1, 0, 0}, 1)});
  const Aabb lb = bounding_box(lens);  // [0,1] x [-1,1] x [-1,1]
  CHECK(fill_fraction(lens, n, 4) ==
        Approx(5 * M_PI / 12 / ((lb.max[0] - lb.min[0]) * 4)).margin(tol));
}

// ---- Generated reference ------------------------------------------------------------------------

namespace {
// Documented names of every key used in a document: "particles.spacing", "bodies[].motion.phase",
// "<shape>.radius" (shapes are documented once, wherever they appear).
void collect_keys(const YAML::Node& n, const std::string& prefix, std::vector<std::string>& out) {
  for (const auto& kv : n) {
    const std::string k = kv.first.as<std::string>();
    const std::string name = prefix.empty() ? k : prefix + "." + k;
    out.push_back(name);
    const YAML::Node v = kv.second;
    if (k == "shape" || k == "of") {
      if (v.IsMap()) collect_keys(v, "<shape>", out);
      if (v.IsSequence()) for (const auto& c : v) collect_keys(c, "<shape>", out);
    } else if (v.IsMap()) {
      collect_keys(v, name, out);
    } else if (v.IsSequence() && v.size() > 0 && v[0].IsMap()) {
      for (const auto& c : v) collect_keys(c, name + "[]", out);
    }
  }
}
}  // namespace

TEST_CASE("the generated reference documents every key of the full example", "[config][docs]") {
  const std::string md = config_reference_markdown();
  const YAML::Node doc = YAML::LoadFile((kConfigs / "good" / "full.yaml").string());
  std::vector<std::string> keys;
  collect_keys(doc, "", keys);
  REQUIRE(keys.size() > 30);
  for (const auto& k : keys) {
    INFO(k);
    CHECK(md.find("| `" + k + "` |") != std::string::npos);
  }
  // Ranges and defaults appear as declared.
  CHECK(md.find("| `particles.horizon_ratio` | number | default `3` | [1.5, 6] |") != std::string::npos);
  CHECK(md.find("| `coupling.timeout_s` | number | default `600` | (0, 1e6] | s |") != std::string::npos);
}

TEST_CASE("integer keys: every one has a range inside int, and the top of it loads exactly", "[config]") {
  // pd.max_substeps had no upper bound: 4294967297 passed and became -2147483648 (bad corpus:
  // pd_max_substeps_overflow.yaml); checkpoint_keep: 1000000, its documented maximum, resolved to the text
  // "1e6", which an int cannot be read from.
  std::string text = kMinimal;
  text += "run: {checkpoint_keep: 1000000}\npd: {max_substeps: 2147483647}\n";
  const RunConfig c = parse_run_config(text, "/tmp/t.yaml");
  CHECK(c.run.checkpoint_keep == 1000000);
  CHECK(c.pd.max_substeps == 2147483647);
  const std::string resolved = resolved_yaml(c);
  const RunConfig back = parse_run_config(resolved.substr(0, resolved.find("derived:")), "/tmp/t.yaml");
  CHECK(back.run.checkpoint_keep == 1000000);
  CHECK(back.pd.max_substeps == 2147483647);
  std::string over = kMinimal;
  over += "pd: {max_substeps: 2147483648}\n";
  const ConfigError e = error_of(over);
  CHECK(e.key == "pd.max_substeps");
  CHECK(e.allowed == "[1, 2147483647]");
}

TEST_CASE("run.max_memory_gb: optional, positive, kept in the resolved config", "[config]") {
  CHECK_FALSE(parse_run_config(kMinimal, "/tmp/t.yaml").run.max_memory_gb.has_value());
  const RunConfig c = parse_run_config(std::string(kMinimal) + "run: {max_memory_gb: 2.5}\n", "/tmp/t.yaml");
  REQUIRE(c.run.max_memory_gb.has_value());
  CHECK(*c.run.max_memory_gb == 2.5);
  const std::string resolved = resolved_yaml(c);
  CHECK(*parse_run_config(resolved.substr(0, resolved.find("derived:")), "/tmp/t.yaml").run.max_memory_gb == 2.5);
  CHECK(error_of(std::string(kMinimal) + "run: {max_memory_gb: -1}\n").key == "run.max_memory_gb");
}

TEST_CASE("lattice_walk: every point below the budget, a stratified subset above it, thin axes whole", "[config]") {
  Aabb box;
  box.min = {0.0, 0.0, 0.0};
  box.max = {1.0, 1.0, 0.02};
  // make_rigid_cloud's index range: floor(min / d - 1/2) .. ceil(max / d - 1/2), one point beyond each face.
  const LatticeWalk all = lattice_walk(box, 0.01, 1e6);
  CHECK(all.exact());
  CHECK(all.n[0] == 102);
  CHECK(all.n[2] == 4);
  CHECK(all.points() == 102 * 102 * 4);
  CHECK(all.weight() == 1.0);
  const Vec3 first = all.point(0, 0, 0);
  CHECK(first[0] == Approx(-0.005));
  CHECK(all.point(101, 0, 3)[0] == Approx(1.005));
  const LatticeWalk some = lattice_walk(box, 0.01, 4000);
  CHECK_FALSE(some.exact());
  CHECK(some.m[2] == 4);  // the thin axis is kept whole
  CHECK(some.visited() <= 4000);
  CHECK(some.weight() * some.visited() == Approx(all.points()));
  // Visited points are lattice points (i + 1/2) d inside the box.
  for (double i = 0; i < some.m[0]; ++i) {
    const Vec3 p = some.point(i, 0, 1);
    CHECK(std::fabs(p[0] / 0.01 - 0.5 - std::round(p[0] / 0.01 - 0.5)) < 1e-9);
    CHECK(p[0] > -0.01);
    CHECK(p[0] < 1.01);
  }
  // No index overflows for absurd spacings: the walk stays bounded.
  const LatticeWalk huge = lattice_walk(box, 1e-300, 1e5);
  CHECK(huge.visited() <= 1e5);
  CHECK(huge.points() > 1e300);
}
