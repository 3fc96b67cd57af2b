#include "inspect.hpp"

#include "adhesion_calibration.hpp"
#include "scene_check.hpp"

#include "estimate.hpp"
#include "tfsi/config/run_config.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace tfsi::engine {

namespace fs = std::filesystem;

namespace {

// The config as tfsi run will see it: copied under its own file name into the run folder, so that the run
// name (the file's stem, unless run.name is set) stays and a relative output_dir lands in the run folder.
config::RunConfig load(const InspectArgs& a) {
  config::RunConfig cfg = config::load_run_config(a.config);
  if (a.run_dir.empty()) return cfg;
  std::ifstream in(a.config, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  // Relative surface files stay relative to the config's own folder: tfsi run writes them absolute in its copy.
  return config::parse_run_config(text.str(), (fs::path(a.run_dir) / fs::path(a.config).filename()).string(),
                                  fs::absolute(a.config).parent_path().string());
}

// MemAvailable of /proc/meminfo in bytes; 0 when unknown.
double available_memory() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  double kb = 0;
  std::string unit;
  while (in >> key >> kb >> unit)
    if (key == "MemAvailable:") return kb * 1024.0;
  return 0.0;
}

std::string count(double n, bool exact) {
  char buf[64];
  if (n < 1e7)
    std::snprintf(buf, sizeof buf, "%s%.0f", exact ? "" : "~", n);
  else
    std::snprintf(buf, sizeof buf, "~%.3g", n);
  return buf;
}

std::string gb(double bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, bytes < 1e8 ? "%.3f GB" : bytes < 1e13 ? "%.2f GB" : "%.3g GB", bytes / 1e9);
  return buf;
}

// Three significant digits, rounded up (a spacing that fits stays one that fits).
std::string spacing_text(double d) {
  const double unit = std::pow(10.0, std::floor(std::log10(d)) - 2);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", std::ceil(d / unit - 1e-9) * unit);
  return buf;
}

struct Limit {
  double bytes = 0;  // 0: none known
  std::string source;
};

Limit memory_limit(const config::RunConfig& cfg) {
  if (cfg.run.max_memory_gb) return {*cfg.run.max_memory_gb * 1e9, "run.max_memory_gb"};
  return {available_memory(), "the memory available on this machine"};
}

void print_warnings(const config::RunConfig& cfg, const SceneEstimate& s) {
  for (const std::string& w : s.patch_walls)
    std::printf("  note: wall '%s' is made of mesh patches: its anchors and adhesive bonds are built from the faces the "
                "fluid sends at start-up and are not in this estimate\n", w.c_str());
  for (const BodyEstimate& b : s.bodies)
    if (!b.exact && b.particles == 0)
      std::printf("  warning: body '%s': no particle found in a sample of the lattice of its bounding box at d_p = %g m; "
                  "it may hold none (the run would then stop with status 2)\n",
                  b.name.c_str(), cfg.particles.spacing);
}

// The config of the command line, or its error on stderr.
bool load_or_report(const InspectArgs& a, config::RunConfig& cfg) {
  try {
    cfg = load(a);
    return true;
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return false;
  }
}

EstimateOptions estimate_options(const InspectArgs& a) {
  EstimateOptions opt;
  opt.engine_ranks = a.engine_ranks;
  opt.domain = a.domain;
  opt.cell_size = a.cell_size;
  return opt;
}

}  // namespace

bool parse_inspect_args(const std::vector<std::string>& args, InspectArgs& out) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if ((a == "-m" || a == "--run-dir" || a == "--domain" || a == "--cell-size") && i + 1 >= args.size()) {
      std::fprintf(stderr, "tfsi-engine: %s needs a value\n", a.c_str());
      return false;
    }
    if (a == "-m") {
      char* end = nullptr;
      const long m = std::strtol(args[++i].c_str(), &end, 10);
      if (*end != '\0' || m < 1 || m > 1000000) {
        std::fprintf(stderr, "tfsi-engine: -m must be an integer in [1, 1000000] (got '%s')\n", args[i].c_str());
        return false;
      }
      out.engine_ranks = static_cast<int>(m);
    } else if (a == "--run-dir") {
      out.run_dir = args[++i];
    } else if (a == "--domain") {
      config::Aabb b;
      const int n = std::sscanf(args[++i].c_str(), "%lf,%lf,%lf,%lf,%lf,%lf", &b.min[0], &b.min[1], &b.min[2],
                                &b.max[0], &b.max[1], &b.max[2]);
      if (n != 6 || b.empty()) {
        std::fprintf(stderr, "tfsi-engine: --domain needs X0,Y0,Z0,X1,Y1,Z1 with X0 <= X1 ... (got '%s')\n",
                     args[i].c_str());
        return false;
      }
      out.domain = b;
    } else if (a == "--cell-size") {
      char* end = nullptr;
      out.cell_size = std::strtod(args[++i].c_str(), &end);
      if (*end != '\0' || !(out.cell_size > 0)) {
        std::fprintf(stderr, "tfsi-engine: --cell-size needs a positive length (got '%s')\n", args[i].c_str());
        return false;
      }
    } else if (out.config.empty() && !a.empty() && a[0] != '-') {
      out.config = a;
    } else {
      std::fprintf(stderr, "tfsi-engine: unexpected argument '%s'\n", a.c_str());
      return false;
    }
  }
  if (out.config.empty()) std::fprintf(stderr, "tfsi-engine: no CONFIG.yaml given\n");
  return !out.config.empty();
}

