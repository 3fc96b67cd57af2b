#include "adhesion_calibration.hpp"

#include "pd_material.hpp"
#include "tfsi/pd/pull_off.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace tfsi::engine {

namespace fs = std::filesystem;

namespace {

double anchor_depth(const config::RunConfig& cfg) {
  double t = cfg.particles.horizon();
  for (const auto& w : cfg.walls) t = std::min(t, w.thickness);
  return t / cfg.particles.spacing;
}

std::string file_stem(std::string s) {
  for (char& c : s)
    if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-')) c = '_';
  return s;
}

struct Named {
  std::string where, stem;
  const config::MaterialSpec* m;
};

std::vector<Named> adhesive_materials(const config::RunConfig& cfg) {
  std::vector<Named> out;
  auto adhesive = [](const config::MaterialSpec& m) { return m.adhesion > 0.0 || m.adhesion_strength.has_value(); };
  for (const auto& b : cfg.bodies) {
    if (b.kind != config::BodyKind::Deformable) continue;
    if (adhesive(b.material)) out.push_back({"body '" + b.name + "'", file_stem(b.name), &b.material});
    for (const auto& r : b.regions)
      if (adhesive(r.material))
        out.push_back({"body '" + b.name + "', region '" + r.name + "'", file_stem(b.name + "_" + r.name), &r.material});
  }
  return out;
}

}  // namespace

std::vector<AdhesionInForce> adhesion_in_force(const config::RunConfig& cfg) {
  const pd::Options opt = pd_options(cfg);
  const double depth = anchor_depth(cfg);
  std::vector<AdhesionInForce> out;
  for (const Named& n : adhesive_materials(cfg)) {
    const config::MaterialSpec& m = *n.m;
    AdhesionInForce a;
    a.where = n.where;
    a.material = n.m;
    a.anchor_depth = depth;
    a.per_ka_normal = pd::flat_wall_curve(opt.horizon_factor, opt.influence, m.adhesion_onset, m.adhesion_break, depth,
                                          {0.0, 0.0, 1.0}).peak;
    a.per_ka_shear = pd::flat_wall_curve(opt.horizon_factor, opt.influence, m.adhesion_onset, m.adhesion_break, depth,
                                         {1.0, 0.0, 0.0}).peak;
    a.from_strength = m.adhesion_strength.has_value();
    // The model converts a strength with the wall of the horizon's depth (pd::Model::resolve_ka).
    a.ka = a.from_strength ? *m.adhesion_strength / pd::flat_wall_normal_strength(opt.horizon_factor, opt.influence,
                                                                                  m.adhesion_onset, m.adhesion_break)
                           : m.adhesion;
    a.normal = a.per_ka_normal * a.ka;
    a.shear = a.per_ka_shear * a.ka;
    out.push_back(a);
  }
  return out;
}

void print_adhesion_in_force(const config::RunConfig& cfg, std::FILE* out) {
  const std::vector<AdhesionInForce> all = adhesion_in_force(cfg);
  if (all.empty()) return;
  const double dp = cfg.particles.spacing;
  if (cfg.walls.empty())
    std::fprintf(out, "  adhesion: no walls, so no anchors to adhere to (the values below apply once walls are given)\n");
  for (const AdhesionInForce& a : all) {
    std::fprintf(out,
                 "  adhesion of %s: k_a = %.6g Pa%s; interface strength %.4g Pa normal, %.4g Pa shear "
                 "(%.4g / %.4g N per d_p^2 of contact)\n",
                 a.where.c_str(), a.ka, a.from_strength ? " (from adhesion_strength)" : "", a.normal, a.shear,
                 a.normal * dp * dp, a.shear * dp * dp);
    std::fprintf(out,
                 "    flat wall, uniform pull: sigma_n = %.4f k_a, tau = %.4f k_a (k_a = %.2f sigma_n; horizon %g d_p, "
                 "influence %s, anchors to %g d_p)\n",
                 a.per_ka_normal, a.per_ka_shear, 1.0 / a.per_ka_normal, cfg.particles.horizon_ratio,
                 config::to_string(cfg.pd.influence).c_str(), a.anchor_depth);
  }
  if (anchor_depth(cfg) < cfg.particles.horizon_ratio - 1e-9)
    std::fprintf(out, "  note: a wall thinner than the horizon holds less than the flat-wall value a strength is "
                      "converted with\n");
}

