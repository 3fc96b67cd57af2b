#include "tfsi/pd_mpi/distributed_model.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <stdexcept>

namespace tfsi::pd_mpi {

DistributedModel::DistributedModel(MPI_Comm comm, const std::vector<double>& x, const pd::Options& opt,
                                   const pd::MaterialParams& material, const std::vector<double>& volumes, int axis)
    : comm_(comm) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
  if (x.size() % 3 != 0) throw std::invalid_argument("pd_mpi::DistributedModel: x must hold 3 values per particle");
  nglobal_ = x.size() / 3;
  if (!volumes.empty() && volumes.size() != nglobal_)
    throw std::invalid_argument("pd_mpi::DistributedModel: volumes must hold one value per particle");
  if (axis < 0) axis = longest_axis(x);
  std::vector<double> slo, shi;
  assign_slabs(x, axis, slo, shi);
  // Local set of rank r: owned + every particle within 2 delta along the axis, in global-id order.
  const double reach = 2.0 * opt.horizon_factor * opt.dp * (1.0 + 1e-12);
  auto in_local = [&](std::size_t g, int r) {
    if (owner_[g] == r) return true;
    const double c = x[3 * g + axis];
    return slo[r] <= shi[r] && c >= slo[r] - reach && c <= shi[r] + reach;
  };
  std::vector<double> xl, vl;
  std::vector<std::int64_t> local_of(nglobal_, -1);
  for (std::size_t g = 0; g < nglobal_; ++g)
    if (in_local(g, rank_)) {
      local_of[g] = static_cast<std::int64_t>(gid_.size());
      gid_.push_back(static_cast<std::int64_t>(g));
      owned_.push_back(owner_[g] == rank_ ? 1 : 0);
      xl.insert(xl.end(), {x[3 * g], x[3 * g + 1], x[3 * g + 2]});
      if (!volumes.empty()) vl.push_back(volumes[g]);
    }
  nowned_ = static_cast<std::size_t>(std::count(owned_.begin(), owned_.end(), 1));
  model_ = std::make_unique<pd::Model>(std::move(xl), opt, material, std::move(vl));
  build_exchange_lists(in_local, local_of);
}

int DistributedModel::longest_axis(const std::vector<double>& x) {
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (std::size_t g = 0; g + 3 <= x.size(); g += 3)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], x[g + k]);
      hi[k] = std::max(hi[k], x[g + k]);
    }
  int axis = 0;
  for (int k = 1; k < 3; ++k)
    if (hi[k] - lo[k] > hi[axis] - lo[axis]) axis = k;
  return axis;
}

// Ownership: equal-count slabs along the axis (ties by global id); each rank's extent along it.
void DistributedModel::assign_slabs(const std::vector<double>& x, int axis, std::vector<double>& slo,
                                    std::vector<double>& shi) {
  std::vector<std::size_t> order(nglobal_);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return x[3 * a + axis] < x[3 * b + axis] || (x[3 * a + axis] == x[3 * b + axis] && a < b);
  });
  owner_.assign(nglobal_, 0);
  slo.assign(size_, 1e300);
  shi.assign(size_, -1e300);
  for (std::size_t p = 0; p < nglobal_; ++p) {
    const int r = static_cast<int>((p * static_cast<std::size_t>(size_)) / std::max<std::size_t>(nglobal_, 1));
    owner_[order[p]] = r;
    slo[r] = std::min(slo[r], x[3 * order[p] + axis]);
    shi[r] = std::max(shi[r], x[3 * order[p] + axis]);
  }
}