int check_command(const InspectArgs& a) {
  config::RunConfig cfg;
  if (!load_or_report(a, cfg)) return 2;
  const EstimateOptions opt = estimate_options(a);
  const SceneEstimate s = estimate_scene(cfg, opt);
  const MemoryEstimate mem = estimate_memory(s, a.engine_ranks);
  const Limit limit = memory_limit(cfg);
  std::printf("%s: valid (run '%s', %zu bod%s, d_p = %g m, output in %s)\n", a.config.c_str(), cfg.run.name.c_str(),
              cfg.bodies.size(), cfg.bodies.size() == 1 ? "y" : "ies", cfg.particles.spacing, cfg.run.output_dir.c_str());
  std::printf("  estimate: %s particles, %s bonds, %s anchors, %s pMesh voxels; engine memory %s on %d rank(s)%s\n",
              count(s.particles, s.exact).c_str(), count(s.bonds, s.exact).c_str(), count(s.anchors, s.exact).c_str(),
              count(s.voxels, s.exact).c_str(), gb(mem.total).c_str(), a.engine_ranks,
              limit.bytes > 0 ? (" (limit " + gb(limit.bytes) + ": " + limit.source + ")").c_str() : "");
  print_warnings(cfg, s);
  if (limit.bytes > 0 && mem.total > limit.bytes) {
    const double fit = spacing_that_fits(cfg, limit.bytes, opt);
    std::fprintf(stderr,
                 "%s: particles.spacing: the engine would need about %s (%s particles, %s bonds, %s pMesh voxels on %d "
                 "rank(s)), more than the limit of %s (%s); %s\n",
                 a.config.c_str(), gb(mem.total).c_str(), count(s.particles, s.exact).c_str(),
                 count(s.bonds, s.exact).c_str(), count(s.voxels, s.exact).c_str(), a.engine_ranks,
                 gb(limit.bytes).c_str(), limit.source.c_str(),
                 fit > 0 ? ("a spacing of " + spacing_text(fit) + " m or more would fit (or raise run.max_memory_gb)").c_str()
                         : "no spacing fits: the fixed part alone exceeds it");
    return 2;
  }
  print_adhesion_in_force(cfg, stdout);  // k_a and the interface strength in force
  // Within the limit: build the scene once to report each body (tfsi check's body report, scene_check.hpp).
  std::fputs(format_scene_check(check_scene(cfg)).c_str(), stdout);
  return 0;
}

int info_command(const InspectArgs& a) {
  config::RunConfig cfg;
  if (!load_or_report(a, cfg)) return 2;
  const EstimateOptions opt = estimate_options(a);
  const SceneEstimate s = estimate_scene(cfg, opt);
  const MemoryEstimate mem = estimate_memory(s, a.engine_ranks);
  std::printf("run '%s' (%s)\n  d_p = %g m, horizon %g m (%g d_p), fluid rho = %g kg/m^3\n", cfg.run.name.c_str(),
              a.config.c_str(), cfg.particles.spacing, cfg.particles.horizon(), cfg.particles.horizon_ratio,
              cfg.fluid.rho);
  std::printf("  %-16s %-11s %12s  %s\n", "body", "kind", "particles", "work per step");
  for (std::size_t b = 0; b < cfg.bodies.size(); ++b)
    std::printf("  %-16s %-11s %12s  %s\n", cfg.bodies[b].name.c_str(),
                config::to_string(cfg.bodies[b].kind).c_str(), count(s.bodies[b].particles, s.bodies[b].exact).c_str(),
                cfg.bodies[b].kind == config::BodyKind::Static       ? "transfer only (no PD, no motion)"
                : cfg.bodies[b].kind == config::BodyKind::Prescribed ? "transfer + prescribed motion (no PD)"
                                                                     : "transfer + NOSB-PD (sub-cycled)");
  std::printf("  estimated before building anything (~: from a sample of the lattice):\n");
  std::printf("    particles        %s (%s static/prescribed, %s deformable)\n", count(s.particles, s.exact).c_str(),
              count(s.rigid_particles, s.exact).c_str(), count(s.deformable_particles, s.exact).c_str());
  std::printf("    bonds            %s (complete family: %.0f)\n", count(s.bonds, s.exact).c_str(), s.family_size);
  std::printf("    wall anchors     %s, adhesive bonds %s\n", count(s.anchors, s.exact).c_str(),
              count(s.adhesive_bonds, s.exact).c_str());
  std::printf("    pMesh voxels     %s over about %s exchanged cells (cells of d_p unless the mesh is known, within %g m of a body: "
              "coupling.active_margin; %s)\n",
              count(s.voxels, s.exact).c_str(), count(s.cells, false).c_str(), cfg.coupling.active_margin,
              a.domain ? "inside the mesh's bounding box" : "no case given: the fluid is taken to fill them");
  if (a.cell_size > 0) std::printf("                     (mean cell size of the mesh: %g m)\n", a.cell_size);
  std::printf("    engine memory    %s per rank (rank 0), %s on %d rank(s); %s of it on every rank\n",
              gb(mem.per_rank).c_str(), gb(mem.total).c_str(), a.engine_ranks, gb(mem.replicated).c_str());
  const Limit limit = memory_limit(cfg);
  if (limit.bytes > 0)
    std::printf("    limit            %s (%s)%s\n", gb(limit.bytes).c_str(), limit.source.c_str(),
                mem.total > limit.bytes ? ": tfsi run would refuse this config" : "");
  print_warnings(cfg, s);
  return 0;
}

int paths_command(const InspectArgs& a) {
  try {
    const config::RunConfig cfg = load(a);
    std::printf("name=%s\noutput_dir=%s\n", cfg.run.name.c_str(), cfg.run.output_dir.c_str());
    return 0;
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
}

}  // namespace tfsi::engine
