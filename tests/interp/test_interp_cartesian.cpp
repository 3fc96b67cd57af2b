// F and B on Cartesian CFD meshes: exactness and conservation (paper A.2), boundedness, (55)-(57).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "cartesian_cells.hpp"
#include "tfsi/interp/interp.hpp"

using namespace tfsi::interp;
using tfsi::interp::testing::cartesian;

namespace {

std::vector<double> random_field(std::size_t n, int ncomp, unsigned seed) {
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> u(-1.0, 2.0);
  std::vector<double> f(n * std::size_t(ncomp));
  for (double& x : f) x = u(g);
  return f;
}

double integral(const std::vector<double>& f, int ncomp, int c, const double* vol, double vconst = 0.0) {
  double s = 0.0;
  for (std::size_t i = 0; i < f.size() / std::size_t(ncomp); ++i) s += f[i * std::size_t(ncomp) + std::size_t(c)] * (vol ? vol[i] : vconst);
  return s;
}

double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::fabs(a[i] - b[i]));
  return m;
}

}  // namespace

TEST_CASE("spacing heuristic (55) and lattice fitting", "[interp]") {
  const auto cells = cartesian({-0.5, -0.5, -0.5}, {0.5, 0.5, 0.5}, {10, 10, 10});
  const CellStats s = cell_stats(cells.view());
  CHECK(mean_cell_size(s) == Approx(0.1).epsilon(1e-12));  // 1000 cube roots summed
  CHECK(s.sum_volume == Approx(1.0).epsilon(1e-14));
  const Lattice l = make_lattice(cells.view(), 0.0);  // heuristic: one voxel per cell
  CHECK(l.n == std::array<index_t, 3>{10, 10, 10});
  const Lattice f = make_lattice(cells.view(), 0.3, true);  // 1/0.3 rounds to 3 voxels of 1/3
  CHECK(f.n[0] == 3);
  CHECK(f.h[0] == Approx(1.0 / 3.0));
  const Lattice u = make_lattice(cells.view(), 0.3, false);  // keeps 0.3, rounds the count up
  CHECK(u.n[0] == 4);
  CHECK(u.h[0] == 0.3);
  CHECK_THROWS_AS(make_lattice(s.lo, s.lo, 0.1), std::invalid_argument);
}

TEST_CASE("aligned Cartesian mesh: F and B exact, round trip to round-off (A.2)", "[interp]") {
  const int ncomp = GENERATE(1, 3, 9);
  CAPTURE(ncomp);
  const auto cells = cartesian({-0.5, -0.25, 0.0}, {0.5, 0.35, 0.4}, {10, 6, 4});
  const Lattice l = make_lattice(cells.view(), 0.1);
  const PMesh pm = build_pmesh(l, cells.view());
  REQUIRE(pm.size() == 240);
  CHECK(pm.volume() == Approx(0.24).epsilon(1e-13));
  const MeshWeights w = build_weights(pm, cells.view());
  CHECK(w.nnz() == 240);  // one voxel per cell
  CHECK(w.uncovered_cells() == 0);

  const auto phi = random_field(240, ncomp, 7);
  std::vector<double> onp(240 * std::size_t(ncomp)), back(phi.size());
  apply_F(w, phi.data(), ncomp, onp.data());
  // F exact: the voxel holding cell i's centre carries phi_i.
  for (std::size_t i = 0; i < 240; ++i) {
    std::array<index_t, 3> ijk;
    for (int a = 0; a < 3; ++a) ijk[a] = index_t(std::floor((cells.centre[3 * i + a] - l.origin[a]) / l.h[a]));
    const index_t v = pm.find(ijk[0], ijk[1], ijk[2]);
    REQUIRE(v >= 0);
    for (int c = 0; c < ncomp; ++c) CHECK(onp[std::size_t(v) * ncomp + c] == Approx(phi[i * ncomp + c]).epsilon(1e-14));
  }
  apply_B(w, onp.data(), ncomp, back.data());
  CHECK(max_abs_diff(back, phi) < 1e-14);
  // E(C_i) = E(P_j) = 0, so the local error (A6) vanishes.
  const auto ec = local_error_cells(w), ev = local_error_voxels(w);
  CHECK(std::fabs(*std::max_element(ec.begin(), ec.end(), [](double a, double b) { return std::fabs(a) < std::fabs(b); })) < 1e-13);
  CHECK(std::fabs(*std::max_element(ev.begin(), ev.end(), [](double a, double b) { return std::fabs(a) < std::fabs(b); })) < 1e-13);
  for (double f : cell_correction_factor(w)) CHECK(f == Approx(1.0).epsilon(1e-13));
  for (double f : voxel_correction_factor(w)) CHECK(f == Approx(1.0).epsilon(1e-13));
}

