#pragma once
// pMesh <-> particle cloud: F' (39), B' (40), alpha_s, and the compositions (41).

#include <vector>

#include "tfsi/interp/weights.hpp"

namespace tfsi::interp {

/// Particle I is the cuboid of edge `size` centred at its position (a floating pMesh cell), so its
/// overlaps with voxels are exact products of 1-D interval overlaps. Overlaps with lattice voxels
/// that are not part of the pMesh are dropped; covered_volume says how much of each particle the
/// pMesh holds (equal to V(I) for a particle inside the pMesh).
struct ParticleStencil {
  index_t n_particles = 0;
  index_t n_voxels = 0;
  std::vector<std::int64_t> ptr;  // n_particles + 1
  std::vector<index_t> voxel;
  std::vector<double> overlap;    // V(P_j ∩ I)
  std::vector<double> covered_volume;
  std::vector<index_t> touched;   // the voxels some particle overlaps, ascending
  double particle_volume = 0.0;   // V(I)
  double voxel_volume = 0.0;      // V(P_j)
};

/// @param position interleaved particle centres (3 n).
/// @param size cuboid edges; a non-positive entry means "the lattice spacing" on that axis.
ParticleStencil build_particle_stencil(const PMesh& pmesh, const double* position, std::size_t n,
                                       std::array<double, 3> size = {0.0, 0.0, 0.0});

/// F' (39): out[I] = (1/V(I)) sum_j chi_j V(P_j ∩ I).
void apply_Fp(const ParticleStencil& s, const double* chi_voxels, int ncomp, double* out_particles);

/// B' (40): out[j] = (1/V(P_j)) sum_I Omega_I V(P_j ∩ I) over all active voxels (out is overwritten).
void apply_Bp(const ParticleStencil& s, const double* omega_particles, int ncomp, double* out_voxels);

/// alpha_s = B'(Omega = 1) (40).
void alpha_s(const ParticleStencil& s, double* out_voxels);

/// I_f->s = F' o F (41), F evaluated on the touched voxels only. voxel_scratch holds n_voxels * ncomp
/// doubles (resized if smaller).
void fluid_to_particles(const MeshWeights& w, const ParticleStencil& s, const double* phi_cells, int ncomp,
                        double* out_particles, std::vector<double>& voxel_scratch);
/// I_s->f = B o B' (41).
void particles_to_fluid(const MeshWeights& w, const ParticleStencil& s, const double* omega_particles, int ncomp,
                        double* out_cells, std::vector<double>& voxel_scratch);

}  // namespace tfsi::interp
