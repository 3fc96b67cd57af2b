#include "tfsi/interp/weights.hpp"

#include <algorithm>

#include "binning.hpp"
#include "gather_kernels.hpp"

namespace tfsi::interp {

namespace {

struct SpatialSort {
  std::vector<index_t> order;           // order[k]: the k-th cell in lattice order
  std::vector<std::int64_t> slab_start;  // positions where the (coarse) z layer changes, then n
};

SpatialSort spatial_sort(const Lattice& l, const CellsView& cells) {
  // Counting sort of the cells by the voxel holding their bounding-box centre, on the lattice coarsened
  // by powers of two until the number of buckets is O(n) (memory bounded whatever the lattice size).
  // Buckets are numbered x fastest, so the sorted cells form slabs of one (coarse) z layer each.
  const std::size_t n = cells.n;
  SpatialSort out;
  out.order.resize(n);
  out.slab_start.assign(1, 0);
  if (n == 0) return out;
  out.slab_start.clear();
  std::vector<index_t> ijk(3 * n);
  index_t lo[3], hi[3];
  for (int a = 0; a < 3; ++a) lo[a] = l.n[a], hi[a] = 0;
  for (std::size_t c = 0; c < n; ++c)
    for (std::size_t a = 0; a < 3; ++a) {
      // Bounding-box centre, nudged by an odd fraction of a voxel so that the centres of cells aligned
      // with the lattice (on voxel corners) do not fall either side of a voxel face by round-off.
      const double x = 0.5 * (cells.bbox_min[3 * c + a] + cells.bbox_max[3 * c + a]) + 0.1234567 * l.h[a];
      const double f = std::floor((x - l.origin[a]) / l.h[a]);
      const index_t i = index_t(std::clamp(f, 0.0, double(l.n[a] - 1)));
      ijk[3 * c + a] = i;
      lo[a] = std::min(lo[a], i);
      hi[a] = std::max(hi[a], i);
    }
  const double max_buckets = std::max(4.0 * double(n), double(1 << 20));
  int shift = 0;
  std::int64_t m[3];
  for (;; ++shift) {
    for (int a = 0; a < 3; ++a) m[a] = ((std::int64_t(hi[a]) - lo[a]) >> shift) + 1;
    if (double(m[0]) * double(m[1]) * double(m[2]) <= max_buckets) break;
  }
  std::vector<std::int64_t> key(n);
  std::vector<index_t> start(std::size_t(m[0] * m[1] * m[2]) + 1, 0);
  for (std::size_t c = 0; c < n; ++c) {
    const std::int64_t i = (ijk[3 * c] - lo[0]) >> shift, j = (ijk[3 * c + 1] - lo[1]) >> shift,
                       k = (ijk[3 * c + 2] - lo[2]) >> shift;
    key[c] = i + m[0] * (j + m[1] * k);
    ++start[std::size_t(key[c]) + 1];
  }
  for (std::size_t b = 1; b < start.size(); ++b) start[b] += start[b - 1];
  const std::int64_t layer = m[0] * m[1];
  for (std::int64_t k = 0; k < m[2]; ++k) {
    const std::int64_t first = start[std::size_t(k * layer)], last = start[std::size_t((k + 1) * layer)];
    if (last > first) out.slab_start.push_back(first);
  }
  out.slab_start.push_back(std::int64_t(n));
  for (std::size_t c = 0; c < n; ++c) out.order[std::size_t(start[std::size_t(key[c])]++)] = index_t(c);
  return out;
}

// Slab table of the scatter form of F: the voxel window each slab of rows touches, as a prefix maximum
// of the ends (zero up to there before the slab) and a suffix minimum of the starts of the later slabs
// (voxels below it are complete after the slab). Row entries are in increasing voxel order.
void set_slabs(MeshWeights& w, const std::vector<std::int64_t>& slab_start) {
  const std::size_t ns = slab_start.size() - 1;
  std::vector<index_t> lo(ns, w.n_voxels), hi(ns, 0);
  for (std::size_t s = 0; s < ns; ++s)
    for (std::int64_t r = slab_start[s]; r < slab_start[s + 1]; ++r) {
      const std::int64_t a = w.c2v_ptr[std::size_t(r)], b = w.c2v_ptr[std::size_t(r) + 1];
      if (b == a) continue;
      lo[s] = std::min(lo[s], w.c2v_voxel[std::size_t(a)]);
      hi[s] = std::max(hi[s], index_t(w.c2v_voxel[std::size_t(b - 1)] + 1));
    }
  w.slab_row = slab_start;
  w.slab_zero_end.resize(ns);
  w.slab_done_end.resize(ns);
  index_t end = 0, start = w.n_voxels;
  for (std::size_t s = 0; s < ns; ++s) w.slab_zero_end[s] = end = std::max(end, hi[s]);
  for (std::size_t s = ns; s-- > 0;) {
    w.slab_done_end[s] = start;
    start = std::min(start, lo[s]);
  }
}

}  // namespace

std::vector<index_t> spatial_order(const Lattice& l, const CellsView& cells) { return spatial_sort(l, cells).order; }

MeshWeights build_weights(const PMesh& pmesh, const CellsView& cells, const WeightOptions& options) {
  MeshWeights w;
  const std::size_t nc = cells.n;
  w.n_cells = index_t(nc);
  w.n_voxels = pmesh.size();
  w.voxel_volume = pmesh.voxel_volume();
  w.cell_volume.assign(cells.volume, cells.volume + nc);
  w.cell_overlap.assign(nc, 0.0);
  w.voxel_overlap.assign(std::size_t(w.n_voxels), 0.0);

  const Lattice& l = pmesh.lattice;
  const std::size_t nx = std::size_t(pmesh.window_n[0]), ny = std::size_t(pmesh.window_n[1]);
  std::vector<double> bx, by, bz;
  index_t f[3] = {0, 0, 0}, m[3] = {0, 0, 0};
  auto bin = [&](std::size_t c) {
    for (int a = 0; a < 3; ++a) {
      std::vector<double>& buf = a == 0 ? bx : (a == 1 ? by : bz);
      m[a] = detail::bin_axis(cells.bbox_min[3 * c + a], cells.bbox_max[3 * c + a], l.origin[a], l.h[a],
                              pmesh.window_lo[a], pmesh.window_lo[a] + pmesh.window_n[a], buf, f[a]);
      if (!m[a]) return false;
    }
    return true;
  };

  // Cells are visited, and their rows stored, in spatial order, so that voxel rows are filled and later
  // read coherently whatever the caller's numbering. Pass 1 counts the entries of each row both ways, so
  // every array is allocated once at its final size.
  SpatialSort sorted = spatial_sort(l, cells);
  w.row_cell = std::move(sorted.order);
  w.cell_row.resize(nc);
  w.rows_in_cell_order = true;
  for (std::size_t t = 0; t < nc; ++t) {
    w.cell_row[std::size_t(w.row_cell[t])] = index_t(t);
    w.rows_in_cell_order = w.rows_in_cell_order && w.row_cell[t] == index_t(t);
  }
  w.c2v_ptr.assign(nc + 1, 0);
  w.v2c_ptr.assign(std::size_t(w.n_voxels) + 1, 0);
  auto row_of = [&](index_t j, index_t k) {
    return pmesh.window_to_local.data() + std::size_t(f[0] - pmesh.window_lo[0]) +
           nx * (std::size_t(f[1] + j - pmesh.window_lo[1]) + ny * std::size_t(f[2] + k - pmesh.window_lo[2]));
  };
  for (std::size_t t = 0; t < nc; ++t) {
    const std::size_t c = std::size_t(w.row_cell[t]);
    if (!bin(c)) continue;
    std::int64_t count = 0;
    for (index_t k = 0; k < m[2]; ++k)
      for (index_t j = 0; j < m[1]; ++j) {
        const index_t* map = row_of(j, k);
        for (index_t i = 0; i < m[0]; ++i)
          if (map[i] >= 0) {
            ++count;
            ++w.v2c_ptr[std::size_t(map[i]) + 1];
          }
      }
    w.c2v_ptr[t + 1] = count;
  }
  for (std::size_t t = 0; t < nc; ++t) w.c2v_ptr[t + 1] += w.c2v_ptr[t];
  for (std::size_t v = 0; v < std::size_t(w.n_voxels); ++v) w.v2c_ptr[v + 1] += w.v2c_ptr[v];
  const std::size_t nnz = std::size_t(w.c2v_ptr[nc]);
  w.c2v_voxel.resize(nnz);
  w.c2v_w.resize(nnz);
  w.v2c_cell.resize(nnz);
  w.v2c_w.resize(nnz);

  // Pass 2: each bounding box maps to an index range of voxels, w_ij = V(BB(C_i) ∩ P_j) (38).
  std::vector<std::int64_t> fill(w.v2c_ptr.begin(), w.v2c_ptr.end() - 1);  // insertion cursor per voxel row
  for (std::size_t t = 0; t < nc; ++t) {
    const std::size_t c = std::size_t(w.row_cell[t]);
    if (!bin(c)) continue;
    std::size_t e = std::size_t(w.c2v_ptr[t]);
    double rowsum = 0.0;
    double scale = 1.0;  // (38); volume_scaled: times V(C_i) / V(BB(C_i))
    if (options.volume_scaled) {
      double vbb = 1.0;
      for (std::size_t a = 0; a < 3; ++a) vbb *= cells.bbox_max[3 * c + a] - cells.bbox_min[3 * c + a];
      scale = vbb > 0.0 ? cells.volume[c] / vbb : 1.0;
    }
    for (index_t k = 0; k < m[2]; ++k)
      for (index_t j = 0; j < m[1]; ++j) {
        const double wjk = by[std::size_t(j)] * bz[std::size_t(k)];
        const index_t* map = row_of(j, k);
        for (index_t i = 0; i < m[0]; ++i) {
          const index_t v = map[i];
          if (v < 0) continue;
          const double wij = scale * wjk * bx[std::size_t(i)];
          w.c2v_voxel[e] = v;
          w.c2v_w[e++] = wij;
          const std::size_t slot = std::size_t(fill[std::size_t(v)]++);
          w.v2c_cell[slot] = index_t(t);
          w.v2c_w[slot] = wij;
          rowsum += wij;
          w.voxel_overlap[std::size_t(v)] += wij;
        }
      }
    w.cell_overlap[c] = rowsum;
  }

  // Pass 3: normalise the rows, B by sum_j w_ij (37) and F by sum_i w_ij (36).
  for (std::size_t t = 0; t < nc; ++t) {
    const double o = w.cell_overlap[std::size_t(w.row_cell[t])];
    const double inv = o > 0.0 ? 1.0 / o : 0.0;
    for (std::int64_t k = w.c2v_ptr[t]; k < w.c2v_ptr[t + 1]; ++k) w.c2v_w[std::size_t(k)] *= inv;
  }
  w.inv_voxel_overlap.resize(std::size_t(w.n_voxels));
  for (std::size_t v = 0; v < std::size_t(w.n_voxels); ++v) {
    const double inv = w.voxel_overlap[v] > 0.0 ? 1.0 / w.voxel_overlap[v] : 0.0;
    w.inv_voxel_overlap[v] = inv;
    for (std::int64_t k = w.v2c_ptr[v]; k < w.v2c_ptr[v + 1]; ++k) w.v2c_w[std::size_t(k)] *= inv;
  }
  set_slabs(w, sorted.slab_start);
  // Measured (docs/interp.md, section 7): the scatter wins when the voxel rows are short and irregular
  // while the cell rows are long (poly dual on 1M voxels: 5.3 and 101 entries); the gather when the voxel
  // rows are long (tets: 21) or the cell rows short too (aligned hexahedra: 1.5 and 12).
  const bool short_voxel_rows = w.nnz() < 8 * std::int64_t(w.n_voxels);
  const bool long_cell_rows = w.nnz() > 32 * std::int64_t(w.n_cells);
  w.scalar_F_by_scatter = options.scalar_F == WeightOptions::ScalarF::scatter ||
                          (options.scalar_F == WeightOptions::ScalarF::automatic && short_voxel_rows && long_cell_rows);
  return w;
}

index_t MeshWeights::uncovered_cells() const {
  index_t n = 0;
  for (index_t r = 0; r < n_cells; ++r) n += c2v_ptr[std::size_t(r) + 1] == c2v_ptr[std::size_t(r)] ? 1 : 0;
  return n;
}

namespace {

// Scratch for the permutations between the caller's cell order and the row order: one buffer per
// thread, grown on demand, so the operators stay re-entrant and allocate nothing once warm.
double* cell_scratch(std::size_t size) {
  thread_local std::vector<double> buffer;
  if (buffer.size() < size) buffer.resize(size);
  return buffer.data();
}

}  // namespace

void apply_F(const MeshWeights& w, const double* phi_cells, int ncomp, double* out_voxels) {
  if (ncomp == 1 && w.scalar_F_by_scatter) {
    // (36) as a scatter over the cell rows: sum_i phi_i w_ij = sum_i phi_i o_i b_w(i,j), then / sum_i w_ij.
    detail::csr_scatter_slabs(w.c2v_ptr.data(), w.c2v_voxel.data(), w.c2v_w.data(), w.row_cell.data(),
                              w.cell_overlap.data(), w.slab_row.data(), w.slab_zero_end.data(),
                              w.slab_done_end.data(), w.slab_zero_end.size(), w.inv_voxel_overlap.data(),
                              w.n_voxels, phi_cells, out_voxels);
    return;
  }
  const double* in = phi_cells;
  if (!w.rows_in_cell_order) {  // the voxel rows index cells by row number: phi in row order first
    double* sorted = cell_scratch(std::size_t(w.n_cells) * std::size_t(ncomp));
    detail::gather_permute(w.row_cell.data(), std::size_t(w.n_cells), phi_cells, ncomp, sorted);
    in = sorted;
  }
  detail::csr_gather(w.v2c_ptr.data(), w.v2c_cell.data(), w.v2c_w.data(), w.n_voxels, in, ncomp, out_voxels);
}

void apply_F_rows(const MeshWeights& w, const index_t* voxels, std::size_t n, const double* phi_cells, int ncomp,
                  double* out_voxels) {
  detail::csr_gather_rows(w.v2c_ptr.data(), w.v2c_cell.data(), w.v2c_w.data(), voxels, n, nullptr,
                          w.rows_in_cell_order ? nullptr : w.row_cell.data(), phi_cells, ncomp, out_voxels);
}

void apply_B_rows(const MeshWeights& w, const index_t* cells, std::size_t n, const double* psi_voxels, int ncomp,
                  double* out_cells) {
  detail::csr_gather_rows(w.c2v_ptr.data(), w.c2v_voxel.data(), w.c2v_w.data(), cells, n,
                          w.rows_in_cell_order ? nullptr : w.cell_row.data(), nullptr, psi_voxels, ncomp, out_cells);
}

void apply_B(const MeshWeights& w, const double* psi_voxels, int ncomp, double* out_cells) {
  if (w.rows_in_cell_order) {
    detail::csr_gather(w.c2v_ptr.data(), w.c2v_voxel.data(), w.c2v_w.data(), w.n_cells, psi_voxels, ncomp, out_cells);
    return;
  }
  // Rows in lattice order (coherent reads of psi), then one pass into the caller's order.
  double* sorted = cell_scratch(std::size_t(w.n_cells) * std::size_t(ncomp));
  detail::csr_gather(w.c2v_ptr.data(), w.c2v_voxel.data(), w.c2v_w.data(), w.n_cells, psi_voxels, ncomp, sorted);
  detail::scatter_permute(w.row_cell.data(), std::size_t(w.n_cells), sorted, ncomp, out_cells);
}

std::vector<double> cell_correction_factor(const MeshWeights& w) {
  std::vector<double> f(std::size_t(w.n_cells));
  for (std::size_t c = 0; c < f.size(); ++c) f[c] = w.cell_overlap[c] / w.cell_volume[c];  // 1 + E(C_i)/V(C_i) (56)-(57)
  return f;
}

std::vector<double> voxel_correction_factor(const MeshWeights& w) {
  std::vector<double> f(std::size_t(w.n_voxels));
  for (std::size_t v = 0; v < f.size(); ++v) f[v] = w.voxel_overlap[v] / w.voxel_volume;  // 1 + E(P_j)/V(P_j)
  return f;
}

void scale_field(const double* factor, std::size_t n, int ncomp, double* field) {
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < ncomp; ++c) field[i * std::size_t(ncomp) + std::size_t(c)] *= factor[i];
}