TEST_CASE("Cartesian cells coarser, finer and refined with hanging faces: exact conservation", "[interp]") {
  // Cells of 0.1 (0.05 where refined) against voxels of 0.05 or 0.1: every cell is a union of voxels or
  // every voxel a union of cells, so E(C_i) = E(P_j) = 0 and both F and B conserve exactly (A.2).
  const double h = GENERATE(0.05, 0.1);
  CAPTURE(h);
  const auto cells = cartesian({-0.5, -0.5, -0.5}, {0.5, 0.5, 0.5}, {10, 10, 10}, {-0.5, -0.5, -0.5}, {0.0, 0.0, 0.5});
  REQUIRE(cells.volume.size() == 750 + 250 * 8);
  const PMesh pm = build_pmesh(make_lattice(cells.view(), h), cells.view());
  CHECK(pm.volume() == Approx(1.0).epsilon(1e-13));
  const MeshWeights w = build_weights(pm, cells.view());
  const auto phi = random_field(cells.volume.size(), 3, 11);
  std::vector<double> onp(std::size_t(pm.size()) * 3), back(phi.size()), again(onp.size());
  apply_F(w, phi.data(), 3, onp.data());
  apply_B(w, onp.data(), 3, back.data());
  for (int c = 0; c < 3; ++c) {
    const double ref = integral(phi, 3, c, cells.volume.data());
    CHECK(integral(onp, 3, c, nullptr, pm.voxel_volume()) == Approx(ref).epsilon(1e-13));
    CHECK(integral(back, 3, c, cells.volume.data()) == Approx(ref).epsilon(1e-13));
  }
  const auto e = local_error_cells(w);
  for (double x : e) REQUIRE(std::fabs(x) < 1e-13);
  // Where a voxel is a union of cells (h = 0.1 everywhere, h = 0.05 in the refined part), F o B is the
  // identity on the voxels; where a cell is a union of voxels, B o F is the identity on the cells.
  const auto psi = random_field(std::size_t(pm.size()), 3, 5);
  apply_B(w, psi.data(), 3, back.data());
  apply_F(w, back.data(), 3, again.data());
  std::size_t checked = 0;
  for (index_t v = 0; v < pm.size(); ++v) {
    const auto x = pm.centre(v);
    const bool refined = x[0] < 0.0 && x[1] < 0.0;
    if (h == 0.1 || refined) {
      for (int c = 0; c < 3; ++c) REQUIRE(again[std::size_t(v) * 3 + c] == Approx(psi[std::size_t(v) * 3 + c]).epsilon(1e-13));
      ++checked;
    }
  }
  CHECK(checked > 0);
  apply_F(w, phi.data(), 3, onp.data());
  apply_B(w, onp.data(), 3, back.data());
  for (std::size_t i = 0; i < cells.volume.size(); ++i) {
    const double size = cells.bmax[3 * i] - cells.bmin[3 * i];
    if (size >= h * (1 - 1e-9))
      for (int c = 0; c < 3; ++c) REQUIRE(back[i * 3 + c] == Approx(phi[i * 3 + c]).epsilon(1e-13));
  }
}

