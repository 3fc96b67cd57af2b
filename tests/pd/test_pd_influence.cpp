// Influence functions w(|xi|) (issue 16): one w in the shape tensor (9), the deformation gradient (10), the
// force state (8), the stabilisation (11)-(13) and the adhesion (46)-(49). For each w: the patch test, zero
// stress under a rigid rotation, objectivity of a non-affine state, energy conservation (the forces are the
// derivative of the energy with this w) and the bound on the zero-energy mode.
#include <catch2/catch.hpp>

#include <random>

#include "pd_test_util.hpp"
#include "tfsi/pd/mat3.hpp"

using namespace tfsi::pd;

namespace {
const Influence kAll[] = {Influence::Constant, Influence::InverseLength, Influence::Conical, Influence::Gaussian};

const char* name(Influence w) {
  switch (w) {
    case Influence::Constant: return "constant";
    case Influence::InverseLength: return "inverse-length";
    case Influence::Conical: return "conical";
    case Influence::Gaussian: return "gaussian";
  }
  return "?";
}

// The weights as this test reads their definitions (model.hpp), written out independently.
double w_expected(Influence w, double r, double delta) {
  if (w == Influence::Constant) return 1.0;
  if (w == Influence::InverseLength) return delta / r;
  if (w == Influence::Conical) return 1.0 - r / delta;
  return std::exp(-4.0 * r * r / (delta * delta));
}

MaterialParams ogden() {
  MaterialParams mp;
  mp.law = Law::Ogden;
  mp.mu = 1.0;
  mp.beta = 7.0;
  mp.kappa = 10.0;
  mp.rho = 1.0;
  return mp;
}
}  // namespace

TEST_CASE("influence functions: the weights as defined", "[pd][influence]") {
  for (Influence w : kAll)
    for (double r : {0.5, 1.0, 2.2, 2.999})
      CHECK(influence_weight(w, r, 3.0) == Approx(w_expected(w, r, 3.0)).epsilon(1e-15));
  CHECK(influence_weight(Influence::Conical, 3.0, 3.0) == 0.0);
}

TEST_CASE("influence functions: patch test, affine deformation reproduced exactly", "[pd][influence][patch]") {
  for (Influence w : kAll) {
    Options opt;
    opt.influence = w;
    const double dp = 0.1;
    auto m = pdtest::make_box(14, 13, 13, dp, opt, ogden());
    const double A[9] = {1.10, 0.05, -0.02, 0.03, 0.95, 0.04, -0.01, 0.02, 1.05};
    double* y = m.positions_mut();
    const double* x = m.reference_positions();
    for (std::size_t i = 0; i < m.size(); ++i)
      for (int r = 0; r < 3; ++r)
        y[3 * i + r] = A[3 * r] * x[3 * i] + A[3 * r + 1] * x[3 * i + 1] + A[3 * r + 2] * x[3 * i + 2] + 0.1 * r;
    m.compute_forces();
    const double L[3] = {1.4, 1.3, 1.3};
    double maxF = 0.0, maxf = 0.0, fscale = 0.0, es = 0.0;
    for (std::size_t i = 0; i < m.size(); ++i) {
      const double* F = m.deformation_gradient() + 9 * i;
      for (int k = 0; k < 9; ++k) maxF = std::max(maxF, std::fabs(F[k] - A[k]));
      const double* f = m.force_density() + 3 * i;
      if (pdtest::interior(x + 3 * i, 2.0 * m.horizon(), L))
        maxf = std::max(maxf, std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]));
      for (int k = 0; k < 9; ++k) fscale = std::max(fscale, std::fabs(m.stress()[9 * i + k]) / dp);
    }
    es = m.stabilisation_energy();
    INFO(name(w) << ": F error " << maxF << ", interior force " << maxf / fscale << ", stabilisation energy " << es);
    CHECK(maxF < 1e-12);
    CHECK(maxf < 1e-12 * fscale);
    CHECK(es < 1e-20 * m.strain_energy());  // z = 0 for affine motion
  }
}

