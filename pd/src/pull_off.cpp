#include "tfsi/pd/pull_off.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "nosb_kernels.hpp"
#include "tfsi/pd/laws.hpp"

namespace tfsi::pd {

namespace {
constexpr double kPi = 3.14159265358979323846;

Vec3 unit(const Vec3& d, const char* who) {
  const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  if (!(n > 0.0)) throw std::invalid_argument(std::string(who) + ": direction must be nonzero");
  return {d[0] / n, d[1] / n, d[2] / n};
}

// Anchor layers below the wall z = 0 (centres at -(k + 1/2)): those within `depth` of the particle straight
// above, the rule of the engine's wall anchors (a lattice point outside the fluid within the thickness of one
// inside it).
int anchor_layers(double depth) {
  int k = 0;
  while ((k + 1.0) * (k + 1.0) <= depth * depth * (1.0 + 1e-12)) ++k;
  return k;
}
}  // namespace

WallCurve flat_wall_curve(double h, Influence w, double s1a, double s2a, double depth, const Vec3& direction) {
  if (!(h > 0.0) || !(s2a > s1a) || !(s1a > 1.0)) throw std::invalid_argument("pd::flat_wall_curve: bad parameters");
  const Vec3 n = unit(direction, "pd::flat_wall_curve");
  // One column of the half-space (particles at (0, 0, m + 1/2)) and every anchor of the wall within the horizon.
  struct Bond { double e[3], len, w; };
  std::vector<Bond> bonds;
  const int R = static_cast<int>(std::ceil(h)), layers = anchor_layers(depth);
  const double r2max = h * h * (1.0 - 1e-10);  // families are strict, as in Model::add_anchors
  for (int m = 0; m + 0.5 < h; ++m)
    for (int k = 0; k < layers; ++k)
      for (int i = -R; i <= R; ++i)
        for (int j = -R; j <= R; ++j) {
          const double e[3] = {double(i), double(j), -(k + 0.5) - (m + 0.5)};  // x_a - x_P
          const double r2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
          if (r2 >= r2max) continue;
          const double len = std::sqrt(r2);
          bonds.push_back({{e[0], e[1], e[2]}, len, influence_weight(w, len, h)});
        }
  WallCurve c;
  c.bonds = bonds.size();
  const double c18 = 18.0 / (kPi * h * h * h * h);  // (46) with d_p = 1, V = 1; stress = force of a column / d_p^2
  std::vector<double> mu(bonds.size(), 1.0);
  const double u_end = (s2a + 1.0) * h;  // beyond it every bond is longer than s2a times its length
  double u = 0.0, prev_u = 0.0, prev_s = 0.0;
  bool first = true;
  while (true) {
    double sigma = 0.0, live = 0.0;
    for (std::size_t b = 0; b < bonds.size(); ++b) {
      const Bond& q = bonds[b];
      const double d[3] = {q.e[0] - u * n[0], q.e[1] - u * n[1], q.e[2] - u * n[2]};  // x_a - y_P
      const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      const double s = r / q.len;                                      // (48)
      mu[b] = std::min(mu[b], kernels::bilinear(s, s1a, s2a));         // (49), irreversible
      live += mu[b];
      // (46): the bond pulls P toward its anchor; the traction resisting the motion is -F . n
      if (mu[b] > 0.0 && r > 0.0) sigma -= q.w * mu[b] * (s - 1.0) * c18 * (d[0] * n[0] + d[1] * n[1] + d[2] * n[2]) / r;
    }
    c.u.push_back(u);
    c.stress.push_back(sigma);
    if (sigma > c.peak) {
      c.peak = sigma;
      c.u_peak = u;
    }
    if (!first) c.work += 0.5 * (sigma + prev_s) * (u - prev_u);
    first = false;
    prev_u = u;
    prev_s = sigma;
    if (live == 0.0 || u >= u_end) break;
    u += u < 0.5 ? 1e-5 : 1e-3;  // fine where the bonds soften and break first
  }
  return c;
}

PullOffResult pull_off_test(const PullOffSpec& sp) {
  const Options& o = sp.options;
  const double dp = o.dp, h = o.horizon_factor;
  const int R = static_cast<int>(std::ceil(h - 1e-12));
  const int np = sp.patch > 0 ? sp.patch : 4 * R, nh = sp.height > 0 ? sp.height : 2 * R;
  const int ng = sp.grip > 0 ? sp.grip : R;
  if (ng >= nh && !sp.rigid) throw std::invalid_argument("pd::pull_off_test: the grip must leave free layers");
  const double depth = sp.anchor_depth > 0.0 ? sp.anchor_depth : h;
  const Vec3 n = unit(sp.direction, "pd::pull_off_test");
  std::vector<double> x, xa;
  for (int i = 0; i < np; ++i)
    for (int j = 0; j < np; ++j)
      for (int k = 0; k < nh; ++k) x.insert(x.end(), {(i + 0.5) * dp, (j + 0.5) * dp, (k + 0.5) * dp});
  const int layers = anchor_layers(depth);
  for (int i = -R; i < np + R; ++i)
    for (int j = -R; j < np + R; ++j)
      for (int k = 0; k < layers; ++k) xa.insert(xa.end(), {(i + 0.5) * dp, (j + 0.5) * dp, -(k + 0.5) * dp});
  Model m(x, o, sp.material);
  m.add_anchors(xa, dp * dp * dp);
  PullOffResult r;
  r.ka = m.material(0).ka;
  r.area = np * np * dp * dp;
  r.particles = m.size();
  r.anchors = m.num_anchors();
  r.adhesive_bonds = m.num_adhesive_bonds();
  if (!(r.ka > 0.0)) throw std::invalid_argument("pd::pull_off_test: the material has no adhesion (k_a = 0)");
  const MaterialParams& mp = sp.material;
  const double M = mp.kappa + 4.0 * shear_modulus(mp.law, mp.mu, mp.beta) / 3.0, c = std::sqrt(M / mp.rho);
  const double speed = sp.speed > 0.0 ? sp.speed : (sp.rigid ? c : 1e-3 * c);  // a rigid pull is kinematic
  m.set_damping(sp.damping >= 0.0 ? sp.damping : c / (nh * dp));
  std::vector<std::size_t> grip;
  for (std::size_t i = 0; i < m.size(); ++i)
    if (sp.rigid || x[3 * i + 2] > (nh - ng) * dp) grip.push_back(i);
  const Vec3 v{speed * n[0], speed * n[1], speed * n[2]};
  m.set_prescribed(grip, [v](double, const Vec3&) { return v; });
  // Grip travel: until every adhesive bond is broken, at most far enough for the bonds of a rigid patch to
  // break (s2a + 1) delta plus the patch's elastic stretch under a generous traction (k_a).
  const double E = 9.0 * mp.kappa * shear_modulus(mp.law, mp.mu, mp.beta) /
                   (3.0 * mp.kappa + shear_modulus(mp.law, mp.mu, mp.beta));
  const double travel = (mp.s2a + 1.0) * h * dp + (sp.rigid ? 0.0 : r.ka / E * nh * dp);
  const double dt_rec = sp.record * dp / speed;
  auto traction = [&] {
    m.ensure_forces();
    double f = 0.0;
    const double* fw = m.wall_force_density();
    for (std::size_t i = 0; i < m.size(); ++i)
      f -= (fw[3 * i] * n[0] + fw[3 * i + 1] * n[1] + fw[3 * i + 2] * n[2]) * m.volumes()[i];
    return f / r.area;
  };
  double prev_u = 0.0, prev_s = traction();
  r.u.push_back(0.0);
  r.stress.push_back(prev_s);
  while (true) {
    r.substeps += m.advance(dt_rec);
    const double u = speed * m.time(), s = traction();
    r.u.push_back(u);
    r.stress.push_back(s);
    if (s > r.peak) {
      r.peak = s;
      r.u_peak = u;
    }
    r.work += 0.5 * (s + prev_s) * (u - prev_u);
    prev_u = u;
    prev_s = s;
    const auto& af = m.adhesive_factor();
    r.separated = std::all_of(af.begin(), af.end(), [](double q) { return q == 0.0; });
    // Done when every adhesive bond is broken, or once past the peak the traction has fallen below
    // sp.tail of it (the rest of the work of separation is then at most about that fraction).
    if (r.separated || u >= travel || (sp.tail > 0.0 && u > r.u_peak && s < sp.tail * r.peak && r.peak > 0.0)) break;
  }
  return r;
}

}  // namespace tfsi::pd
