#pragma once
// Hot loops of the NOSB step on raw arrays (Peridigm style: free functions, no classes, no virtuals).
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace tfsi::pd::kernels {

// Bilinear bond factor (14) / (49).
inline double bilinear(double s, double s1, double s2) {
  if (s < s1) return 1.0;
  if (s >= s2) return 0.0;
  return (s2 - s) / (s2 - s1);
}

// Pass 1: bond stretch against the current positions, irreversible damage update (14)-(15), and the
// damaged-weighted deformation sum N_P = sum_N w mu (Y x xi) V_N of (10). Particles whose bonds changed
// are flagged (their K^-1 must be rebuilt). Nlsum = sum_N w mu (Y x xi) V_N / |xi| (for the
// consistent stabilisation term). Bond factors depend only on the two end positions, so the
// result does not depend on loop order.
void stretch_damage_deformation(std::size_t n, const std::size_t* off, const std::int32_t* nbr, const double* wv,
                                const double* ilen, double* mu, const double* x, const double* y, const double* s1,
                                const double* s2, double* Nsum, double* Nlsum, std::uint8_t* dirty);

constexpr int kGStride = 20;
// Pass 3: pairwise forces (6) with T = T_c + T_s (8), (11)-(13). G holds per particle (stride 20)
// [A = (1-alpha) P K^-1 (9), c F (9), c = 9 kappa/(pi delta^4) or 0 (1), unused (1)].
// vector_form = false: leading term along the reference bond exactly as (12), c (xi.z) xi / |xi|^3;
// vector_form = true : leading term c z / |xi| (the non-affine vector itself).
template <bool vector_form>
void correspondence_forces(std::size_t n, const std::size_t* off, const std::int32_t* nbr, const double* wv,
                           const double* ilen, const double* mu, const double* x, const double* y,
                           const double* G, const int* motion, double* f);

}  // namespace tfsi::pd::kernels
