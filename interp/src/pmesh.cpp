#include "tfsi/interp/pmesh.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>

#include "binning.hpp"

namespace tfsi::interp {

namespace {

// Window of lattice indices spanned by the cells' bounding boxes, clamped to the lattice and to the
// owned box of the options.
void cell_window(const Lattice& l, const CellsView& cells, const PMeshOptions& o, std::array<index_t, 3>& lo,
                 std::array<index_t, 3>& n) {
  const CellStats s = cell_stats(cells);
  for (int a = 0; a < 3; ++a) {
    double i0 = std::floor((s.lo[a] - l.origin[a]) / l.h[a]);
    double i1 = std::ceil((s.hi[a] - l.origin[a]) / l.h[a]);
    const bool boxed = o.box_hi[a] > o.box_lo[a];
    i0 = std::clamp(i0, boxed ? double(o.box_lo[a]) : 0.0, boxed ? double(o.box_hi[a]) : double(l.n[a]));
    i1 = std::clamp(i1, boxed ? double(o.box_lo[a]) : 0.0, boxed ? double(o.box_hi[a]) : double(l.n[a]));
    i0 = std::clamp(i0, 0.0, double(l.n[a]));
    i1 = std::clamp(i1, 0.0, double(l.n[a]));
    lo[a] = index_t(i0);
    n[a] = std::max<index_t>(index_t(i1) - lo[a], 0);
  }
}

}  // namespace

PMesh build_pmesh(const Lattice& lattice, const CellsView& cells, const PMeshOptions& options) {
  PMesh p;
  p.lattice = lattice;
  if (cells.n == 0) return p;
  cell_window(lattice, cells, options, p.window_lo, p.window_n);
  const std::size_t nx = std::size_t(p.window_n[0]), ny = std::size_t(p.window_n[1]), nz = std::size_t(p.window_n[2]);
  const std::size_t nw = nx * ny * nz;
  if (nw == 0) return p;

  // Spread each cell's volume uniformly over its bounding box: phi_j V(P_j) = sum_i V(C_i) V(BB_i ∩ P_j) / V(BB_i).
  std::vector<double> phi(nw, 0.0);
  std::vector<double> bx, by, bz;
  for (std::size_t c = 0; c < cells.n; ++c) {
    double lo[3], hi[3];
    double vbb = 1.0;
    for (int a = 0; a < 3; ++a) {
      lo[a] = cells.bbox_min[3 * c + a];
      hi[a] = cells.bbox_max[3 * c + a];
      vbb *= hi[a] - lo[a];
    }
    if (!(vbb > 0.0)) continue;
    index_t f0 = 0, f1 = 0, f2 = 0;
    const index_t m0 = detail::bin_axis(lo[0], hi[0], lattice.origin[0], lattice.h[0], p.window_lo[0],
                                        p.window_lo[0] + p.window_n[0], bx, f0);
    const index_t m1 = detail::bin_axis(lo[1], hi[1], lattice.origin[1], lattice.h[1], p.window_lo[1],
                                        p.window_lo[1] + p.window_n[1], by, f1);
    const index_t m2 = detail::bin_axis(lo[2], hi[2], lattice.origin[2], lattice.h[2], p.window_lo[2],
                                        p.window_lo[2] + p.window_n[2], bz, f2);
    if (!m0 || !m1 || !m2) continue;
    const double rho = cells.volume[c] / vbb;
    for (index_t k = 0; k < m2; ++k) {
      for (index_t j = 0; j < m1; ++j) {
        const double wjk = rho * by[std::size_t(j)] * bz[std::size_t(k)];
        double* row = phi.data() + std::size_t(f0 - p.window_lo[0]) +
                      nx * (std::size_t(f1 + j - p.window_lo[1]) + ny * std::size_t(f2 + k - p.window_lo[2]));
        for (index_t i = 0; i < m0; ++i) row[i] += wjk * bx[std::size_t(i)];
      }
    }
  }

  const double vvox = lattice.voxel_volume();
  std::vector<char> keep(nw, 0);
  double threshold = options.coverage == PMeshOptions::Coverage::any_overlap ? 0.0 : options.min_fraction * vvox;
  if (options.coverage == PMeshOptions::Coverage::volume_matched) {
    // The level of phi that keeps K = round(sum_j phi_j) voxels: V(pMesh) = sum_i V(C_i) to one voxel.
    std::vector<double> pos;
    double total = 0.0;
    for (double x : phi)
      if (x > 0.0) pos.push_back(x), total += x;
    const std::size_t k = std::min(pos.size(), std::size_t(std::llround(total / vvox)));
    if (k > 0) {
      std::nth_element(pos.begin(), pos.begin() + std::ptrdiff_t(k - 1), pos.end(), std::greater<double>());
      threshold = pos[k - 1];
    }
  }
  for (std::size_t w = 0; w < nw; ++w)
    keep[w] = options.coverage == PMeshOptions::Coverage::any_overlap ? phi[w] > 0.0 : phi[w] >= threshold;
  if (options.keep_centre_voxels && cells.centre) {
    for (std::size_t c = 0; c < cells.n; ++c) {
      std::array<index_t, 3> ijk;
      bool inside = true;
      for (int a = 0; a < 3; ++a) {
        const double x = std::floor((cells.centre[3 * c + a] - lattice.origin[a]) / lattice.h[a]) - p.window_lo[a];
        inside = inside && x >= 0.0 && x < double(p.window_n[a]);
        ijk[a] = inside ? index_t(x) : 0;
      }
      if (inside) keep[std::size_t(ijk[0]) + nx * (std::size_t(ijk[1]) + ny * std::size_t(ijk[2]))] = 1;
    }
  }

  // Window order (i fastest) is ascending global id because the window is a sub-box of the lattice.
  p.window_to_local.assign(nw, -1);
  std::size_t count = 0;
  for (std::size_t w = 0; w < nw; ++w) count += keep[w] ? 1 : 0;
  p.voxel_id.reserve(count);
  p.fraction.reserve(count);
  for (std::size_t k = 0; k < nz; ++k)
    for (std::size_t j = 0; j < ny; ++j)
      for (std::size_t i = 0; i < nx; ++i) {
        const std::size_t w = i + nx * (j + ny * k);
        if (!keep[w]) continue;
        p.window_to_local[w] = index_t(p.voxel_id.size());
        p.voxel_id.push_back(lattice.linear(index_t(i) + p.window_lo[0], index_t(j) + p.window_lo[1],
                                            index_t(k) + p.window_lo[2]));
        p.fraction.push_back(phi[w] / vvox);
      }
  return p;
}

}  // namespace tfsi::interp