// Exchange lists, grouped by peer and ordered by global id on both sides.
void DistributedModel::build_exchange_lists(const std::function<bool(std::size_t, int)>& in_local,
                                            const std::vector<std::int64_t>& local_of) {
  scount_.assign(size_, 0);
  rcount_.assign(size_, 0);
  for (int r = 0; r < size_; ++r) {
    if (r == rank_) continue;
    for (std::size_t g = 0; g < nglobal_; ++g) {
      if (owner_[g] == rank_ && in_local(g, r)) {  // I own it, r holds it as a ghost
        send_idx_.push_back(static_cast<std::size_t>(local_of[g]));
        scount_[r] += 3;
      } else if (owner_[g] == r && local_of[g] >= 0) {  // r owns it, I hold it as a ghost
        recv_idx_.push_back(static_cast<std::size_t>(local_of[g]));
        rcount_[r] += 3;
      }
    }
  }
  sdispl_.assign(size_, 0);
  rdispl_.assign(size_, 0);
  for (int r = 1; r < size_; ++r) {
    sdispl_[r] = sdispl_[r - 1] + scount_[r - 1];
    rdispl_[r] = rdispl_[r - 1] + rcount_[r - 1];
  }
  sbuf_.resize(3 * send_idx_.size());
  rbuf_.resize(3 * recv_idx_.size());
}

void DistributedModel::exchange(double* field) {
  for (std::size_t s = 0; s < send_idx_.size(); ++s)
    for (int k = 0; k < 3; ++k) sbuf_[3 * s + k] = field[3 * send_idx_[s] + k];
  MPI_Alltoallv(sbuf_.data(), scount_.data(), sdispl_.data(), MPI_DOUBLE, rbuf_.data(), rcount_.data(),
                rdispl_.data(), MPI_DOUBLE, comm_);
  for (std::size_t s = 0; s < recv_idx_.size(); ++s)
    for (int k = 0; k < 3; ++k) field[3 * recv_idx_[s] + k] = rbuf_[3 * s + k];
}

double DistributedModel::stable_dt() const {
  double dt = model_->stable_dt(owned_.data()), g = 0.0;
  MPI_Allreduce(&dt, &g, 1, MPI_DOUBLE, MPI_MIN, comm_);
  return g;
}

void DistributedModel::step(double dt) {
  model_->begin_step(dt);                // (20) on every local particle
  exchange(model_->positions_mut());     // ghosts take their owners' new positions
  model_->end_step(dt);                  // forces, (21)
  exchange(model_->velocities_mut());
}

int DistributedModel::advance(double dt, const double* b) {
  if (!(dt > 0.0)) throw std::invalid_argument("pd_mpi::DistributedModel::advance: dt must be > 0");
  // pd::Model's sub-cycling loop with the owned particles' limits, reduced over the ranks, and this step.
  pd::SubcycleHooks hooks;
  hooks.only = owned_.data();
  hooks.global_min = [this](double v) {
    double g = 0.0;
    MPI_Allreduce(&v, &g, 1, MPI_DOUBLE, MPI_MIN, comm_);
    return g;
  };
  hooks.step = [this](double h) { step(h); };
  return model_->advance(dt, b, hooks);
}

namespace {
// Allgather (global id, values) of owned particles into a global array with `width` values each.
void gather_owned(MPI_Comm comm, const std::vector<std::int64_t>& gid, const std::vector<std::uint8_t>& owned,
                  const double* vals, int width, std::size_t nglobal, std::vector<double>& out) {
  std::vector<double> mine;
  for (std::size_t i = 0; i < gid.size(); ++i)
    if (owned[i]) {
      mine.push_back(static_cast<double>(gid[i]));
      for (int k = 0; k < width; ++k) mine.push_back(vals[width * i + k]);
    }
  int size = 1;
  MPI_Comm_size(comm, &size);
  int n = static_cast<int>(mine.size());
  std::vector<int> counts(size), displ(size, 0);
  MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
  for (int r = 1; r < size; ++r) displ[r] = displ[r - 1] + counts[r - 1];
  std::vector<double> all(static_cast<std::size_t>(displ[size - 1] + counts[size - 1]));
  MPI_Allgatherv(mine.data(), n, MPI_DOUBLE, all.data(), counts.data(), displ.data(), MPI_DOUBLE, comm);
  out.assign(nglobal * static_cast<std::size_t>(width), 0.0);
  for (std::size_t p = 0; p < all.size(); p += static_cast<std::size_t>(width) + 1) {
    const auto g = static_cast<std::size_t>(all[p]);
    for (int k = 0; k < width; ++k) out[width * g + k] = all[p + 1 + k];
  }
}
}  // namespace

