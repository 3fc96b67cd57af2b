// Conservation study on the unit cube (paper Section 4.1.1, Fig. 12, Appendix A.1):
// E_c (53) of Lambda (54) after one F/B round trip and the local error (A6), over pMesh spacings.
//   tfsi_interp_ec_study CASE_DIR [ratio ...]    ratio = dx_pMesh / dx_CFD (55); default 4 2.83 2 1.41 1 0.71 0.5
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdint>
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
  // TFSI_INTERP_KEEP_CENTRE=1: also keep the voxel holding each cell centre (PMeshOptions::keep_centre_voxels)
  if (const char* c = std::getenv("TFSI_INTERP_KEEP_CENTRE")) popt.keep_centre_voxels = c[0] == '1';
  // TFSI_INTERP_FILL=0: the fraction rule alone, without filling enclosed voxels (PMeshOptions::fill_enclosed)
  if (const char* c = std::getenv("TFSI_INTERP_FILL")) popt.fill_enclosed = c[0] != '0';
  WeightOptions wopt;  // TFSI_INTERP_WEIGHTS = bbox (default, (38)) | volume_scaled
  if (const char* c = std::getenv("TFSI_INTERP_WEIGHTS")) wopt.volume_scaled = std::string(c) == "volume_scaled";
  std::printf("# coverage %s%s%s, weights %s\n", popt.coverage == PMeshOptions::Coverage::any_overlap      ? "any_overlap"
              : popt.coverage == PMeshOptions::Coverage::volume_matched ? "volume_matched"
                                                                        : "fraction",
              popt.keep_centre_voxels ? " + keep_centre_voxels" : "",
              popt.coverage == PMeshOptions::Coverage::fraction && popt.fill_enclosed ? " + fill_enclosed" : "",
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
  // Boundary cells: bounding box touching a face of the domain's bounding box (the cube's faces).
  std::vector<char> boundary(cells.n, 0);
  std::size_t n_boundary = 0;
  for (std::size_t i = 0; i < cells.n; ++i) {
    for (int a = 0; a < 3; ++a)
      boundary[i] |= geo.bbox_min[3 * i + a] <= st.lo[a] + 1e-9 || geo.bbox_max[3 * i + a] >= st.hi[a] - 1e-9;
    n_boundary += boundary[i] ? 1 : 0;
  }
  auto wall_distance = [&](std::size_t i) {
    double d = 1e300;
    for (int a = 0; a < 3; ++a)
      d = std::min({d, geo.centre[3 * i + a] - st.lo[a], st.hi[a] - geo.centre[3 * i + a]});
    return d;
  };

  // (53) with the CFD integral of Lambda as reference (the round trip alone), and with the analytic
  // integral of (54) over the unit cube, 1 (the paper's "reference value of unity"; adds the quadrature
  // error; meaningful on the unit cube only). L1 = sum_i |B(F(Lambda))_i - Lambda_i| V_i / sum_i Lambda_i V_i:
  // the local round-trip error, which has no cancellation between cells (E_c is a signed sum).
  // Local error (A6) per cell: max and mean over all cells, over the boundary cells (bounding box on the
  // cube's faces) and over the interior ones, the 99th percentile, and where the maximum sits.
  std::printf("# sum_i Lambda(c_i) V_i = %.12f (analytic 1); %zu of %zu cells touch the boundary\n", ref, n_boundary,
              cells.n);
  std::printf("%8s %9s %9s %12s %13s %13s %11s | %9s %9s %9s %9s %9s %9s | %18s %8s %7s\n", "ratio", "dx_pMesh",
              "N_pMesh", "V_pMesh", "E_c(%)", "E_c,ref=1(%)", "L1(%)", "max|A6|", "max,bnd", "max,int", "mean,bnd",
              "mean,int", "p99", "argmax (x y z)", "d_wall", "t_w(s)");
  std::vector<double> hs, ecs, l1s, maxs, means;
  for (double r : ratios) {
    const auto t0 = std::chrono::steady_clock::now();
    const Lattice l = make_lattice(st.lo, st.hi, r * dx_cfd, true);
    const PMesh pm = build_pmesh(l, cells, popt);
    const MeshWeights w = build_weights(pm, cells, wopt);
    const double tw = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::vector<double> onp(std::size_t(pm.size())), back(cells.n);
    apply_F(w, lambda.data(), 1, onp.data());
    apply_B(w, onp.data(), 1, back.data());
    double got = 0.0, l1 = 0.0;
    for (std::size_t i = 0; i < cells.n; ++i) {
      got += back[i] * geo.volume[i];
      l1 += std::fabs(back[i] - lambda[i]) * geo.volume[i];
    }
    const double ec = (1.0 - got / ref) * 100.0;  // (53)
    l1 *= 100.0 / ref;
    const auto e = local_error_cells(w);           // (A6)
    double emax = 0.0, emax_b = 0.0, emax_i = 0.0, emean = 0.0, emean_b = 0.0, emean_i = 0.0;
    std::size_t arg = 0;
    std::vector<double> mag(cells.n);
    for (std::size_t i = 0; i < cells.n; ++i) {
      const double a = mag[i] = std::fabs(e[i]);
      if (a > emax) emax = a, arg = i;
      (boundary[i] ? emax_b : emax_i) = std::max(boundary[i] ? emax_b : emax_i, a);
      (boundary[i] ? emean_b : emean_i) += a;
      emean += a / double(cells.n);
    }
    emean_b /= double(std::max<std::size_t>(n_boundary, 1));
    emean_i /= double(std::max<std::size_t>(cells.n - n_boundary, 1));
    std::nth_element(mag.begin(), mag.begin() + std::ptrdiff_t(0.99 * double(cells.n)), mag.end());
    const double p99 = mag[std::size_t(0.99 * double(cells.n))];
    // (A6) split into its two terms (the algebra of A.1): e_i = E(C_i)/V(C_i) - t_i with
    // t_i = (1/V(C_i)) sum_j w_ij E(P_j) / (V(P_j) + E(P_j)) = (1 + E(C_i)/V(C_i)) B(E(P)/(V(P)+E(P)))_i:
    // the cell's own volume error (bounding box vs cell, or the part of the box outside the pMesh) and the
    // voxels' volume errors averaged over the cell. "literal" is the paper's printed right-hand side,
    // (E(C_i) - B(E(P_j), C_i)) / V(C_i) with the operator B of the extensive E(P_j).
    std::vector<double> g(std::size_t(pm.size())), ev(std::size_t(pm.size())), bg(cells.n), bev(cells.n);
    for (std::size_t j = 0; j < g.size(); ++j) {
      ev[j] = w.voxel_overlap[j] - w.voxel_volume;
      g[j] = w.voxel_overlap[j] > 0 ? ev[j] / w.voxel_overlap[j] : 0.0;
    }
    apply_B(w, g.data(), 1, bg.data());
    apply_B(w, ev.data(), 1, bev.data());
    std::vector<double> t1(cells.n), t2(cells.n);
    double t1max = 0, t2max = 0, t2max_i = 0, resid = 0, litmax = 0;
    for (std::size_t i = 0; i < cells.n; ++i) {
      t1[i] = w.cell_overlap[i] / geo.volume[i] - 1.0;
      t2[i] = (1.0 + t1[i]) * bg[i];
      t1max = std::max(t1max, std::fabs(t1[i]));
      t2max = std::max(t2max, std::fabs(t2[i]));
      if (!boundary[i]) t2max_i = std::max(t2max_i, std::fabs(t2[i]));
      resid = std::max(resid, std::fabs(e[i] - (t1[i] - t2[i])));
      litmax = std::max(litmax, std::fabs(t1[i] - bev[i] / geo.volume[i]));
    }
    std::printf("#   A6 terms at ratio %.3f: max|E(C)/V(C)| %.4f, max|voxel term| %.4f (interior cells %.4f), "
                "identity residual %.1e; max|paper's literal RHS| %.4f\n",
                r, t1max, t2max, t2max_i, resid, litmax);
    {  // lattice voxels left out of the pMesh, by depth (voxel layers from the lattice's outer faces; 0 =
       // the outer layer; meaningful for a box-shaped domain such as the cube)
      std::size_t by_depth[4] = {0, 0, 0, 0};
      for (index_t k = 0; k < l.n[2]; ++k)
        for (index_t j = 0; j < l.n[1]; ++j)
          for (index_t i = 0; i < l.n[0]; ++i) {
            if (pm.find(i, j, k) >= 0) continue;
            const index_t d = std::min({i, j, k, l.n[0] - 1 - i, l.n[1] - 1 - j, l.n[2] - 1 - k});
            ++by_depth[std::min<index_t>(d, 3)];
          }
      std::printf("#   lattice voxels not in the pMesh by depth 0 / 1 / 2 / >= 3 layers: %zu / %zu / %zu / %zu\n",
                  by_depth[0], by_depth[1], by_depth[2], by_depth[3]);
    }
    if (const char* dump = std::getenv("TFSI_INTERP_A6_DUMP")) {  // per-cell values for plotting
      char fn[512];
      std::snprintf(fn, sizeof fn, "%s_r%.2f.bin", dump, r);
      if (FILE* f = std::fopen(fn, "wb")) {
        const std::int64_t n = std::int64_t(cells.n);
        std::fwrite(&n, sizeof n, 1, f);
        std::vector<double> col(cells.n);
        for (int a = 0; a < 3; ++a) {
          for (std::size_t i = 0; i < cells.n; ++i) col[i] = geo.centre[3 * i + std::size_t(a)];
          std::fwrite(col.data(), sizeof(double), cells.n, f);
        }
        std::fwrite(e.data(), sizeof(double), cells.n, f);
        std::fwrite(t1.data(), sizeof(double), cells.n, f);
        std::fwrite(t2.data(), sizeof(double), cells.n, f);
        for (std::size_t i = 0; i < cells.n; ++i) col[i] = boundary[i] ? 1.0 : 0.0;
        std::fwrite(col.data(), sizeof(double), cells.n, f);
        for (std::size_t i = 0; i < cells.n; ++i) col[i] = wall_distance(i);
        std::fwrite(col.data(), sizeof(double), cells.n, f);
        std::fclose(f);
      }
    }
    char where[64];
    std::snprintf(where, sizeof where, "%.3f %.3f %.3f%s", geo.centre[3 * arg], geo.centre[3 * arg + 1],
                  geo.centre[3 * arg + 2], boundary[arg] ? " b" : " i");
    std::printf("%8.3f %9.5f %9d %12.8f %13.5e %13.5e %11.4e | %9.4f %9.4f %9.4f %9.4f %9.4f %9.4f | %18s %8.4f %7.3f\n", r,
                l.h[0], pm.size(), pm.volume(), ec, (1.0 - got) * 100.0, l1, emax, emax_b, emax_i, emean_b, emean_i, p99,
                where, wall_distance(arg), tw);
    hs.push_back(l.h[0]);
    ecs.push_back(std::fabs(ec));
    l1s.push_back(l1);
    maxs.push_back(emax);
    means.push_back(emean);
  }
  // Least-squares slopes of log(metric) against log dx_pMesh (Fig. 12(a)), over all ratios and over the
  // ratios >= 1 (the paper's "practically usable range": dx_pMesh no finer than dx_CFD).
  auto slope = [&](const std::vector<double>& y, double min_ratio) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int n = 0;
    for (std::size_t k = 0; k < hs.size(); ++k) {
      if (!(y[k] > 0) || ratios[k] < min_ratio - 1e-9) continue;
      const double x = std::log(hs[k]), v = std::log(y[k]);
      sx += x, sy += v, sxx += x * x, sxy += x * v, ++n;
    }
    return n >= 2 ? (n * sxy - sx * sy) / (n * sxx - sx * sx) : NAN;
  };
  if (hs.size() >= 2) {
    std::printf("# fitted orders (slope of log metric vs log dx_pMesh; paper's |E_c|: tet 0.8, poly 1.7):\n");
    std::printf("#   |E_c|:      all ratios %.2f, ratios >= 1 %.2f\n", slope(ecs, 0.0), slope(ecs, 1.0));
    std::printf("#   L1:         all ratios %.2f, ratios >= 1 %.2f\n", slope(l1s, 0.0), slope(l1s, 1.0));
    std::printf("#   max|A6|:    all ratios %.2f, ratios >= 1 %.2f\n", slope(maxs, 0.0), slope(maxs, 1.0));
    std::printf("#   mean|A6|:   all ratios %.2f, ratios >= 1 %.2f\n", slope(means, 0.0), slope(means, 1.0));
  }
  return 0;
}
