#pragma once
// The hot loops of F and B on the CSR weights, for interleaved fields of NC components:
//  - csr_gather:  out[r] = sum_k w_k in[col_k]                      (B (37); F (36) on long voxel rows)
//  - csr_scatter: out[col_k] += s_r w_k in[r], blocked by lattice slabs (F (36) on short voxel rows)
//  - permutations between the caller's cell numbering and the spatial row order of the weights.

#include <algorithm>
#include <cstdint>
#include <cstring>

#include "tfsi/interp/lattice.hpp"

namespace tfsi::interp::detail {

/// SIMD form of csr_gather_fixed<3> (gather_simd.cpp, AVX2+FMA chosen at run time); false when the
/// CPU lacks it or set_simd_kernels(false) / TFSI_INTERP_SIMD=0 selected the portable loops.
bool csr_gather3_simd(const std::int64_t* ptr, const index_t* col, const double* w, index_t nrows, const double* in,
                      double* out);
bool simd_available();
bool simd_active();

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
    case 3:
      if (csr_gather3_simd(ptr, col, w, nrows, in, out)) return;
      return csr_gather_fixed<3>(ptr, col, w, nrows, in, out);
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

/// The same for a list of rows only: out[rows[q]*ncomp + c] for each listed row; other rows untouched.
/// Optional maps: row_map[rows[q]] is the stored row of output row rows[q]; col_map[col] the index of
/// `in` of a stored column.
inline void csr_gather_rows(const std::int64_t* ptr, const index_t* col, const double* w, const index_t* rows,
                            std::size_t nrows, const index_t* row_map, const index_t* col_map, const double* in,
                            int ncomp, double* out) {
  for (std::size_t q = 0; q < nrows; ++q) {
    const index_t r = row_map ? row_map[rows[q]] : rows[q];
    double* y = out + std::int64_t(rows[q]) * ncomp;
    for (int c = 0; c < ncomp; ++c) y[c] = 0.0;
    for (std::int64_t k = ptr[r]; k < ptr[r + 1]; ++k) {
      const index_t j = col_map ? col_map[col[k]] : col[k];
      const double* x = in + std::int64_t(j) * ncomp;
      for (int c = 0; c < ncomp; ++c) y[c] += w[k] * x[c];
    }
  }
}

/// Scalar F (36) as a scatter over the cell rows, which are stored in lattice order and grouped into
/// slabs of the lattice: out[j] = inv_col_sum[j] sum_r in[row_cell[r]] row_scale[row_cell[r]] w_rj.
/// Before slab s its output window [.., zero_end[s]) is zeroed; after it the voxels [.., done_end[s]),
/// which no later slab touches, are normalised. Each voxel is therefore zeroed, accumulated and
/// normalised while it is in cache, and the cell rows (tens to hundreds of entries, runs of adjacent
/// voxels) replace the short, irregular voxel rows of the gather.
inline void csr_scatter_slabs(const std::int64_t* ptr, const index_t* col, const double* w, const index_t* row_cell,
                              const double* row_scale, const std::int64_t* slab_row, const index_t* zero_end,
                              const index_t* done_end, std::size_t n_slabs, const double* inv_col_sum, index_t ncols,
                              const double* in, double* out) {
  constexpr std::int64_t ahead = 16;  // prefetch distance for the caller-ordered input
  const std::int64_t nrows = n_slabs ? slab_row[n_slabs] : 0;
  index_t zeroed = 0, normalised = 0;
  auto normalise = [&](index_t end) {
    for (index_t j = normalised; j < end; ++j) out[j] *= inv_col_sum[j];
    normalised = std::max(normalised, end);
  };
  for (std::size_t s = 0; s < n_slabs; ++s) {
    if (zero_end[s] > zeroed) {
      std::memset(out + zeroed, 0, sizeof(double) * std::size_t(zero_end[s] - zeroed));
      zeroed = zero_end[s];
    }
    for (std::int64_t r = slab_row[s]; r < slab_row[s + 1]; ++r) {
      if (r + ahead < nrows) {
        __builtin_prefetch(in + row_cell[r + ahead]);
        __builtin_prefetch(row_scale + row_cell[r + ahead]);
      }
      const index_t c = row_cell[r];
      const double p = in[c] * row_scale[c];
      for (std::int64_t k = ptr[r]; k < ptr[r + 1]; ++k) out[col[k]] += p * w[k];
    }
    normalise(std::min(done_end[s], zeroed));
  }
  if (ncols > zeroed) std::memset(out + zeroed, 0, sizeof(double) * std::size_t(ncols - zeroed));
  normalise(ncols);
}

/// out[k] = in[perm[k]] (ncomp components each).
inline void gather_permute(const index_t* perm, std::size_t n, const double* in, int ncomp, double* out) {
  const std::size_t nc = std::size_t(ncomp);
  if (nc == 1) {
    for (std::size_t k = 0; k < n; ++k) out[k] = in[perm[k]];
    return;
  }
  // The caller's numbering may be random (gmsh): prefetch the entries a few iterations ahead.
  constexpr std::size_t ahead = 16;
  for (std::size_t k = 0; k < n; ++k) {
    if (k + ahead < n) __builtin_prefetch(in + std::size_t(perm[k + ahead]) * nc);
    for (std::size_t c = 0; c < nc; ++c) out[k * nc + c] = in[std::size_t(perm[k]) * nc + c];
  }
}

/// out[perm[k]] = in[k] (ncomp components each).
inline void scatter_permute(const index_t* perm, std::size_t n, const double* in, int ncomp, double* out) {
  const std::size_t nc = std::size_t(ncomp);
  if (nc == 1) {
    for (std::size_t k = 0; k < n; ++k) out[perm[k]] = in[k];
    return;
  }
  constexpr std::size_t ahead = 16;
  for (std::size_t k = 0; k < n; ++k) {
    if (k + ahead < n) __builtin_prefetch(out + std::size_t(perm[k + ahead]) * nc, 1);
    for (std::size_t c = 0; c < nc; ++c) out[std::size_t(perm[k]) * nc + c] = in[k * nc + c];
  }
}

}  // namespace tfsi::interp::detail