void DistributedModel::gather_positions(std::vector<double>& y) const {
  gather_owned(comm_, gid_, owned_, model_->positions(), 3, nglobal_, y);
}
void DistributedModel::gather_damage(std::vector<double>& d) const {
  gather_owned(comm_, gid_, owned_, model_->damage(), 1, nglobal_, d);
}

double DistributedModel::kinetic_energy() const {
  double e = 0.0, g = 0.0;
  const double* v = model_->velocities();
  for (std::size_t i = 0; i < gid_.size(); ++i)
    if (owned_[i])
      e += 0.5 * model_->material(i).rho * model_->volumes()[i] *
           (v[3 * i] * v[3 * i] + v[3 * i + 1] * v[3 * i + 1] + v[3 * i + 2] * v[3 * i + 2]);
  MPI_Allreduce(&e, &g, 1, MPI_DOUBLE, MPI_SUM, comm_);
  return g;
}

double DistributedModel::clot_surface_damage() const {
  double s[2] = {0.0, 0.0}, g[2] = {0.0, 0.0};
  for (std::size_t i = 0; i < gid_.size(); ++i)
    if (owned_[i]) {
      s[0] += model_->surface_damage()[i];
      s[1] += model_->wall_fraction(i);
    }
  MPI_Allreduce(s, g, 2, MPI_DOUBLE, MPI_SUM, comm_);
  return g[1] > 0.0 ? g[0] / g[1] : 0.0;
}

// ---- checkpoint ---------------------------------------------------------------------------------

std::vector<double> gather_concat(MPI_Comm comm, const std::vector<double>& local, int root) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  int n = static_cast<int>(local.size());
  std::vector<int> counts(size), displs(size, 0);
  MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, root, comm);
  std::vector<double> all;
  if (rank == root) {
    for (int r = 1; r < size; ++r) displs[r] = displs[r - 1] + counts[r - 1];
    all.resize(static_cast<std::size_t>(displs[size - 1] + counts[size - 1]));
  }
  MPI_Gatherv(local.data(), n, MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE, root, comm);
  return all;
}

