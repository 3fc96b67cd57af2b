// Step 6: wall anchors, adhesive bonds (46)-(49), collision (50), surface damage (52).
#include <catch2/catch.hpp>

#include "pd_test_util.hpp"

using namespace tfsi::pd;

namespace {
constexpr int NX = 5, NY = 5, NZ = 3;

std::vector<double> anchor_slab() {  // three anchor layers below z = 0, reaching delta beyond the block
  return lattice_points(Shape::box({-3, -3, -3}, {NX + 3.0, NY + 3.0, 0.0}), 1.0);
}

MaterialParams block_material(double ka) {
  MaterialParams mp;
  mp.law = Law::NeoHookean;
  mp.mu = 50.0;
  mp.kappa = 150.0;
  mp.rho = 1.0;
  mp.ka = ka;
  mp.kb = 100.0 * mp.kappa;
  return mp;
}

// Quasi-static adhesive resistance of a rigid block lifted by u (independent evaluation of (46)-(49)).
double rigid_peak_force(const Model& m, const std::vector<double>& xa, double ka) {
  const double delta = m.horizon(), c18 = 18.0 / (M_PI * std::pow(delta, 4));
  const double* x = m.reference_positions();
  double peak = 0.0;
  for (double u = 0.0; u < 0.2; u += 1e-4) {
    double F = 0.0;
    for (std::size_t i = 0; i < m.size(); ++i)
      for (std::size_t a = 0; a < xa.size() / 3; ++a) {
        const double d0[3] = {xa[3 * a] - x[3 * i], xa[3 * a + 1] - x[3 * i + 1], xa[3 * a + 2] - x[3 * i + 2]};
        const double L = std::sqrt(d0[0] * d0[0] + d0[1] * d0[1] + d0[2] * d0[2]);
        if (L >= delta * (1 - 1e-10)) continue;
        const double dz = d0[2] - u, l = std::sqrt(d0[0] * d0[0] + d0[1] * d0[1] + dz * dz);
        const double s = l / L, mu = s < 1.03 ? 1.0 : (s >= 1.05 ? 0.0 : (1.05 - s) / 0.02);
        F += -mu * (s - 1.0) * c18 * ka * 1.0 * (dz / l) * m.volumes()[i];  // downward pull, sign flipped
      }
    peak = std::max(peak, F);
  }
  return peak;
}

struct PullResult {
  double load_at_detach, peak_estimate, dg_paper_final, dg_final, t_detach;
  bool monotone;
};

PullResult pull(double ka) {
  Options opt;
  auto m = pdtest::make_box(NX, NY, NZ, 1.0, opt, block_material(ka));
  const auto xa = anchor_slab();
  m.add_anchors(xa, 1.0);
  REQUIRE(m.num_wall_particles() == static_cast<std::size_t>(NX * NY * 2));  // two layers within delta
  m.set_damping(1.0);
  PullResult r{};
  r.peak_estimate = rigid_peak_force(m, xa, ka);
  const double vtot = static_cast<double>(m.size());
  const double rate = r.peak_estimate / vtot / 100.0;  // reach the peak at t ~ 100
  std::vector<double> b(3 * m.size(), 0.0);
  const double dt = m.stable_dt();
  double dg_prev = 0.0;
  r.monotone = true;
  r.load_at_detach = -1.0;
  while (m.time() < 400.0) {
    const double bz = rate * m.time();
    for (std::size_t i = 0; i < m.size(); ++i) b[3 * i + 2] = bz;
    m.set_body_force(b.data());
    m.step(dt);
    const double dg = m.clot_surface_damage();
    if (dg < dg_prev - 1e-15) r.monotone = false;
    dg_prev = dg;
    double reaction = 0.0;  // internal forces sum to zero: this is the total adhesive pull
    for (std::size_t i = 0; i < m.size(); ++i) reaction -= m.force_density()[3 * i + 2] * m.volumes()[i];
    r.load_at_detach = std::max(r.load_at_detach, reaction);  // the largest load the bonds carried
    if (m.detached()) break;
  }
  r.dg_final = m.clot_surface_damage();
  r.t_detach = m.time();
  r.dg_paper_final = m.clot_surface_damage_paper();
  return r;
}
}  // namespace

TEST_CASE("adhesion: detachment load is linear in k_a and matches the quasi-static peak", "[pd][adhesion]") {
  const PullResult r1 = pull(1.0), r2 = pull(2.0);
  INFO("k_a = 1: load " << r1.load_at_detach << " rigid peak " << r1.peak_estimate << "; k_a = 2: load "
                        << r2.load_at_detach << " rigid peak " << r2.peak_estimate << "; paper d_G at detachment "
                        << r1.dg_paper_final << " detached at t = " << r1.t_detach << ", " << r2.t_detach);
  REQUIRE(r1.load_at_detach > 0.0);
  REQUIRE(r2.load_at_detach > 0.0);
  CHECK(r2.load_at_detach / r1.load_at_detach == Approx(2.0).epsilon(0.03));
  CHECK(r1.load_at_detach == Approx(r1.peak_estimate).epsilon(0.03));
  CHECK(r1.monotone);
  CHECK(r2.monotone);
  CHECK(r1.dg_final >= 0.9);
}

