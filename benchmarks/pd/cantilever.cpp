// PD-only check of bending stiffness: the thick beam of Section 3.5 (x 0.45-0.55, y 0-0.2, z -0.2..0.2 m,
// neo-Hookean E = 1e4 Pa, nu = 0.4, rho 1000), clamped by three particle layers below y = 0, under a uniform
// body force of total F in +x (default 4.93 N, the fluid force on the coupled beam), damped to rest.
// Prints the displacement of the particle nearest the probe (0.45, 0.15, 0.15) (what the coupled beam
// reports) and the mean deflection of the cross-section at y = 0.15 (quadratic interpolation between the
// three nearest particle layers: comparable between resolutions), against Timoshenko beam theory for a
// cantilever of length L = 0.2 under a uniform load q = F / L at s = 0.15:
//   v(s) = q s^2 (6 L^2 - 4 L s + s^2) / (24 E I) + q (L s - s^2 / 2) / (k G A),  k = 5/6, I = b h^3 / 12,
// which is 13.76 mm for the defaults (plane stress E; the wide section, b / h = 4, lies between E and
// E / (1 - nu^2): the same formula with E / (1 - nu^2) gives 12.2 mm).
//
// Usage: cantilever [--n N | --dp DP] [--influence constant|conical|gaussian|inverse-length]
//                   [--stabilisation consistent|printed|none] [--scale S] [--force F] [--t-end T] [--stability S]
//                   [--damping THETA]
//   --damping THETA: theta of (22) (default 20 1/s, overdamped; about 13 is critical for the first bending mode,
//   omega_1 ~ 6.6 rad/s, and reaches rest in about half the time).
//   --stability S: Options::stability of the elastic sub-step limit (default 0.25; the rest state does not depend on
//   it, 1 is stable here and 4x cheaper).
//   --n N: particles across the thickness h = 0.1 m (d_p = h / N; default 10, the coupled beam's d_p 0.01).
// One line of results (key = value) is printed last, for scripts.
#include "tfsi/pd/model.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

using namespace tfsi::pd;

namespace {
constexpr double kE = 1e4, kNu = 0.4, kH = 0.1, kL = 0.2, kB = 0.4;

double timoshenko(double F, double s, double E) {
  const double q = F / kL, I = kB * kH * kH * kH / 12.0, A = kB * kH, G = kE / (2.0 * (1.0 + kNu));
  return q * s * s * (6 * kL * kL - 4 * kL * s + s * s) / (24.0 * E * I) + q * (kL * s - 0.5 * s * s) / (5.0 / 6.0 * G * A);
}

bool parse_influence(const std::string& s, Influence& w) {
  if (s == "constant") w = Influence::Constant;
  else if (s == "conical") w = Influence::Conical;
  else if (s == "gaussian") w = Influence::Gaussian;
  else if (s == "inverse-length") w = Influence::InverseLength;
  else return false;
  return true;
}

// Mean x-displacement of the cross-section at height yq, quadratic through the three nearest layers.
double section_deflection(const Model& m, double dp, double yq) {
  const int nl = static_cast<int>(std::lround(kL / dp));
  std::vector<double> sum(static_cast<std::size_t>(nl), 0.0), cnt(static_cast<std::size_t>(nl), 0.0);
  const double* x = m.reference_positions();
  for (std::size_t i = 0; i < m.size(); ++i) {
    const long k = std::lround(x[3 * i + 1] / dp - 0.5);
    if (k < 0 || k >= nl) continue;
    sum[static_cast<std::size_t>(k)] += m.positions()[3 * i] - x[3 * i];
    cnt[static_cast<std::size_t>(k)] += 1.0;
  }
  int k0 = static_cast<int>(std::lround(yq / dp - 0.5)) - 1;  // the nearest layer and its two neighbours
  k0 = std::max(0, std::min(nl - 3, k0));
  double u = 0.0;
  for (int a = 0; a < 3; ++a) {
    double l = 1.0;
    const double ya = (k0 + a + 0.5) * dp;
    for (int b = 0; b < 3; ++b)
      if (b != a) l *= (yq - (k0 + b + 0.5) * dp) / (ya - (k0 + b + 0.5) * dp);
    u += l * sum[static_cast<std::size_t>(k0 + a)] / cnt[static_cast<std::size_t>(k0 + a)];
  }
  return u;
}
}  // namespace