namespace {

// The owned particles' records, in local order: gid, y v a b (12), [drag u (3), c], nb, nb x (gid, mu), na,
// na x (anchor, mu^a).
std::vector<double> pack_owned(const pd::Model& m, const pd::Model::State& st, const std::vector<std::int64_t>& gid,
                               const std::vector<std::uint8_t>& owned, bool all_drag) {
  const bool drag = !st.drag_c.empty();
  const auto& off = m.bond_offsets();
  const auto& nbr = m.bond_neighbours();
  const auto& aoff = m.adhesive_offsets();
  const auto& anbr = m.adhesive_neighbours();
  std::vector<double> buf;
  for (std::size_t i = 0; i < m.size(); ++i) {
    if (!owned[i]) continue;
    buf.push_back(static_cast<double>(gid[i]));
    for (const std::vector<double>* f : {&st.y, &st.v, &st.a, &st.b})
      buf.insert(buf.end(), f->begin() + 3 * i, f->begin() + 3 * i + 3);
    if (all_drag) {
      for (int k = 0; k < 3; ++k) buf.push_back(drag ? st.drag_u[3 * i + k] : 0.0);
      buf.push_back(drag ? st.drag_c[i] : 0.0);
    }
    buf.push_back(static_cast<double>(off[i + 1] - off[i]));
    for (std::size_t b = off[i]; b < off[i + 1]; ++b) {
      buf.push_back(static_cast<double>(gid[static_cast<std::size_t>(nbr[b])]));
      buf.push_back(st.bond_factor[b]);
    }
    buf.push_back(static_cast<double>(aoff[i + 1] - aoff[i]));
    for (std::size_t b = aoff[i]; b < aoff[i + 1]; ++b) {
      buf.push_back(static_cast<double>(anbr[b]));
      buf.push_back(st.adhesive_factor[b]);
    }
  }
  return buf;
}

// Every rank's records (rank order) into the global state, particles and CSR tables in global order.
void unpack_global(const std::vector<double>& all, std::size_t N, bool all_drag, DistributedModel::GlobalState& g) {
  for (std::vector<double>* f : {&g.y, &g.v, &g.a, &g.b}) f->assign(3 * N, 0.0);
  if (all_drag) {
    g.drag_u.assign(3 * N, 0.0);
    g.drag_c.assign(N, 0.0);
  }
  // First pass: where each particle's record starts; then CSR in global order.
  std::vector<std::size_t> at(N, static_cast<std::size_t>(-1));
  for (std::size_t p = 0; p < all.size();) {
    const std::size_t gid = static_cast<std::size_t>(all[p]);
    at[gid] = p;
    p += 13 + (all_drag ? 4 : 0);
    p += 1 + 2 * static_cast<std::size_t>(all[p]);
    p += 1 + 2 * static_cast<std::size_t>(all[p]);
  }
  g.bond_offsets.assign(N + 1, 0);
  g.adhesive_offsets.assign(N + 1, 0);
  for (std::size_t gid = 0; gid < N; ++gid) {
    if (at[gid] == static_cast<std::size_t>(-1)) throw std::logic_error("pd_mpi::gather_state: particle without owner");
    std::size_t p = at[gid] + 1;
    for (std::vector<double>* f : {&g.y, &g.v, &g.a, &g.b}) {
      for (int k = 0; k < 3; ++k) (*f)[3 * gid + k] = all[p + k];
      p += 3;
    }
    if (all_drag) {
      for (int k = 0; k < 3; ++k) g.drag_u[3 * gid + k] = all[p + k];
      g.drag_c[gid] = all[p + 3];
      p += 4;
    }
    const std::size_t nb = static_cast<std::size_t>(all[p++]);
    for (std::size_t b = 0; b < nb; ++b, p += 2) {
      g.bond_neighbour.push_back(static_cast<std::int64_t>(all[p]));
      g.bond_factor.push_back(all[p + 1]);
    }
    g.bond_offsets[gid + 1] = static_cast<std::int64_t>(g.bond_factor.size());
    const std::size_t na = static_cast<std::size_t>(all[p++]);
    for (std::size_t b = 0; b < na; ++b, p += 2) {
      g.adhesive_anchor.push_back(static_cast<std::int64_t>(all[p]));
      g.adhesive_factor.push_back(all[p + 1]);
    }
    g.adhesive_offsets[gid + 1] = static_cast<std::int64_t>(g.adhesive_factor.size());
  }
}

// The saved factor of each local bond, found by the bond's far end among the saved family [lo, hi) of the same
// particle (the families are stored in the same CSR order, so the search almost always hits at once). Returns
// the first local bond b in [first, last) the checkpoint does not know, or `last`.
template <class KeyOf>
std::size_t restore_factors(const std::vector<std::int64_t>& keys, const std::vector<double>& factors, std::size_t lo,
                            std::size_t hi, std::size_t first, std::size_t last, KeyOf key_of, std::vector<double>& out) {
  std::size_t hint = lo;
  for (std::size_t b = first; b < last; ++b) {
    const std::int64_t key = key_of(b);
    std::size_t q = static_cast<std::size_t>(-1);
    for (std::size_t k = 0, n = hi - lo; k < n; ++k) {
      const std::size_t c = lo + (hint - lo + k) % n;
      if (keys[c] == key) {
        q = c;
        hint = c + 1 < hi ? c + 1 : lo;
        break;
      }
    }
    if (q == static_cast<std::size_t>(-1)) return b;
    out[b] = factors[q];
  }
  return last;
}

}  // namespace