TEST_CASE("influence functions: a rigid rotation gives zero stress and zero force", "[pd][influence][objectivity]") {
  const double a = 0.7, c = std::cos(a), s = std::sin(a);
  const double Q[9] = {c, -s * 0.6, s * 0.8, s, c * 0.6, -c * 0.8, 0, 0.8, 0.6};  // proper rotation
  for (Influence w : kAll) {
    Options opt;
    opt.influence = w;
    auto m = pdtest::make_box(8, 7, 6, 1.0, opt, ogden());
    double* y = m.positions_mut();
    const double* x = m.reference_positions();
    for (std::size_t i = 0; i < m.size(); ++i)
      for (int r = 0; r < 3; ++r)
        y[3 * i + r] = Q[3 * r] * x[3 * i] + Q[3 * r + 1] * x[3 * i + 1] + Q[3 * r + 2] * x[3 * i + 2] + 2.0;
    m.compute_forces();
    double pmax = 0.0, fmax = 0.0;
    for (std::size_t i = 0; i < 9 * m.size(); ++i) pmax = std::max(pmax, std::fabs(m.stress()[i]));
    for (std::size_t i = 0; i < 3 * m.size(); ++i) fmax = std::max(fmax, std::fabs(m.force_density()[i]));
    INFO(name(w) << ": max |P| " << pmax << " (mu = 1), max |f| " << fmax);
    CHECK(pmax < 1e-12);
    CHECK(fmax < 1e-12);
  }
}

TEST_CASE("influence functions: forces of a non-affine state rotate with the body", "[pd][influence][objectivity]") {
  const double a = 1.1, cth = std::cos(a), sth = std::sin(a);
  const double Q[9] = {cth, -sth, 0, sth * 0.6, cth * 0.6, -0.8, sth * 0.8, cth * 0.8, 0.6};
  for (Influence w : kAll) {
    Options opt;
    opt.influence = w;
    auto m1 = pdtest::make_box(9, 8, 7, 1.0, opt, ogden());
    auto m2 = pdtest::make_box(9, 8, 7, 1.0, opt, ogden());
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-0.04, 0.04);
    const double* x = m1.reference_positions();
    std::vector<double> y0(3 * m1.size());
    for (std::size_t i = 0; i < m1.size(); ++i) {
      y0[3 * i] = 1.2 * x[3 * i] + 0.1 * x[3 * i + 1] + u(rng);
      y0[3 * i + 1] = 0.95 * x[3 * i + 1] + u(rng);
      y0[3 * i + 2] = x[3 * i + 2] + 0.05 * x[3 * i] + u(rng);
    }
    std::copy(y0.begin(), y0.end(), m1.positions_mut());
    double* y2 = m2.positions_mut();
    for (std::size_t i = 0; i < m1.size(); ++i)
      for (int r = 0; r < 3; ++r)
        y2[3 * i + r] = Q[3 * r] * y0[3 * i] + Q[3 * r + 1] * y0[3 * i + 1] + Q[3 * r + 2] * y0[3 * i + 2] + 5.0 * r;
    m1.compute_forces();
    m2.compute_forces();
    double ferr = 0, fmax = 0;
    for (std::size_t i = 0; i < m1.size(); ++i) {
      const double* f1 = m1.force_density() + 3 * i;
      const double* f2 = m2.force_density() + 3 * i;
      for (int r = 0; r < 3; ++r) {
        ferr = std::max(ferr, std::fabs(Q[3 * r] * f1[0] + Q[3 * r + 1] * f1[1] + Q[3 * r + 2] * f1[2] - f2[r]));
        fmax = std::max(fmax, std::fabs(f1[r]));
      }
    }
    INFO(name(w) << ": force error " << ferr / fmax);
    REQUIRE(fmax > 0.0);
    CHECK(ferr < 1e-10 * fmax);
    CHECK(m2.stabilisation_energy() == Approx(m1.stabilisation_energy()).epsilon(1e-11));
  }
}

