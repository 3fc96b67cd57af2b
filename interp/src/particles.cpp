#include "tfsi/interp/particles.hpp"

#include <algorithm>

#include "binning.hpp"
#include "gather_kernels.hpp"

namespace tfsi::interp {

ParticleStencil build_particle_stencil(const PMesh& pmesh, const double* position, std::size_t n,
                                       std::array<double, 3> size) {
  const Lattice& l = pmesh.lattice;
  for (int a = 0; a < 3; ++a)
    if (!(size[a] > 0.0)) size[a] = l.h[a];
  ParticleStencil s;
  s.n_particles = index_t(n);
  s.n_voxels = pmesh.size();
  s.particle_volume = size[0] * size[1] * size[2];
  s.voxel_volume = pmesh.voxel_volume();
  s.ptr.assign(n + 1, 0);
  s.covered_volume.assign(n, 0.0);
  s.voxel.reserve(8 * n);
  s.overlap.reserve(8 * n);
  std::vector<double> bx, by, bz;
  const std::size_t nx = std::size_t(pmesh.window_n[0]), ny = std::size_t(pmesh.window_n[1]);
  for (std::size_t p = 0; p < n; ++p) {
    const double* x = position + 3 * p;
    index_t f0 = 0, f1 = 0, f2 = 0;
    // A particle is a floating pMesh cell: exact box overlaps, products of 1-D overlaps. (39)-(40)
    const index_t m0 = detail::bin_axis(x[0] - 0.5 * size[0], x[0] + 0.5 * size[0], l.origin[0], l.h[0],
                                        pmesh.window_lo[0], pmesh.window_lo[0] + pmesh.window_n[0], bx, f0);
    const index_t m1 = m0 ? detail::bin_axis(x[1] - 0.5 * size[1], x[1] + 0.5 * size[1], l.origin[1], l.h[1],
                                             pmesh.window_lo[1], pmesh.window_lo[1] + pmesh.window_n[1], by, f1)
                          : 0;
    const index_t m2 = m1 ? detail::bin_axis(x[2] - 0.5 * size[2], x[2] + 0.5 * size[2], l.origin[2], l.h[2],
                                             pmesh.window_lo[2], pmesh.window_lo[2] + pmesh.window_n[2], bz, f2)
                          : 0;
    double covered = 0.0;
    for (index_t k = 0; k < m2; ++k)
      for (index_t j = 0; j < m1; ++j) {
        const index_t* map = pmesh.window_to_local.data() + std::size_t(f0 - pmesh.window_lo[0]) +
                             nx * (std::size_t(f1 + j - pmesh.window_lo[1]) + ny * std::size_t(f2 + k - pmesh.window_lo[2]));
        for (index_t i = 0; i < m0; ++i) {
          if (map[i] < 0) continue;
          const double ov = bx[std::size_t(i)] * by[std::size_t(j)] * bz[std::size_t(k)];
          s.voxel.push_back(map[i]);
          s.overlap.push_back(ov);
          covered += ov;
        }
      }
    s.covered_volume[p] = covered;
    s.ptr[p + 1] = std::int64_t(s.voxel.size());
  }
  std::vector<char> mark(std::size_t(s.n_voxels), 0);
  for (index_t v : s.voxel) mark[std::size_t(v)] = 1;
  for (std::size_t v = 0; v < mark.size(); ++v)
    if (mark[v]) s.touched.push_back(index_t(v));
  return s;
}

void apply_Fp(const ParticleStencil& s, const double* chi_voxels, int ncomp, double* out_particles) {
  detail::csr_gather(s.ptr.data(), s.voxel.data(), s.overlap.data(), s.n_particles, chi_voxels, ncomp, out_particles);
  const double inv = 1.0 / s.particle_volume;  // (39)
  const std::size_t m = std::size_t(s.n_particles) * std::size_t(ncomp);
  for (std::size_t i = 0; i < m; ++i) out_particles[i] *= inv;
}

void apply_Bp(const ParticleStencil& s, const double* omega_particles, int ncomp, double* out_voxels) {
  const std::size_t nc = std::size_t(ncomp);
  std::fill(out_voxels, out_voxels + std::size_t(s.n_voxels) * nc, 0.0);
  const double inv = 1.0 / s.voxel_volume;  // (40)
  for (std::size_t p = 0; p < std::size_t(s.n_particles); ++p) {
    const double* om = omega_particles + p * nc;
    for (std::int64_t k = s.ptr[p]; k < s.ptr[p + 1]; ++k) {
      double* y = out_voxels + std::size_t(s.voxel[std::size_t(k)]) * nc;
      const double wk = s.overlap[std::size_t(k)] * inv;
      for (std::size_t c = 0; c < nc; ++c) y[c] += wk * om[c];
    }
  }
}

void alpha_s(const ParticleStencil& s, double* out_voxels) {
  std::fill(out_voxels, out_voxels + s.n_voxels, 0.0);
  const double inv = 1.0 / s.voxel_volume;  // (40) with Omega = 1
  for (std::size_t k = 0; k < s.voxel.size(); ++k) out_voxels[s.voxel[k]] += s.overlap[k] * inv;
}

void fluid_to_particles(const MeshWeights& w, const ParticleStencil& s, const double* phi_cells, int ncomp,
                        double* out_particles, std::vector<double>& voxel_scratch) {
  const std::size_t need = std::size_t(w.n_voxels) * std::size_t(ncomp);
  if (voxel_scratch.size() < need) voxel_scratch.resize(need);
  apply_F_rows(w, s.touched.data(), s.touched.size(), phi_cells, ncomp, voxel_scratch.data());  // (41): F' o F
  apply_Fp(s, voxel_scratch.data(), ncomp, out_particles);
}

void particles_to_fluid(const MeshWeights& w, const ParticleStencil& s, const double* omega_particles, int ncomp,
                        double* out_cells, std::vector<double>& voxel_scratch) {
  const std::size_t need = std::size_t(w.n_voxels) * std::size_t(ncomp);
  if (voxel_scratch.size() < need) voxel_scratch.resize(need);
  apply_Bp(s, omega_particles, ncomp, voxel_scratch.data());  // (41): B o B'
  apply_B(w, voxel_scratch.data(), ncomp, out_cells);
}

}  // namespace tfsi::interp
