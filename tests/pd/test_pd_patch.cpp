// Step 1: lattice generators, bond families, shape tensor, deformation gradient, patch test.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "pd_test_util.hpp"
#include "tfsi/pd/mat3.hpp"

using namespace tfsi::pd;

TEST_CASE("lattice generators fill shapes with the expected counts", "[pd][geometry]") {
  const double dp = 0.1;
  auto box = lattice_points(Shape::box({0, 0, 0}, {1.0, 0.5, 0.3}), dp);
  CHECK(box.size() / 3 == 10 * 5 * 3);
  // lattice is aligned to cell centres of the grid anchored at the origin
  CHECK(box[0] == Approx(0.05).margin(1e-15));

  const double R = 1.0, h = 0.05;
  auto sph = lattice_points(Shape::sphere({0, 0, 0}, R), h);
  const double vs = static_cast<double>(sph.size() / 3) * h * h * h;
  CHECK(vs == Approx(4.0 / 3.0 * M_PI).epsilon(0.01));

  auto cyl = lattice_points(Shape::cylinder({0, 0, -1}, {0, 0, 1}, R), h);
  CHECK(static_cast<double>(cyl.size() / 3) * h * h * h == Approx(2.0 * M_PI).epsilon(0.01));

  // Intersection of two orthogonal cylinders (Steinmetz solid) of radius R, long enough: V = 16 R^3 / 3.
  auto st = lattice_points(Shape::orthogonal_cylinders({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, R, 4.0), h);
  CHECK(static_cast<double>(st.size() / 3) * h * h * h == Approx(16.0 / 3.0).epsilon(0.01));

  // Union and difference: sphere minus its upper half-space box is half a sphere.
  auto half = lattice_points(Shape::sphere({0, 0, 0}, R) - Shape::box({-2, -2, 0}, {2, 2, 2}), h);
  CHECK(static_cast<double>(half.size() / 3) * h * h * h == Approx(2.0 / 3.0 * M_PI).epsilon(0.015));
  auto two = lattice_points(Shape::sphere({-3, 0, 0}, R) | Shape::sphere({3, 0, 0}, R), h);
  CHECK(two.size() == 2 * sph.size());
}

TEST_CASE("families are symmetric, strict at the horizon and complete in the interior", "[pd][bonds]") {
  Options opt;
  auto m = pdtest::make_box(10, 10, 10, 1.0, opt);
  const auto& off = m.bond_offsets();
  const auto& nbr = m.bond_neighbours();
  const double L[3] = {10, 10, 10};
  std::size_t n_interior = 0;
  for (std::size_t i = 0; i < m.size(); ++i) {
    // interior family: lattice points with 0 < i^2 + j^2 + k^2 < 9 -> 92 neighbours
    if (pdtest::interior(m.reference_positions() + 3 * i, m.horizon(), L)) {
      ++n_interior;
      REQUIRE(off[i + 1] - off[i] == 92);
    }
    for (std::size_t b = off[i]; b < off[i + 1]; ++b) {
      const std::size_t j = static_cast<std::size_t>(nbr[b]);
      bool found = false;
      for (std::size_t c = off[j]; c < off[j + 1]; ++c) found = found || static_cast<std::size_t>(nbr[c]) == i;
      REQUIRE(found);
    }
  }
  CHECK(n_interior == 4 * 4 * 4);
}

TEST_CASE("patch test: affine deformation gives exact F and zero net force", "[pd][patch]") {
  for (auto law : {Law::Ogden, Law::NeoHookean, Law::StVenantKirchhoff}) {
    Options opt;
    opt.influence = law == Law::Ogden ? Influence::InverseLength : Influence::Constant;
    MaterialParams mp;
    mp.law = law;
    mp.mu = 1.0;
    mp.beta = law == Law::Ogden ? 7.0 : 2.0;
    mp.kappa = 10.0;
    const double dp = 0.1;
    auto m = pdtest::make_box(14, 13, 13, dp, opt, mp);
    const double A[9] = {1.10, 0.05, -0.02, 0.03, 0.95, 0.04, -0.01, 0.02, 1.05};
    const double c[3] = {0.3, -0.2, 0.1};
    double* y = m.positions_mut();
    const double* x = m.reference_positions();
    for (std::size_t i = 0; i < m.size(); ++i)
      for (int r = 0; r < 3; ++r)
        y[3 * i + r] = A[3 * r] * x[3 * i] + A[3 * r + 1] * x[3 * i + 1] + A[3 * r + 2] * x[3 * i + 2] + c[r];
    m.compute_forces();
    const double L[3] = {1.4, 1.3, 1.3};
    double maxF = 0.0, maxf = 0.0, maxfb = 0.0, fscale = 0.0;
    std::size_t nin = 0;
    for (std::size_t i = 0; i < m.size(); ++i) {
      const double* F = m.deformation_gradient() + 9 * i;
      for (int k = 0; k < 9; ++k) maxF = std::max(maxF, std::fabs(F[k] - A[k]));  // exact at every particle
      const double* f = m.force_density() + 3 * i;
      const double fn = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
      // F is exact everywhere; the net force vanishes where the whole family has complete families
      // itself (2 delta from the surface), since A_N = P K_N^-1 enters the force on P.
      if (pdtest::interior(x + 3 * i, 2.0 * m.horizon(), L)) {
        ++nin;
        maxf = std::max(maxf, fn);
      } else {
        maxfb = std::max(maxfb, fn);
      }
      const double* P = m.stress() + 9 * i;
      for (int k = 0; k < 9; ++k) fscale = std::max(fscale, std::fabs(P[k]) / dp);
    }
    INFO("law " << static_cast<int>(law) << " interior particles " << nin);
    REQUIRE(nin > 0);
    CHECK(maxF < 1e-12);
    CHECK(maxf < 1e-12 * fscale);
    CHECK(maxfb > 1e-3 * fscale);  // the surface carries the traction of the uniform stress
  }
}

TEST_CASE("internal forces conserve linear momentum for an arbitrary deformation", "[pd][patch]") {
  Options opt;
  MaterialParams mp;
  mp.mu = 1.0;
  mp.kappa = 10.0;
  auto m = pdtest::make_box(8, 7, 6, 1.0, opt, mp);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  double* y = m.positions_mut();
  for (std::size_t k = 0; k < 3 * m.size(); ++k) y[k] += u(rng);
  m.compute_forces();
  double s[3] = {0, 0, 0}, mag = 0.0;
  for (std::size_t i = 0; i < m.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      s[k] += m.force_density()[3 * i + k] * m.volumes()[i];
      mag += std::fabs(m.force_density()[3 * i + k] * m.volumes()[i]);
    }
  REQUIRE(mag > 0.0);
  for (int k = 0; k < 3; ++k) CHECK(std::fabs(s[k]) < 1e-12 * mag);
}

TEST_CASE("symmetric 3x3 eigen-solver is exact to round-off", "[pd][math]") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int t = 0; t < 200; ++t) {
    double B[9], A[9], lam[3], Q[9];
    for (double& v : B) v = u(rng);
    m3::mul_abt(B, B, A);
    if (t % 3 == 0) m3::identity(A);  // repeated eigenvalues
    m3::sym_eig(A, lam, Q);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        double r = 0.0, o = 0.0;
        for (int k = 0; k < 3; ++k) {
          r += Q[3 * i + k] * lam[k] * Q[3 * j + k];
          o += Q[3 * k + i] * Q[3 * k + j];
        }
        CHECK(std::fabs(r - A[3 * i + j]) < 1e-13);
        CHECK(std::fabs(o - (i == j ? 1.0 : 0.0)) < 1e-13);
      }
  }
}
