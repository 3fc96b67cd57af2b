#pragma once
// The pMesh lattice and the CFD-cell view the interpolation kernels read (paper Section 2.4.1).

#include <array>
#include <cstddef>
#include <cstdint>

namespace tfsi::interp {

using index_t = std::int32_t;  // local cell / voxel / particle index
using gid_t = std::int64_t;    // global id (lattice linear id, CFD cell id)

/// CFD cells as flat arrays (structs of arrays), exactly what the OpenFOAM adapter sends.
/// centre, bbox_min, bbox_max are interleaved x0 y0 z0 x1 y1 z1 ...; volume has n entries.
/// id (optional, may be null) is the caller's global id of each cell; the kernels only pass it through.
struct CellsView {
  std::size_t n = 0;
  const double* centre = nullptr;
  const double* volume = nullptr;
  const double* bbox_min = nullptr;
  const double* bbox_max = nullptr;
  const gid_t* id = nullptr;
};

/// Reduction-friendly summary of a set of cells: combine across ranks with min/max/sum, then
/// pass to make_lattice. sum_cbrt_volume / n is the mean cell size of (55).
struct CellStats {
  std::array<double, 3> lo{};
  std::array<double, 3> hi{};
  double sum_cbrt_volume = 0.0;
  double sum_volume = 0.0;
  std::size_t n = 0;
};

CellStats cell_stats(const CellsView& cells);

/// Delta x_CFD = (1/N) sum_i V(C_i)^(1/3). (55)
double mean_cell_size(const CellStats& stats);

/// Uniform voxel lattice: voxel (i,j,k) is [origin + (i,j,k) h, origin + (i+1,j+1,k+1) h).
/// Linear (global) voxel id = i + n0 (j + n1 k).
struct Lattice {
  std::array<double, 3> origin{};
  std::array<double, 3> h{};
  std::array<index_t, 3> n{};

  gid_t size() const { return gid_t(n[0]) * n[1] * n[2]; }
  gid_t linear(index_t i, index_t j, index_t k) const { return i + gid_t(n[0]) * (j + gid_t(n[1]) * k); }
  std::array<index_t, 3> ijk(gid_t id) const {
    const gid_t n01 = gid_t(n[0]) * n[1];
    const gid_t k = id / n01, r = id - k * n01;
    return {index_t(r % n[0]), index_t(r / n[0]), index_t(k)};
  }
  double voxel_volume() const { return h[0] * h[1] * h[2]; }
};

/// Lattice covering the box [lo, hi]. spacing <= 0 selects the heuristic dx_pMesh = dx_CFD (55)
/// (mean_size must then be > 0). fit = true rounds the voxel count per axis to the nearest integer
/// and stretches h so the lattice ends exactly at hi (spacing is then "average", as in Section 3.1);
/// fit = false keeps h and rounds the count up.
/// @pre hi > lo componentwise.
Lattice make_lattice(const std::array<double, 3>& lo, const std::array<double, 3>& hi, double spacing,
                     bool fit = true, double mean_size = 0.0);

/// Convenience: lattice covering the cells' bounding boxes, spacing as above.
Lattice make_lattice(const CellsView& cells, double spacing, bool fit = true);

}  // namespace tfsi::interp
