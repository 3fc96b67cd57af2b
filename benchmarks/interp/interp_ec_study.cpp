// Conservation study on the unit cube (paper Section 4.1.1, Fig. 12, Appendix A.1):
// E_c (53) of Lambda (54) after one F/B round trip and the local error (A6), over pMesh spacings.
//   tfsi_interp_ec_study CASE_DIR [ratio ...]    ratio = dx_pMesh / dx_CFD (55); default 4 2.83 2 1.41 1 0.71 0.5
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "polymesh_reader.hpp"
#include "tfsi/interp/interp.hpp"

using namespace tfsi::interp;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s CASE_DIR [dx_pMesh/dx_CFD ...]\n", argv[0]);
    return 2;
  }
  std::vector<double> ratios;
  for (int a = 2; a < argc; ++a) ratios.push_back(std::atof(argv[a]));
  if (ratios.empty()) ratios = {4.0, 2.83, 2.0, 1.41, 1.0, 0.71, 0.5};

  PMeshOptions popt;  // TFSI_INTERP_COVERAGE = fraction (default) | volume_matched | any_overlap
  if (const char* c = std::getenv("TFSI_INTERP_COVERAGE"))
  {
    if (std::string(c) == "any_overlap") popt.coverage = PMeshOptions::Coverage::any_overlap;
    if (std::string(c) == "volume_matched") popt.coverage = PMeshOptions::Coverage::volume_matched;
  }
  WeightOptions wopt;  // TFSI_INTERP_WEIGHTS = bbox (default, (38)) | volume_scaled
  if (const char* c = std::getenv("TFSI_INTERP_WEIGHTS")) wopt.volume_scaled = std::string(c) == "volume_scaled";
  std::printf("# coverage %s, weights %s\n", popt.coverage == PMeshOptions::Coverage::any_overlap      ? "any_overlap"
              : popt.coverage == PMeshOptions::Coverage::volume_matched ? "volume_matched"
                                                                        : "fraction",
              wopt.volume_scaled ? "volume_scaled" : "bbox (38)");
  const auto mesh = tfsi::polymesh::read_polymesh(argv[1]);
  const auto geo = tfsi::polymesh::cell_geometry(mesh);
  const CellsView cells = geo.view();
  const CellStats st = cell_stats(cells);
  const double dx_cfd = mean_cell_size(st);
  int fmin = 1 << 30, fmax = 0;
  for (int f : geo.n_faces) fmin = std::min(fmin, f), fmax = std::max(fmax, f);
  std::printf("# %s: %zu cells, %zu faces, %d-%d faces per cell, CFD volume %.12f, dx_CFD (55) = %.6g\n", argv[1],
              cells.n, mesh.n_faces(), fmin, fmax, st.sum_volume, dx_cfd);

  const auto pi = std::acos(-1.0);
  std::vector<double> lambda(cells.n);
  double ref = 0.0;
  for (std::size_t i = 0; i < cells.n; ++i) {
    const double* x = geo.centre.data() + 3 * i;
    lambda[i] = 1.0 + std::sin(2 * pi * x[0]) * std::sin(2 * pi * x[1]) * std::sin(2 * pi * x[2]);  // (54)
    ref += lambda[i] * geo.volume[i];
  }
  // Boundary cells: bounding box touching a face of the cube.
  std::vector<char> boundary(cells.n, 0);
  for (std::size_t i = 0; i < cells.n; ++i)
    for (int a = 0; a < 3; ++a)
      boundary[i] |= geo.bbox_min[3 * i + a] <= st.lo[a] + 1e-9 || geo.bbox_max[3 * i + a] >= st.hi[a] - 1e-9;

  // (53) with the CFD integral of Lambda as reference (the round trip alone), and with the analytic
  // integral of (54) over the unit cube, 1 (the paper's "reference value of unity"; adds the quadrature
  // error; meaningful on the unit cube only).
  std::printf("# sum_i Lambda(c_i) V_i = %.12f (analytic 1)\n", ref);
  std::printf("%10s %10s %10s %12s %14s %14s %12s %12s %12s %9s\n", "ratio", "dx_pMesh", "N_pMesh", "V_pMesh", "E_c(%)",
              "E_c,ref=1(%)", "max|A6|", "max|A6|int", "mean|A6|", "t_w(s)");
  std::vector<double> hs, ecs;
  for (double r : ratios) {
    const auto t0 = std::chrono::steady_clock::now();
    const Lattice l = make_lattice(st.lo, st.hi, r * dx_cfd, true);
    const PMesh pm = build_pmesh(l, cells, popt);
    const MeshWeights w = build_weights(pm, cells, wopt);
    const double tw = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::vector<double> onp(std::size_t(pm.size())), back(cells.n);
    apply_F(w, lambda.data(), 1, onp.data());
    apply_B(w, onp.data(), 1, back.data());
    double got = 0.0;
    for (std::size_t i = 0; i < cells.n; ++i) got += back[i] * geo.volume[i];
    const double ec = (1.0 - got / ref) * 100.0;  // (53)
    const auto e = local_error_cells(w);           // (A6)
    double emax = 0.0, emax_int = 0.0, emean = 0.0;
    for (std::size_t i = 0; i < cells.n; ++i) {
      const double a = std::fabs(e[i]);
      emax = std::max(emax, a);
      if (!boundary[i]) emax_int = std::max(emax_int, a);
      emean += a / double(cells.n);
    }
    std::printf("%10.3f %10.5f %10d %12.8f %14.6e %14.6e %12.4e %12.4e %12.4e %9.3f\n", r, l.h[0], pm.size(), pm.volume(),
                ec, (1.0 - got) * 100.0, emax, emax_int, emean, tw);
    hs.push_back(l.h[0]);
    ecs.push_back(std::fabs(ec));
  }
  // Least-squares slope of log|E_c| against log dx_pMesh: the convergence order of Fig. 12(a).
  if (hs.size() >= 2) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int n = 0;
    for (std::size_t k = 0; k < hs.size(); ++k) {
      if (!(ecs[k] > 0)) continue;
      const double x = std::log(hs[k]), y = std::log(ecs[k]);
      sx += x, sy += y, sxx += x * x, sxy += x * y, ++n;
    }
    if (n >= 2) std::printf("# fitted order of |E_c| vs dx_pMesh: %.2f (paper: tet 0.8, poly 1.7)\n", (n * sxy - sx * sy) / (n * sxx - sx * sx));
  }
  return 0;
}
