#include "domain_exits.hpp"

#include "tfsi/coupling/protocol.hpp"
#include "tfsi/pd_mpi/distributed_model.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <sstream>
#include <cmath>
#include <numeric>
#include <unordered_map>

namespace tfsi::engine {

namespace cpl = tfsi::coupling;

ExitBoundary::ExitBoundary(const FluidBoundary& b, const config::RunConfig& cfg) : names_(b.patch_names) {
  std::vector<char> exit(names_.size(), 0);
  for (std::size_t p = 0; p < names_.size(); ++p) exit[p] = b.patch_kinds[p] == cpl::PatchKind::open;
  if (!cfg.run.exit_patches.empty()) {
    std::fill(exit.begin(), exit.end(), 0);
    for (const std::string& want : cfg.run.exit_patches) {
      const auto it = std::find(names_.begin(), names_.end(), want);
      std::string have;
      for (std::size_t p = 0; p < names_.size(); ++p)
        if (b.patch_kinds[p] == cpl::PatchKind::open) have += (have.empty() ? "" : ", ") + names_[p];
      if (it == names_.end())
        cpl::abort_job("tfsi engine", cfg.source_file + ": run.exit_patches: the fluid mesh has no patch '" + want +
                                          "' (its open patches: " + (have.empty() ? "none" : have) + ")",
                       2);
      const std::size_t p = static_cast<std::size_t>(it - names_.begin());
      if (b.patch_kinds[p] != cpl::PatchKind::open)
        cpl::abort_job("tfsi engine", cfg.source_file + ": run.exit_patches: '" + want +
                                          "' is a wall, not an opening (open patches: " + (have.empty() ? "none" : have) +
                                          ")",
                       2);
      exit[p] = 1;
    }
  }
  const std::vector<double>& f = b.open_faces;
  for (std::size_t k = 0; k + cpl::face_stride <= f.size(); k += cpl::face_stride) {
    const int patch = static_cast<int>(f[k]);
    if (patch < 0 || patch >= static_cast<int>(names_.size()) || !exit[static_cast<std::size_t>(patch)]) continue;
    face_patch_.push_back(patch);
    centre_.insert(centre_.end(), f.begin() + static_cast<long>(k) + 1, f.begin() + static_cast<long>(k) + 4);
    normal_.insert(normal_.end(), f.begin() + static_cast<long>(k) + 4, f.begin() + static_cast<long>(k) + 7);
    radius_.push_back(f[k + 7]);
  }
}

namespace {
// (x - c) . n and the squared sideways distance of x from a face (centre c, unit normal n).
void face_offsets(const double* x, const double* c, const double* n, double& along, double& side2, double& d2) {
  const double d[3] = {x[0] - c[0], x[1] - c[1], x[2] - c[2]};
  along = d[0] * n[0] + d[1] * n[1] + d[2] * n[2];
  d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  side2 = d2 - along * along;
}
}  // namespace

int ExitBoundary::patch_beyond(const double* x, double along_min, double lateral) const {
  int best = -1;
  double best_d2 = INFINITY;
  for (std::size_t i = 0; i < radius_.size(); ++i) {
    double along, side2, d2;
    face_offsets(x, &centre_[3 * i], &normal_[3 * i], along, side2, d2);
    const double reach = radius_[i] + lateral;
    if (along > along_min && side2 <= reach * reach && d2 < best_d2) {
      best_d2 = d2;
      best = face_patch_[i];
    }
  }
  return best;
}

bool beyond_an_opening(const FluidBoundary& b, const double* x, double reach) {
  const std::vector<double>& f = b.open_faces;
  for (std::size_t k = 0; k + cpl::face_stride <= f.size(); k += cpl::face_stride) {
    double along, side2, d2;
    face_offsets(x, &f[k + 1], &f[k + 4], along, side2, d2);
    const double r = f[k + 7] + reach;
    if (along > 0 && side2 <= r * r) return true;
  }
  return false;
}

std::string ExitBoundary::exit_patch_list() const {
  std::vector<int> used(face_patch_);
  std::sort(used.begin(), used.end());
  used.erase(std::unique(used.begin(), used.end()), used.end());
  std::string s;
  for (int p : used) s += (s.empty() ? "" : ", ") + names_[static_cast<std::size_t>(p)];
  return s;
}

namespace {
std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}
}  // namespace