int main(int argc, char** argv) {
  double dp = kH / 10, scale = 1.0, force = 4.93, t_end = 6.0, stability = 0.25, damping = 20.0;
  std::string form = "consistent", wname = "constant";
  Influence w = Influence::Constant;
  for (int a = 1; a < argc; ++a) {
    const std::string k = argv[a];
    const char* v = a + 1 < argc ? argv[a + 1] : nullptr;
    if (!v) {
      std::fprintf(stderr, "cantilever: %s needs a value\n", k.c_str());
      return 2;
    }
    ++a;
    if (k == "--n") dp = kH / std::atof(v);
    else if (k == "--dp") dp = std::atof(v);
    else if (k == "--scale") scale = std::atof(v);
    else if (k == "--force") force = std::atof(v);
    else if (k == "--t-end") t_end = std::atof(v);
    else if (k == "--stability") stability = std::atof(v);
    else if (k == "--damping") damping = std::atof(v);
    else if (k == "--stabilisation") form = v;
    else if (k == "--influence" && parse_influence(v, w)) wname = v;
    else {
      std::fprintf(stderr,
                   "usage: cantilever [--n N | --dp DP] [--influence constant|conical|gaussian|inverse-length]\n"
                   "                  [--stabilisation consistent|printed|none] [--scale S] [--force F] [--t-end T] [--stability S] [--damping THETA]\n");
      return 2;
    }
  }
  std::vector<double> x;
  const int nx = static_cast<int>(std::lround(kH / dp)), ny = static_cast<int>(std::lround(kL / dp)),
            nz = static_cast<int>(std::lround(kB / dp));
  for (int i = 0; i < nx; ++i)
    for (int j = -3; j < ny; ++j)
      for (int k = 0; k < nz; ++k) x.insert(x.end(), {0.45 + (i + 0.5) * dp, (j + 0.5) * dp, -0.2 + (k + 0.5) * dp});
  Options o;
  o.dp = dp;
  o.damping = damping;
  o.influence = w;
  o.stabilise = form != "none";
  if (form == "printed") o.stabilisation_form = StabilisationForm::Printed;
  o.stabilisation_scale = scale;
  o.stability = stability;  // the elastic sub-step factor: the damped rest state does not depend on it
  MaterialParams m;
  m.law = Law::NeoHookean;
  m.mu = kE / (2 * (1 + kNu));
  m.kappa = kE / (3 * (1 - 2 * kNu));
  m.rho = 1000;
  Model model(x, o, m);
  const std::size_t n = model.size();
  std::vector<std::size_t> clamped;
  std::vector<double> b(3 * n, 0.0);
  double free_volume = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (x[3 * i + 1] < 0) clamped.push_back(i);
    else free_volume += dp * dp * dp;
  }
  for (std::size_t i = 0; i < n; ++i)
    if (x[3 * i + 1] > 0) b[3 * i] = force / free_volume;
  model.set_prescribed(clamped, [](double, const Vec3&) { return Vec3{0, 0, 0}; });
  model.set_body_force(b.data());
  const auto t0 = std::chrono::steady_clock::now();
  long steps = 0;
  const int chunks = static_cast<int>(std::lround(t_end / 0.1));
  double u_prev = 0.0, u_sec = 0.0;
  for (int c = 0; c < chunks; ++c) {
    steps += model.advance(0.1);
    if (c == chunks - 11) u_prev = section_deflection(model, dp, 0.15);  // one second before the end
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  u_sec = section_deflection(model, dp, 0.15);
  double best = 1e9, ux = 0, uy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = std::hypot(x[3 * i] - 0.45, x[3 * i + 1] - 0.15, x[3 * i + 2] - 0.15);
    if (d < best) {
      best = d;
      ux = model.positions()[3 * i] - x[3 * i];
      uy = model.positions()[3 * i + 1] - x[3 * i + 1];
    }
  }
  const double ref = timoshenko(force, 0.15, kE), ref_ps = timoshenko(force, 0.15, kE / (1 - kNu * kNu));
  std::printf("d_p %g (%d across h = 0.1 m, delta / h = %.3f), influence %s, stabilisation %s x %g, F %g N, "
              "%zu particles\n",
              dp, nx, o.horizon_factor * dp / kH, wname.c_str(), form.c_str(), scale, force, n);
  std::printf("  probe (0.45, 0.15, 0.15): u = (%.3f, %.3f) mm\n", ux * 1e3, uy * 1e3);
  std::printf("  section mean at y = 0.15: %.3f mm (change over the last second %.2g mm); Timoshenko %.3f mm "
              "(E) / %.3f mm (E / (1 - nu^2)); error %+.1f %%\n",
              u_sec * 1e3, (u_sec - u_prev) * 1e3, ref * 1e3, ref_ps * 1e3, 100.0 * (u_sec / ref - 1.0));
  std::printf("  %ld sub-steps in %.1f s (1 core): %.3f ms per sub-step, %.3f us per particle-step\n", steps, wall,
              1e3 * wall / steps, 1e6 * wall / steps / n);
  std::printf("result n=%d dp=%g influence=%s scale=%g particles=%zu probe_ux_mm=%.4f section_mm=%.4f "
              "timoshenko_mm=%.4f wall_s=%.2f substeps=%ld ms_per_step=%.4f\n",
              nx, dp, wname.c_str(), scale, n, ux * 1e3, u_sec * 1e3, ref * 1e3, wall, steps, 1e3 * wall / steps);
  return 0;
}
