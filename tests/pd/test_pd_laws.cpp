// Step 2a: constitutive laws against the reference uniaxial-tension samples, P = dW/dF, objectivity.
#include <catch2/catch.hpp>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "pd_test_util.hpp"
#include "tfsi/pd/laws.hpp"
#include "tfsi/pd/mat3.hpp"

using namespace tfsi::pd;

namespace {
struct Row {
  double mu, beta, kappa, lam, lt, J, P;
};
std::vector<Row> read_samples() {
  std::ifstream in(std::string(TFSI_REFERENCE_DIR) + "/pd_uniaxial_tension_samples.csv");
  REQUIRE(in.good());
  std::vector<Row> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 'm') continue;
    std::stringstream ss(line);
    Row r{};
    char c;
    ss >> r.mu >> c >> r.beta >> c >> r.kappa >> c >> r.lam >> c >> r.lt >> c >> r.J >> c >> r.P;
    rows.push_back(r);
  }
  return rows;
}
}  // namespace

TEST_CASE("Ogden (45) reproduces the reference uniaxial-tension samples", "[pd][laws]") {
  const auto rows = read_samples();
  REQUIRE(rows.size() >= 30);
  for (const Row& r : rows) {
    const double F[9] = {r.lam, 0, 0, 0, r.lt, 0, 0, 0, r.lt};
    double P[9];
    first_piola(Law::Ogden, F, r.mu, r.beta, r.kappa, P);
    const double scale = std::max(1e-3, std::fabs(r.P));
    INFO("mu " << r.mu << " beta " << r.beta << " kappa " << r.kappa << " lambda " << r.lam);
    // the CSV gives lambda_t to 10 digits: P22 vanishes to that accuracy times the bulk modulus
    CHECK(std::fabs(P[0] - r.P) < 1e-6 * scale + 1e-8 * r.kappa);
    CHECK(std::fabs(P[4]) < 1e-8 * r.kappa + 1e-6);
    // our own bisection agrees with the CSV lateral stretch
    double lt = 0.0;
    if (r.mu * r.beta > 0.0) {
      const double Pa = pdtest::uniaxial_P(Law::Ogden, r.mu, r.beta, r.kappa, r.lam, &lt);
      CHECK(lt == Approx(r.lt).epsilon(1e-8));
      CHECK(std::fabs(Pa - r.P) < 1e-7 * scale);
    }
    if (r.beta == 2.0) {  // neo-Hookean is Ogden with beta = 2
      double Pn[9];
      first_piola(Law::NeoHookean, F, r.mu, 2.0, r.kappa, Pn);
      CHECK(std::fabs(Pn[0] - r.P) < 1e-6 * scale + 1e-8 * r.kappa);
    }
  }
}

TEST_CASE("first Piola stress is the derivative of the strain energy, and objective", "[pd][laws]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.25, 0.25);
  for (auto law : {Law::Ogden, Law::NeoHookean, Law::StVenantKirchhoff}) {
    for (int t = 0; t < 20; ++t) {
      double F[9];
      for (int k = 0; k < 9; ++k) F[k] = (k % 4 == 0 ? 1.0 : 0.0) + u(rng);
      if (m3::det(F) < 0.3) continue;
      const double mu = 1.3, beta = law == Law::Ogden ? 7.0 : 2.0, kappa = 9.0;
      double P[9];
      first_piola(law, F, mu, beta, kappa, P);
      const double h = 1e-6;
      for (int k = 0; k < 9; ++k) {
        double Fp[9], Fm[9];
        std::copy(F, F + 9, Fp);
        std::copy(F, F + 9, Fm);
        Fp[k] += h;
        Fm[k] -= h;
        const double d = (strain_energy_density(law, Fp, mu, beta, kappa) - strain_energy_density(law, Fm, mu, beta, kappa)) / (2 * h);
        INFO("law " << static_cast<int>(law) << " component " << k);
        CHECK(d == Approx(P[k]).margin(1e-6 * (1.0 + std::fabs(P[k]))));
      }
      // P(Q F) = Q P(F) for a rotation Q
      const double a = 0.7, c = std::cos(a), s = std::sin(a);
      const double Q[9] = {c, -s, 0, s * 0.6, c * 0.6, -0.8, s * 0.8, c * 0.8, 0.6};
      double QF[9], PQ[9], QP[9];
      m3::mul(Q, F, QF);
      first_piola(law, QF, mu, beta, kappa, PQ);
      m3::mul(Q, P, QP);
      for (int k = 0; k < 9; ++k) CHECK(PQ[k] == Approx(QP[k]).margin(1e-12 * 10));
    }
  }
}

TEST_CASE("small-strain moduli of the laws", "[pd][laws]") {
  // Ogden small-strain shear modulus is mu*beta/2 (EQUATIONS.md); clot values give E ~ 3.6 kPa.
  const double eps = 1e-7;
  const double G = 0.5 * 360.0 * 7.0, K = 1e4;
  const double Pa = pdtest::uniaxial_P(Law::Ogden, 360.0, 7.0, K, 1.0 + eps);
  const double E = 9.0 * K * G / (3.0 * K + G);
  CHECK(Pa / eps == Approx(E).epsilon(1e-5));
  CHECK(E == Approx(3.6e3).epsilon(0.02));
  double F[9] = {1 + eps, 0, 0, 0, 1, 0, 0, 0, 1}, P[9];
  first_piola(Law::StVenantKirchhoff, F, G, 0.0, K, P);
  CHECK(P[0] / eps == Approx(K + 4.0 * G / 3.0).epsilon(1e-5));
}