namespace {

const char* const kCalibrateUsage =
    "usage: tfsi-engine calibrate adhesion CONFIG.yaml [--out DIR] [--patch N] [--height N] [--plot SCRIPT]\n"
    "  the virtual pull-off test of every adhesive material of CONFIG (PD only): a patch of N x N particles\n"
    "  (default 4 horizons) and --height layers (default 2 horizons) pulled off a flat wall of anchors normal to\n"
    "  it, then a fresh patch sheared; strengths per unit k_a, force-displacement curves in DIR (default\n"
    "  ./tfsi-calibrate-<run name>) as adhesion_<material>.csv; --plot: /usr/bin/python3 SCRIPT DIR afterwards\n";

struct CalibrateArgs {
  std::string config, out, plot;
  int patch = 0, height = 0;
};

// false (after printing the usage) when the arguments are not `adhesion CONFIG [options]`.
bool parse_calibrate_args(const std::vector<std::string>& args, CalibrateArgs& a) {
  if (args.size() < 2 || args[0] != "adhesion" || args[1].rfind("--", 0) == 0) {
    std::fputs(kCalibrateUsage, stderr);
    return false;
  }
  a.config = args[1];
  for (std::size_t i = 2; i < args.size(); i += 2) {
    const std::string& k = args[i];
    if (i + 1 >= args.size()) {
      std::fprintf(stderr, "tfsi calibrate: %s needs a value\n%s", k.c_str(), kCalibrateUsage);
      return false;
    }
    const std::string& v = args[i + 1];
    if (k == "--out") a.out = v;
    else if (k == "--plot") a.plot = v;
    else if (k == "--patch") a.patch = std::atoi(v.c_str());
    else if (k == "--height") a.height = std::atoi(v.c_str());
    else {
      std::fprintf(stderr, "tfsi calibrate: unknown option %s\n%s", k.c_str(), kCalibrateUsage);
      return false;
    }
  }
  return true;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// One material, one direction: the flat-wall lattice curve and the deformable patch, as table rows and CSV lines.
void test_direction(const AdhesionInForce& a, const pd::Options& opt, const CalibrateArgs& ca, int dir, std::ofstream& f) {
  const pd::Vec3 d = dir == 0 ? pd::Vec3{0.0, 0.0, 1.0} : pd::Vec3{1.0, 0.0, 0.0};
  const char* name = dir == 0 ? "normal" : "shear";
  const double dp = opt.dp;
  auto t0 = std::chrono::steady_clock::now();
  const pd::WallCurve c = pd::flat_wall_curve(opt.horizon_factor, opt.influence, a.material->adhesion_onset,
                                              a.material->adhesion_break, a.anchor_depth, d);
  const double tl = seconds_since(t0);
  const std::size_t stride = std::max<std::size_t>(1, c.u.size() / 1500);
  for (std::size_t k = 0; k < c.u.size(); k += stride)
    f << "lattice_" << name << "," << c.u[k] * dp << "," << c.stress[k] * a.ka << "," << c.u[k] << "," << c.stress[k]
      << "\n";
  std::printf("| %s | %s, flat wall (uniform, rigid) | %.6g | %.5g | %.5f | %.4f | %.5g | %.5f | %.2f |\n",
              a.where.c_str(), name, a.ka, c.peak * a.ka, c.peak, c.u_peak, c.work * a.ka * dp, c.work, tl);
  pd::PullOffSpec sp;
  sp.options = opt;
  sp.material = pd_material(*a.material);
  sp.patch = ca.patch;
  sp.height = ca.height;
  sp.anchor_depth = a.anchor_depth;
  sp.direction = d;
  sp.tail = 0.005;  // the curve's tail below 0.5 % of the peak is left out
  t0 = std::chrono::steady_clock::now();
  const pd::PullOffResult r = pd::pull_off_test(sp);
  const double tp = seconds_since(t0);
  for (std::size_t k = 0; k < r.u.size(); ++k)
    f << "patch_" << name << "," << r.u[k] << "," << r.stress[k] << "," << r.u[k] / dp << "," << r.stress[k] / r.ka
      << "\n";
  std::printf("| %s | %s, deformable patch %zu particles%s | %.6g | %.5g | %.5f | %.4f | %.5g | %.5f | %.2f |\n",
              a.where.c_str(), name, r.particles, r.separated ? "" : ", tail < 0.5 % cut", r.ka, r.peak,
              r.peak / r.ka, r.u_peak / dp, r.work, r.work / (r.ka * dp), tp);
}

}  // namespace

int calibrate_adhesion(const std::vector<std::string>& args) {
  CalibrateArgs ca;
  if (!parse_calibrate_args(args, ca)) return 2;
  config::RunConfig cfg;
  try {
    cfg = config::load_run_config(ca.config);
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  const std::vector<AdhesionInForce> all = adhesion_in_force(cfg);
  if (all.empty()) {
    std::fprintf(stderr, "tfsi calibrate: %s has no adhesive material (adhesion or adhesion_strength)\n",
                 ca.config.c_str());
    return 2;
  }
  if (ca.out.empty()) ca.out = "tfsi-calibrate-" + cfg.run.name;
  fs::create_directories(ca.out);
  const pd::Options opt = pd_options(cfg);
  std::printf("virtual pull-off test of %s: d_p = %g m, horizon %g d_p, influence %s, anchors to %g d_p\n",
              ca.config.c_str(), opt.dp, opt.horizon_factor, config::to_string(cfg.pd.influence).c_str(),
              all[0].anchor_depth);
  std::printf("| material | test | k_a (Pa) | peak (Pa) | peak / k_a | u at peak / d_p | work (J/m^2) | "
              "work / (k_a d_p) | wall time (s) |\n|---|---|---|---|---|---|---|---|---|\n");
  const std::vector<Named> named = adhesive_materials(cfg);
  for (std::size_t q = 0; q < all.size(); ++q) {
    const std::string csv = (fs::path(ca.out) / ("adhesion_" + named[q].stem + ".csv")).string();
    std::ofstream f(csv);
    f << "# virtual pull-off test of " << all[q].where << " (" << ca.config << "); k_a = " << all[q].ka
      << " Pa, d_p = " << opt.dp << " m\ntest,u_m,stress_Pa,u_over_dp,stress_over_ka\n";
    for (int dir = 0; dir < 2; ++dir) test_direction(all[q], opt, ca, dir, f);
    std::printf("curves: %s\n", csv.c_str());
  }
  std::printf("work: for the flat wall the work of separation (the energy that breaks every adhesive bond of a unit "
              "area, the same along any path); for the patch the grip's work (that, plus the patch's elastic energy "
              "and the damping)\n");
  std::printf("k_a from a measured pull-off stress sigma on this lattice: k_a = %.2f sigma (the paper's k_a values "
              "hold about k_a / 187 in its own model: docs/pd.md, 'Interface strength')\n",
              1.0 / all[0].per_ka_normal);
  std::fflush(stdout);
  if (ca.plot.empty()) return 0;
  const std::string cmd = "/usr/bin/python3 '" + ca.plot + "' '" + ca.out + "'";
  if (std::system(cmd.c_str()) == 0) return 0;
  std::fprintf(stderr, "tfsi calibrate: the plot script failed (%s)\n", cmd.c_str());
  return 1;
}

}  // namespace tfsi::engine
