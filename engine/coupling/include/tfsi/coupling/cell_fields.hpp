// What the fluid side computes per cell from the engine's answer and its own fields: every formula of the
// coupling that runs in the fluid's program lives here, on flat arrays (3 doubles per vector, interleaved), so
// that the OpenFOAM adapter and the fluid dummy share it and hold none of their own.
#pragma once

#include "tfsi/coupling/protocol.hpp"

#include <cstddef>
#include <vector>

namespace tfsi::coupling {

// Below this fraction of the denominator a cell holds no solid (OpenFOAM's SMALL for double).
constexpr double small_fraction = 1e-15;

// The sharpened forcing weight g(alpha) of eq. (58): alpha^m, or the tanh form with threshold alpha_t and width
// l_w, normalised so that g(0) = 0 and g(1) = 1; `none` gives alpha.
struct SharpeningLaw {
  Sharpening type = Sharpening::none;
  double parameter = 1;   // m (power) or l_w (tanh)
  double threshold = 0.5; // alpha_t (tanh)
  double operator()(double alpha) const;
};
SharpeningLaw sharpening_law(const EngineHello& engine);

// The B rule (37): every engine rank sends, per cell it was given, the numerators sum_j alpha_j w_ij and
// sum_j (alpha u_s)_j w_ij of its own particles and its denominator sum_j w_ij. The numerators add over the
// engine ranks; the denominator is the largest one reported (a rank whose cells do not surround cell i sees
// fewer pMesh voxels there, never more). Then alpha = numerator / denominator (clamped to [0, 1]) and
// U_s = B(B'(v)) / B(B'(1)), the solid's volume-weighted mean velocity in the cell.
class SolidSums {
 public:
  explicit SolidSums(std::size_t n_cells);
  // One engine rank's answer: `partials` holds solid_stride doubles for each of its cells, local ids `cells`.
  void add(const long* cells, std::size_t n, const double* partials);
  // alpha (n_cells), U_s (3 n_cells), g = law(alpha) (n_cells).
  void finish(const SharpeningLaw& law, double* alpha, double* us, double* g) const;
 private:
  std::size_t n_;
  std::vector<double> alpha_n_, mom_n_, denom_;
};

// The direct forcing (35) through the assembled momentum row of cell P: c_P = g/(1 - g) A_P V_P, added to the
// diagonal, with c_P U_s added to the source. g: the forcing weight already capped at g_max < 1.
inline double forcing_coefficient(double g, double A, double V) { return g / (1 - g) * A * V; }

// coupling.solid_force = reaction: the forcing put f_i = c_i (U_s - U) (per unit density, c_i the coefficient
// of (35) over the cell volume) into the fluid of cell i. The engine's (32), rho (I_f->s[u] - v)/dt, summed over
// the particles in the cell gives rho alpha V (u - U_s)/dt (F' o F and B o B' are conservative on the aligned
// pMesh), so u_r = U_s + c dt (U - U_s)/alpha makes the particles feel minus the forcing, -rho f V: Uhlmann's
// (2005) force on the body. Cells without solid, or not forced yet (before the first solve), send U.
void reaction_velocity(std::size_t n, const double* U, const double* Us, const double* c, const double* alpha,
                       double dt, double* u_out);

// After a solve, on this fluid rank (the caller sums over ranks, max for the slip): the slip max |U - U_s| over
// cells with alpha >= 0.999 and their count, and the force and power the direct forcing put into the fluid,
// f_P = c_P (U_s - U) with c the coefficient over the cell volume (per unit density): sum f V, sum (U . f) V;
// and the solid volume sum alpha V.
struct ForcingSums {
  double slip = 0;
  long solid_cells = 0;
  double force[3] = {0, 0, 0};
  double power = 0;
  double solid_volume = 0;
};
ForcingSums forcing_sums(std::size_t n, const double* U, const double* Us, const double* c, const double* alpha,
                         const double* V);

}  // namespace tfsi::coupling