std::string exits_json(const std::vector<ExitRecord>& exits, const std::vector<Fragment>& frags,
                       const config::RunConfig& cfg, const std::vector<long>& free, const ExitBoundary& boundary) {
  std::ostringstream j;
  double volume = 0;
  for (const ExitRecord& e : exits) volume += e.volume;
  j << "  \"exits\": {\n    \"particles\": " << exits.size() << ",\n    \"volume\": " << number(volume)
    << ",\n    \"bodies\": [";
  bool first = true;
  for (std::size_t b = 0; b < cfg.bodies.size(); ++b) {
    if (cfg.bodies[b].kind != config::BodyKind::Deformable) continue;
    long left = 0;
    double vol = 0, t0 = -1, t1 = -1;
    std::map<int, long> by_patch;
    for (const ExitRecord& e : exits) {
      if (e.body != static_cast<int>(b)) continue;
      ++left;
      vol += e.volume;
      t0 = t0 < 0 ? e.time : std::min(t0, e.time);
      t1 = std::max(t1, e.time);
      ++by_patch[e.patch];
    }
    j << (first ? "" : ",") << "\n      {\"name\": \"" << cfg.bodies[b].name << "\", \"free_particles\": " << free[b]
      << ", \"left\": " << left << ", \"volume_left\": " << number(vol)
      << ", \"first_exit_time\": " << (left ? number(t0) : "null")
      << ", \"left_at\": " << (left > 0 && left == free[b] ? number(t1) : "null") << ", \"patches\": {";
    bool fp = true;
    for (const auto& [p, n] : by_patch) {
      j << (fp ? "" : ", ") << "\"" << boundary.patch_name(p) << "\": " << n;
      fp = false;
    }
    j << "}}";
    first = false;
  }
  j << "\n    ]\n  },\n  \"fragments\": [";
  for (std::size_t k = 0; k < frags.size(); ++k) {
    const Fragment& f = frags[k];
    j << (k ? "," : "") << "\n    {\"body\": \"" << cfg.bodies[static_cast<std::size_t>(f.body)].name
      << "\", \"particles\": " << f.particles << ", \"volume\": " << number(f.volume) << ", \"left\": " << f.left
      << ", \"last_exit_time\": " << (f.left ? number(f.last_exit_time) : "null") << "}";
  }
  j << (frags.empty() ? "]" : "\n  ]");
  return j.str();
}

std::vector<ExitRecord> gather_exits(const std::vector<ExitRecord>& mine, MPI_Comm app) {
  constexpr int stride = 11;  // id, body, time, x(3), v(3), patch, volume
  std::vector<double> flat;
  for (const ExitRecord& e : mine)
    flat.insert(flat.end(), {static_cast<double>(e.id), static_cast<double>(e.body), e.time, e.x[0], e.x[1], e.x[2],
                             e.v[0], e.v[1], e.v[2], static_cast<double>(e.patch), e.volume});
  const std::vector<double> all = pd_mpi::gather_concat(app, flat, 0);
  std::vector<ExitRecord> out(all.size() / stride);
  for (std::size_t k = 0; k < out.size(); ++k) {
    const double* q = &all[stride * k];
    ExitRecord& e = out[k];
    e.id = static_cast<std::int64_t>(q[0]);
    e.body = static_cast<int>(q[1]);
    e.time = q[2];
    std::copy(q + 3, q + 6, e.x);
    std::copy(q + 6, q + 9, e.v);
    e.patch = static_cast<int>(q[9]);
    e.volume = q[10];
  }
  std::sort(out.begin(), out.end(), [](const ExitRecord& a, const ExitRecord& b) {
    return a.time != b.time ? a.time < b.time : a.id < b.id;
  });
  return out;
}

std::vector<Fragment> fragments(const Scene& scene, const std::vector<ExitRecord>& exits, MPI_Comm app) {
  const pd_mpi::DistributedModel* pd = scene.pd();
  if (!pd) return {};
  const pd_mpi::DistributedModel::GlobalState g = pd->gather_state(0);
  int rank = 0;
  MPI_Comm_rank(app, &rank);
  if (rank != 0) return {};
  const std::size_t n = pd->num_global();
  const std::vector<int>& body = scene.pd_body();
  // Union-find over the intact bonds between particles of the same body.
  std::vector<std::size_t> root(n);
  std::iota(root.begin(), root.end(), 0);
  const auto find = [&root](std::size_t i) {
    while (root[i] != i) i = root[i] = root[root[i]];
    return i;
  };
  for (std::size_t i = 0; i < n; ++i)
    for (std::int64_t b = g.bond_offsets[i]; b < g.bond_offsets[i + 1]; ++b) {
      const std::size_t j = static_cast<std::size_t>(g.bond_neighbour[static_cast<std::size_t>(b)]);
      if (g.bond_factor[static_cast<std::size_t>(b)] > 0 && body[i] == body[j]) root[find(i)] = find(j);
    }
  std::unordered_map<std::int64_t, const ExitRecord*> exited;
  for (const ExitRecord& e : exits) exited[e.id] = &e;
  std::unordered_map<std::size_t, Fragment> pieces;
  const double volume = std::pow(scene.spacing(), 3);
  for (std::size_t i = 0; i < n; ++i) {
    Fragment& f = pieces[find(i)];
    f.body = body[i];
    ++f.particles;
    f.volume += volume;
    const auto it = exited.find(scene.pd_output_id()[i]);
    if (it != exited.end()) {
      ++f.left;
      f.last_exit_time = std::max(f.last_exit_time, it->second->time);
    }
  }
  std::vector<Fragment> out;
  for (auto& [r, f] : pieces) out.push_back(f);
  std::sort(out.begin(), out.end(), [](const Fragment& a, const Fragment& b) {
    return a.body != b.body ? a.body < b.body : a.particles > b.particles;
  });
  return out;
}

}  // namespace tfsi::engine