TEST_CASE("lattice not aligned with the cells: bounded, constant-preserving, A.5 identity", "[interp]") {
  const auto cells = cartesian({-0.5, -0.5, -0.5}, {0.5, 0.5, 0.5}, {9, 11, 7});
  Lattice l = make_lattice(cells.view(), 0.083, false);
  for (int a = 0; a < 3; ++a) l.origin[a] -= 0.031;  // shift: voxels straddle cell faces
  l.n = {14, 14, 14};
  const PMesh pm = build_pmesh(l, cells.view());
  const MeshWeights w = build_weights(pm, cells.view());
  CHECK(w.uncovered_cells() == 0);
  // The fraction estimate spreads each cell's volume: sum_j phi_j V(P_j) over the window is sum_i V(C_i).
  {
    PMeshOptions all;
    all.coverage = PMeshOptions::Coverage::any_overlap;
    const PMesh full = build_pmesh(l, cells.view(), all);
    const double s = std::accumulate(full.fraction.begin(), full.fraction.end(), 0.0) * full.voxel_volume();
    CHECK(s == Approx(1.0).epsilon(1e-13));
    CHECK(full.size() > pm.size());
  }
  // The boundary-adhering pMesh is within half a voxel layer of the cube on each face.
  CHECK(std::fabs(pm.volume() - 1.0) < 6 * 0.5 * 0.083);
  const std::vector<double> one(cells.volume.size(), 1.0);
  std::vector<double> onp(std::size_t(pm.size())), back(cells.volume.size());
  apply_F(w, one.data(), 1, onp.data());
  for (double x : onp) REQUIRE(x == Approx(1.0).epsilon(1e-14));
  const auto phi = random_field(cells.volume.size(), 1, 3);
  apply_F(w, phi.data(), 1, onp.data());
  const auto [mn, mx] = std::minmax_element(phi.begin(), phi.end());
  for (double x : onp) REQUIRE((x >= *mn - 1e-14 && x <= *mx + 1e-14));
  // A.5: sum_i B(psi)_i (V(C_i) + E(C_i)) = sum_j psi_j (V(P_j) + E(P_j)) for any psi; this is what makes
  // the corrected forces (56) unconditionally dissipative.
  const auto psi = random_field(std::size_t(pm.size()), 1, 9);
  apply_B(w, psi.data(), 1, back.data());
  const auto fc = cell_correction_factor(w), fv = voxel_correction_factor(w);
  double lhs = 0.0, rhs = 0.0;
  for (std::size_t i = 0; i < back.size(); ++i) lhs += back[i] * fc[i] * w.cell_volume[i];
  for (std::size_t j = 0; j < psi.size(); ++j) rhs += psi[j] * fv[j] * w.voxel_volume;
  CHECK(lhs == Approx(rhs).epsilon(1e-13));
  // The corrected force f^m = (1 + E/V) f (56) is scale_field with those factors.
  std::vector<double> f(3 * back.size(), 2.0);
  scale_field(fc.data(), back.size(), 3, f.data());
  CHECK(f[3 * 5 + 2] == Approx(2.0 * fc[5]));
}

TEST_CASE("results do not depend on the cell numbering; spatial_order is a permutation", "[interp]") {
  const auto cells = cartesian({-0.5, -0.5, -0.5}, {0.5, 0.5, 0.5}, {9, 11, 7}, {-0.5, -0.5, -0.5}, {0.0, 0.0, 0.5});
  const std::size_t n = cells.volume.size();
  const Lattice l = make_lattice(cells.view(), 0.047);
  // A random renumbering of the same cells.
  std::vector<std::size_t> perm(n);
  std::iota(perm.begin(), perm.end(), std::size_t(0));
  std::shuffle(perm.begin(), perm.end(), std::mt19937(13));
  tfsi::interp::testing::Cells shuffled;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t c = perm[k];
    shuffled.add({cells.bmin[3 * c], cells.bmin[3 * c + 1], cells.bmin[3 * c + 2]},
                 {cells.bmax[3 * c], cells.bmax[3 * c + 1], cells.bmax[3 * c + 2]});
  }
  const auto order = spatial_order(l, shuffled.view());
  std::vector<index_t> sorted(order);
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t k = 0; k < n; ++k) REQUIRE(sorted[k] == index_t(k));

  const PMesh a = build_pmesh(l, cells.view()), b = build_pmesh(l, shuffled.view());
  REQUIRE(a.voxel_id == b.voxel_id);
  const MeshWeights wa = build_weights(a, cells.view()), wb = build_weights(b, shuffled.view());
  CHECK(wa.nnz() == wb.nnz());
  const auto phi = random_field(n, 1, 21);
  std::vector<double> phi_b(n);
  for (std::size_t k = 0; k < n; ++k) phi_b[k] = phi[perm[k]];
  std::vector<double> fa(std::size_t(a.size())), fb(fa.size()), ba(n), bb(n);
  apply_F(wa, phi.data(), 1, fa.data());
  apply_F(wb, phi_b.data(), 1, fb.data());
  CHECK(max_abs_diff(fa, fb) < 1e-14);
  apply_B(wa, fa.data(), 1, ba.data());
  apply_B(wb, fa.data(), 1, bb.data());
  for (std::size_t k = 0; k < n; ++k) REQUIRE(bb[k] == Approx(ba[perm[k]]).epsilon(1e-14));
}

