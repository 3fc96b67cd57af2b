// Stability of the PD solver on a fracture case: a pre-notched plate (30 x 30 x 3 particles, d_p = 1 mm,
// neo-Hookean, bilinear bond damage (14) with s1 = 1.02, s2 = 1.04) pulled apart by grips moving at
// v_g = grip_ratio * c_P (c_P: P-wave speed). Stepped with the damped velocity Verlet (19)-(22) at the
// sub-step the engine would take, dt = dt_scale * stable_dt() (stable_dt: min of the elastic limit
// stability d_p / c_P and the Courant limit courant d_p / max|v|), to a fixed time: the nominal strain
// reaches 8 % and two more wave transits pass (or max_steps sub-steps were taken: reported, not an instability).
// Unstable: a non-finite position or velocity, or a particle faster than c_P (no physical motion of this
// plate comes near the wave speed: grips move at 2 % of it, fragments snap back at ~ s2 - 1 of it).
// Usage: fracture_stability key=value ... (keys below); prints one JSON line.
#include "tfsi/pd/model.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>

using namespace tfsi::pd;

namespace {

struct Params {
  double mu = 1.0e5, kappa = 3.0e5, rho = 1000.0;  // Pa, Pa, kg/m^3
  double horizon = 3.0, damping = 0.0, courant = 0.01, stability = 0.25, dt_scale = 1.0;
  double ramp = 0.0;          // raised-cosine ramp of the grip velocity over `ramp` times the wave transit L / c_P; 0: sudden
  double grip_ratio = 0.02;   // v_g / c_P
  double max_steps = 2000;
};

Params parse(int argc, char** argv) {
  Params p;
  std::map<std::string, double*> keys{{"mu", &p.mu},           {"kappa", &p.kappa},         {"rho", &p.rho},
                                      {"horizon", &p.horizon}, {"damping", &p.damping},     {"courant", &p.courant},
                                      {"stability", &p.stability}, {"dt_scale", &p.dt_scale}, {"ramp", &p.ramp},
                                      {"grip_ratio", &p.grip_ratio}, {"max_steps", &p.max_steps}};
  for (int a = 1; a < argc; ++a) {
    const char* eq = std::strchr(argv[a], '=');
    auto it = eq ? keys.find(std::string(argv[a], static_cast<std::size_t>(eq - argv[a]))) : keys.end();
    if (it == keys.end()) {
      std::fprintf(stderr, "fracture_stability: unknown argument '%s'\n", argv[a]);
      std::exit(2);
    }
    *it->second = std::atof(eq + 1);
  }
  return p;
}

// 0.5 (1 - cos(pi t / T)) for t < T, else 1 (the engine's forcing.ramp form); T = 0: a step.
double ramp_factor(double t, double T) { return (T <= 0.0 || t >= T) ? 1.0 : 0.5 * (1.0 - std::cos(M_PI * t / T)); }

// Largest reference x of a damaged (d > 0.3) particle near the notch plane, right of the notch tip.
double crack_front(const Model& m, double tip, double y0, double dp) {
  double front = 0.0;
  const double* x = m.reference_positions();
  for (std::size_t i = 0; i < m.size(); ++i)
    if (m.damage()[i] > 0.3 && x[3 * i] > tip && std::fabs(x[3 * i + 1] - y0) < 4 * dp) front = std::max(front, x[3 * i]);
  return front;
}

}  // namespace

int main(int argc, char** argv) {
  const Params p = parse(argc, argv);
  const int nx = 30, ny = 30, nz = 3;
  const double dp = 1.0e-3, y0 = 15 * dp, tip = 9 * dp, L = ny * dp;
  MaterialParams mp;
  mp.law = Law::NeoHookean;
  mp.mu = p.mu;
  mp.kappa = p.kappa;
  mp.rho = p.rho;
  mp.s1 = 1.02;
  mp.s2 = 1.04;
  Options opt;
  opt.dp = dp;
  opt.horizon_factor = p.horizon;
  opt.damping = p.damping;
  opt.courant = p.courant;
  opt.stability = p.stability;
  Model m(lattice_points(Shape::box({0, 0, 0}, {nx * dp, ny * dp, nz * dp}), dp), opt, mp);
  // notch: every bond crossing y = y0 left of x = tip
  m.cut_bonds([&](const Vec3& a, const Vec3& b) {
    if ((a[1] - y0) * (b[1] - y0) >= 0.0) return false;
    const double t = (y0 - a[1]) / (b[1] - a[1]);
    return a[0] + t * (b[0] - a[0]) < tip;
  });
  const double cP = std::sqrt((p.kappa + 4.0 * p.mu / 3.0) / p.rho);
  const double vg = p.grip_ratio * cP, T_ramp = p.ramp * L / cP;
  m.set_prescribed(Shape::box({-1, -1, -1}, {1.0, 3 * dp, 1.0}),
                   [&](double t, const Vec3&) { return Vec3{0, -vg * ramp_factor(t, T_ramp), 0}; });
  m.set_prescribed(Shape::box({-1, ny * dp - 3 * dp, -1}, {1.0, 1.0, 1.0}),
                   [&](double t, const Vec3&) { return Vec3{0, vg * ramp_factor(t, T_ramp), 0}; });
  // nominal strain 2 v_g t / L = 8 % (half the ramp is lost), then two wave transits L / c_P
  const double t_end = T_ramp / 2 + 0.04 * L / vg + 2.0 * L / cP;
  const auto wall0 = std::chrono::steady_clock::now();
  long step = 0, first_bad = -1;
  double vmax_seen = 0.0, dt_min = 1e300, dt_max = 0.0;
  std::string reason = "";
  while (m.time() < t_end && step < static_cast<long>(p.max_steps)) {
    const double dt = p.dt_scale * m.stable_dt();
    dt_min = std::min(dt_min, dt);
    dt_max = std::max(dt_max, dt);
    m.step(dt);
    ++step;
    const double* y = m.positions();
    const double* v = m.velocities();
    double v2max = 0.0;
    bool finite = true;
    for (std::size_t k = 0; k < 3 * m.size(); k += 3) {
      const double v2 = v[k] * v[k] + v[k + 1] * v[k + 1] + v[k + 2] * v[k + 2];
      finite = finite && std::isfinite(v2) && std::isfinite(y[k] + y[k + 1] + y[k + 2]);
      v2max = std::max(v2max, v2);
    }
    vmax_seen = std::max(vmax_seen, std::sqrt(v2max));
    if (!finite || v2max > cP * cP) {
      first_bad = step;
      reason = finite ? "particle faster than c_P" : "non-finite particle state";
      break;
    }
  }
  double dmax = 0.0;
  for (std::size_t i = 0; i < m.size(); ++i) dmax = std::max(dmax, m.damage()[i]);
  const double front = crack_front(m, tip, y0, dp);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  std::printf(
      "{\"stable\": %s, \"first_unstable_step\": %ld, \"reason\": \"%s\", \"steps\": %ld, \"t\": %.6g, \"t_end\": %.6g, "
      "\"dt_min\": %.4g, \"dt_max\": %.4g, \"c_P\": %.4g, \"v_grip\": %.4g, \"vmax_over_vgrip\": %.4g, "
      "\"max_damage\": %.4g, \"crack_front_mm\": %.4g, \"particles\": %zu, \"bonds\": %zu, \"wall_s\": %.3f}\n",
      first_bad < 0 ? "true" : "false", first_bad, reason.c_str(), step, m.time(), t_end, dt_min, dt_max, cP, vg,
      vmax_seen / vg, dmax, front * 1e3, m.size(), m.num_bonds(), wall);
  return 0;
}
