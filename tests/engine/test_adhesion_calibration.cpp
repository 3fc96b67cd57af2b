// Interface strength in force and the calibrate subcommand (issue 16): adhesion_strength sets k_a through the
// flat-wall strength of the run's lattice, in the engine's summary and in the PD model alike; pd.influence
// reaches the PD options; `calibrate adhesion` writes the four curves.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "adhesion_calibration.hpp"
#include "pd_material.hpp"
#include "tfsi/pd/pull_off.hpp"

using namespace tfsi;
namespace fs = std::filesystem;

namespace {
std::string yaml(const std::string& material, const std::string& pd = "{}") {
  return "version: 1\nfluid: {rho: 1000}\nparticles: {spacing: 0.0005}\npd: " + pd +
         "\nwalls:\n  - name: floor\n    fluid_region: {type: box, min: [-1, -1, 0], max: [1, 1, 1]}\n"
         "bodies:\n  - name: clot\n    kind: deformable\n    shape: {type: box, min: [0, 0, 0], max: [0.003, 0.003, 0.002]}\n"
         "    material: {law: ogden, mu: 360, beta: 7, kappa: 1.0e4, rho: 1000, " + material + "}\n";
}
}  // namespace

TEST_CASE("adhesion_strength sets k_a with the flat-wall strength; check's summary and the model agree", "[engine][adhesion]") {
  const config::RunConfig cfg = config::parse_run_config(yaml("adhesion_strength: 650"), "/tmp/a.yaml");
  REQUIRE(cfg.bodies[0].material.adhesion_strength);
  const auto all = engine::adhesion_in_force(cfg);
  REQUIRE(all.size() == 1);
  CHECK(all[0].from_strength);
  CHECK(all[0].per_ka_normal == Approx(0.0525).epsilon(2e-3));
  CHECK(all[0].ka == Approx(650.0 / all[0].per_ka_normal).epsilon(1e-12));
  CHECK(all[0].normal == Approx(650.0).epsilon(1e-12));
  // the PD model, given the strength, sets the same k_a
  const pd::Options opt = engine::pd_options(cfg);
  pd::Model m(pd::lattice_points(pd::Shape::box({0, 0, 0}, {0.002, 0.002, 0.002}), opt.dp), opt,
              engine::pd_material(cfg.bodies[0].material));
  CHECK(m.material(0).ka == Approx(all[0].ka).epsilon(1e-14));
  // the resolved config keeps the strength (and loads back)
  const std::string resolved = config::resolved_yaml(cfg);
  const config::RunConfig again = config::parse_run_config(resolved.substr(0, resolved.find("derived:")), "/tmp/a.yaml");
  CHECK(again.bodies[0].material.adhesion_strength == cfg.bodies[0].material.adhesion_strength);
}

TEST_CASE("pd.influence reaches the PD options and weakens the wall", "[engine][adhesion]") {
  const config::RunConfig c = config::parse_run_config(yaml("adhesion: 6.0e4"), "/tmp/a.yaml");
  const config::RunConfig g = config::parse_run_config(yaml("adhesion: 6.0e4", "{influence: conical}"), "/tmp/a.yaml");
  CHECK(engine::pd_options(c).influence == pd::Influence::Constant);
  CHECK(engine::pd_options(g).influence == pd::Influence::Conical);
  CHECK(engine::pd_options(g).stabilisation_scale == 0.333);
  const double wc = engine::adhesion_in_force(c)[0].normal, wg = engine::adhesion_in_force(g)[0].normal;
  CHECK(wc == Approx(0.0525 * 6.0e4).epsilon(2e-3));
  CHECK(wg == Approx(0.0130 * 6.0e4).epsilon(3e-3));
}

TEST_CASE("calibrate adhesion writes the lattice and patch curves, normal and shear", "[engine][adhesion]") {
  const fs::path dir = fs::temp_directory_path() / "tfsi_test_calibrate";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "run.yaml") << yaml("adhesion: 2.0e4");
  const int rc = engine::calibrate_adhesion({"adhesion", (dir / "run.yaml").string(), "--out", (dir / "out").string(),
                                             "--patch", "6", "--height", "4"});
  REQUIRE(rc == 0);
  std::ifstream f(dir / "out" / "adhesion_clot.csv");
  REQUIRE(f.good());
  std::stringstream ss;
  ss << f.rdbuf();
  for (const char* t : {"lattice_normal,", "lattice_shear,", "patch_normal,", "patch_shear,"})
    CHECK(ss.str().find(t) != std::string::npos);
  CHECK(engine::calibrate_adhesion({"adhesion"}) == 2);
}
