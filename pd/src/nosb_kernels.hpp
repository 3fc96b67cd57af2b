#pragma once
// Hot loops of the NOSB step on raw arrays (Peridigm style: free functions, no classes, no virtuals).
//
// The library is built for baseline x86-64. On x86-64 CPUs with AVX2 and FMA, the two bond loops and the
// eigen-solver have SIMD forms (nosb_kernels.cpp, GCC/Clang `target` attribute, chosen at run time with
// __builtin_cpu_supports; TFSI_PD_SIMD=0 in the environment forces the portable loops). In both forms
// every per-particle sum runs in an order fixed by the particle numbering and the families alone (not by
// where a row sits in the CSR arrays), so a distributed run whose particles are numbered in global-id order
// stays bit for bit equal to a serial one. The two forms differ by round-off (FMA contraction; the SIMD pair
// pass visits each bond once and applies it to both ends, see correspondence_forces).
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

// True when the AVX2+FMA forms are used (CPU support, and TFSI_PD_SIMD is not "0"). Decided once.
// (AVX-512 forms with two bonds per 512-bit register were tried: no faster on the Xeon here.)
bool simd_enabled();

// Symmetric 3x3 eigen-decompositions of four matrices at once: cyclic Jacobi as m3::sym_eig (same sweep
// order, rotation and convergence test), each lane rotated only while its own test fails, so a lane's
// result depends on its own matrix alone. A: 4 x 9 row-major; lam: 4 x 3; Q: 4 x 9 (columns: eigenvectors).
void sym_eig4(const double* A, double* lam, double* Q);

// Pass 1: bond stretch against the current positions, irreversible damage update (14)-(15), and the
// damaged-weighted deformation sum N_P = sum_N w mu (Y x xi) V_N of (10). Particles whose bonds changed
// are flagged (their K^-1 must be rebuilt). Nlsum = sum_N w mu (Y x xi) V_N / |xi| (for the
// consistent stabilisation term). Bond factors depend only on the two end positions, so the
// result does not depend on loop order.
// vol (N) and w: as for correspondence_forces (with w = 1 the SIMD forms read V_N from vol instead of
// streaming the per-bond wv, which then equals it bit for bit).
void stretch_damage_deformation(std::size_t n, const std::size_t* off, const std::int32_t* nbr, const double* wv,
                                const double* ilen, double* mu, const double* x, const double* y, const double* s1,
                                const double* s2, const double* vol, const double* w, double* Nsum, double* Nlsum,
                                std::uint8_t* dirty);

// Per-particle record G of the pair pass, stride kGStride = 24 doubles (192 bytes: three cache lines when
// the array is 64-byte aligned, as Model keeps it), 3x3 matrices stored by columns padded to 4 (entry (r, c)
// at 4 c + r) so that one 256-bit load is a column:
//   [ 0, 12): A = (1 - alpha) P_eff K^-1 (9), the padding of column 0 (index kGc = 3) holding
//             c = 9 kappa / (pi delta^4) (0 without stabilisation), that of columns 1, 2 zero;
//   [12, 24): c F, padding zero.
constexpr int kGStride = 24;
constexpr int kGA = 0, kGC = 12, kGc = 3;

// Pass 3: pairwise forces (6) with T = T_c + T_s (8), (11)-(13), per bond
//   w mu V_N [ (A_P + A_N) xi + ((c_P + c_N) Y - (c_P F_P + c_N F_N) xi) / |xi| ]   (vector_form), or with
// the stabilisation along the reference bond exactly as (12), c (xi.z) xi / |xi|^3 (vector_form = false).
// wv = w V_N per bond; vol (N) and w (the influence w(|xi|) per bond, nullptr for w = 1) give the weight
// w V_P of the bond seen from N: the SIMD form of vector_form visits each bond once and applies it to both
// ends (w depends on |xi| only, so it is the same from both ends).
template <bool vector_form>
void correspondence_forces(std::size_t n, const std::size_t* off, const std::int32_t* nbr, const double* wv,
                           const double* ilen, const double* mu, const double* x, const double* y,
                           const double* vol, const double* w, const double* G, const int* motion, double* f);

}  // namespace tfsi::pd::kernels
