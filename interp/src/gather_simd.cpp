// Runtime-dispatched SIMD forms of the 3-component CSR gather (F (36) and B (37) of vector fields).
// The library is built for baseline x86-64; the AVX2+FMA kernel below is compiled with a GCC/Clang
// `target` attribute and chosen at run time with __builtin_cpu_supports, so the same binary runs on
// any x86-64 CPU (and on other architectures the portable loop of gather_kernels.hpp is used).
//
// Why it helps: the portable loop does, per non-zero, three scalar loads of the input vector and three
// scalar multiply-adds; that is no longer bandwidth-bound (12 bytes of index and weight per entry feed
// 3 flops). Here one masked 256-bit load fetches x, y, z of the input entry (the fourth lane is masked
// off, so nothing past the array is read), one broadcast of the weight and one FMA accumulate it.
#include <atomic>
#include <cstdint>
#include <cstdlib>

#include "gather_kernels.hpp"

#if (defined(__GNUC__) || defined(__clang__)) && defined(__x86_64__)
#include <immintrin.h>
#define TFSI_INTERP_X86_SIMD 1
#endif

namespace tfsi::interp {

namespace detail {

#ifdef TFSI_INTERP_X86_SIMD
namespace {

__attribute__((target("avx2,fma"))) void csr_gather3_avx2(const std::int64_t* ptr, const index_t* col,
                                                          const double* w, index_t nrows, const double* in,
                                                          double* out) {
  const __m256i xyz = _mm256_setr_epi64x(-1, -1, -1, 0);
  for (index_t r = 0; r < nrows; ++r) {
    // Four partial sums (as the portable loop) hide the FMA latency on rows of tens of entries.
    __m256d a0 = _mm256_setzero_pd(), a1 = _mm256_setzero_pd(), a2 = _mm256_setzero_pd(),
            a3 = _mm256_setzero_pd();
    std::int64_t k = ptr[r];
    const std::int64_t end = ptr[r + 1];
    for (; k + 4 <= end; k += 4) {
      a0 = _mm256_fmadd_pd(_mm256_broadcast_sd(w + k), _mm256_maskload_pd(in + std::int64_t(col[k]) * 3, xyz), a0);
      a1 = _mm256_fmadd_pd(_mm256_broadcast_sd(w + k + 1),
                           _mm256_maskload_pd(in + std::int64_t(col[k + 1]) * 3, xyz), a1);
      a2 = _mm256_fmadd_pd(_mm256_broadcast_sd(w + k + 2),
                           _mm256_maskload_pd(in + std::int64_t(col[k + 2]) * 3, xyz), a2);
      a3 = _mm256_fmadd_pd(_mm256_broadcast_sd(w + k + 3),
                           _mm256_maskload_pd(in + std::int64_t(col[k + 3]) * 3, xyz), a3);
    }
    for (; k < end; ++k)
      a0 = _mm256_fmadd_pd(_mm256_broadcast_sd(w + k), _mm256_maskload_pd(in + std::int64_t(col[k]) * 3, xyz), a0);
    const __m256d s = _mm256_add_pd(_mm256_add_pd(a0, a1), _mm256_add_pd(a2, a3));
    double* y = out + std::int64_t(r) * 3;
    _mm_storeu_pd(y, _mm256_castpd256_pd128(s));
    _mm_store_sd(y + 2, _mm256_extractf128_pd(s, 1));
  }
}

bool cpu_has_avx2_fma() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}

}  // namespace
#endif

namespace {
// -1: not decided yet; 0: portable loops; 1: SIMD where the CPU supports it.
std::atomic<int>& simd_setting() {
  static std::atomic<int> s{-1};
  return s;
}
}  // namespace

bool simd_available() {
#ifdef TFSI_INTERP_X86_SIMD
  static const bool has = cpu_has_avx2_fma();
  return has;
#else
  return false;
#endif
}

bool simd_active() {
  int s = simd_setting().load(std::memory_order_relaxed);
  if (s < 0) {
    // TFSI_INTERP_SIMD=0 selects the portable loops (for comparisons); default: SIMD where available.
    const char* env = std::getenv("TFSI_INTERP_SIMD");
    s = (env && env[0] == '0') ? 0 : 1;
    simd_setting().store(s, std::memory_order_relaxed);
  }
  return s == 1 && simd_available();
}

bool csr_gather3_simd(const std::int64_t* ptr, const index_t* col, const double* w, index_t nrows, const double* in,
                      double* out) {
#ifdef TFSI_INTERP_X86_SIMD
  if (simd_active()) {
    csr_gather3_avx2(ptr, col, w, nrows, in, out);
    return true;
  }
#else
  (void)ptr, (void)col, (void)w, (void)nrows, (void)in, (void)out;
#endif
  return false;
}

}  // namespace detail

bool simd_kernels() { return detail::simd_active(); }

bool set_simd_kernels(bool on) {
  detail::simd_setting().store(on ? 1 : 0, std::memory_order_relaxed);
  return detail::simd_active();
}

}  // namespace tfsi::interp
