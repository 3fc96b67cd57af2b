#pragma once
// The pMesh: the voxels of a Lattice that the CFD domain occupies (paper Section 2.4.1, Fig. 2).

#include <vector>

#include "tfsi/interp/lattice.hpp"

namespace tfsi::interp {

struct PMeshOptions {
  enum class Coverage {
    fraction,        // keep voxel j when phi_j >= min_fraction (boundary-adhering, the default)
    volume_matched,  // keep the round(sum_j phi_j) voxels of largest phi: V(pMesh) = V(CFD) to a voxel
    any_overlap      // keep every voxel that some cell's bounding box overlaps
  };
  Coverage coverage = Coverage::fraction;
  /// phi_j = (1/V(P_j)) sum_i V(C_i) V(BB(C_i) ∩ P_j) / V(BB(C_i)): the fluid fraction of voxel j estimated
  /// by spreading each cell's true volume uniformly over its bounding box. sum_j phi_j V(P_j) = sum_i V(C_i)
  /// exactly over the lattice; the pMesh keeps the voxels more than half full (docs/interp.md).
  /// volume_matched picks the level of phi instead; use it only on cells covering the whole domain.
  double min_fraction = 0.5;
  /// Also keep the voxel holding each cell centre, so that every cell overlaps at least one voxel
  /// and B (37) is defined everywhere. Off by default: it biases the pMesh volume outward.
  bool keep_centre_voxels = false;
  /// Coverage::fraction only: also keep every voxel that the fraction rule drops but that is enclosed by
  /// the pMesh, i.e. not connected to the certain exterior through dropped voxels (26-neighbour flood fill
  /// of the window). The certain exterior is the voxels that no cell's bounding box overlaps (phi_j = 0) and
  /// those reaching beyond the bounding box of all cells. phi estimated from bounding boxes is not 1
  /// pointwise, and voxels finer than the cells fall below 1/2 deep inside the domain (docs/interp.md,
  /// section 2); this fills those holes and leaves the boundary as the fraction rule puts it. A filled
  /// voxel has phi_j > 0, so some cell overlaps it and its weights (38) exist.
  bool fill_enclosed = true;
  /// Owned box of lattice indices [box_lo, box_hi) per axis (an axis with box_hi <= box_lo is not
  /// restricted). An engine rank that owns a box of voxels and received every cell overlapping it builds
  /// exactly the voxels of the single-rank pMesh that lie in its box, with the same phi and weights
  /// (with fill_enclosed, up to exterior pockets that cross the cut and reach their exterior only beyond it).
  std::array<index_t, 3> box_lo{0, 0, 0};
  std::array<index_t, 3> box_hi{0, 0, 0};
};

/// Active voxels of a lattice, numbered 0..size()-1 in increasing global id.
/// Only the window of lattice voxels spanned by the cells it was built from is indexed.
struct PMesh {
  Lattice lattice;
  std::array<index_t, 3> window_lo{};  // first lattice index of the window, per axis
  std::array<index_t, 3> window_n{};   // window extent, per axis
  std::vector<index_t> window_to_local;  // -1 where the voxel is not part of the pMesh
  std::vector<gid_t> voxel_id;           // global lattice id of each active voxel (ascending)
  std::vector<double> fraction;          // phi_j of each active voxel (see PMeshOptions)

  index_t size() const { return index_t(voxel_id.size()); }
  double voxel_volume() const { return lattice.voxel_volume(); }
  double volume() const { return voxel_volume() * double(voxel_id.size()); }

  /// Local index of lattice voxel (i,j,k), or -1 when it is outside the window or not active.
  index_t find(index_t i, index_t j, index_t k) const {
    i -= window_lo[0];
    j -= window_lo[1];
    k -= window_lo[2];
    if (i < 0 || j < 0 || k < 0 || i >= window_n[0] || j >= window_n[1] || k >= window_n[2]) return -1;
    return window_to_local[std::size_t(i) + std::size_t(window_n[0]) * (std::size_t(j) + std::size_t(window_n[1]) * k)];
  }
  /// Lower corner of active voxel v.
  std::array<double, 3> corner(index_t v) const {
    const auto c = lattice.ijk(voxel_id[std::size_t(v)]);
    return {lattice.origin[0] + c[0] * lattice.h[0], lattice.origin[1] + c[1] * lattice.h[1],
            lattice.origin[2] + c[2] * lattice.h[2]};
  }
  std::array<double, 3> centre(index_t v) const {
    auto c = corner(v);
    for (int a = 0; a < 3; ++a) c[a] += 0.5 * lattice.h[a];
    return c;
  }
};

/// Voxelise the cells onto the lattice by direct binning: each cell's bounding box maps to an index
/// range of voxels (constant work per overlapped voxel, no search structure).
/// @pre every cell has bbox_max >= bbox_min and volume > 0.
PMesh build_pmesh(const Lattice& lattice, const CellsView& cells, const PMeshOptions& options = {});

}  // namespace tfsi::interp
