// PD-only check of bending stiffness: the thick beam of Section 3.5 (x 0.45-0.55, y 0-0.2, z -0.2..0.2 m,
// neo-Hookean E = 1e4 Pa, nu = 0.4, rho 1000), clamped by three particle layers below y = 0, under a uniform
// body force of total F in +x (default 4.93 N, the fluid force on the coupled beam), damped to rest (6 s).
// Prints the displacement of the particle nearest the probe (0.45, 0.15, 0.15). A Timoshenko estimate of
// this load case is about 13.8 mm.
// Usage: cantilever DP [consistent|printed|none] [stabilisation_scale] [F]
#include "tfsi/pd/model.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

using namespace tfsi::pd;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: cantilever DP [consistent|printed|none] [stabilisation_scale] [F]\n");
    return 2;
  }
  const double dp = std::atof(argv[1]);
  const char* form = argc > 2 ? argv[2] : "consistent";
  const double scale = argc > 3 ? std::atof(argv[3]) : 1.0, force = argc > 4 ? std::atof(argv[4]) : 4.93;
  std::vector<double> x;
  for (double xx = 0.45 + dp / 2; xx < 0.55; xx += dp)
    for (double y = -3 * dp + dp / 2; y < 0.2; y += dp)
      for (double z = -0.2 + dp / 2; z < 0.2; z += dp) x.insert(x.end(), {xx, y, z});
  Options o;
  o.dp = dp;
  o.damping = 20;
  o.stabilise = std::strcmp(form, "none") != 0;
  if (std::strcmp(form, "printed") == 0) o.stabilisation_form = StabilisationForm::Printed;
  o.stabilisation_scale = scale;
  MaterialParams m;
  m.law = Law::NeoHookean;
  m.mu = 1e4 / 2.8;          // E / (2 (1 + nu))
  m.kappa = 1e4 / (3 * 0.2);  // E / (3 (1 - 2 nu))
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
  for (int k = 0; k < 60; ++k) model.advance(0.1);
  double best = 1e9, ux = 0, uy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = std::hypot(x[3 * i] - 0.45, x[3 * i + 1] - 0.15, x[3 * i + 2] - 0.15);
    if (d < best) {
      best = d;
      ux = model.positions()[3 * i] - x[3 * i];
      uy = model.positions()[3 * i + 1] - x[3 * i + 1];
    }
  }
  std::printf("d_p %g, stabilisation %s x %g, F %g N: probe u = (%.3f, %.3f) mm, %zu particles\n", dp, form, scale,
              force, ux * 1e3, uy * 1e3, n);
  return 0;
}
