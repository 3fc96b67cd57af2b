// The virtual pull-off test (issue 16): the strength of the adhesive law (46)-(49) on a flat wall of the lattice,
// checked against a lattice sum written out independently here, for each influence function; the Model-based
// rigid pull reproduces it sample by sample; a strength given in Pa sets k_a; a deformable patch separates.
#include <catch2/catch.hpp>

#include "pd_test_util.hpp"
#include "tfsi/pd/pull_off.hpp"

using namespace tfsi::pd;

namespace {
double w_of(Influence w, double r, double d) {
  if (w == Influence::Conical) return 1.0 - r / d;
  if (w == Influence::Gaussian) return std::exp(-4.0 * r * r / (d * d));
  return 1.0;
}

// Traction per unit k_a on the wall of a half-space moved rigidly by u (units of d_p) along n, from an explicit
// slab of anchors (three layers below z = 0, 13 x 13 wide) and the particles of one column above it, with the
// bond factors of the history `mu` (irreversible). delta = 3.
struct LatticeSum {
  std::vector<std::array<double, 3>> xi;  // x_a - x_P of every adhesive bond of the column
  std::vector<double> mu;
  Influence w;
  explicit LatticeSum(Influence w_) : w(w_) {
    for (int pz = 0; pz < 6; ++pz)
      for (int ax = -6; ax <= 6; ++ax)
        for (int ay = -6; ay <= 6; ++ay)
          for (int az = 0; az < 3; ++az) {
            const std::array<double, 3> d{double(ax), double(ay), -(az + 0.5) - (pz + 0.5)};
            if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < 9.0 * (1.0 - 1e-10)) xi.push_back(d);
          }
    mu.assign(xi.size(), 1.0);
  }
  double at(double u, const double n[3]) {
    const double c18 = 18.0 / (M_PI * 81.0);
    double t = 0.0;
    for (std::size_t b = 0; b < xi.size(); ++b) {
      const double L = std::sqrt(xi[b][0] * xi[b][0] + xi[b][1] * xi[b][1] + xi[b][2] * xi[b][2]);
      const double d[3] = {xi[b][0] - u * n[0], xi[b][1] - u * n[1], xi[b][2] - u * n[2]};
      const double l = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]), s = l / L;
      const double m = s < 1.03 ? 1.0 : (s >= 1.05 ? 0.0 : (1.05 - s) / 0.02);
      mu[b] = std::min(mu[b], m);
      t -= w_of(w, L, 3.0) * mu[b] * (s - 1.0) * c18 * (d[0] * n[0] + d[1] * n[1] + d[2] * n[2]) / l;
    }
    return t;
  }
};

double peak_of(Influence w, const double n[3]) {
  LatticeSum ls(w);
  double p = 0.0;
  for (double u = 0.0; u < 6.2; u += u < 1.0 ? 5e-6 : 1e-4) p = std::max(p, ls.at(u, n));  // to full separation
  return p;
}
}  // namespace

TEST_CASE("pull-off: flat-wall strength per unit k_a equals an independent lattice sum", "[pd][adhesion][pull_off]") {
  const double normal[3] = {0, 0, 1}, shear[3] = {1, 0, 0};
  for (Influence w : {Influence::Constant, Influence::Conical, Influence::Gaussian}) {
    const WallCurve cn = flat_wall_curve(3.0, w, 1.03, 1.05, 3.0, {0, 0, 1});
    const WallCurve cs = flat_wall_curve(3.0, w, 1.03, 1.05, 3.0, {1, 0, 0});
    const double pn = peak_of(w, normal), ps = peak_of(w, shear);
    INFO("influence " << static_cast<int>(w) << ": normal " << cn.peak << " (sum " << pn << "), shear " << cs.peak
                      << " (sum " << ps << "), bonds per column " << cn.bonds << ", work " << cn.work << " k_a d_p");
    CHECK(cn.peak == Approx(pn).epsilon(2e-4));
    CHECK(cs.peak == Approx(ps).epsilon(2e-4));
    CHECK(cn.bonds == LatticeSum(w).xi.size());
    CHECK(cn.work > 0.0);
    if (w == Influence::Constant) {
      CHECK(cn.peak == Approx(0.0525).epsilon(2e-3));  // the measurement of the printed law
      CHECK(cs.peak == Approx(0.0678).epsilon(2e-3));  // the upper end of the 0.035-0.068
    }
  }
  // the strength does not depend on the anchors beyond the horizon, and falls with a thinner anchor layer
  CHECK(flat_wall_curve(3.0, Influence::Constant, 1.03, 1.05, 5.0, {0, 0, 1}).peak ==
        flat_wall_curve(3.0, Influence::Constant, 1.03, 1.05, 3.0, {0, 0, 1}).peak);
  CHECK(flat_wall_curve(3.0, Influence::Constant, 1.03, 1.05, 1.0, {0, 0, 1}).peak <
        0.9 * flat_wall_curve(3.0, Influence::Constant, 1.03, 1.05, 3.0, {0, 0, 1}).peak);
}

