#pragma once
// The half-torus transfer case of paper Section 3.1 with an analytic velocity field in place of the
// paper's pimpleFoam solution (shared by test_interp_foam and tfsi_interp_torus_study).
// Geometry (make_mesh.sh halftorus): tube radius 1 about the circle of radius 3 in z = 0, x >= 0.

#include <algorithm>
#include <cmath>
#include <vector>

#include "tfsi/interp/interp.hpp"

namespace tfsi::halftorus {

/// Axial flow along the tube, modulated along it and across it, plus a swirl in the cross-section.
inline void velocity(const double* x, double* u) {
  const double rho = std::hypot(x[0], x[1]), phi = std::atan2(x[1], x[0]);
  const double r = rho - 3.0, z = x[2];
  const double bulk = std::max(0.0, 1.0 - (r * r + z * z));
  const double axial = 5.0 * bulk * (1.0 + 0.3 * std::sin(3.0 * phi) + 0.5 * r);
  const double swirl = 1.5 * bulk;
  const double ur = -swirl * z, uz = swirl * r;
  u[0] = -axial * std::sin(phi) + ur * std::cos(phi);
  u[1] = axial * std::cos(phi) + ur * std::sin(phi);
  u[2] = uz;
}

inline double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = double(a.size());
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) ma += a[i] / n, mb += b[i] / n;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

struct LineSamples {
  std::vector<double> pmesh, cfd, exact;  // |u| at the samples
};

/// |u| along the line through (R, sy R, 0), 0 <= R <= 4 (Fig. 5(e)-(f)), sampled every h/4 where the
/// line is inside the pMesh: the pMesh value F(u), the CFD value (the voxel's dominant cell, largest
/// weight) and the exact field at the sample point.
inline LineSamples sample_line(const interp::PMesh& pm, const interp::MeshWeights& w, const double* u_cells,
                               const double* u_voxels, double sy) {
  LineSamples s;
  const auto& l = pm.lattice;
  auto norm = [](const double* v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); };
  for (double R = 0.0; R <= 4.0; R += 0.25 * l.h[0]) {
    const double x[3] = {R, sy * R, 0.0};
    interp::index_t ijk[3];
    bool in = true;
    for (int a = 0; a < 3; ++a) {
      const double f = std::floor((x[a] - l.origin[a]) / l.h[a]);
      in = in && f >= 0 && f < l.n[a];
      ijk[a] = in ? interp::index_t(f) : 0;
    }
    const interp::index_t v = in ? pm.find(ijk[0], ijk[1], ijk[2]) : -1;
    if (v < 0) continue;
    interp::index_t best = -1;
    double bw = -1.0;
    for (std::int64_t k = w.v2c_ptr[std::size_t(v)]; k < w.v2c_ptr[std::size_t(v) + 1]; ++k)
      if (w.v2c_w[std::size_t(k)] > bw) bw = w.v2c_w[std::size_t(k)], best = w.row_cell[std::size_t(w.v2c_cell[std::size_t(k)])];
    double ue[3];
    velocity(x, ue);
    s.pmesh.push_back(norm(u_voxels + 3 * std::size_t(v)));
    s.cfd.push_back(norm(u_cells + 3 * std::size_t(best)));
    s.exact.push_back(norm(ue));
  }
  return s;
}

}  // namespace tfsi::halftorus