TEST_CASE("fill_enclosed: voxels with phi < 1/2 enclosed by the pMesh are kept, a real cavity is not", "[interp]") {
  // A 10^3 grid of the cube whose central cell claims only a fifth of its box (phi = 0.2 there, as where the
  // bounding boxes of a polyhedral mesh are sparse, section 2): the fraction rule alone drops the enclosed
  // voxels, the default keeps them.
  auto cells = cartesian({-0.5, -0.5, -0.5}, {0.5, 0.5, 0.5}, {10, 10, 10});
  std::size_t centre = 0;
  for (std::size_t i = 0; i < cells.volume.size(); ++i)
    if (std::fabs(cells.centre[3 * i] - 0.05) < 1e-9 && std::fabs(cells.centre[3 * i + 1] - 0.05) < 1e-9 &&
        std::fabs(cells.centre[3 * i + 2] - 0.05) < 1e-9)
      centre = i;
  cells.volume[centre] *= 0.2;
  const Lattice l = make_lattice(cells.view(), 0.05);  // 20^3: the central cell holds 2^3 voxels
  PMeshOptions nofill;
  nofill.fill_enclosed = false;
  const PMesh raw = build_pmesh(l, cells.view(), nofill), pm = build_pmesh(l, cells.view());
  CHECK(raw.size() == 20 * 20 * 20 - 8);
  CHECK(pm.size() == 20 * 20 * 20);
  CHECK(pm.fraction[std::size_t(pm.find(11, 11, 11))] == Approx(0.2).epsilon(1e-12));
  const MeshWeights w = build_weights(pm, cells.view());
  CHECK(w.uncovered_cells() == 0);
  for (index_t v = 0; v < pm.size(); ++v) REQUIRE(w.voxel_overlap[std::size_t(v)] > 0.0);

  // A cavity in the cells (no cell in [-0.2, 0.2]^3) on a lattice whose voxels straddle its walls: the
  // voxels less than half fluid at the cavity's walls connect to its empty inside (phi = 0), which is
  // exterior, so filling changes nothing; likewise the partial voxels beyond the cube's faces.
  testing::Cells hollow;
  const auto grid = cartesian({-0.5, -0.5, -0.5}, {0.5, 0.5, 0.5}, {10, 10, 10});
  for (std::size_t i = 0; i < grid.volume.size(); ++i) {
    bool in_cavity = true;
    for (int a = 0; a < 3; ++a) in_cavity = in_cavity && std::fabs(grid.centre[3 * i + a]) < 0.2;
    if (!in_cavity)
      hollow.add({grid.bmin[3 * i], grid.bmin[3 * i + 1], grid.bmin[3 * i + 2]},
                 {grid.bmax[3 * i], grid.bmax[3 * i + 1], grid.bmax[3 * i + 2]});
  }
  Lattice s = make_lattice(hollow.view(), 0.037, false);
  for (int a = 0; a < 3; ++a) s.origin[a] -= 0.013;
  s.n = {29, 29, 29};
  const PMesh a = build_pmesh(s, hollow.view(), nofill), b = build_pmesh(s, hollow.view());
  REQUIRE(a.size() == b.size());
  CHECK(a.voxel_id == b.voxel_id);
  for (index_t v = 0; v < b.size(); ++v) {
    const auto c = b.centre(v);
    REQUIRE(!(std::fabs(c[0]) < 0.2 - 0.5 * s.h[0] && std::fabs(c[1]) < 0.2 - 0.5 * s.h[1] &&
              std::fabs(c[2]) < 0.2 - 0.5 * s.h[2]));
  }
}
