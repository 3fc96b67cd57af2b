// F' (39), B' (40), alpha_s and the compositions (41) for particles at arbitrary positions.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "cartesian_cells.hpp"
#include "tfsi/interp/interp.hpp"

using namespace tfsi::interp;
using tfsi::interp::testing::cartesian;

namespace {

struct Setup {
  tfsi::interp::testing::Cells cells = cartesian({-0.5, -0.5, -0.5}, {0.5, 0.5, 0.5}, {12, 12, 12});
  Lattice lattice = make_lattice(cells.view(), 0.0);  // (55): h = 1/12
  PMesh pmesh = build_pmesh(lattice, cells.view());
};

std::vector<double> random_positions(std::size_t n, double lo, double hi, unsigned seed) {
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> u(lo, hi);
  std::vector<double> x(3 * n);
  for (double& v : x) v = u(g);
  return x;
}

}  // namespace

TEST_CASE("B' conserves exactly and F' is its adjoint for particles at arbitrary positions", "[interp]") {
  const Setup s;
  const double h = s.lattice.h[0];
  const std::size_t n = 500;
  // Centres at least half a particle inside the pMesh: every particle is fully covered.
  const auto x = random_positions(n, -0.5 + 0.5 * h, 0.5 - 0.5 * h, 42);
  const ParticleStencil st = build_particle_stencil(s.pmesh, x.data(), n);
  CHECK(st.particle_volume == Approx(s.pmesh.voxel_volume()));
  for (double c : st.covered_volume) REQUIRE(c == Approx(st.particle_volume).epsilon(1e-13));

  const int ncomp = GENERATE(1, 3);
  CAPTURE(ncomp);
  std::mt19937 g(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> omega(n * std::size_t(ncomp)), chi(std::size_t(s.pmesh.size()) * std::size_t(ncomp));
  for (double& v : omega) v = u(g);
  for (double& v : chi) v = u(g);
  std::vector<double> onp(chi.size()), onparticles(omega.size());
  apply_Bp(st, omega.data(), ncomp, onp.data());
  apply_Fp(st, chi.data(), ncomp, onparticles.data());
  for (int c = 0; c < ncomp; ++c) {
    // Conservation (40): sum_j B'(Omega)_j V(P_j) = sum_I Omega_I V(I).
    double on_mesh = 0.0, on_cloud = 0.0;
    for (index_t j = 0; j < s.pmesh.size(); ++j) on_mesh += onp[std::size_t(j) * ncomp + c] * st.voxel_volume;
    for (std::size_t p = 0; p < n; ++p) on_cloud += omega[p * ncomp + c] * st.particle_volume;
    CHECK(on_mesh == Approx(on_cloud).epsilon(1e-13));
    // Adjointness of (39) and (40): sum_I F'(chi)_I Omega_I V(I) = sum_j chi_j B'(Omega)_j V(P_j).
    double a = 0.0, b = 0.0;
    for (std::size_t p = 0; p < n; ++p) a += onparticles[p * ncomp + c] * omega[p * ncomp + c] * st.particle_volume;
    for (std::size_t j = 0; j < chi.size() / ncomp; ++j) b += chi[j * ncomp + c] * onp[j * ncomp + c] * st.voxel_volume;
    CHECK(a == Approx(b).epsilon(1e-12));
  }
  // F' of a constant is that constant for covered particles.
  std::vector<double> k(std::size_t(s.pmesh.size()), 3.5), kp(n);
  apply_Fp(st, k.data(), 1, kp.data());
  for (double v : kp) REQUIRE(v == Approx(3.5).epsilon(1e-13));
}

TEST_CASE("particle on a voxel: F' returns that voxel, alpha_s is 1 there", "[interp]") {
  const Setup s;
  const index_t v0 = 17, v1 = 900;
  const auto c0 = s.pmesh.centre(v0), c1 = s.pmesh.centre(v1);
  const std::vector<double> x{c0[0], c0[1], c0[2], c1[0], c1[1], c1[2]};
  const ParticleStencil st = build_particle_stencil(s.pmesh, x.data(), 2);
  CHECK(st.ptr[1] - st.ptr[0] >= 1);
  std::vector<double> chi(std::size_t(s.pmesh.size()));
  for (std::size_t j = 0; j < chi.size(); ++j) chi[j] = double(j);
  std::vector<double> out(2);
  apply_Fp(st, chi.data(), 1, out.data());
  CHECK(out[0] == Approx(double(v0)).epsilon(1e-12));
  CHECK(out[1] == Approx(double(v1)).epsilon(1e-12));
  std::vector<double> a(chi.size());
  alpha_s(st, a.data());
  double total = 0.0;
  for (std::size_t j = 0; j < a.size(); ++j) {
    total += a[j];
    if (j == std::size_t(v0) || j == std::size_t(v1)) CHECK(a[j] == Approx(1.0).epsilon(1e-12));
    else REQUIRE(std::fabs(a[j]) < 1e-12);
  }
  CHECK(total == Approx(2.0).epsilon(1e-12));
}

TEST_CASE("particles partly outside the pMesh keep only their covered part", "[interp]") {
  const Setup s;
  const double h = s.lattice.h[0];
  const std::vector<double> x{0.5, 0.0, 0.0, 0.5 + 0.25 * h, 0.5, -0.5, 2.0, 2.0, 2.0};
  const ParticleStencil st = build_particle_stencil(s.pmesh, x.data(), 3);
  CHECK(st.covered_volume[0] == Approx(0.5 * st.particle_volume));
  CHECK(st.covered_volume[1] == Approx(0.25 * 0.5 * 0.5 * st.particle_volume));
  CHECK(st.covered_volume[2] == 0.0);
  std::vector<double> a(std::size_t(s.pmesh.size()));
  alpha_s(st, a.data());
  double total = 0.0;
  for (double v : a) total += v * st.voxel_volume;
  CHECK(total == Approx(st.covered_volume[0] + st.covered_volume[1]).epsilon(1e-13));
}

TEST_CASE("compositions (41) on an aligned Cartesian mesh conserve the particle volume", "[interp]") {
  const Setup s;
  const MeshWeights w = build_weights(s.pmesh, s.cells.view());
  const double h = s.lattice.h[0];
  const std::size_t n = 300;
  const auto x = random_positions(n, -0.5 + 0.5 * h, 0.5 - 0.5 * h, 7);
  const ParticleStencil st = build_particle_stencil(s.pmesh, x.data(), n);
  std::vector<double> scratch, cells_out(s.cells.volume.size());
  const std::vector<double> one(n, 1.0);
  // I_s->f (1) is the solid volume fraction on the CFD mesh; its integral is the cloud volume (E = 0 here).
  particles_to_fluid(w, st, one.data(), 1, cells_out.data(), scratch);
  double vol = 0.0;
  for (std::size_t i = 0; i < cells_out.size(); ++i) vol += cells_out[i] * s.cells.volume[i];
  CHECK(vol == Approx(double(n) * st.particle_volume).epsilon(1e-12));
  // I_f->s of a uniform velocity is that velocity on every particle.
  std::vector<double> u(3 * s.cells.volume.size());
  for (std::size_t i = 0; i < s.cells.volume.size(); ++i) {
    u[3 * i] = 1.0;
    u[3 * i + 1] = -2.0;
    u[3 * i + 2] = 0.5;
  }
  std::vector<double> up(3 * n);
  fluid_to_particles(w, st, u.data(), 3, up.data(), scratch);
  for (std::size_t p = 0; p < n; ++p) {
    REQUIRE(up[3 * p] == Approx(1.0).epsilon(1e-13));
    REQUIRE(up[3 * p + 1] == Approx(-2.0).epsilon(1e-13));
    REQUIRE(up[3 * p + 2] == Approx(0.5).epsilon(1e-13));
  }
}

TEST_CASE("F and B on row subsets agree with the full operators", "[interp]") {
  const Setup s;
  const MeshWeights w = build_weights(s.pmesh, s.cells.view());
  const std::size_t n = 50;
  const auto x = random_positions(n, -0.4, 0.4, 3);
  const ParticleStencil st = build_particle_stencil(s.pmesh, x.data(), n);
  REQUIRE(!st.touched.empty());
  CHECK(std::is_sorted(st.touched.begin(), st.touched.end()));
  CHECK(st.touched.size() <= 8 * n);
  std::mt19937 g(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> phi(3 * s.cells.volume.size());
  for (double& v : phi) v = u(g);
  // F' o F through the touched voxels only equals the full composition.
  std::vector<double> full(3 * std::size_t(s.pmesh.size())), a(3 * n), b(3 * n), scratch;
  apply_F(w, phi.data(), 3, full.data());
  apply_Fp(st, full.data(), 3, a.data());
  fluid_to_particles(w, st, phi.data(), 3, b.data(), scratch);
  for (std::size_t i = 0; i < a.size(); ++i) REQUIRE(b[i] == Approx(a[i]).epsilon(1e-14).margin(1e-15));
  // B on a list of cells.
  std::vector<double> cells_full(phi.size()), cells_rows(phi.size(), -7.0);
  apply_B(w, full.data(), 3, cells_full.data());
  const std::vector<index_t> rows{0, 5, 17, 1000, 1727};
  apply_B_rows(w, rows.data(), rows.size(), full.data(), 3, cells_rows.data());
  for (index_t r : rows)
    for (int c = 0; c < 3; ++c) CHECK(cells_rows[3 * std::size_t(r) + c] == Approx(cells_full[3 * std::size_t(r) + c]));
  CHECK(cells_rows[3] == -7.0);  // rows not listed are left alone
}
