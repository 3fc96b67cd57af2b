// Step 7: spatially heterogeneous per-particle parameters.
#include <catch2/catch.hpp>

#include "pd_test_util.hpp"
#include "tfsi/pd/mat3.hpp"

using namespace tfsi::pd;

namespace {
using pdtest::nh;
}  // namespace

TEST_CASE("a two-material bar stretches each half along its own analytic curve", "[pd][heterogeneity]") {
  const int nx = 40, ny = 6, nz = 6;
  Options opt;
  // same Poisson ratio and wave speed, 2.5x contrast in stiffness and density
  MaterialParams stiff = nh(2.5, 25.0);
  stiff.rho = 2.5;
  const MaterialParams soft = nh(1.0, 10.0);
  auto m = pdtest::make_box(nx, ny, nz, 1.0, opt, stiff);
  m.set_material(Shape::box({nx / 2.0, -1, -1}, {nx + 1.0, ny + 1.0, nz + 1.0}), soft);
  const double P_app = 0.5;
  const double* x = m.reference_positions();
  std::vector<double> b(3 * m.size(), 0.0);
  const double c0 = std::sqrt(9.0 * 10.0 * 1.0 / (30.0 + 1.0));
  m.set_damping(2.0 * M_PI * c0 / (2.0 * nx));
  const double dt = m.stable_dt();
  const int nsteps = static_cast<int>(std::ceil(3.0 * 2.0 * nx / c0 / dt));  // 3 periods of the bar
  for (int n = 0; n < nsteps; ++n) {
    const double s = std::min(1.0, n / (0.3 * nsteps));
    for (std::size_t i = 0; i < m.size(); ++i) {
      if (x[3 * i] < 1.0) b[3 * i] = -s * P_app;
      if (x[3 * i] > nx - 1.0) b[3 * i] = s * P_app;
    }
    m.set_body_force(b.data());
    m.step(dt);
  }
  auto plane_mean = [&](double xp) {
    double s = 0.0;
    int c = 0;
    for (std::size_t i = 0; i < m.size(); ++i)
      if (x[3 * i] == xp) {
        s += m.positions()[3 * i];
        ++c;
      }
    return s / c;
  };
  // planes more than a bar width from the interface and the loaded ends (Saint-Venant: the lateral
  // contraction mismatch at the interface decays over about one width)
  const double lam_stiff = (plane_mean(13.5) - plane_mean(6.5)) / 7.0;
  const double lam_soft = (plane_mean(33.5) - plane_mean(26.5)) / 7.0;
  const double P_stiff = pdtest::uniaxial_P(Law::NeoHookean, 2.5, 2.0, 25.0, lam_stiff);
  const double P_soft = pdtest::uniaxial_P(Law::NeoHookean, 1.0, 2.0, 10.0, lam_soft);
  INFO("stiff half lambda " << lam_stiff << " P " << P_stiff << "; soft half lambda " << lam_soft << " P " << P_soft
                            << "; applied " << P_app);
  CHECK(lam_soft > 1.3 * (lam_stiff - 1.0) + 1.0);
  CHECK(P_stiff == Approx(P_app).epsilon(0.03));
  CHECK(P_soft == Approx(P_app).epsilon(0.03));
}

TEST_CASE("per-particle parameters travel with the particles through large motion", "[pd][heterogeneity]") {
  Options opt;
  const double R = 5.0;
  const Vec3 c0{0, 0, 0};
  auto pts = lattice_points(Shape::sphere(c0, R), 1.0);
  Model m(pts, opt, nh(1.0, 10.0));
  MaterialParams soft = nh(0.3, 3.0);
  soft.ka = 7.0;
  soft.s1 = 1.5;
  soft.s2 = 1.6;
  const Shape region = Shape::sphere({2.0, 0.0, 0.0}, 2.5) | Shape::box({-5, -1, -1}, {-2, 1, 1});
  m.set_material(region, soft);
  std::vector<std::size_t> soft_ids;
  double v_region0 = 0.0;
  for (std::size_t i = 0; i < m.size(); ++i)
    if (m.material(i).mu == 0.3) {
      soft_ids.push_back(i);
      v_region0 += m.volumes()[i];
    }
  REQUIRE(soft_ids.size() > 30);
  // rigid spin about z plus a drift: half a revolution, no damping
  const double T = 150.0, w = M_PI / T, vd[3] = {0.05, -0.02, 0.01};
  const double* x = m.reference_positions();
  double* v = m.velocities_mut();
  for (std::size_t i = 0; i < m.size(); ++i) {
    v[3 * i] = -w * x[3 * i + 1] + vd[0];
    v[3 * i + 1] = w * x[3 * i] + vd[1];
    v[3 * i + 2] = vd[2];
  }
  const double dt = m.stable_dt();
  const int nsteps = static_cast<int>(T / dt);
  for (int n = 0; n < nsteps; ++n) m.step(dt);
  const double t = m.time(), a = w * t;
  // map current positions back through the exact rigid motion
  double err = 0.0, v_region = 0.0;
  std::size_t nsoft = 0;
  for (std::size_t i = 0; i < m.size(); ++i) {
    const double* y = m.positions() + 3 * i;
    const double d[3] = {y[0] - vd[0] * t, y[1] - vd[1] * t, y[2] - vd[2] * t};
    const double X[3] = {std::cos(a) * d[0] + std::sin(a) * d[1], -std::sin(a) * d[0] + std::cos(a) * d[1], d[2]};
    double e2 = 0.0;
    for (int k = 0; k < 3; ++k) e2 += (X[k] - x[3 * i + k]) * (X[k] - x[3 * i + k]);
    err = std::max(err, std::sqrt(e2));
    const MaterialParams mi = m.material(i);
    if (mi.mu == 0.3) {
      ++nsoft;
      v_region += m.volumes()[i];
      REQUIRE(mi.kappa == 3.0);
      REQUIRE(mi.ka == 7.0);
      REQUIRE(mi.s1 == 1.5);
    }
  }
  INFO("rotation " << a << " rad, max deviation from the rigid motion " << err);
  CHECK(a == Approx(M_PI).epsilon(0.01));
  CHECK(nsoft == soft_ids.size());
  CHECK(v_region == v_region0);  // region volume conserved exactly
  CHECK(err < 0.05);             // the body really went through the large rigid motion (small centrifugal strain)
}
