#pragma once
// CFD cell <-> pMesh voxel weights (38) in CSR both ways, and the operators F (36) and B (37).

#include <vector>

#include "tfsi/interp/pmesh.hpp"

namespace tfsi::interp {

/// w_ij = V(BB(C_i) ∩ P_j) (38), stored twice:
///  - by cell (row r): voxels j with b_w = w_ij / sum_j w_ij  -> B is a streaming gather (37)
///  - by voxel (row j): cells with f_w = w_ij / sum_i w_ij    -> F is a streaming gather (36)
/// The cell rows are stored in the lattice (spatial) order of the cells, not the caller's order, so that
/// every operator walks the pMesh coherently whatever the caller's numbering: row r holds cell
/// row_cell[r], cell i is row cell_row[i], and v2c_cell holds row numbers (the cell is row_cell[k]).
/// Everything indexed by cell (cell_overlap, cell_volume, the fields) keeps the caller's numbering.
struct MeshWeights {
  index_t n_cells = 0;
  index_t n_voxels = 0;
  std::vector<std::int64_t> c2v_ptr;  // n_cells + 1, by row
  std::vector<index_t> c2v_voxel;     // voxels of each row, increasing
  std::vector<double> c2v_w;
  std::vector<std::int64_t> v2c_ptr;  // n_voxels + 1
  std::vector<index_t> v2c_cell;      // rows (not cells): the cell is row_cell[v2c_cell[k]]
  std::vector<double> v2c_w;
  std::vector<index_t> row_cell;      // row r -> the caller's cell
  std::vector<index_t> cell_row;      // the caller's cell -> row
  bool rows_in_cell_order = false;    // row_cell is the identity (cells given in lattice order)
  std::vector<double> cell_overlap;   // sum_j w_ij = V(C_i) + E(C_i)   (A2)
  std::vector<double> voxel_overlap;  // sum_i w_ij = V(P_j) + E(P_j)   (A1)
  std::vector<double> inv_voxel_overlap;  // 1 / voxel_overlap (0 where it is 0)
  std::vector<double> cell_volume;    // V(C_i), copied from the cells
  double voxel_volume = 0.0;          // V(P_j)
  // Slabs of rows (cells whose bounding-box centres share a z layer of the lattice) for the scatter
  // form of F: before slab s the voxels below slab_zero_end[s] are zeroed; after it the voxels below
  // slab_done_end[s] are complete (no later slab touches them).
  std::vector<std::int64_t> slab_row;  // n_slabs + 1 row offsets
  std::vector<index_t> slab_zero_end, slab_done_end;
  bool scalar_F_by_scatter = false;    // apply_F with ncomp == 1 uses the scatter form (WeightOptions)

  std::int64_t nnz() const { return std::int64_t(c2v_voxel.size()); }
  /// Cells whose bounding box overlaps no active voxel: B leaves them 0.
  index_t uncovered_cells() const;
};

struct WeightOptions {
  /// false: w_ij = V(BB(C_i) ∩ P_j), the paper's (38).
  /// true:  w_ij = V(BB(C_i) ∩ P_j) V(C_i) / V(BB(C_i)) (not in the paper): each cell's bounding box
  ///        carries the cell's true volume, so sum_j w_ij = V(C_i) for cells inside the pMesh and
  ///        E(C_i) vanishes there. B (37) is unchanged (the factor cancels); F (36) weighs cells by
  ///        their volume instead of their bounding-box volume, which cuts the local error (A6).
  bool volume_scaled = false;
  /// How apply_F evaluates a scalar field (the result is the same to round-off):
  ///  gather:  by voxel rows (best when voxel rows are long: cells smaller than voxels),
  ///  scatter: by cell rows, blocked by lattice slabs (best when voxel rows are short and irregular:
  ///           cells larger than voxels, e.g. the polyhedral dual on a 1M-voxel pMesh),
  ///  automatic: scatter when the voxel rows hold fewer than 8 entries on average and the cell rows
  ///           more than 32 (measured on this machine, docs/interp.md section 7).
  /// Fields of several components always use the gather.
  enum class ScalarF { automatic, gather, scatter } scalar_F = ScalarF::automatic;
};

/// A numbering of the cells in lattice order (counting sort by the voxel holding each bounding-box
/// centre): order[k] is the k-th cell. Passing cells in this order makes F and B stream their inputs;
/// build_weights uses it internally whatever the caller's numbering.
std::vector<index_t> spatial_order(const Lattice& lattice, const CellsView& cells);

/// Build the weights by direct binning of each cell's bounding box on the pMesh lattice.
/// Cell i of the result is cells[i]; voxel j is pmesh local voxel j.
MeshWeights build_weights(const PMesh& pmesh, const CellsView& cells, const WeightOptions& options = {});

/// F (36): out[j*ncomp + c] = sum_i phi[i*ncomp + c] w_ij / sum_i w_ij, for all active voxels j.
/// Fields with ncomp components are interleaved (scalar 1, vector 3, tensor 9, any n >= 1).
void apply_F(const MeshWeights& w, const double* phi_cells, int ncomp, double* out_voxels);

/// B (37): out[i*ncomp + c] = sum_j psi[j*ncomp + c] w_ij / sum_j w_ij, for all cells i.
void apply_B(const MeshWeights& w, const double* psi_voxels, int ncomp, double* out_cells);

/// Vector fields (3 components) in apply_F, apply_B and apply_Fp use an AVX2+FMA kernel chosen at run time
/// where the CPU has it (the library itself is built for baseline x86-64); the result differs from the
/// portable loop by round-off only (fused multiply-adds). simd_kernels() tells whether it is in use;
/// set_simd_kernels(false) (or the environment variable TFSI_INTERP_SIMD=0 at the first call) selects the
/// portable loops, set_simd_kernels(true) the SIMD kernel again where available; it returns simd_kernels().
bool simd_kernels();
bool set_simd_kernels(bool on);

/// F (36) on the listed voxels only (e.g. those under particles, ParticleStencil::touched); the
/// other entries of out_voxels are left as they are.
void apply_F_rows(const MeshWeights& w, const index_t* voxels, std::size_t n, const double* phi_cells, int ncomp,
                  double* out_voxels);
/// B (37) on the listed cells only; the other entries of out_cells are left as they are.
void apply_B_rows(const MeshWeights& w, const index_t* cells, std::size_t n, const double* psi_voxels, int ncomp,
                  double* out_cells);

/// Volume-error factors of (56)-(57): cell_factor[i] = 1 + E(C_i)/V(C_i), voxel_factor[j] = 1 + E(P_j)/V(P_j).
std::vector<double> cell_correction_factor(const MeshWeights& w);
std::vector<double> voxel_correction_factor(const MeshWeights& w);

/// Multiply an interleaved field in place by a per-entity factor: the corrected forces f^m, b^m (56).
void scale_field(const double* factor, std::size_t n, int ncomp, double* field);

/// Local conservation error (A6) of extensive transfer CFD -> pMesh, per cell:
/// e_i = sum_j V(P_j) f_w(i,j) / V(C_i) - 1 (0 on Cartesian meshes aligned with the lattice, A.2).
std::vector<double> local_error_cells(const MeshWeights& w);
/// The same in the other direction (pMesh -> CFD), per voxel: e_j = sum_i V(C_i) b_w(i,j) / V(P_j) - 1.
std::vector<double> local_error_voxels(const MeshWeights& w);

}  // namespace tfsi::interp
