#include "tfsi/pd/model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "nosb_kernels.hpp"
#include "tfsi/pd/cell_list.hpp"
#include "tfsi/pd/laws.hpp"
#include "tfsi/pd/mat3.hpp"
#include "tfsi/pd/pull_off.hpp"

namespace tfsi::pd {

double influence_weight(Influence w, double len, double delta) {
  switch (w) {
    case Influence::Constant: return 1.0;
    case Influence::InverseLength: return delta / len;
    case Influence::Conical: return 1.0 - len / delta;
    case Influence::Gaussian: {
      const double q = 2.0 * len / delta;  // standard deviation delta / 2 (Peridigm's "Gaussian")
      return std::exp(-q * q);
    }
  }
  return 1.0;
}

namespace {
constexpr double kPi = 3.14159265358979323846;


// Smallest eigenvalue of K_P = sum_N w mu (xi x xi) V_N (9) with the current bond factors.
double shape_tensor_min_eigenvalue(std::size_t i, const std::size_t* off, const std::int32_t* nbr, const double* wv,
                                   const double* mu, const double* x) {
  double K[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  for (std::size_t b = off[i]; b < off[i + 1]; ++b) {
    const std::size_t j = static_cast<std::size_t>(nbr[b]);
    const double e[3] = {x[3 * j] - x[3 * i], x[3 * j + 1] - x[3 * i + 1], x[3 * j + 2] - x[3 * i + 2]};
    const double c = wv[b] * mu[b];
    for (int r = 0; r < 3; ++r)
      for (int q = 0; q < 3; ++q) K[3 * r + q] += c * e[r] * e[q];
  }
  double lam[3], Q[9];
  m3::sym_eig(K, lam, Q);
  return std::min(lam[0], std::min(lam[1], lam[2]));
}
// Step 2 of compute_forces for all particles (K^-1 already rebuilt where damage changed it). Compiled twice,
// for x86-64-v3 (AVX2, FMA) and the baseline, chosen at load time (GCC target_clones); the same clone runs
// for every particle, so a result depends on the particle's own data alone.
struct ParticleStage {
  std::size_t n;
  const Options* opt;
  const Law* law;
  const double *mu_c, *beta, *kappa, *d, *Kinv, *Kl, *Nl;
  const std::uint8_t* kbad;
  double *F, *P, *G;
  double cstab, alpha_den;
};

#if (defined(__GNUC__) && !defined(__clang__)) && defined(__x86_64__)
__attribute__((target_clones("arch=x86-64-v3", "default")))
#endif
void particle_stage(const ParticleStage& q) {
  // Four particles at a time: F (10) and b = F F^T for each, the eigen-decompositions the Ogden law needs
  // in one call (kernels::sym_eig4), then the rest particle by particle.
  for (std::size_t i0 = 0; i0 < q.n; i0 += 4) {
    const std::size_t cnt = std::min<std::size_t>(4, q.n - i0);
    double bq[36], lamq[12], Qq[36];
    bool eig[4] = {false, false, false, false};
    for (std::size_t l = 0; l < 4; ++l) {
      m3::identity(bq + 9 * l);
      if (l >= cnt) continue;
      const std::size_t i = i0 + l;
      if (q.kbad[i]) continue;
      double* F = q.F + 9 * i;
      double N[9];
      std::copy(F, F + 9, N);
      m3::mul(N, q.Kinv + 9 * i, F);
      if (q.law[i] == Law::Ogden && m3::det(F) > 1e-3) {
        m3::mul_abt(F, F, bq + 9 * l);
        eig[l] = true;
      }
    }
    if (eig[0] || eig[1] || eig[2] || eig[3]) kernels::sym_eig4(bq, lamq, Qq);
    for (std::size_t l = 0; l < cnt; ++l) {
      const std::size_t i = i0 + l;
      double* F = q.F + 9 * i;
      double* P = q.P + 9 * i;
      double* G = q.G + kernels::kGStride * i;
      double A[9];  // A_P, row-major
      if (q.kbad[i]) {
        m3::identity(F);
        for (int k = 0; k < 9; ++k) P[k] = A[k] = 0.0;
      } else {
        if (eig[l])
          laws::Ogden::pk1_from_eig(F, lamq + 3 * l, Qq + 9 * l, q.mu_c[i], q.beta[i], q.kappa[i], P);
        else if (m3::det(F) > 1e-3)
          first_piola(q.law[i], F, q.mu_c[i], q.beta[i], q.kappa[i], P);
        else  // inverted or collapsed family (e.g. a fragment of broken bonds): no stress
          for (int k = 0; k < 9; ++k) P[k] = 0.0;
        if (q.opt->stress_degradation && q.d[i] > 0.0) {
          const double alpha = (1.0 - std::exp(-q.opt->degradation_a * std::pow(q.d[i], q.opt->degradation_m))) / q.alpha_den;
          for (int k = 0; k < 9; ++k) P[k] *= (1.0 - alpha);
        }
        if (q.opt->stabilise && q.opt->stabilisation_form == StabilisationForm::Consistent) {
          // consistent term: P_eff = P - B, B = c (Nl - F Kl) = sum_N w c (z x xi) / |xi| V_N
          double FK[9];
          m3::mul(F, q.Kl + 9 * i, FK);
          const double ci = q.cstab * q.kappa[i];
          const double* Nl = q.Nl + 9 * i;
          double Pe[9];
          for (int k = 0; k < 9; ++k) Pe[k] = P[k] - ci * (Nl[k] - FK[k]);
          m3::mul(Pe, q.Kinv + 9 * i, A);
        } else {
          m3::mul(P, q.Kinv + 9 * i, A);
        }
      }
      // G record (nosb_kernels.hpp): A and c F by columns padded to 4, c in the padding of A's first column.
      const double ci = q.cstab * q.kappa[i];
      for (int c = 0; c < 3; ++c) {
        for (int r = 0; r < 3; ++r) {
          G[kernels::kGA + 4 * c + r] = A[3 * r + c];
          G[kernels::kGC + 4 * c + r] = ci * F[3 * r + c];
        }
        G[kernels::kGA + 4 * c + 3] = 0.0;
        G[kernels::kGC + 4 * c + 3] = 0.0;
      }
      G[kernels::kGc] = ci;
    }
  }
}
}  // namespace

Model::Model(std::vector<double> x_ref, const Options& opt, const MaterialParams& material, std::vector<double> volumes)
    : opt_(opt), x_(std::move(x_ref)) {
  if (x_.size() % 3 != 0) throw std::invalid_argument("pd::Model: x_ref must hold 3 values per particle");
  if (!(opt_.dp > 0.0) || !(opt_.horizon_factor > 0.0))
    throw std::invalid_argument("pd::Model: Options.dp and Options.horizon_factor must be > 0");
  n_ = x_.size() / 3;
  if (n_ > static_cast<std::size_t>(INT32_MAX)) throw std::invalid_argument("pd::Model: too many particles");
  delta_ = opt_.horizon_factor * opt_.dp;
  if (volumes.empty()) volumes.assign(n_, opt_.dp * opt_.dp * opt_.dp);
  if (volumes.size() != n_) throw std::invalid_argument("pd::Model: volumes must hold one value per particle");
  vol_ = std::move(volumes);
  y_ = x_;
  v_.assign(3 * n_, 0.0);
  a_.assign(3 * n_, 0.0);
  f_.assign(3 * n_, 0.0);
  fw_.assign(3 * n_, 0.0);
  b_.assign(3 * n_, 0.0);
  law_.assign(n_, material.law);
  mu_c_.assign(n_, material.mu);
  beta_.assign(n_, material.beta);
  kappa_.assign(n_, material.kappa);
  rho_.assign(n_, material.rho);
  s1_.assign(n_, material.s1);
  s2_.assign(n_, material.s2);
  ka_.assign(n_, resolve_ka(material));
  kb_.assign(n_, material.kb);
  s1a_.assign(n_, material.s1a);
  s2a_.assign(n_, material.s2a);
  motion_.assign(n_, -1);
  Kinv_.assign(9 * n_, 0.0);
  Kl_.assign(9 * n_, 0.0);
  kmin_.assign(n_, 0.0);
  Nl_.assign(9 * n_, 0.0);
  F_.resize(9 * n_);  // the reference configuration, F = I, until the first force evaluation
  for (std::size_t i = 0; i < n_; ++i) m3::identity(&F_[9 * i]);
  P_.assign(9 * n_, 0.0);
  G_.assign(kernels::kGStride * n_ + 8, 0.0);  // + 8: room to start the records on a 64-byte boundary
  d_.assign(n_, 0.0);
  dg_.assign(n_, 0.0);
  sumv_.assign(n_, 0.0);
  kdirty_.assign(n_, 1);
  kbad_.assign(n_, 0);
  sumva_.assign(n_, 0.0);
  a_off_.assign(n_ + 1, 0);
  build_families();
  for (std::size_t i = 0; i < n_; ++i) {
    update_shape_tensor(i);
    kmin_[i] = shape_tensor_min_eigenvalue(i, off_.data(), nbr_.data(), wv_.data(), mu_.data(), x_.data());
  }
  // Shape-tensor eigenvalue of a complete family on the lattice of spacing dp (volumes dp^3), used to
  // scale the time step of particles with truncated (stiffer) families.
  const int r = static_cast<int>(std::ceil(opt_.horizon_factor));
  double kf = 0.0;
  for (int a = -r; a <= r; ++a)
    for (int b = -r; b <= r; ++b)
      for (int c = -r; c <= r; ++c) {
        const double l2 = (a * a + b * b + c * c) * opt_.dp * opt_.dp;
        if (l2 == 0.0 || l2 >= delta_ * delta_ * (1.0 - 1e-10)) continue;
        kf += influence_weight(opt_.influence, std::sqrt(l2), delta_) * std::pow(opt_.dp, 3) * a * a * opt_.dp * opt_.dp;
      }
  kfull_ = kf;
}

void Model::build_families() {
  // Families H_P = {x_N : |x_N - x_P| < delta, N != P} (1), built once with a uniform cell list.
  // Points at exactly delta (to 1e-10 relative) are excluded.
  CellList cl;
  cl.build(x_.data(), n_, delta_);
  const double r2max = delta_ * delta_ * (1.0 - 1e-10);
  off_.assign(n_ + 1, 0);
  nbr_.clear();
  std::vector<std::int32_t> fam;
  for (std::size_t i = 0; i < n_; ++i) {
    fam.clear();
    cl.visit(&x_[3 * i], delta_, [&](std::size_t j) {
      if (j == i) return;
      const double e0 = x_[3 * j] - x_[3 * i], e1 = x_[3 * j + 1] - x_[3 * i + 1], e2 = x_[3 * j + 2] - x_[3 * i + 2];
      if (e0 * e0 + e1 * e1 + e2 * e2 < r2max) fam.push_back(static_cast<std::int32_t>(j));
    });
    std::sort(fam.begin(), fam.end());
    nbr_.insert(nbr_.end(), fam.begin(), fam.end());
    off_[i + 1] = nbr_.size();
  }
  const std::size_t nb = nbr_.size();
  wv_.resize(nb);
  w_.assign(opt_.influence == Influence::Constant ? 0 : nb, 0.0);  // w per bond (empty for w = 1)
  ilen_.resize(nb);
  mu_.assign(nb, 1.0);
  for (std::size_t i = 0; i < n_; ++i) {
    double sv = 0.0;
    for (std::size_t b = off_[i]; b < off_[i + 1]; ++b) {
      const std::size_t j = static_cast<std::size_t>(nbr_[b]);
      const double e0 = x_[3 * j] - x_[3 * i], e1 = x_[3 * j + 1] - x_[3 * i + 1], e2 = x_[3 * j + 2] - x_[3 * i + 2];
      const double len = std::sqrt(e0 * e0 + e1 * e1 + e2 * e2);
      ilen_[b] = 1.0 / len;
      wv_[b] = influence_weight(opt_.influence, len, delta_) * vol_[j];  // w_PN V_N
      if (!w_.empty()) w_[b] = influence_weight(opt_.influence, len, delta_);
      sv += vol_[j];
    }
    sumv_[i] = sv;
  }
}

void Model::update_shape_tensor(std::size_t i) {
  // K_P = sum_N w mu (xi x xi) V_N (9); point damage d_P (16).
  double K[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  double* Kl = &Kl_[9 * i];  // sum_N w mu (xi x xi) V_N / |xi| for the consistent stabilisation
  for (int k = 0; k < 9; ++k) Kl[k] = 0.0;
  double live = 0.0;
  std::size_t nlive = 0;
  for (std::size_t b = off_[i]; b < off_[i + 1]; ++b) {
    const std::size_t j = static_cast<std::size_t>(nbr_[b]);
    const double e[3] = {x_[3 * j] - x_[3 * i], x_[3 * j + 1] - x_[3 * i + 1], x_[3 * j + 2] - x_[3 * i + 2]};
    const double c = wv_[b] * mu_[b];
    for (int r = 0; r < 3; ++r)
      for (int s = 0; s < 3; ++s) {
        K[3 * r + s] += c * e[r] * e[s];
        Kl[3 * r + s] += c * ilen_[b] * e[r] * e[s];
      }
    live += mu_[b] * vol_[j];
    if (mu_[b] > 0.0) ++nlive;
  }
  d_[i] = sumv_[i] > 0.0 ? 1.0 - live / sumv_[i] : 1.0;
  double* Ki = &Kinv_[9 * i];
  const double tr = K[0] + K[4] + K[8];
  const double dK = m3::det(K);
  // A particle whose live bonds no longer span 3D has no usable K^-1: it carries no stress.
  if (nlive < 3 || !(tr > 0.0) || dK <= 1e-10 * tr * tr * tr / 27.0) {
    kbad_[i] = 1;
    for (int k = 0; k < 9; ++k) Ki[k] = 0.0;
  } else {
    kbad_[i] = 0;
    m3::inverse(K, Ki);
  }
  // kmin_ (the time-step truncation factor of elastic_dt) is not updated here: it belongs to the family
  // as built (constructor, cut_bonds), not to the one that stretch damage leaves (see elastic_dt).
  kdirty_[i] = 0;
}

void Model::set_material(std::size_t i, const MaterialParams& m) {
  if (i >= n_) throw std::out_of_range("pd::Model::set_material: particle index out of range");
  law_[i] = m.law;
  mu_c_[i] = m.mu;
  beta_[i] = m.beta;
  kappa_[i] = m.kappa;
  rho_[i] = m.rho;
  s1_[i] = m.s1;
  s2_[i] = m.s2;
  ka_[i] = resolve_ka(m);
  kb_[i] = m.kb;
  s1a_[i] = m.s1a;
  s2a_[i] = m.s2a;
  forces_stale_ = true;
}
double Model::resolve_ka(const MaterialParams& m) {
  if (!(m.sa > 0.0)) return m.ka;
  // k_a such that a flat wall on this lattice (anchors to the horizon's depth, this influence function) holds a
  // uniform normal pull of m.sa: (46)-(49) are linear in k_a up to the bond factors, which do not depend on it.
  for (const auto& c : strength_cache_)
    if (c[0] == m.s1a && c[1] == m.s2a) return m.sa / c[2];
  const double per_ka = flat_wall_normal_strength(opt_.horizon_factor, opt_.influence, m.s1a, m.s2a);
  strength_cache_.push_back({m.s1a, m.s2a, per_ka});
  return m.sa / per_ka;
}

void Model::set_material(const MaterialParams& m) {
  for (std::size_t i = 0; i < n_; ++i) set_material(i, m);
}
void Model::set_material(const Shape& region, const MaterialParams& m) {
  for (std::size_t i = 0; i < n_; ++i)
    if (region.contains({x_[3 * i], x_[3 * i + 1], x_[3 * i + 2]})) set_material(i, m);
}
MaterialParams Model::material(std::size_t i) const {
  MaterialParams m;
  m.law = law_[i];
  m.mu = mu_c_[i];
  m.beta = beta_[i];
  m.kappa = kappa_[i];
  m.rho = rho_[i];
  m.s1 = s1_[i];
  m.s2 = s2_[i];
  m.ka = ka_[i];
  m.kb = kb_[i];
  m.s1a = s1a_[i];
  m.s2a = s2a_[i];
  return m;
}

std::size_t Model::set_prescribed(const Shape& region, VelocityLaw law) {
  std::vector<std::size_t> ids;
  for (std::size_t i = 0; i < n_; ++i)
    if (region.contains({x_[3 * i], x_[3 * i + 1], x_[3 * i + 2]})) ids.push_back(i);
  set_prescribed(ids, std::move(law));
  return ids.size();
}
void Model::set_prescribed(const std::vector<std::size_t>& ids, VelocityLaw law) {
  if (!law) throw std::invalid_argument("pd::Model::set_prescribed: empty velocity law");
  const int g = static_cast<int>(motion_laws_.size());
  motion_laws_.push_back(std::move(law));
  for (std::size_t i : ids) {
    if (i >= n_) throw std::out_of_range("pd::Model::set_prescribed: particle index out of range");
    motion_[i] = g;
    const Vec3 vv = motion_laws_[g](t_, {x_[3 * i], x_[3 * i + 1], x_[3 * i + 2]});
    for (int k = 0; k < 3; ++k) v_[3 * i + k] = vv[k];
  }
  forces_stale_ = true;
}

void Model::add_anchors(const std::vector<double>& xa, double volume) {
  if (xa.size() % 3 != 0) throw std::invalid_argument("pd::Model::add_anchors: xa must hold 3 values per anchor");
  if (!(volume > 0.0)) throw std::invalid_argument("pd::Model::add_anchors: anchor volume must be > 0");
  if (!a_nbr_.empty() && std::any_of(a_mu_.begin(), a_mu_.end(), [](double m) { return m < 1.0; }))
    throw std::logic_error("pd::Model::add_anchors: add all anchors before adhesive bonds are damaged");
  xa_.insert(xa_.end(), xa.begin(), xa.end());
  va_.resize(xa_.size() / 3, volume);
  const std::size_t na = va_.size();
  // Adhesive families N_P^a = {x_a : |x_a - x_P| < delta} (46), from the reference positions.
  CellList cl;
  cl.build(xa_.data(), na, delta_);
  const double r2max = delta_ * delta_ * (1.0 - 1e-10);
  a_off_.assign(n_ + 1, 0);
  a_nbr_.clear();
  std::vector<std::int32_t> fam;
  for (std::size_t i = 0; i < n_; ++i) {
    fam.clear();
    cl.visit(&x_[3 * i], delta_, [&](std::size_t j) {
      const double e0 = xa_[3 * j] - x_[3 * i], e1 = xa_[3 * j + 1] - x_[3 * i + 1], e2 = xa_[3 * j + 2] - x_[3 * i + 2];
      const double r2 = e0 * e0 + e1 * e1 + e2 * e2;
      if (r2 < r2max && r2 > 0.0) fam.push_back(static_cast<std::int32_t>(j));
    });
    std::sort(fam.begin(), fam.end());
    a_nbr_.insert(a_nbr_.end(), fam.begin(), fam.end());
    a_off_[i + 1] = a_nbr_.size();
  }
  a_wv_.resize(a_nbr_.size());
  a_ilen_.resize(a_nbr_.size());
  a_mu_.assign(a_nbr_.size(), 1.0);
  sumva_.assign(n_, 0.0);
  for (std::size_t i = 0; i < n_; ++i) {
    for (std::size_t b = a_off_[i]; b < a_off_[i + 1]; ++b) {
      const std::size_t j = static_cast<std::size_t>(a_nbr_[b]);
      const double e0 = xa_[3 * j] - x_[3 * i], e1 = xa_[3 * j + 1] - x_[3 * i + 1], e2 = xa_[3 * j + 2] - x_[3 * i + 2];
      const double len = std::sqrt(e0 * e0 + e1 * e1 + e2 * e2);
      a_ilen_[b] = 1.0 / len;
      a_wv_[b] = influence_weight(opt_.influence, len, delta_) * va_[j];  // w(xi^a) V^a of (46)
      sumva_[i] += va_[j];
    }
  }
  // Cell list over anchors for the collision search (50), cell size r_c.
  anchor_cells_.build(xa_.data(), na, opt_.collision_radius_factor * opt_.dp);
  forces_stale_ = true;
}

std::size_t Model::cut_bonds(const std::function<bool(const Vec3&, const Vec3&)>& cut) {
  std::size_t count = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    const Vec3 p{x_[3 * i], x_[3 * i + 1], x_[3 * i + 2]};
    for (std::size_t b = off_[i]; b < off_[i + 1]; ++b) {
      const std::size_t j = static_cast<std::size_t>(nbr_[b]);
      if (mu_[b] > 0.0 && cut(p, {x_[3 * j], x_[3 * j + 1], x_[3 * j + 2]})) {
        mu_[b] = 0.0;
        kdirty_[i] = 1;
        ++count;
      }
    }
  }
  for (std::size_t i = 0; i < n_; ++i)
    if (kdirty_[i]) {
      update_shape_tensor(i);
      kmin_[i] = shape_tensor_min_eigenvalue(i, off_.data(), nbr_.data(), wv_.data(), mu_.data(), x_.data());
    }
  forces_stale_ = true;
  return count;
}

void Model::set_body_force(const double* b) {
  if (b)
    std::copy(b, b + 3 * n_, b_.begin());
  else
    std::fill(b_.begin(), b_.end(), 0.0);
  accel_stale_ = true;
}

void Model::compute_forces() {
  // 1. Bond stretch, irreversible damage (14)-(15), deformation sums of (10).
  const double* const w = w_.empty() ? nullptr : w_.data();  // influence per bond, nullptr for w = 1
  kernels::stretch_damage_deformation(n_, off_.data(), nbr_.data(), wv_.data(), ilen_.data(), mu_.data(), x_.data(),
                                      y_.data(), s1_.data(), s2_.data(), vol_.data(), w, F_.data(), Nl_.data(),
                                      kdirty_.data());
  // 2. Per particle: K^-1 where damage changed it (9), F (10), P from the law, (17)-(18), A = P K^-1.
  const double cstab =
      opt_.stabilise ? opt_.stabilisation_scale * 9.0 / (kPi * delta_ * delta_ * delta_ * delta_) : 0.0;
  const double alpha_den = 1.0 - std::exp(-opt_.degradation_a);
  for (std::size_t i = 0; i < n_; ++i)
    if (kdirty_[i]) update_shape_tensor(i);
  ParticleStage q;
  q.n = n_;
  q.opt = &opt_;
  q.law = law_.data();
  q.mu_c = mu_c_.data();
  q.beta = beta_.data();
  q.kappa = kappa_.data();
  q.d = d_.data();
  q.Kinv = Kinv_.data();
  q.Kl = Kl_.data();
  q.Nl = Nl_.data();
  q.kbad = kbad_.data();
  q.F = F_.data();
  q.P = P_.data();
  // the G records start on a 64-byte boundary (three cache lines each)
  double* const Gb = reinterpret_cast<double*>((reinterpret_cast<std::uintptr_t>(G_.data()) + 63) & ~std::uintptr_t(63));
  q.G = Gb;
  q.cstab = cstab;
  q.alpha_den = alpha_den;
  particle_stage(q);
  // 3. Pairwise forces (6), (8), (11)-(13).
  if (opt_.stabilisation_form == StabilisationForm::Consistent)
    kernels::correspondence_forces<true>(n_, off_.data(), nbr_.data(), wv_.data(), ilen_.data(), mu_.data(), x_.data(),
                                         y_.data(), vol_.data(), w, Gb, motion_.data(), f_.data());
  else
    kernels::correspondence_forces<false>(n_, off_.data(), nbr_.data(), wv_.data(), ilen_.data(), mu_.data(),
                                          x_.data(), y_.data(), vol_.data(), w, Gb, motion_.data(),
                                          f_.data());
  // 4. Adhesion (46)-(49) with irreversible bilinear damage, surface damage (52). A particle with
  //    k_a = 0 holds no adhesive bonds (it collides with the anchors instead).
  const double c18 = 18.0 / (kPi * delta_ * delta_ * delta_ * delta_);
  std::fill(fw_.begin(), fw_.end(), 0.0);
  for (std::size_t i = 0; i < n_; ++i) {
    if (a_off_[i + 1] == a_off_[i] || !(ka_[i] > 0.0)) {
      dg_[i] = 0.0;
      continue;
    }
    double fa[3] = {0, 0, 0}, broken = 0.0;
    for (std::size_t b = a_off_[i]; b < a_off_[i + 1]; ++b) {
      const std::size_t j = static_cast<std::size_t>(a_nbr_[b]);
      const double e[3] = {xa_[3 * j] - y_[3 * i], xa_[3 * j + 1] - y_[3 * i + 1], xa_[3 * j + 2] - y_[3 * i + 2]};
      const double r = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
      const double s = r * a_ilen_[b];  // (48)
      const double m = std::min(a_mu_[b], kernels::bilinear(s, s1a_[i], s2a_[i]));  // (49), irreversible
      a_mu_[b] = m;
      broken += (1.0 - m) * va_[j];
      if (m > 0.0 && r > 0.0) {
        // (46): pulls P back toward the anchor when s > 1, e = (x_a - y_P)/|x_a - y_P|.
        const double c = a_wv_[b] * m * (s - 1.0) * c18 * ka_[i] / r;
        for (int k = 0; k < 3; ++k) fa[k] += c * e[k];
      }
    }
    // (52): broken anchoring bonds over all bonds (adhesive and internal) of P, by volume.
    dg_[i] = broken / (sumva_[i] + sumv_[i]);
    for (int k = 0; k < 3; ++k) fw_[3 * i + k] = fa[k];  // also on prescribed particles (the grip's reaction)
    if (motion_[i] < 0)
      for (int k = 0; k < 3; ++k) f_[3 * i + k] += fa[k];
  }
  // 5. Collision with anchors holding no live adhesive bond to P (50), |y_P - x_a| <= r_c.
  if (!va_.empty()) {
    const double rc = opt_.collision_radius_factor * opt_.dp;
    for (std::size_t i = 0; i < n_; ++i) {
      if (motion_[i] >= 0) continue;
      const double* yi = &y_[3 * i];
      anchor_cells_.visit(yi, rc, [&](std::size_t j) {
        const double e[3] = {yi[0] - xa_[3 * j], yi[1] - xa_[3 * j + 1], yi[2] - xa_[3 * j + 2]};
        const double r = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
        if (r > rc || r <= 0.0) return;
        bool bonded = false;
        if (ka_[i] > 0.0)
          for (std::size_t b = a_off_[i]; b < a_off_[i + 1]; ++b)
            if (static_cast<std::size_t>(a_nbr_[b]) == j && a_mu_[b] > 0.0) {
              bonded = true;
              break;
            }
        if (bonded) return;
        // (50): factor max(1 - r / r_c, 0), repulsive along (y_P - x_a)/|y_P - x_a|.
        double fn = (1.0 - r / rc) * c18 * kb_[i] * va_[j];
        if (opt_.contact_damping > 0.0) {
          // Normal dashpot on the spring of stiffness k = c18 k_b V_a / r_c per unit volume; the
          // velocity is the sub-step's start value (explicit, stable: c dt / rho <= zeta, stable_dt).
          const double vn = (v_[3 * i] * e[0] + v_[3 * i + 1] * e[1] + v_[3 * i + 2] * e[2]) / r;
          const double k = c18 * kb_[i] * va_[j] / rc;
          fn = std::max(0.0, fn - 2.0 * opt_.contact_damping * std::sqrt(k * rho_[i]) * vn);
        }
        const double c = fn / r;
        for (int k = 0; k < 3; ++k) {
          f_[3 * i + k] += c * e[k];
          fw_[3 * i + k] += c * e[k];
        }
      });
    }
  }
  forces_stale_ = false;
  accel_stale_ = true;
}

void Model::set_drag(const double* u, const double* c) {
  if (!u || !c) {
    drag_u_.clear();
    drag_c_.clear();
  } else {
    drag_u_.assign(u, u + 3 * n_);
    drag_c_.assign(c, c + n_);
  }
  accel_stale_ = true;
}

void Model::refresh_accelerations() {
  if (forces_stale_) compute_forces();
  const bool drag = !drag_c_.empty();
  for (std::size_t i = 0; i < n_; ++i) {
    const double ir = 1.0 / rho_[i];
    for (int k = 0; k < 3; ++k) {
      double b = b_[3 * i + k];
      if (drag) b += drag_c_[i] * (drag_u_[3 * i + k] - v_[3 * i + k]);
      a_[3 * i + k] = (f_[3 * i + k] + b) * ir;
    }
  }
  accel_stale_ = false;
}

double Model::elastic_dt(const std::uint8_t* only) const {
  // Per particle: stability * dp / c with c^2 = M / rho, M the larger of the small-strain P-wave modulus
  // kappa + 4G/3 and the current tangent dP_kk/dF_kk (k = 1..3, central differences at F_P; this sees
  // the stiffening of the Ogden law at large stretch); shortened by sqrt(lambda_min(K_P)/lambda_full)
  // for truncated families (their K^-1, hence their stiffness, is larger); wall springs (46), (50) as
  // 0.5 / omega.
  // lambda_min is that of the family as built (the body's surfaces and pre-cracks: constructor and
  // cut_bonds), not of the family stretch damage leaves. Under damage a bond's factor mu weighs both
  // K_P and the force the bond carries, w mu V_N A_P xi: as the last bonds holding a direction soften,
  // lambda_min(K_P) -> 0 like mu while mu K_P^-1 xi, i.e. the force per unit displacement, stays bounded;
  // P is degraded by 1 - alpha(d) (17)-(18) on top; and once they are broken the particle is flagged
  // (no usable K^-1) and carries no stress. A damaged particle is therefore not stiffer than its intact
  // family; following lambda_min of the damaged K_P drove the sub-step of a fracturing plate down
  // 10-10^4 times (docs/stability.md, issue 8; test_pd_fracture "sub-step limit after fracture").
  const double c18 = 18.0 / (kPi * delta_ * delta_ * delta_ * delta_);
  const double rc = opt_.collision_radius_factor * opt_.dp;
  double vamax = 0.0;
  for (double va : va_) vamax = std::max(vamax, va);
  double dt = 1e300;
  for (std::size_t i = 0; i < n_; ++i) {
    if (only && !only[i]) continue;
    const double G = shear_modulus(law_[i], mu_c_[i], beta_[i]);
    double M = std::fabs(kappa_[i] + 4.0 * G / 3.0);
    const double* F = &F_[9 * i];
    // The stress the particle carries is (1 - alpha(d)) P(F) (17)-(18), so is its tangent. (The small-strain
    // modulus above stays undegraded: it also bounds the stabilisation, whose coefficient is not degraded.)
    const double deg = (opt_.stress_degradation && d_[i] > 0.0)
                           ? 1.0 - (1.0 - std::exp(-opt_.degradation_a * std::pow(d_[i], opt_.degradation_m))) /
                                       (1.0 - std::exp(-opt_.degradation_a))
                           : 1.0;
    if (!kbad_[i] && m3::det(F) > 1e-3) {
      const double h = 1e-5;
      for (int k = 0; k < 3; ++k) {
        double Fp[9], Fm[9], Pp[9], Pm[9];
        std::copy(F, F + 9, Fp);
        std::copy(F, F + 9, Fm);
        Fp[4 * k] += h;
        Fm[4 * k] -= h;
        first_piola(law_[i], Fp, mu_c_[i], beta_[i], kappa_[i], Pp);
        first_piola(law_[i], Fm, mu_c_[i], beta_[i], kappa_[i], Pm);
        M = std::max(M, deg * std::fabs(Pp[4 * k] - Pm[4 * k]) / (2.0 * h));
      }
    }
    const double c = std::sqrt(M / rho_[i]);
    const double trunc = kbad_[i] ? 1.0 : std::min(1.0, std::sqrt(std::max(kmin_[i], 0.0) / kfull_));
    if (c > 0.0 && trunc > 0.0) dt = std::min(dt, opt_.stability * opt_.dp / c * trunc);
    if (!va_.empty()) {
      double kw = 4.0 * c18 * kb_[i] * vamax / rc;  // a few anchors in contact
      if (ka_[i] > 0.0)
        for (std::size_t b = a_off_[i]; b < a_off_[i + 1]; ++b) kw += c18 * ka_[i] * a_wv_[b] * a_ilen_[b];
      if (kw > 0.0) dt = std::min(dt, 0.5 * std::sqrt(rho_[i] / kw));
    }
  }
  return dt;
}

double Model::courant_dt(const std::uint8_t* only) const {
  double vmax = 0.0;
  for (std::size_t i = 0; i < n_; ++i) {
    if (only && !only[i]) continue;
    const double v2 = v_[3 * i] * v_[3 * i] + v_[3 * i + 1] * v_[3 * i + 1] + v_[3 * i + 2] * v_[3 * i + 2];
    vmax = std::max(vmax, std::sqrt(v2));
  }
  return vmax > 0.0 ? opt_.courant * opt_.dp / vmax : 1e300;
}

double Model::stable_dt(const std::uint8_t* only) const { return std::min(elastic_dt(only), courant_dt(only)); }

int Model::advance(double dt, const double* b) { return advance(dt, b, SubcycleHooks{}); }

int Model::advance(double dt, const double* b, const SubcycleHooks& hooks) {
  if (!(dt > 0.0)) throw std::invalid_argument("pd::Model::advance: dt must be > 0");
  auto global = [&](double v) { return hooks.global_min ? hooks.global_min(v) : v; };
  if (b) set_body_force(b);
  ensure_forces();  // F at the current positions for the elastic limit
  const double dt_el = global(elastic_dt(hooks.only));  // once per call; the Courant limit every sub-step
  double done = 0.0;
  int nsub = 0;
  while (done < dt * (1.0 - 1e-12)) {
    // Equal sub-steps over what is left, none above the current limit.
    const double left = dt - done;
    const int m = static_cast<int>(std::ceil(left / std::min(dt_el, global(courant_dt(hooks.only))) - 1e-9));
    const double h = left / std::max(1, m);
    if (hooks.step)
      hooks.step(h);
    else
      step(h);
    done += h;
    ++nsub;
  }
  return nsub;
}

void Model::step(double dt) {
  begin_step(dt);
  end_step(dt);
}

void Model::begin_step(double dt) {
  if (forces_stale_ || accel_stale_) refresh_accelerations();
  const double g1 = 1.0 - 0.5 * opt_.damping * dt;  // 1 - gamma (22)
  const double tmid = t_ + 0.5 * dt;
  for (std::size_t i = 0; i < n_; ++i) {
    if (motion_[i] >= 0) {
      const Vec3 vv = motion_laws_[motion_[i]](tmid, {x_[3 * i], x_[3 * i + 1], x_[3 * i + 2]});
      for (int k = 0; k < 3; ++k) y_[3 * i + k] += vv[k] * dt;
    } else {
      for (int k = 0; k < 3; ++k) y_[3 * i + k] += v_[3 * i + k] * g1 * dt + 0.5 * a_[3 * i + k] * dt * dt;  // (20)
    }
  }
}

void Model::end_step(double dt) {
  const double g1 = 1.0 - 0.5 * opt_.damping * dt;
  compute_forces();
  t_ += dt;
  for (std::size_t i = 0; i < n_; ++i) {
    if (motion_[i] >= 0) {
      const Vec3 vv = motion_laws_[motion_[i]](t_, {x_[3 * i], x_[3 * i + 1], x_[3 * i + 2]});
      for (int k = 0; k < 3; ++k) {
        v_[3 * i + k] = vv[k];
        a_[3 * i + k] = 0.0;
      }
      continue;
    }
    const double ir = 1.0 / rho_[i];
    if (drag_c_.empty()) {
      for (int k = 0; k < 3; ++k) {
        const double an = (f_[3 * i + k] + b_[3 * i + k]) * ir;
        v_[3 * i + k] = g1 * g1 * v_[3 * i + k] + 0.5 * dt * g1 * (a_[3 * i + k] + an);  // (21)
        a_[3 * i + k] = an;
      }
    } else {
      // (21) with the drag c (u - v^{n+1}) taken at the new velocity: solved for v^{n+1}.
      const double cr = drag_c_[i] * ir, denom = 1.0 + 0.5 * dt * g1 * cr;
      for (int k = 0; k < 3; ++k) {
        const double rest = (f_[3 * i + k] + b_[3 * i + k]) * ir + cr * drag_u_[3 * i + k];
        v_[3 * i + k] = (g1 * g1 * v_[3 * i + k] + 0.5 * dt * g1 * (a_[3 * i + k] + rest)) / denom;
        a_[3 * i + k] = rest - cr * v_[3 * i + k];
      }
    }
  }
  accel_stale_ = false;
}

std::size_t Model::num_wall_particles() const {
  std::size_t n = 0;
  for (std::size_t i = 0; i < n_; ++i) n += (a_off_[i + 1] > a_off_[i] && ka_[i] > 0.0) ? 1 : 0;
  return n;
}

double Model::wall_fraction(std::size_t i) const {
  if (a_off_[i + 1] == a_off_[i] || !(ka_[i] > 0.0)) return 0.0;
  return sumva_[i] / (sumva_[i] + sumv_[i]);
}

double Model::clot_surface_damage() const {
  // (52) with the factor 2 replaced by the exact normalisation: sum_P d_G(x_P) / sum_P f_P over the wall
  // set B_cb (particles holding adhesive bonds at t = 0, k_a > 0), f_P = sum V^a / (sum V^a + sum V) the
  // value d_G(x_P) reaches once all its adhesive bonds are broken. The paper's 2 / N_bc assumes f_P = 1/2.
  double s = 0.0, f = 0.0;
  for (std::size_t i = 0; i < n_; ++i)
    if (a_off_[i + 1] > a_off_[i] && ka_[i] > 0.0) {
      s += dg_[i];
      f += sumva_[i] / (sumva_[i] + sumv_[i]);
    }
  return f > 0.0 ? s / f : 0.0;
}

double Model::clot_surface_damage_paper() const {
  // (52) literally: d_G = (2 / N_bc) sum over B_cb of d_G(x_P).
  double s = 0.0;
  std::size_t nbc = 0;
  for (std::size_t i = 0; i < n_; ++i)
    if (a_off_[i + 1] > a_off_[i] && ka_[i] > 0.0) {
      s += dg_[i];
      ++nbc;
    }
  return nbc ? 2.0 * s / static_cast<double>(nbc) : 0.0;
}

double Model::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < n_; ++i) {
    const double v2 = v_[3 * i] * v_[3 * i] + v_[3 * i + 1] * v_[3 * i + 1] + v_[3 * i + 2] * v_[3 * i + 2];
    e += 0.5 * rho_[i] * vol_[i] * v2;
  }
  return e;
}

