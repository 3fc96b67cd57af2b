#include "pmesh_transfer.hpp"

#include <algorithm>
#include <cmath>

namespace tfsi::engine {

void PMeshTransfer::rebuild(const std::vector<FluidCells>& cells, double h) {
  stencil_valid_ = false;
  stencil_builds_ = 0;
  offset_.assign(cells.size() + 1, 0);
  centre_.clear();
  volume_.clear();
  bb_min_.clear();
  bb_max_.clear();
  for (std::size_t f = 0; f < cells.size(); ++f) {
    const FluidCells& c = cells[f];
    offset_[f + 1] = offset_[f] + c.size();
    centre_.insert(centre_.end(), c.centre.begin(), c.centre.end());
    volume_.insert(volume_.end(), c.volume.begin(), c.volume.end());
    bb_min_.insert(bb_min_.end(), c.bb_min.begin(), c.bb_min.end());
    bb_max_.insert(bb_max_.end(), c.bb_max.begin(), c.bb_max.end());
  }
  const std::size_t n = volume_.size();
  empty_ = n == 0;
  if (empty_) return;
  const interp::CellsView view{n, centre_.data(), volume_.data(), bb_min_.data(), bb_max_.data(), nullptr};
  const interp::CellStats s = interp::cell_stats(view);
  // Lattice with corners at integer multiples of h: identical voxels on every engine rank.
  interp::Lattice lattice;
  for (int a = 0; a < 3; ++a) {
    const double lo = h * std::floor(s.lo[a] / h + 1e-9);
    lattice.origin[a] = lo;
    lattice.h[a] = h;
    lattice.n[a] = std::max<interp::index_t>(1, interp::index_t(std::ceil((s.hi[a] - lo) / h - 1e-9)));
  }
  pmesh_ = interp::build_pmesh(lattice, view);   // voxels more than half fluid (boundary-adhering)
  weights_ = interp::build_weights(pmesh_, view); // (38)
}

const interp::ParticleStencil& PMeshTransfer::stencil(const double* x, std::size_t n) const {
  if (!stencil_valid_ || stencil_x_.size() != 3 * n || !std::equal(x, x + 3 * n, stencil_x_.begin())) {
    stencil_ = interp::build_particle_stencil(pmesh_, x, n);
    stencil_x_.assign(x, x + 3 * n);
    stencil_valid_ = true;
    ++stencil_builds_;
    ++total_stencil_builds_;
  }
  return stencil_;
}

void PMeshTransfer::solid_partial_sums(const double* x, const double* v, std::size_t n_particles,
                                       std::vector<std::vector<double>>& out) {
  const std::size_t n_fluid = offset_.size() - 1;
  out.assign(n_fluid, {});
  for (std::size_t f = 0; f < n_fluid; ++f) out[f].assign(5 * (offset_[f + 1] - offset_[f]), 0.0);
  if (empty_) return;
  const std::size_t n = volume_.size();
  alpha_cell_.assign(n, 0.0);
  mom_cell_.assign(3 * n, 0.0);
  if (n_particles > 0) {
    const interp::ParticleStencil& st = stencil(x, n_particles);
    alpha_vox_.assign(std::size_t(pmesh_.size()), 0.0);
    mom_vox_.assign(3 * std::size_t(pmesh_.size()), 0.0);
    interp::alpha_s(st, alpha_vox_.data());             // B'(1), (40)
    interp::apply_Bp(st, v, 3, mom_vox_.data());        // B'(v), (40)
    interp::apply_B(weights_, alpha_vox_.data(), 1, alpha_cell_.data());  // B, (37)
    interp::apply_B(weights_, mom_vox_.data(), 3, mom_cell_.data());
  }
  for (std::size_t f = 0; f < n_fluid; ++f)
    for (std::size_t k = 0; k < offset_[f + 1] - offset_[f]; ++k) {
      const std::size_t i = offset_[f] + k;
      const double d = weights_.cell_overlap[i];  // sum_j w_ij: B (37) times d is the numerator
      double* q = &out[f][5 * k];
      q[0] = alpha_cell_[i] * d;
      q[1] = mom_cell_[3 * i] * d;
      q[2] = mom_cell_[3 * i + 1] * d;
      q[3] = mom_cell_[3 * i + 2] * d;
      q[4] = d;
    }
}



void PMeshTransfer::fluid_to_particles(const std::vector<const double*>& u, const double* x, std::size_t n,
                                       double* out) {
  std::fill(out, out + 3 * n, 0.0);
  if (empty_ || n == 0) return;
  u_cells_.resize(3 * volume_.size());
  for (std::size_t f = 0; f + 1 < offset_.size(); ++f)
    std::copy(u[f], u[f] + 3 * (offset_[f + 1] - offset_[f]), u_cells_.begin() + 3 * offset_[f]);
  const interp::ParticleStencil& st = stencil(x, n);
  interp::fluid_to_particles(weights_, st, u_cells_.data(), 3, out, scratch_);  // F' o F, (36), (39)
}

void PMeshTransfer::coverage(const double* x, std::size_t n, double* fraction) const {
  std::fill(fraction, fraction + n, 0.0);
  if (empty_ || n == 0) return;
  const interp::ParticleStencil& st = stencil(x, n);
  for (std::size_t p = 0; p < n; ++p) {
    double v = 0.0;
    for (std::int64_t k = st.ptr[p]; k < st.ptr[p + 1]; ++k) v += st.overlap[static_cast<std::size_t>(k)];
    fraction[p] = st.particle_volume > 0 ? v / st.particle_volume : 0.0;
  }
}

}  // namespace tfsi::engine
