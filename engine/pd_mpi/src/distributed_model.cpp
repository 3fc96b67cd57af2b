#include "tfsi/pd_mpi/distributed_model.hpp"

#include <algorithm>
#include <cmath>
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
  if (axis < 0) {  // longest extent
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (std::size_t g = 0; g < nglobal_; ++g)
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], x[3 * g + k]);
        hi[k] = std::max(hi[k], x[3 * g + k]);
      }
    axis = 0;
    for (int k = 1; k < 3; ++k)
      if (hi[k] - lo[k] > hi[axis] - lo[axis]) axis = k;
  }
  // Ownership: equal-count slabs along the axis (ties by global id).
  std::vector<std::size_t> order(nglobal_);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return x[3 * a + axis] < x[3 * b + axis] || (x[3 * a + axis] == x[3 * b + axis] && a < b);
  });
  owner_.assign(nglobal_, 0);
  std::vector<double> slo(size_, 1e300), shi(size_, -1e300);
  for (std::size_t p = 0; p < nglobal_; ++p) {
    const int r = static_cast<int>((p * static_cast<std::size_t>(size_)) / std::max<std::size_t>(nglobal_, 1));
    owner_[order[p]] = r;
    slo[r] = std::min(slo[r], x[3 * order[p] + axis]);
    shi[r] = std::max(shi[r], x[3 * order[p] + axis]);
  }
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
  // Exchange lists, grouped by peer and ordered by global id on both sides.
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
  if (b) model_->set_body_force(b);
  model_->ensure_forces();  // F at the current positions for the elastic limit
  double el = model_->elastic_dt(owned_.data()), dt_el = 0.0;
  MPI_Allreduce(&el, &dt_el, 1, MPI_DOUBLE, MPI_MIN, comm_);
  double done = 0.0;
  int nsub = 0;
  while (done < dt * (1.0 - 1e-12)) {
    const double left = dt - done;
    double co = model_->courant_dt(owned_.data()), dt_co = 0.0;
    MPI_Allreduce(&co, &dt_co, 1, MPI_DOUBLE, MPI_MIN, comm_);
    const int m = static_cast<int>(std::ceil(left / std::min(dt_el, dt_co) - 1e-9));
    const double h = left / std::max(1, m);
    step(h);
    done += h;
    ++nsub;
  }
  return nsub;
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

}  // namespace tfsi::pd_mpi