double Model::strain_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < n_; ++i)
    if (!kbad_[i] && m3::det(&F_[9 * i]) > 1e-3) e += strain_energy_density(law_[i], &F_[9 * i], mu_c_[i], beta_[i], kappa_[i]) * vol_[i];
  return e;
}

double Model::stabilisation_energy() const {
  if (!opt_.stabilise) return 0.0;
  const double cstab = opt_.stabilisation_scale * 9.0 / (kPi * delta_ * delta_ * delta_ * delta_);
  double e = 0.0;
  for (std::size_t i = 0; i < n_; ++i) {
    const double* F = &F_[9 * i];
    double ei = 0.0;
    for (std::size_t b = off_[i]; b < off_[i + 1]; ++b) {
      const std::size_t j = static_cast<std::size_t>(nbr_[b]);
      double z2 = 0.0;
      for (int r = 0; r < 3; ++r) {
        double z = y_[3 * j + r] - y_[3 * i + r];
        for (int s = 0; s < 3; ++s) z -= F[3 * r + s] * (x_[3 * j + s] - x_[3 * i + s]);
        z2 += z * z;
      }
      ei += 0.5 * wv_[b] * mu_[b] * z2 * ilen_[b];
    }
    e += cstab * kappa_[i] * ei * vol_[i];
  }
  return e;
}

