#include "nosb_kernels.hpp"

#include "tfsi/pd/mat3.hpp"

#include <cstdlib>
#include <cstring>

#if (defined(__GNUC__) || defined(__clang__)) && defined(__x86_64__)
#include <immintrin.h>
#define TFSI_PD_X86_SIMD 1
#endif

namespace tfsi::pd::kernels {

namespace {

// ---- portable loops -------------------------------------------------------------------------------

void stretch_damage_deformation_scalar(std::size_t n, const std::size_t* __restrict off,
                                       const std::int32_t* __restrict nbr, const double* __restrict wv,
                                       const double* __restrict ilen, double* __restrict mu,
                                       const double* __restrict x, const double* __restrict y,
                                       const double* __restrict s1, const double* __restrict s2,
                                       double* __restrict Nsum, double* __restrict Nlsum,
                                       std::uint8_t* __restrict dirty) {
  for (std::size_t i = 0; i < n; ++i) {
    const double xi0 = x[3 * i], xi1 = x[3 * i + 1], xi2 = x[3 * i + 2];
    const double yi0 = y[3 * i], yi1 = y[3 * i + 1], yi2 = y[3 * i + 2];
    const double s1i = s1[i], s2i = s2[i];
    double n00 = 0, n01 = 0, n02 = 0, n10 = 0, n11 = 0, n12 = 0, n20 = 0, n21 = 0, n22 = 0;
    double l00 = 0, l01 = 0, l02 = 0, l10 = 0, l11 = 0, l12 = 0, l20 = 0, l21 = 0, l22 = 0;
    std::uint8_t changed = 0;
    for (std::size_t b = off[i]; b < off[i + 1]; ++b) {
      const std::size_t j = static_cast<std::size_t>(nbr[b]);
      const double e0 = x[3 * j] - xi0, e1 = x[3 * j + 1] - xi1, e2 = x[3 * j + 2] - xi2;
      const double Y0 = y[3 * j] - yi0, Y1 = y[3 * j + 1] - yi1, Y2 = y[3 * j + 2] - yi2;
      double m = mu[b];
      const double il = ilen[b];
      const double s2b = (Y0 * Y0 + Y1 * Y1 + Y2 * Y2) * il * il;  // squared bond stretch (14)
      const double a1 = s1i < s1[j] ? s1i : s1[j];
      if (s2b >= a1 * a1 && m > 0.0) {  // rare branch: bond in its softening range
        const double a2 = s2i < s2[j] ? s2i : s2[j];
        const double mn = bilinear(std::sqrt(s2b), a1, a2);
        if (mn < m) {  // (15): never heals
          m = mn;
          mu[b] = m;
          changed = 1;
        }
      }
      const double c = wv[b] * m;
      n00 += c * Y0 * e0; n01 += c * Y0 * e1; n02 += c * Y0 * e2;
      n10 += c * Y1 * e0; n11 += c * Y1 * e1; n12 += c * Y1 * e2;
      n20 += c * Y2 * e0; n21 += c * Y2 * e1; n22 += c * Y2 * e2;
      const double cl = c * il;
      l00 += cl * Y0 * e0; l01 += cl * Y0 * e1; l02 += cl * Y0 * e2;
      l10 += cl * Y1 * e0; l11 += cl * Y1 * e1; l12 += cl * Y1 * e2;
      l20 += cl * Y2 * e0; l21 += cl * Y2 * e1; l22 += cl * Y2 * e2;
    }
    double* N = Nsum + 9 * i;
    N[0] = n00; N[1] = n01; N[2] = n02; N[3] = n10; N[4] = n11; N[5] = n12; N[6] = n20; N[7] = n21; N[8] = n22;
    double* Nl = Nlsum + 9 * i;
    Nl[0] = l00; Nl[1] = l01; Nl[2] = l02; Nl[3] = l10; Nl[4] = l11; Nl[5] = l12; Nl[6] = l20; Nl[7] = l21; Nl[8] = l22;
    if (changed) dirty[i] = 1;
  }
}

template <bool vector_form>
void correspondence_forces_scalar(std::size_t n, const std::size_t* __restrict off, const std::int32_t* __restrict nbr,
                                  const double* __restrict wv, const double* __restrict ilen,
                                  const double* __restrict mu, const double* __restrict x,
                                  const double* __restrict y, const double* __restrict G,
                                  const int* __restrict motion, double* __restrict f) {
  // entry (r, c) of the A / cF columns of a G record
#define TFSI_A(g, r, c) (g)[kGA + 4 * (c) + (r)]
#define TFSI_C(g, r, c) (g)[kGC + 4 * (c) + (r)]
  for (std::size_t i = 0; i < n; ++i) {
    if (motion[i] >= 0) {  // prescribed motion: no force computation
      f[3 * i] = f[3 * i + 1] = f[3 * i + 2] = 0.0;
      continue;
    }
    const double xi0 = x[3 * i], xi1 = x[3 * i + 1], xi2 = x[3 * i + 2];
    const double yi0 = y[3 * i], yi1 = y[3 * i + 1], yi2 = y[3 * i + 2];
    const double* Gi = G + kGStride * i;
    double f0 = 0, f1 = 0, f2 = 0;
    for (std::size_t b = off[i]; b < off[i + 1]; ++b) {
      const std::size_t j = static_cast<std::size_t>(nbr[b]);
      const double* Gj = G + kGStride * j;
      const double e0 = x[3 * j] - xi0, e1 = x[3 * j + 1] - xi1, e2 = x[3 * j + 2] - xi2;
      const double Y0 = y[3 * j] - yi0, Y1 = y[3 * j + 1] - yi1, Y2 = y[3 * j + 2] - yi2;
      // (A_P + A_N) xi = T_c[x_P]<xi> - T_c[x_N]<-xi> of (8) (the weight w mu is common to both)
      double t[3], z[3];
      const double cs = Gi[kGc] + Gj[kGc];
      for (int r = 0; r < 3; ++r) {
        t[r] = (TFSI_A(Gi, r, 0) + TFSI_A(Gj, r, 0)) * e0 + (TFSI_A(Gi, r, 1) + TFSI_A(Gj, r, 1)) * e1 +
               (TFSI_A(Gi, r, 2) + TFSI_A(Gj, r, 2)) * e2;
        // stabilisation (12)-(13), z = Y - F xi at both ends: (c_P + c_N) Y - (c_P F_P + c_N F_N) xi
        z[r] = cs * (r == 0 ? Y0 : r == 1 ? Y1 : Y2) -
               ((TFSI_C(Gi, r, 0) + TFSI_C(Gj, r, 0)) * e0 + (TFSI_C(Gi, r, 1) + TFSI_C(Gj, r, 1)) * e1 +
                (TFSI_C(Gi, r, 2) + TFSI_C(Gj, r, 2)) * e2);
      }
      const double il = ilen[b];
      const double c = wv[b] * mu[b];
      if constexpr (vector_form) {
        f0 += c * (t[0] + z[0] * il);  // c z / |xi|
        f1 += c * (t[1] + z[1] * il);
        f2 += c * (t[2] + z[2] * il);
      } else {
        const double st = (z[0] * e0 + z[1] * e1 + z[2] * e2) * il * il * il;  // (xi . z) / |xi|^3 along xi
        f0 += c * (t[0] + st * e0);
        f1 += c * (t[1] + st * e1);
        f2 += c * (t[2] + st * e2);
      }
    }
    f[3 * i] = f0;
    f[3 * i + 1] = f1;
    f[3 * i + 2] = f2;
  }
#undef TFSI_A
#undef TFSI_C
}

#ifdef TFSI_PD_X86_SIMD
// ---- AVX2 + FMA forms (selected at run time) ---------------------------------------------------------
// One bond at a time, its 3-vectors in one 256-bit register (4th lane masked off on load, so nothing past
// an array is read): the order of every sum over a family is the CSR order, as in the portable loops.

// Bond pass, one particle's row at a time, one bond after the other in CSR order (as the portable loop);
// N and Nl are summed by rows, row r += Y_r (w V mu xi) and Y_r (w V mu xi / |xi|).
// const_w: influence w = 1, so w V_N is V_N (the per-bond wv array, equal to it bit for bit, is not streamed).
template <bool const_w>
__attribute__((target("avx2,fma"))) void stretch_damage_deformation_avx2(
    std::size_t n, const std::size_t* __restrict off, const std::int32_t* __restrict nbr, const double* __restrict wv,
    const double* __restrict ilen, double* __restrict mu, const double* __restrict x, const double* __restrict y,
    const double* __restrict s1, const double* __restrict s2, const double* __restrict vol, double* __restrict Nsum,
    double* __restrict Nlsum, std::uint8_t* __restrict dirty) {
  const __m256i m3 = _mm256_setr_epi64x(-1, -1, -1, 0);
  // Every bond's s1 is at least the smallest s1 of all: bonds below it are not looked at further.
  double s1min = 1e300;
  for (std::size_t i = 0; i < n; ++i) s1min = s1[i] < s1min ? s1[i] : s1min;
  const double s1min2 = s1min * s1min;
  for (std::size_t i = 0; i < n; ++i) {
    const __m256d xi = _mm256_maskload_pd(x + 3 * i, m3);
    const __m256d by0 = _mm256_set1_pd(y[3 * i]), by1 = _mm256_set1_pd(y[3 * i + 1]), by2 = _mm256_set1_pd(y[3 * i + 2]);
    const double s1i = s1[i], s2i = s2[i];
    // row r of N = sum c Y_r xi, of Nl = sum c Y_r xi / |xi|
    __m256d n0 = _mm256_setzero_pd(), n1 = _mm256_setzero_pd(), n2 = _mm256_setzero_pd();
    __m256d l0 = _mm256_setzero_pd(), l1 = _mm256_setzero_pd(), l2 = _mm256_setzero_pd();
    std::uint8_t changed = 0;
    const std::size_t bend = off[i + 1];
    for (std::size_t b = off[i]; b < bend; ++b) {
      const std::size_t j = static_cast<std::size_t>(nbr[b]);
      const double* yj = y + 3 * j;
      const __m256d Yb0 = _mm256_sub_pd(_mm256_broadcast_sd(yj), by0);  // Y_r in every lane
      const __m256d Yb1 = _mm256_sub_pd(_mm256_broadcast_sd(yj + 1), by1);
      const __m256d Yb2 = _mm256_sub_pd(_mm256_broadcast_sd(yj + 2), by2);
      const __m256d vil = _mm256_broadcast_sd(ilen + b);
      // squared bond stretch (14), the same from either end of the bond (Y changes sign only)
      const __m256d y2 = _mm256_fmadd_pd(Yb2, Yb2, _mm256_fmadd_pd(Yb1, Yb1, _mm256_mul_pd(Yb0, Yb0)));
      const double s2b = _mm256_cvtsd_f64(_mm256_mul_pd(_mm256_mul_pd(y2, vil), vil));
      double m = mu[b];
      if (s2b >= s1min2) {
        const double a1 = s1i < s1[j] ? s1i : s1[j];
        if (s2b >= a1 * a1 && m > 0.0) {  // rare branch: bond in its softening range
          const double a2 = s2i < s2[j] ? s2i : s2[j];
          const double s = __builtin_sqrt(s2b);
          const double mn = s < a1 ? 1.0 : (s >= a2 ? 0.0 : (a2 - s) / (a2 - a1));  // bilinear (14)
          if (mn < m) {  // (15): never heals
            m = mn;
            mu[b] = m;
            changed = 1;
          }
        }
      }
      const __m256d e = _mm256_sub_pd(_mm256_maskload_pd(x + 3 * j, m3), xi);
      const __m256d ce = _mm256_mul_pd(_mm256_set1_pd((const_w ? vol[j] : wv[b]) * m), e);
      const __m256d cle = _mm256_mul_pd(vil, ce);
      n0 = _mm256_fmadd_pd(Yb0, ce, n0);
      n1 = _mm256_fmadd_pd(Yb1, ce, n1);
      n2 = _mm256_fmadd_pd(Yb2, ce, n2);
      l0 = _mm256_fmadd_pd(Yb0, cle, l0);
      l1 = _mm256_fmadd_pd(Yb1, cle, l1);
      l2 = _mm256_fmadd_pd(Yb2, cle, l2);
    }
    double* N = Nsum + 9 * i;
    double* Nl = Nlsum + 9 * i;
    _mm256_maskstore_pd(N, m3, n0);
    _mm256_maskstore_pd(N + 3, m3, n1);
    _mm256_maskstore_pd(N + 6, m3, n2);
    _mm256_maskstore_pd(Nl, m3, l0);
    _mm256_maskstore_pd(Nl + 3, m3, l1);
    _mm256_maskstore_pd(Nl + 6, m3, l2);
    if (changed) dirty[i] = 1;
  }
}

// Pair pass over each bond once (j > i, the upper part of the sorted CSR row), Newton's third law: the
// bracket g of (6) is odd under P <-> N (xi, Y change sign), so f_P += w V_N mu g and f_N -= w V_P mu g.
// f_N receives its terms from the rows P < N in increasing P, then its own row's sum, so every sum runs
// in an order fixed by the numbering alone (a distributed run with global-id-ordered particles and
// complete families of the owned ones gives the same bits).
template <bool const_w>
__attribute__((target("avx2,fma"))) void correspondence_forces_avx2(
    std::size_t n, const std::size_t* __restrict off, const std::int32_t* __restrict nbr, const double* __restrict wv,
    const double* __restrict ilen, const double* __restrict mu, const double* __restrict x,
    const double* __restrict y, const double* __restrict vol, const double* __restrict wb, const double* __restrict G,
    const int* __restrict motion, double* __restrict f) {
  const __m256i m3 = _mm256_setr_epi64x(-1, -1, -1, 0);
  for (std::size_t k = 0; k < 3 * n; ++k) f[k] = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double* Gi = G + kGStride * i;
    const __m256d A0 = _mm256_loadu_pd(Gi + kGA), A1 = _mm256_loadu_pd(Gi + kGA + 4), A2 = _mm256_loadu_pd(Gi + kGA + 8);
    const __m256d C0 = _mm256_loadu_pd(Gi + kGC), C1 = _mm256_loadu_pd(Gi + kGC + 4), C2 = _mm256_loadu_pd(Gi + kGC + 8);
    const __m256d xi = _mm256_maskload_pd(x + 3 * i, m3);
    const __m256d yi = _mm256_maskload_pd(y + 3 * i, m3);
    const __m256d vi = _mm256_set1_pd(vol[i]);
    __m256d acc = _mm256_setzero_pd();
    // first bond of the row with j > i (rows are sorted by neighbour)
    std::size_t lo = off[i], hi = off[i + 1];
    while (lo < hi) {
      const std::size_t mid = lo + (hi - lo) / 2;
      if (static_cast<std::size_t>(nbr[mid]) <= i) lo = mid + 1; else hi = mid;
    }
    const std::size_t bend = off[i + 1];
    for (std::size_t b = lo; b < bend; ++b) {
      const std::size_t j = static_cast<std::size_t>(nbr[b]);
      const double* Gj = G + kGStride * j;
      const __m256d ev = _mm256_sub_pd(_mm256_maskload_pd(x + 3 * j, m3), xi);
      const __m256d Yv = _mm256_sub_pd(_mm256_maskload_pd(y + 3 * j, m3), yi);
      const __m256d e0 = _mm256_permute4x64_pd(ev, 0x00);
      const __m256d e1 = _mm256_permute4x64_pd(ev, 0x55);
      const __m256d e2 = _mm256_permute4x64_pd(ev, 0xAA);
      // (A_P + A_N) xi; lane 3 of the first column sum is c_P + c_N (its lane-3 products are never used)
      const __m256d As0 = _mm256_add_pd(A0, _mm256_loadu_pd(Gj + kGA));
      const __m256d cs = _mm256_permute4x64_pd(As0, 0xFF);
      __m256d t = _mm256_mul_pd(As0, e0);
      t = _mm256_fmadd_pd(_mm256_add_pd(A1, _mm256_loadu_pd(Gj + kGA + 4)), e1, t);
      t = _mm256_fmadd_pd(_mm256_add_pd(A2, _mm256_loadu_pd(Gj + kGA + 8)), e2, t);
      // (c_P F_P + c_N F_N) xi
      __m256d u = _mm256_mul_pd(_mm256_add_pd(C0, _mm256_loadu_pd(Gj + kGC)), e0);
      u = _mm256_fmadd_pd(_mm256_add_pd(C1, _mm256_loadu_pd(Gj + kGC + 4)), e1, u);
      u = _mm256_fmadd_pd(_mm256_add_pd(C2, _mm256_loadu_pd(Gj + kGC + 8)), e2, u);
      const __m256d w = _mm256_fmsub_pd(cs, Yv, u);
      const __m256d il = _mm256_broadcast_sd(ilen + b);
      const __m256d g = _mm256_fmadd_pd(il, w, t);  // the bracket of (6)
      const __m256d m = _mm256_broadcast_sd(mu + b);
      acc = _mm256_fmadd_pd(_mm256_mul_pd(_mm256_broadcast_sd(const_w ? vol + j : wv + b), m), g, acc);
      // w V_P mu of the bond seen from N (w = 1: V_P mu)
      const __m256d cji = const_w ? _mm256_mul_pd(vi, m) : _mm256_mul_pd(_mm256_broadcast_sd(wb + b), _mm256_mul_pd(vi, m));
      double* fj = f + 3 * j;  // f_N -= w V_P mu g: x, y as one 128-bit pair, z alone
      const __m128d cj = _mm256_castpd256_pd128(cji);
      _mm_storeu_pd(fj, _mm_fnmadd_pd(cj, _mm256_castpd256_pd128(g), _mm_loadu_pd(fj)));
      _mm_store_sd(fj + 2, _mm_fnmadd_sd(cj, _mm256_extractf128_pd(g, 1), _mm_load_sd(fj + 2)));
    }
    alignas(32) double av[4];
    _mm256_store_pd(av, acc);
    f[3 * i] += av[0];
    f[3 * i + 1] += av[1];
    f[3 * i + 2] += av[2];
  }
  for (std::size_t i = 0; i < n; ++i)
    if (motion[i] >= 0) f[3 * i] = f[3 * i + 1] = f[3 * i + 2] = 0.0;  // prescribed motion: no force
}

// One Jacobi rotation in the plane (p, r) of four symmetric matrices (k: the third index), in the lanes of
// `active` whose a_pr is not zero; the other lanes keep their values.
struct Eig4 {
  __m256d a00, a11, a22, a01, a02, a12;
  __m256d q[3][3];
};

__attribute__((target("avx2,fma"))) inline void jacobi_rotate4(__m256d& app, __m256d& arr, __m256d& apr, __m256d& akp,
                                                               __m256d& akr, __m256d (&q)[3][3], int p, int r,
                                                               __m256d active) {
  const __m256d zero = _mm256_setzero_pd();
  const __m256d m = _mm256_and_pd(active, _mm256_cmp_pd(apr, zero, _CMP_NEQ_OQ));
  if (_mm256_movemask_pd(m) == 0) return;
  const __m256d sign = _mm256_set1_pd(-0.0);
  // d = (a_rr - a_pp) / 2, h = |d| + sqrt(d^2 + a_pr^2), c = h / sqrt(h^2 + a_pr^2), s = sgn(d) a_pr / sqrt(..)
  const __m256d d = _mm256_mul_pd(_mm256_set1_pd(0.5), _mm256_sub_pd(arr, app));
  const __m256d h = _mm256_add_pd(_mm256_andnot_pd(sign, d), _mm256_sqrt_pd(_mm256_fmadd_pd(apr, apr, _mm256_mul_pd(d, d))));
  const __m256d inv = _mm256_div_pd(_mm256_set1_pd(1.0), _mm256_sqrt_pd(_mm256_fmadd_pd(apr, apr, _mm256_mul_pd(h, h))));
  const __m256d sapr = _mm256_blendv_pd(_mm256_xor_pd(apr, sign), apr, _mm256_cmp_pd(d, zero, _CMP_GE_OQ));
  const __m256d c = _mm256_mul_pd(h, inv), s = _mm256_mul_pd(sapr, inv);
  const __m256d t = _mm256_div_pd(sapr, h);  // tan of the angle
  const __m256d tapr = _mm256_mul_pd(t, apr);
  app = _mm256_blendv_pd(app, _mm256_sub_pd(app, tapr), m);
  arr = _mm256_blendv_pd(arr, _mm256_add_pd(arr, tapr), m);
  apr = _mm256_blendv_pd(apr, zero, m);
  const __m256d kp = _mm256_fmsub_pd(c, akp, _mm256_mul_pd(s, akr));
  const __m256d kr = _mm256_fmadd_pd(s, akp, _mm256_mul_pd(c, akr));
  akp = _mm256_blendv_pd(akp, kp, m);
  akr = _mm256_blendv_pd(akr, kr, m);
  for (int k = 0; k < 3; ++k) {
    const __m256d qkp = q[k][p], qkr = q[k][r];
    q[k][p] = _mm256_blendv_pd(qkp, _mm256_fmsub_pd(c, qkp, _mm256_mul_pd(s, qkr)), m);
    q[k][r] = _mm256_blendv_pd(qkr, _mm256_fmadd_pd(s, qkp, _mm256_mul_pd(c, qkr)), m);
  }
}

__attribute__((target("avx2,fma"))) void sym_eig4_avx2(const double* A, double* lam, double* Q) {
#define TFSI_COL(k) _mm256_setr_pd(A[k], A[9 + (k)], A[18 + (k)], A[27 + (k)])
  Eig4 e;
  e.a00 = TFSI_COL(0);
  e.a11 = TFSI_COL(4);
  e.a22 = TFSI_COL(8);
  e.a01 = TFSI_COL(1);
  e.a02 = TFSI_COL(2);
  e.a12 = TFSI_COL(5);
#undef TFSI_COL
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) e.q[i][j] = _mm256_set1_pd(i == j ? 1.0 : 0.0);
  __m256d active = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  const __m256d tol = _mm256_set1_pd(1e-32), zero = _mm256_setzero_pd();
  for (int sweep = 0; sweep < 30; ++sweep) {
    const __m256d off = _mm256_fmadd_pd(e.a12, e.a12, _mm256_fmadd_pd(e.a02, e.a02, _mm256_mul_pd(e.a01, e.a01)));
    const __m256d diag = _mm256_fmadd_pd(e.a22, e.a22, _mm256_fmadd_pd(e.a11, e.a11, _mm256_mul_pd(e.a00, e.a00)));
    const __m256d done = _mm256_or_pd(_mm256_cmp_pd(off, _mm256_mul_pd(tol, diag), _CMP_LE_OQ),
                                      _mm256_cmp_pd(off, zero, _CMP_EQ_OQ));
    active = _mm256_andnot_pd(done, active);
    if (_mm256_movemask_pd(active) == 0) break;
    jacobi_rotate4(e.a00, e.a11, e.a01, e.a02, e.a12, e.q, 0, 1, active);  // (p, r) = (0, 1), k = 2
    jacobi_rotate4(e.a00, e.a22, e.a02, e.a01, e.a12, e.q, 0, 2, active);  // (0, 2), k = 1
    jacobi_rotate4(e.a11, e.a22, e.a12, e.a01, e.a02, e.q, 1, 2, active);  // (1, 2), k = 0
  }
  alignas(32) double t[4];
  const __m256d dg[3] = {e.a00, e.a11, e.a22};
  for (int i = 0; i < 3; ++i) {
    _mm256_store_pd(t, dg[i]);
    for (int l = 0; l < 4; ++l) lam[3 * l + i] = t[l];
  }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      _mm256_store_pd(t, e.q[i][j]);
      for (int l = 0; l < 4; ++l) Q[9 * l + 3 * i + j] = t[l];
    }
}