DistributedModel::GlobalState DistributedModel::gather_state(int root) const {
  const pd::Model& m = *model_;
  const pd::Model::State st = m.state();
  int any_drag = st.drag_c.empty() ? 0 : 1, all_drag = 0;
  MPI_Allreduce(&any_drag, &all_drag, 1, MPI_INT, MPI_MAX, comm_);
  const std::vector<double> all = gather_concat(comm_, pack_owned(m, st, gid_, owned_, all_drag != 0), root);
  GlobalState g;
  if (rank_ != root) return g;
  g.time = m.time();
  unpack_global(all, nglobal_, all_drag != 0, g);
  return g;
}

void DistributedModel::restore_state(const GlobalState& g) {
  pd::Model& m = *model_;
  const std::size_t N = nglobal_;
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("pd_mpi::restore_state: " + what);
  };
  need(g.y.size() == 3 * N && g.v.size() == 3 * N && g.a.size() == 3 * N && g.b.size() == 3 * N,
       "the checkpoint holds " + std::to_string(g.y.size() / 3) + " particles, this model " + std::to_string(N));
  need(g.bond_offsets.size() == N + 1 && g.adhesive_offsets.size() == N + 1 &&
           static_cast<std::size_t>(g.bond_offsets[N]) == g.bond_factor.size() &&
           static_cast<std::size_t>(g.adhesive_offsets[N]) == g.adhesive_factor.size(),
       "malformed bond tables");
  const bool drag = !g.drag_c.empty();
  pd::Model::State st = m.state();
  const auto& off = m.bond_offsets();
  const auto& nbr = m.bond_neighbours();
  const auto& aoff = m.adhesive_offsets();
  const auto& anbr = m.adhesive_neighbours();
  st.time = g.time;
  st.drag_u.assign(drag ? 3 * m.size() : 0, 0.0);
  st.drag_c.assign(drag ? m.size() : 0, 0.0);
  for (std::size_t i = 0; i < m.size(); ++i) {
    const std::size_t gi = static_cast<std::size_t>(gid_[i]);
    for (int k = 0; k < 3; ++k) {
      st.y[3 * i + k] = g.y[3 * gi + k];
      st.v[3 * i + k] = g.v[3 * gi + k];
      st.a[3 * i + k] = g.a[3 * gi + k];
      st.b[3 * i + k] = g.b[3 * gi + k];
      if (drag) st.drag_u[3 * i + k] = g.drag_u[3 * gi + k];
    }
    if (drag) st.drag_c[i] = g.drag_c[gi];
    const auto far_end = [&](std::size_t b) { return gid_[static_cast<std::size_t>(nbr[b])]; };
    std::size_t bad = restore_factors(g.bond_neighbour, g.bond_factor, static_cast<std::size_t>(g.bond_offsets[gi]),
                                      static_cast<std::size_t>(g.bond_offsets[gi + 1]), off[i], off[i + 1], far_end,
                                      st.bond_factor);
    need(bad == off[i + 1], "particle " + std::to_string(gi) + " has a bond to " +
                                (bad < off[i + 1] ? std::to_string(far_end(bad)) : std::string()) +
                                " that the checkpoint does not know (different particle set-up?)");
    const auto anchor = [&](std::size_t b) { return static_cast<std::int64_t>(anbr[b]); };
    bad = restore_factors(g.adhesive_anchor, g.adhesive_factor, static_cast<std::size_t>(g.adhesive_offsets[gi]),
                          static_cast<std::size_t>(g.adhesive_offsets[gi + 1]), aoff[i], aoff[i + 1], anchor,
                          st.adhesive_factor);
    need(bad == aoff[i + 1], "particle " + std::to_string(gi) + " has an adhesive bond to anchor " +
                                 (bad < aoff[i + 1] ? std::to_string(anchor(bad)) : std::string()) +
                                 " that the checkpoint does not know (different walls?)");
  }
  m.restore(st);
}

}  // namespace tfsi::pd_mpi