std::size_t Model::memory_bytes() const {
  auto vb = [](const auto& v) { return v.capacity() * sizeof(typename std::decay_t<decltype(v)>::value_type); };
  std::size_t s = vb(x_) + vb(y_) + vb(v_) + vb(a_) + vb(f_) + vb(fw_) + vb(b_) + vb(vol_) + vb(law_) + vb(mu_c_) + vb(beta_) +
                  vb(kappa_) + vb(rho_) + vb(s1_) + vb(s2_) + vb(ka_) + vb(kb_) + vb(s1a_) + vb(s2a_) + vb(motion_);
  s += vb(Kinv_) + vb(kmin_) + vb(Kl_) + vb(Nl_) + vb(F_) + vb(P_) + vb(G_) + vb(d_) + vb(dg_) + vb(sumv_) + vb(kdirty_) + vb(kbad_);
  s += vb(off_) + vb(nbr_) + vb(wv_) + vb(w_) + vb(ilen_) + vb(mu_);
  s += vb(xa_) + vb(va_) + vb(a_off_) + vb(a_nbr_) + vb(a_wv_) + vb(a_ilen_) + vb(a_mu_) + vb(sumva_) +
       vb(anchor_cells_.start) + vb(anchor_cells_.idx);
  return s;
}

}  // namespace tfsi::pd