TEST_CASE("surface damage d_G(x_P) is the broken fraction of the anchoring bonds", "[pd][adhesion]") {
  Options opt;
  auto m = pdtest::make_box(NX, NY, NZ, 1.0, opt, block_material(1.0));
  m.add_anchors(anchor_slab(), 1.0);
  m.compute_forces();
  CHECK(m.clot_surface_damage() == 0.0);
  // lift the block rigidly far enough to break every adhesive bond
  double* y = m.positions_mut();
  for (std::size_t i = 0; i < m.size(); ++i) y[3 * i + 2] += 0.5;
  m.compute_forces();
  const auto& aoff = m.adhesive_offsets();
  for (std::size_t i = 0; i < m.size(); ++i) {
    const std::size_t na = aoff[i + 1] - aoff[i];
    if (na == 0) continue;
    const std::size_t ni = m.bond_offsets()[i + 1] - m.bond_offsets()[i];  // unit volumes: counts
    for (std::size_t b = aoff[i]; b < aoff[i + 1]; ++b) REQUIRE(m.adhesive_factor()[b] == 0.0);
    CHECK(m.surface_damage()[i] == Approx(double(na) / double(na + ni)).epsilon(1e-14));
  }
  CHECK(m.clot_surface_damage() == Approx(1.0).epsilon(1e-14));
  // the printed 2 / N_bc normalisation assumes half the bonds of a wall particle are adhesive; on this
  // lattice fewer are, so it cannot reach the 0.9 detachment criterion even when all bonds are broken
  INFO("printed (52) at full detachment " << m.clot_surface_damage_paper());
  CHECK(m.clot_surface_damage_paper() < 0.9);
  // pushing back does not restore anything (49) irreversible
  for (std::size_t i = 0; i < m.size(); ++i) y[3 * i + 2] -= 0.5;
  m.compute_forces();
  CHECK(m.clot_surface_damage() == Approx(1.0).epsilon(1e-14));
}

TEST_CASE("collision (50) keeps a non-adhesive block out of the wall", "[pd][collision]") {
  Options opt;
  MaterialParams mp = block_material(0.0);  // k_a = 0: no adhesion, only collision
  auto m = pdtest::make_box(NX, NY, NZ, 1.0, opt, mp);
  const auto xa = anchor_slab();
  m.add_anchors(xa, 1.0);
  CHECK(m.num_wall_particles() == 0);
  double* y = m.positions_mut();
  for (std::size_t i = 0; i < m.size(); ++i) y[3 * i + 2] += 0.2;  // start 0.2 dp above contact range
  m.set_damping(2.0);
  const double g = 1.0;
  std::vector<double> b(3 * m.size(), 0.0);
  for (std::size_t i = 0; i < m.size(); ++i) b[3 * i + 2] = -g;
  m.set_body_force(b.data());
  const double dt = m.stable_dt();
  double dmin = 1e9;
  const int nsteps = static_cast<int>(50.0 / dt);
  for (int n = 0; n < nsteps; ++n) {
    m.step(dt);
    for (std::size_t i = 0; i < m.size(); ++i)
      for (std::size_t a = 0; a < xa.size() / 3; ++a) {
        double d2 = 0.0;
        for (int k = 0; k < 3; ++k) d2 += std::pow(m.positions()[3 * i + k] - xa[3 * a + k], 2);
        dmin = std::min(dmin, std::sqrt(d2));
      }
  }
  double fz = 0.0;
  for (std::size_t i = 0; i < m.size(); ++i) fz += m.force_density()[3 * i + 2] * m.volumes()[i];
  const double r_c = 0.55;
  INFO("closest approach " << dmin << " wall reaction " << fz << " weight " << g * m.size());
  CHECK(dmin > 0.9 * r_c);
  CHECK(dmin < r_c);                                              // it did touch
  CHECK(fz == Approx(g * static_cast<double>(m.size())).epsilon(0.01));  // reaction balances the weight
}

namespace {
// A non-adhesive block thrown at the wall with speed 0.1 (no gravity, no damping): its mean normal velocity
// after the bounce over the one before it, i.e. the coefficient of restitution of the collision (50).
double restitution(double zeta) {
  Options opt;
  opt.contact_damping = zeta;
  MaterialParams mp = block_material(0.0);
  mp.kb = 0.01 * mp.kappa;  // contact much softer than the block: the block bounces as one body on the springs
  auto m = pdtest::make_box(NX, NY, NZ, 1.0, opt, mp);
  m.add_anchors(anchor_slab(), 1.0);
  double* y = m.positions_mut();
  for (std::size_t i = 0; i < m.size(); ++i) y[3 * i + 2] += 0.05;  // just outside the contact range
  const double v0 = 0.1;
  for (std::size_t i = 0; i < m.size(); ++i) m.velocities_mut()[3 * i + 2] = -v0;
  const double dt = m.stable_dt();
  double vz = -v0;
  for (int n = 0; n < static_cast<int>(60.0 / dt); ++n) {
    m.step(dt);
    vz = 0.0;
    for (std::size_t i = 0; i < m.size(); ++i) vz += m.velocities()[3 * i + 2];
    vz /= static_cast<double>(m.size());
  }
  return vz / v0;
}
}  // namespace

TEST_CASE("contact damping (pd.contact_damping) makes the collision (50) inelastic", "[pd][collision]") {
  const double e0 = restitution(0.0), e5 = restitution(0.5), e10 = restitution(1.0);
  INFO("restitution at zeta 0 / 0.5 / 1: " << e0 << " / " << e5 << " / " << e10);
  CHECK(e0 > 0.9);  // elastic springs: the block leaves with nearly its speed
  // one linear spring-dashpot: e = exp(-zeta pi / sqrt(1 - zeta^2)) = 0.16 at zeta 0.5 (here several
  // anchors engage one after the other, and the dashpot is cut where it would pull)
  CHECK(e5 < 0.5 * e0);
  CHECK(e10 < e5);
  CHECK(e10 > -1e-3);  // a dashpot never pulls the block back into the wall
}