TEST_CASE("influence functions: undamped energy is conserved (forces are the energy's derivative)",
          "[pd][influence][energy]") {
  const MaterialParams mp = pdtest::nh(1.0, 5.0);
  for (Influence w : kAll) {
    Options opt;
    opt.influence = w;
    auto m = pdtest::make_box(6, 6, 6, 1.0, opt, mp);
    const double* x = m.reference_positions();
    double* v = m.velocities_mut();
    for (std::size_t i = 0; i < m.size(); ++i) {  // bending + breathing vibration
      v[3 * i] = 0.02 * std::sin(M_PI * x[3 * i + 1] / 6.0);
      v[3 * i + 2] = 0.01 * std::cos(M_PI * x[3 * i + 2] / 6.0);
    }
    const double dt = 0.05 / std::sqrt((mp.kappa + 4.0 * mp.mu / 3.0) / mp.rho);
    m.compute_forces();
    auto total = [&] { return m.kinetic_energy() + m.strain_energy() + m.stabilisation_energy(); };
    const double e0 = total();
    double early = 0.0, late = 0.0, dev = 0.0, es_max = 0.0;
    const int nsteps = 6000, win = 1000;
    for (int n = 0; n < nsteps; ++n) {
      m.step(dt);
      const double e = total();
      dev = std::max(dev, std::fabs(e - e0) / e0);
      es_max = std::max(es_max, m.stabilisation_energy());
      if (n < win) early += e / win;
      if (n >= nsteps - win) late += e / win;
    }
    INFO(name(w) << ": drift " << std::fabs(late - early) / e0 << ", max deviation " << dev
                 << ", largest stabilisation energy " << es_max / e0 << " of the total");
    CHECK(es_max > 1e-6 * e0);  // the stabilisation takes part
    CHECK(std::fabs(late - early) / e0 < 1e-4);
    CHECK(dev < 1e-4);
  }
}

TEST_CASE("influence functions: the zero-energy mode stays bounded", "[pd][influence][stabilisation]") {
  // Checkerboard velocity (-1)^(i+j+k) e_x, F = I at particles with complete families (test_pd_dynamics).
  const int nb = 12;
  const double v0 = 1e-3;
  for (Influence w : kAll) {
    Options opt;
    opt.influence = w;
    auto m = pdtest::make_box(nb, nb, nb, 1.0, opt, pdtest::nh(1.0, 10.0));
    const double* x = m.reference_positions();
    double* v = m.velocities_mut();
    std::vector<double> sign(m.size());
    std::vector<std::size_t> inner;
    const double L[3] = {double(nb), double(nb), double(nb)};
    for (std::size_t i = 0; i < m.size(); ++i) {
      const long p = std::lround(x[3 * i] - 0.5) + std::lround(x[3 * i + 1] - 0.5) + std::lround(x[3 * i + 2] - 0.5);
      sign[i] = p % 2 == 0 ? 1.0 : -1.0;
      v[3 * i] = v0 * sign[i];
      if (pdtest::interior(x + 3 * i, 1.0 * m.horizon(), L)) inner.push_back(i);
    }
    REQUIRE(!inner.empty());
    const double dt = m.stable_dt();
    const int nsteps = 300;
    double amax = 0.0;
    for (int n = 0; n < nsteps; ++n) {
      m.step(dt);
      double a = 0.0;
      for (std::size_t i : inner) a += sign[i] * (m.positions()[3 * i] - x[3 * i]);
      amax = std::max(amax, std::fabs(a / static_cast<double>(inner.size())));
    }
    INFO(name(w) << ": largest mode amplitude " << amax / (v0 * nsteps * dt) << " v0 T");
    CHECK(amax < 0.05 * v0 * nsteps * dt);
  }
}
