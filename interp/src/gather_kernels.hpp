#pragma once
// The one hot loop of F and B: a CSR gather out[r] = sum_k w_k in[col_k] for interleaved fields.

#include <cstdint>

#include "tfsi/interp/lattice.hpp"

namespace tfsi::interp::detail {

// Four independent partial sums per component break the floating-point add dependency chain
// (rows of a poly or tet mesh hold tens to hundreds of entries).
template <int NC>
void csr_gather_fixed(const std::int64_t* ptr, const index_t* col, const double* w, index_t nrows, const double* in,
                      double* out) {
  for (index_t r = 0; r < nrows; ++r) {
    double acc[4][NC] = {};
    std::int64_t k = ptr[r];
    const std::int64_t end = ptr[r + 1];
    for (; k + 4 <= end; k += 4)
      for (int u = 0; u < 4; ++u) {
        const double* x = in + std::int64_t(col[k + u]) * NC;
        for (int c = 0; c < NC; ++c) acc[u][c] += w[k + u] * x[c];
      }
    for (; k < end; ++k) {
      const double* x = in + std::int64_t(col[k]) * NC;
      for (int c = 0; c < NC; ++c) acc[0][c] += w[k] * x[c];
    }
    double* y = out + std::int64_t(r) * NC;
    for (int c = 0; c < NC; ++c) y[c] = (acc[0][c] + acc[1][c]) + (acc[2][c] + acc[3][c]);
  }
}

inline void csr_gather(const std::int64_t* ptr, const index_t* col, const double* w, index_t nrows, const double* in,
                       int ncomp, double* out) {
  switch (ncomp) {
    case 1: return csr_gather_fixed<1>(ptr, col, w, nrows, in, out);
    case 3: return csr_gather_fixed<3>(ptr, col, w, nrows, in, out);
    case 6: return csr_gather_fixed<6>(ptr, col, w, nrows, in, out);
    case 9: return csr_gather_fixed<9>(ptr, col, w, nrows, in, out);
    default: break;
  }
  for (index_t r = 0; r < nrows; ++r) {
    double* y = out + std::int64_t(r) * ncomp;
    for (int c = 0; c < ncomp; ++c) y[c] = 0.0;
    for (std::int64_t k = ptr[r]; k < ptr[r + 1]; ++k) {
      const double* x = in + std::int64_t(col[k]) * ncomp;
      for (int c = 0; c < ncomp; ++c) y[c] += w[k] * x[c];
    }
  }
}

/// The same for a list of rows only: out[row*ncomp + c] for each listed row; other rows untouched.
inline void csr_gather_rows(const std::int64_t* ptr, const index_t* col, const double* w, const index_t* rows,
                            std::size_t nrows, const double* in, int ncomp, double* out) {
  for (std::size_t q = 0; q < nrows; ++q) {
    const index_t r = rows[q];
    double* y = out + std::int64_t(r) * ncomp;
    for (int c = 0; c < ncomp; ++c) y[c] = 0.0;
    for (std::int64_t k = ptr[r]; k < ptr[r + 1]; ++k) {
      const double* x = in + std::int64_t(col[k]) * ncomp;
      for (int c = 0; c < ncomp; ++c) y[c] += w[k] * x[c];
    }
  }
}

}  // namespace tfsi::interp::detail
