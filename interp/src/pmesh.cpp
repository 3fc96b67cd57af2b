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
void cell_window(const Lattice& l, const CellStats& s, const PMeshOptions& o, std::array<index_t, 3>& lo,
                 std::array<index_t, 3>& n) {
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

// keep[w]: 1 = in the pMesh, 0 = dropped. Sets keep[w] = 1 for every dropped voxel that is not connected
// (26 neighbours) through dropped voxels to a certain-exterior voxel: phi = 0 (no bounding box overlaps it)
// or reaching beyond the cells' bounds [s.lo, s.hi] (partly outside every cell). The exterior is marked 2
// during the flood and reset to 0 afterwards.
void fill_enclosed_voxels(const Lattice& l, const CellStats& s, const PMesh& p, const std::vector<double>& phi,
                          std::vector<char>& keep) {
  const std::size_t nx = std::size_t(p.window_n[0]), ny = std::size_t(p.window_n[1]), nz = std::size_t(p.window_n[2]);
  const std::size_t nw = keep.size();
  bool any_dropped = false;  // nothing to do when no voxel with phi > 0 was dropped (hexahedra, tets)
  for (std::size_t w = 0; w < nw && !any_dropped; ++w) any_dropped = !keep[w] && phi[w] > 0.0;
  if (!any_dropped) return;
  // Per axis: does window layer i reach beyond the cells' bounds (1e-9 h: a fitted lattice ends on them)?
  std::array<std::vector<char>, 3> beyond;
  for (int a = 0; a < 3; ++a) {
    beyond[a].resize(std::size_t(p.window_n[a]));
    const double tol = 1e-9 * l.h[a];
    for (index_t i = 0; i < p.window_n[a]; ++i) {
      const double x0 = l.origin[a] + double(p.window_lo[a] + i) * l.h[a], x1 = x0 + l.h[a];
      beyond[a][std::size_t(i)] = x0 < s.lo[a] - tol || x1 > s.hi[a] + tol;
    }
  }
  std::vector<std::size_t> stack;
  for (std::size_t k = 0; k < nz; ++k)
    for (std::size_t j = 0; j < ny; ++j)
      for (std::size_t i = 0; i < nx; ++i) {
        const std::size_t w = i + nx * (j + ny * k);
        if (keep[w] || !(phi[w] == 0.0 || beyond[0][i] || beyond[1][j] || beyond[2][k])) continue;
        keep[w] = 2;
        stack.push_back(w);
      }
  while (!stack.empty()) {
    const std::size_t w = stack.back();
    stack.pop_back();
    const std::size_t i = w % nx, j = (w / nx) % ny, k = w / (nx * ny);
    const std::size_t i0 = i ? i - 1 : 0, i1 = std::min(i + 1, nx - 1), j0 = j ? j - 1 : 0,
                      j1 = std::min(j + 1, ny - 1), k0 = k ? k - 1 : 0, k1 = std::min(k + 1, nz - 1);
    for (std::size_t c = k0; c <= k1; ++c)
      for (std::size_t b = j0; b <= j1; ++b)
        for (std::size_t a = i0; a <= i1; ++a) {
          const std::size_t u = a + nx * (b + ny * c);
          if (keep[u] == 0) keep[u] = 2, stack.push_back(u);
        }
  }
  for (std::size_t w = 0; w < nw; ++w) keep[w] = keep[w] == 2 ? 0 : 1;  // enclosed dropped voxels join
}

}  // namespace

PMesh build_pmesh(const Lattice& lattice, const CellsView& cells, const PMeshOptions& options) {
  PMesh p;
  p.lattice = lattice;
  if (cells.n == 0) return p;
  const CellStats stats = cell_stats(cells);
  cell_window(lattice, stats, options, p.window_lo, p.window_n);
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

  if (options.fill_enclosed && options.coverage == PMeshOptions::Coverage::fraction)
    fill_enclosed_voxels(lattice, stats, p, phi, keep);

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