bool cpu_has_avx2_fma() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}
#endif

}  // namespace

bool simd_enabled() {
#ifdef TFSI_PD_X86_SIMD
  static const bool on = [] {
    const char* e = std::getenv("TFSI_PD_SIMD");
    if (e && std::strcmp(e, "0") == 0) return false;
    return cpu_has_avx2_fma();
  }();
  return on;
#else
  return false;
#endif
}

void sym_eig4(const double* A, double* lam, double* Q) {
#ifdef TFSI_PD_X86_SIMD
  if (simd_enabled()) return sym_eig4_avx2(A, lam, Q);
#endif
  for (int l = 0; l < 4; ++l) m3::sym_eig(A + 9 * l, lam + 3 * l, Q + 9 * l);
}

void stretch_damage_deformation(std::size_t n, const std::size_t* off, const std::int32_t* nbr, const double* wv,
                                const double* ilen, double* mu, const double* x, const double* y, const double* s1,
                                const double* s2, const double* vol, const double* w, double* Nsum, double* Nlsum,
                                std::uint8_t* dirty) {
#ifdef TFSI_PD_X86_SIMD
  if (simd_enabled()) {
    if (w)
      return stretch_damage_deformation_avx2<false>(n, off, nbr, wv, ilen, mu, x, y, s1, s2, vol, Nsum, Nlsum, dirty);
    return stretch_damage_deformation_avx2<true>(n, off, nbr, wv, ilen, mu, x, y, s1, s2, vol, Nsum, Nlsum, dirty);
  }
#else
  (void)vol;
  (void)w;
#endif
  stretch_damage_deformation_scalar(n, off, nbr, wv, ilen, mu, x, y, s1, s2, Nsum, Nlsum, dirty);
}