TEST_CASE("pull-off: a rigid patch in the Model follows the lattice sum sample by sample", "[pd][adhesion][pull_off]") {
  for (Influence w : {Influence::Constant, Influence::Conical}) {
    for (int dir = 0; dir < 2; ++dir) {
      PullOffSpec sp;
      sp.options.dp = 1e-3;
      sp.options.influence = w;
      sp.material = pdtest::nh(1.0e3, 5.0e3);
      sp.material.ka = 2.0e4;
      sp.patch = 6;
      sp.height = 3;  // every particle of a column within the horizon of the anchors
      sp.rigid = true;
      sp.direction = dir == 0 ? Vec3{0, 0, 1} : Vec3{1, 0, 0};
      const PullOffResult r = pull_off_test(sp);
      LatticeSum ls(w);
      const double n[3] = {sp.direction[0], sp.direction[1], sp.direction[2]};
      double err = 0.0, scale = 0.0;
      for (std::size_t k = 0; k < r.u.size(); ++k) {
        const double ref = ls.at(r.u[k] / sp.options.dp, n) * sp.material.ka;
        err = std::max(err, std::fabs(r.stress[k] - ref));
        scale = std::max(scale, std::fabs(ref));
      }
      INFO("influence " << static_cast<int>(w) << " direction " << dir << ": " << r.u.size() << " samples, peak "
                        << r.peak / r.ka << " k_a, largest difference " << err / scale);
      CHECK(r.separated);
      CHECK(scale > 0.0);
      CHECK(err < 1e-9 * scale);
    }
  }
}

TEST_CASE("pull-off: a strength in Pa sets k_a; a deformable patch separates below the uniform strength",
          "[pd][adhesion][pull_off]") {
  MaterialParams mp = pdtest::nh(1.26e3, 1.0e4);
  mp.rho = 1000.0;
  mp.sa = 650.0;  // Pa, polyurethane at 3 h (issue 16)
  Options opt;
  opt.dp = 5e-4;
  const double per_ka = flat_wall_curve(3.0, Influence::Constant, 1.03, 1.05, 3.0, {0, 0, 1}).peak;
  Model m(lattice_points(Shape::box({0, 0, 0}, {4 * opt.dp, 4 * opt.dp, 4 * opt.dp}), opt.dp), opt, mp);
  CHECK(m.material(0).ka == Approx(650.0 / per_ka).epsilon(1e-14));
  MaterialParams other = mp;
  other.sa = 0.0;
  other.ka = 123.0;
  m.set_material(3, other);
  CHECK(m.material(3).ka == 123.0);

  PullOffSpec sp;
  sp.options = opt;
  sp.material = mp;
  sp.patch = 8;
  sp.height = 6;
  const PullOffResult r = pull_off_test(sp);
  INFO("deformable patch: k_a " << r.ka << " Pa, peak " << r.peak << " Pa (" << r.peak / r.ka << " k_a) at u = "
                               << r.u_peak / opt.dp << " d_p, work " << r.work << " J/m^2, " << r.substeps
                               << " sub-steps, separated " << r.separated);
  CHECK(r.ka == Approx(650.0 / per_ka).epsilon(1e-14));
  CHECK(r.separated);
  CHECK(r.peak > 0.3 * 650.0);
  CHECK(r.peak < 650.0 * 1.001);
}
