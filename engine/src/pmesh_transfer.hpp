// Solid -> fluid transfer through the pMesh: B' (40) from the particles to the pMesh voxels, then B (37)
// with the bounding-box weights (38) to the CFD cells an engine rank received (interp/ operators).
//
// The pMesh lattice of every engine rank has spacing d_p and corners at integer multiples of d_p, so the
// voxels of all ranks coincide and a particle on the lattice site (i + 1/2) d_p is exactly one voxel.
// Each rank builds its pMesh over the cells it received (those overlapping its active boxes). For a cell
// that touches one of its particles, the rank has all the cells around that cell (coupling.active_margin >=
// one cell), so it sees the same pMesh voxels over the cell as a single rank would and the same
// denominator sum_j w_ij. The fluid adds the ranks' numerators and takes that denominator.
#pragma once

#include "tfsi/interp/interp.hpp"

#include <cstddef>
#include <vector>

namespace tfsi::engine {

// Geometry of the cells received from one fluid rank (3 doubles per cell for the vectors).
struct FluidCells {
  std::vector<double> centre, volume, bb_min, bb_max;
  std::size_t size() const { return volume.size(); }
};

class PMeshTransfer {
 public:
  // (Re)builds the pMesh and the weights over all received cells (in fluid-rank order).
  void rebuild(const std::vector<FluidCells>& cells, double spacing);

  // For the received cells of fluid rank f: per cell 5 doubles,
  //   sum_j alpha_j w_ij, sum_j (alpha u_s)_j w_ij (3), sum_j w_ij
  // with alpha = B'(1) and alpha u_s = B'(v) of this rank's particles (positions x, velocities v).
  void solid_partial_sums(const double* x, const double* v, std::size_t n_particles,
                          std::vector<std::vector<double>>& out_per_fluid_rank);

  // I_f->s = F' o F (41): the fluid velocity at the particles (3 per particle) from the velocities of the
  // received cells (u_per_fluid_rank[f]: 3 per cell of fluid rank f, in the order they were received).
  void fluid_to_particles(const std::vector<const double*>& u_per_fluid_rank, const double* x,
                          std::size_t n_particles, double* u_particles);

  // Fraction of each particle's cuboid that lies on pMesh voxels, i.e. inside the received fluid cells
  // (0: the particle is outside the fluid domain, or outside this rank's active region).
  void coverage(const double* x, std::size_t n_particles, double* fraction) const;

  std::size_t voxels() const { return pmesh_.voxel_id.size(); }
  double pmesh_volume() const { return pmesh_.volume(); }
  // How many particle stencils were built since the last rebuild() (each distinct set of positions once).
  long stencil_builds() const { return stencil_builds_; }
  long total_stencil_builds() const { return total_stencil_builds_; }  // over every rebuild

 private:
  std::vector<std::size_t> offset_;  // first cell of each fluid rank in the concatenated list
  std::vector<double> centre_, volume_, bb_min_, bb_max_;
  interp::PMesh pmesh_;
  interp::MeshWeights weights_;
  std::vector<double> alpha_vox_, mom_vox_, alpha_cell_, mom_cell_, u_cells_, scratch_;
  bool empty_ = true;
  // The particle stencil of the last positions asked for: the force (32) and the coverage guard at time t use
  // the positions the last solid_partial_sums sent, so one build serves all three.
  const interp::ParticleStencil& stencil(const double* x, std::size_t n) const;
  mutable interp::ParticleStencil stencil_;
  mutable std::vector<double> stencil_x_;
  mutable bool stencil_valid_ = false;
  mutable long stencil_builds_ = 0, total_stencil_builds_ = 0;
};

}  // namespace tfsi::engine