template <bool vector_form>
void correspondence_forces(std::size_t n, const std::size_t* off, const std::int32_t* nbr, const double* wv,
                           const double* ilen, const double* mu, const double* x, const double* y,
                           const double* vol, const double* w, const double* G, const int* motion, double* f) {
#ifdef TFSI_PD_X86_SIMD
  if constexpr (vector_form)
    if (simd_enabled()) {
      if (w) return correspondence_forces_avx2<false>(n, off, nbr, wv, ilen, mu, x, y, vol, w, G, motion, f);
      return correspondence_forces_avx2<true>(n, off, nbr, wv, ilen, mu, x, y, vol, w, G, motion, f);
    }
#else
  (void)vol;
  (void)w;
#endif
  correspondence_forces_scalar<vector_form>(n, off, nbr, wv, ilen, mu, x, y, G, motion, f);
}

template void correspondence_forces<true>(std::size_t, const std::size_t*, const std::int32_t*, const double*,
                                          const double*, const double*, const double*, const double*, const double*,
                                          const double*, const double*, const int*, double*);
template void correspondence_forces<false>(std::size_t, const std::size_t*, const std::int32_t*, const double*,
                                           const double*, const double*, const double*, const double*, const double*,
                                           const double*, const double*, const int*, double*);

}  // namespace tfsi::pd::kernels
