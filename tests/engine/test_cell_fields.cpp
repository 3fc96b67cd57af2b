// The fluid side's formulas (engine/coupling: tfsi/coupling/cell_fields.hpp): the B rule over engine ranks, the
// sharpening (58), the forcing coefficient (35), the reaction velocity and the forcing diagnostics.
#include <catch2/catch.hpp>

#include "tfsi/coupling/cell_fields.hpp"

#include <cmath>
#include <vector>

using namespace tfsi::coupling;

TEST_CASE("B rule: numerators add over engine ranks, the largest denominator divides", "[cell_fields]") {
  SolidSums sums(3);
  // Engine rank 0 holds particles in cells 0 and 1; rank 1 in cell 1 (sees fewer voxels there) and 2.
  const long cells0[] = {0, 1};
  const double part0[] = {0.2, 0.2, 0, 0, 1.0,    // cell 0: alpha w 0.2, (alpha u) w (0.2, 0, 0), sum w 1
                          0.3, 0, 0.3, 0, 1.0};   // cell 1
  const long cells1[] = {1, 2};
  const double part1[] = {0.4, 0, -0.4, 0, 0.8,   // cell 1, partial denominator
                          1.5, 0, 0, 3.0, 1.0};   // cell 2: more than full (clamped)
  sums.add(cells0, 2, part0);
  sums.add(cells1, 2, part1);
  std::vector<double> alpha(3), us(9), g(3);
  sums.finish(SharpeningLaw{}, alpha.data(), us.data(), g.data());
  CHECK(alpha[0] == Approx(0.2));
  CHECK(alpha[1] == Approx(0.7));  // (0.3 + 0.4) / max(1, 0.8)
  CHECK(alpha[2] == 1.0);
  CHECK(us[0] == Approx(1.0));     // (alpha u) / alpha
  CHECK(us[4] == Approx((0.3 - 0.4) / 0.7));
  CHECK(us[8] == Approx(2.0));
  CHECK(g == alpha);               // no sharpening
}

TEST_CASE("sharpening (58): g(0) = 0, g(1) = 1, monotone", "[cell_fields]") {
  for (const SharpeningLaw law : {SharpeningLaw{Sharpening::power, 3.0, 0.5}, SharpeningLaw{Sharpening::tanh, 0.1, 0.4},
                                  SharpeningLaw{Sharpening::none, 1.0, 0.5}}) {
    CHECK(law(0.0) == Approx(0.0).margin(1e-15));
    CHECK(law(1.0) == Approx(1.0));
    double last = -1;
    for (double a = 0; a <= 1.0; a += 0.05) {
      CHECK(law(a) >= last);
      last = law(a);
    }
  }
  CHECK(SharpeningLaw{Sharpening::power, 2.0, 0.5}(0.5) == Approx(0.25));
}

TEST_CASE("reaction velocity: (32) over the solid part of a cell is minus the forcing", "[cell_fields]") {
  // One cell of volume V with solid fraction alpha moving at Us; the fluid at U; forcing coefficient c (1/s).
  const double V = 2e-3, alpha = 0.4, dt = 1e-3, c = 300.0, rho = 1000.0;
  const double U[3] = {1.0, -0.5, 0.2}, Us[3] = {0.1, 0.0, 0.0}, cs[1] = {c}, as[1] = {alpha};
  double ur[3];
  reaction_velocity(1, U, Us, cs, as, dt, ur);
  // The engine's (32), rho (u_r - v)/dt over the particles in the cell (volume alpha V, moving at Us) ...
  const double vs[1] = {V};
  const ForcingSums f = forcing_sums(1, U, Us, cs, as, vs);
  for (int k = 0; k < 3; ++k) {
    const double particles = rho * (ur[k] - Us[k]) / dt * alpha * V;
    CHECK(particles == Approx(-rho * f.force[k]));  // ... equals minus the forcing rho f V
  }
  // Cells without solid, or not forced, send U itself.
  const double none[1] = {0.0};
  reaction_velocity(1, U, Us, none, as, dt, ur);
  CHECK(ur[0] == U[0]);
  reaction_velocity(1, U, Us, cs, none, dt, ur);
  CHECK(ur[1] == U[1]);
}

TEST_CASE("forcing coefficient (35) gives U = (1 - g) U* + g U_s", "[cell_fields]") {
  // Row A U = A U* (per unit volume, V = 1) plus the forcing: (A + c) U = A U* + c U_s.
  const double A = 50.0, g = 0.8, Ustar = 2.0, Us = -1.0;
  const double c = forcing_coefficient(g, A, 1.0);
  CHECK((A * Ustar + c * Us) / (A + c) == Approx((1 - g) * Ustar + g * Us));
}

#include "tfsi/coupling/protocol.hpp"

TEST_CASE("wait policy: spin while the job's ranks fit the node's cores, else back off; the environment wins",
          "[protocol]") {
  const WaitPolicy fits = choose_wait_policy(2, 2, nullptr);
  CHECK(fits.spin());
  CHECK(fits.cap_us == 0);
  const WaitPolicy over = choose_wait_policy(3, 2, nullptr);
  CHECK_FALSE(over.spin());
  CHECK(over.cap_us == 1000);
  CHECK(over.description.find("3 ranks of the job on the 2 cores") != std::string::npos);
  const WaitPolicy forced_sleep = choose_wait_policy(2, 16, "250");
  CHECK_FALSE(forced_sleep.spin());
  CHECK(forced_sleep.cap_us == 250);
  const WaitPolicy forced_spin = choose_wait_policy(64, 2, "0");
  CHECK(forced_spin.spin());
  CHECK(choose_wait_policy(2, 2, "").spin());  // an empty variable is no override
}