std::vector<double> local_error_cells(const MeshWeights& w) {
  // sum_j w^f_ji - 1 with w^f_ji = V(C_i ∩ P_j) V(P_j) / (V(C_i) (V(P_j) + E(P_j))). (A5)-(A6)
  std::vector<double> e(std::size_t(w.n_cells), 0.0);
  for (index_t v = 0; v < w.n_voxels; ++v)
    for (std::int64_t k = w.v2c_ptr[std::size_t(v)]; k < w.v2c_ptr[std::size_t(v) + 1]; ++k)
      e[std::size_t(w.row_cell[std::size_t(w.v2c_cell[std::size_t(k)])])] += w.voxel_volume * w.v2c_w[std::size_t(k)];
  for (std::size_t c = 0; c < e.size(); ++c) e[c] = e[c] / w.cell_volume[c] - 1.0;
  return e;
}

std::vector<double> local_error_voxels(const MeshWeights& w) {
  std::vector<double> e(std::size_t(w.n_voxels), 0.0);
  for (index_t r = 0; r < w.n_cells; ++r) {
    const double vc = w.cell_volume[std::size_t(w.row_cell[std::size_t(r)])];
    for (std::int64_t k = w.c2v_ptr[std::size_t(r)]; k < w.c2v_ptr[std::size_t(r) + 1]; ++k)
      e[std::size_t(w.c2v_voxel[std::size_t(k)])] += vc * w.c2v_w[std::size_t(k)];
  }
  for (double& x : e) x = x / w.voxel_volume - 1.0;
  return e;
}

}  // namespace tfsi::interp
