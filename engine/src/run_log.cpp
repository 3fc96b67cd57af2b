#include "run_log.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

namespace tfsi::engine {

namespace fs = std::filesystem;

void CouplingCsv::open(const std::string& path, const config::RunConfig& cfg, bool restart, long restart_step) {
  std::string kept;
  if (restart) {
    std::ifstream in(path);
    std::string line;
    bool header = true;
    while (std::getline(in, line)) {
      if (!header && std::atol(line.c_str()) >= restart_step) break;
      kept += line + "\n";
      header = false;
    }
  }
  if (kept.empty()) {
    std::ostringstream h;
    h << "step,time,dt,exchanged_cells,particles,solid_slip,solid_cells,"
         "fluid_fx,fluid_fy,fluid_fz,solid_fx,solid_fy,solid_fz,power_fluid,power_solid,power_net,cd,cl,"
         "pd_substeps,max_damage,surface_damage,fluid_cells,solid_volume";
    for (const auto& b : cfg.bodies) h << "," << b.name << "_fx," << b.name << "_fy," << b.name << "_fz";
    kept = h.str() + "\n";
  }
  const std::string tmp = path + ".tmp";
  std::ofstream(tmp, std::ios::trunc) << kept;
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot write " + path + ": " + ec.message());
  csv_.open(path, std::ios::app);
}

void CouplingCsv::write(const config::RunConfig& cfg, const StepRow& r) {
  const coupling::StepHeader& h = *r.header;
  // Fluid side: the force of the fluid on the bodies is minus what the forcing applied to the fluid.
  const double rho = cfg.fluid.rho;
  double fb[3], fs[3] = {0, 0, 0};
  for (int k = 0; k < 3; ++k) fb[k] = -rho * h.fluid_force[k];
  for (std::size_t b = 0; b < cfg.bodies.size(); ++b)
    for (int k = 0; k < 3; ++k) fs[k] += r.body_forces[3 * b + k];
  const double pf = rho * h.fluid_power, ps = r.solid_power;
  double cd = NAN, cl = NAN;
  const auto& dg = cfg.diagnostics;
  if (dg.coefficients()) {
    // (43): Cd = -sum rho_f (f . u_hat) V / (1/2 rho_f U0^2 A), f the forcing on the fluid.
    const double q = 0.5 * rho * *dg.reference_velocity * *dg.reference_velocity * *dg.reference_area;
    cd = (fb[0] * dg.drag_direction[0] + fb[1] * dg.drag_direction[1] + fb[2] * dg.drag_direction[2]) / q;
    cl = (fb[0] * dg.lift_direction[0] + fb[1] * dg.lift_direction[1] + fb[2] * dg.lift_direction[2]) / q;
  }
  char line[1024];
  std::snprintf(line, sizeof line,
                "%ld,%.12g,%.12g,%ld,%zu,%.12g,%.0f,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g",
                r.step, r.time, r.dt, r.exchanged_cells, r.particles, h.solid_slip, h.solid_cells, fb[0], fb[1], fb[2],
                fs[0], fs[1], fs[2], pf, ps, pf + ps, cd, cl);
  csv_ << line;
  std::snprintf(line, sizeof line, ",%d,%.8g,%.8g,%.0f,%.12g", r.pd_substeps, r.max_damage, r.surface_damage,
                r.fluid_cells, h.solid_volume);
  csv_ << line;
  for (std::size_t b = 0; b < cfg.bodies.size(); ++b)
    for (int k = 0; k < 3; ++k) {
      std::snprintf(line, sizeof line, ",%.10g", r.body_forces[3 * b + k]);
      csv_ << line;
    }
  csv_ << "\n";
  csv_.flush();
}

Progress::Progress(const config::RunConfig& cfg, long first_step, double end_time)
    : on_(cfg.run.progress != config::ProgressMode::Off),
      first_step_(first_step),
      end_time_(end_time),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

bool Progress::due() {
  if (!on_) return false;
  const auto now = std::chrono::steady_clock::now();
  if (std::chrono::duration<double>(now - last_).count() <= 1.0) return false;
  last_ = now;
  return true;
}

void Progress::print(long step, double t, double dt, long cells, double slip, const std::string& rest) {
  const double wall = std::chrono::duration<double>(last_ - start_).count();
  const double rate = (step - first_step_) / std::max(wall, 1e-9);
  const double eta = (end_time_ - t) / std::max(dt, 1e-300) / std::max(rate, 1e-9);
  std::printf("[tfsi engine] t = %.6g s  step %ld  %.1f steps/s  ETA %.0f s  cells %ld  slip %.3g m/s%s\n", t, step,
              rate, eta, cells, slip, rest.c_str());
  std::fflush(stdout);
}

void print_cost(const CostSplit& cost, long steps, long stencils) {
  const double n = std::max<double>(1.0, static_cast<double>(steps));
  const double* s = cost.seconds;
  std::printf("[tfsi engine] cost per step (engine rank 0): fluid %.3g ms, exchange + interpolation %.3g ms, "
              "PD %.3g ms, other %.3g ms; PD / fluid = %.2f; particle stencils per step %.2f\n",
              1e3 * s[CostSplit::wait] / n, 1e3 * s[CostSplit::transfer] / n, 1e3 * s[CostSplit::pd] / n,
              1e3 * s[CostSplit::other] / n, s[CostSplit::pd] / std::max(s[CostSplit::wait], 1e-12), stencils / n);
  std::fflush(stdout);
}

void write_summary(const std::string& path, const RunSummary& s) {
  std::ofstream js(path);
  char buf[1024];
  const double* c = s.cost.seconds;
  std::snprintf(buf, sizeof buf,
                "{\n  \"run\": \"%s\",\n  \"fluid_ranks\": %d,\n  \"engine_ranks\": %d,\n"
                "  \"fluid_cells\": %.0f,\n  \"fluid_volume\": %.15g,\n  \"exchanged_cells\": %ld,\n"
                "  \"particles\": %zu,\n  \"steps\": %ld,\n  \"end_time\": %.12g,\n  \"regroups\": %d,\n"
                "  \"remeshes\": %ld,\n"
                "  \"solid_slip_final\": %.12g,\n  \"solid_cells\": %.0f,\n  \"outputs\": %zu,\n"
                "  \"surface_damage_final\": %.8g,\n  \"detach_time\": %.8g,\n  \"max_damage_final\": %.8g,\n"
                "  \"cost_fluid_s\": %.4f,\n  \"cost_transfer_s\": %.4f,\n  \"cost_pd_s\": %.4f,\n"
                "  \"cost_other_s\": %.4f,\n  \"wall_s\": %.3f,\n  \"stopped_by\": \"%s\",\n",
                s.run.c_str(), s.fluid_ranks, s.engine_ranks, s.fluid_cells, s.fluid_volume, s.exchanged_cells,
                s.particles, s.steps, s.end_time, s.regroups, s.remeshes, s.solid_slip, s.solid_cells, s.outputs, s.surface_damage,
                s.detach_time, s.max_damage, c[CostSplit::wait], c[CostSplit::transfer], c[CostSplit::pd],
                c[CostSplit::other], s.wall_s, s.stopped_by.c_str());
  js << buf << (s.exits_json.empty() ? "  \"exits\": null" : s.exits_json) << "\n}\n";
}

}  // namespace tfsi::engine
