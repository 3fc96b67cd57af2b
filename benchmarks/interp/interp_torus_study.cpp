// Half-torus transfer (paper Section 3.1, Figs. 2, 4, 5) with an analytic velocity field in place of
// the paper's pimpleFoam solution: pMesh volume against the CFD volume for each coverage rule, the
// time of one vector F, and the Pearson correlation of |u| along the lines through (R, -R, 0) and
// (R, R, 0), 0 <= R <= 4, between the pMesh (F(u)) and the CFD cells (and the exact field).
//   tfsi_interp_torus_study CASE_DIR [spacing = 0.032] [U_FILE]
// With U_FILE (an ASCII volVectorField on CASE_DIR's mesh, e.g. from halftorus_flow.sh) that field is
// transferred instead of the analytic one (and "exact" is then that field at the dominant cell too).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "halftorus_case.hpp"
#include "polymesh_reader.hpp"
#include "tfsi/interp/interp.hpp"

using namespace tfsi::interp;
using tfsi::halftorus::pearson;
using tfsi::halftorus::velocity;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s CASE_DIR [spacing]\n", argv[0]);
    return 2;
  }
  const double spacing = argc > 2 ? std::atof(argv[2]) : 0.032;
  const auto mesh = tfsi::polymesh::read_polymesh(argv[1]);
  const auto geo = tfsi::polymesh::cell_geometry(mesh);
  const CellsView cells = geo.view();
  const CellStats st = cell_stats(cells);
  std::printf("# %s: %zu cells, V_CFD = %.4f m^3 (analytic torus %.4f), dx_CFD (55) = %.4f, dx_pMesh = %.4f\n", argv[1],
              cells.n, st.sum_volume, std::pow(std::acos(-1.0), 2) * 3.0, mean_cell_size(st), spacing);
  std::printf("# paper (911,284 voxels at 0.032 on its own mesh): V_pMesh 29.4656 vs V_CFD 29.4477 (+0.061 %%)\n");
  const Lattice lattice = make_lattice(st.lo, st.hi, spacing, false);

  const std::pair<PMeshOptions::Coverage, const char*> rules[] = {{PMeshOptions::Coverage::fraction, "fraction"},
                                                                  {PMeshOptions::Coverage::volume_matched, "volume_matched"},
                                                                  {PMeshOptions::Coverage::any_overlap, "any_overlap"}};
  std::printf("%-15s %10s %12s %10s\n", "coverage", "N_pMesh", "V_pMesh", "dV/V_CFD");
  for (const auto& [rule, name] : rules) {
    PMeshOptions o;
    o.coverage = rule;
    const PMesh pm = build_pmesh(lattice, cells, o);
    std::printf("%-15s %10d %12.4f %+9.3f%%\n", name, pm.size(), pm.volume(), (pm.volume() / st.sum_volume - 1.0) * 100.0);
  }

  const auto t0 = std::chrono::steady_clock::now();
  const PMesh pm = build_pmesh(lattice, cells);
  const MeshWeights w = build_weights(pm, cells);
  const double tw = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::vector<double> u(3 * cells.n), up(3 * std::size_t(pm.size()));
  const bool solved = argc > 3;
  if (solved)
    u = tfsi::polymesh::read_internal_field(argv[3], 3, cells.n);
  else
    for (std::size_t i = 0; i < cells.n; ++i) velocity(geo.centre.data() + 3 * i, u.data() + 3 * i);
  std::printf("# velocity: %s\n", solved ? argv[3] : "analytic (halftorus_case.hpp)");
  double tf = 1e300;
  for (int r = 0; r < 5; ++r) {
    const auto a = std::chrono::steady_clock::now();
    apply_F(w, u.data(), 3, up.data());
    tf = std::min(tf, std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
  }
  std::printf("# fraction pMesh: t_pmesh + t_w = %.3f s, one vector F = %.1f ms on one core (paper: 17 ms per transfer on 6)\n",
              tw, tf * 1e3);

  // Lines of Fig. 5(e)-(f).
  for (const double sy : {-1.0, 1.0}) {
    const auto line = tfsi::halftorus::sample_line(pm, w, u.data(), up.data(), sy);
    if (solved)
      std::printf("line through (R, %+.0fR, 0): %zu samples, Pearson |u| pMesh vs CFD %.5f\n", sy, line.pmesh.size(),
                  pearson(line.pmesh, line.cfd));
    else
      std::printf("line through (R, %+.0fR, 0): %zu samples, Pearson |u| pMesh vs CFD %.5f, pMesh vs exact %.5f\n", sy,
                  line.pmesh.size(), pearson(line.pmesh, line.cfd), pearson(line.pmesh, line.exact));
  }
  return 0;
}
