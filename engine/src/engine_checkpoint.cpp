#include "engine_checkpoint.hpp"

#include "tfsi/coupling/protocol.hpp"
#include "tfsi/output/checkpoint.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <unordered_map>
#include <utility>

namespace tfsi::engine {

namespace fs = std::filesystem;
using GlobalState = pd_mpi::DistributedModel::GlobalState;

namespace {

const char* const side = "tfsi engine";

// ---- every dataset of an engine checkpoint ---------------------------------------------------------
// The PD model in global numbering (pd_mpi::DistributedModel::GlobalState), plus "pd_time".
constexpr std::pair<const char*, std::vector<double> GlobalState::*> pd_real_datasets[] = {
    {"pd_y", &GlobalState::y},           {"pd_v", &GlobalState::v},
    {"pd_a", &GlobalState::a},           {"pd_b", &GlobalState::b},
    {"pd_drag_u", &GlobalState::drag_u}, {"pd_drag_c", &GlobalState::drag_c},
    {"pd_bond_factor", &GlobalState::bond_factor}, {"pd_adhesive_factor", &GlobalState::adhesive_factor}};
constexpr std::pair<const char*, std::vector<std::int64_t> GlobalState::*> pd_integer_datasets[] = {
    {"pd_bond_offsets", &GlobalState::bond_offsets}, {"pd_bond_neighbour", &GlobalState::bond_neighbour},
    {"pd_adhesive_offsets", &GlobalState::adhesive_offsets}, {"pd_adhesive_anchor", &GlobalState::adhesive_anchor}};
// The loop's scalars, one dataset of length 1 each.
constexpr std::pair<const char*, double EngineScalars::*> scalar_datasets[] = {
    {"clot_detach_time", &EngineScalars::clot_detach_time},
    {"clot_surface_damage", &EngineScalars::clot_surface_damage},
    {"max_damage", &EngineScalars::max_damage},
    {"next_output_time", &EngineScalars::next_output_time},
    {"last_output_time", &EngineScalars::last_output_time},
    {"regroups", &EngineScalars::regroups},
    {"next_checkpoint_time", &EngineScalars::next_checkpoint_time},
    {"last_pd_substeps", &EngineScalars::last_pd_substeps}};
// Per-particle and per-rank records, gathered in rank order:
//   pd_detach_time            per global PD particle: first time d_G(x_P) >= 0.9 (-1: not yet)
//   rigid_id, rigid_x, rigid_v              static / prescribed particles: id, position, velocity
//   reaction_id, reaction_v_prev, reaction_relaxed   the reaction filter of every particle it has seen
//   boxes_per_rank, boxes_valid, boxes_min, boxes_max   the active boxes each engine rank announced
//   exit_id, exit_body, exit_time, exit_position, exit_velocity, exit_patch, exit_volume
//                             the particles that left the fluid domain (out of the coupling since)
//   ke_history                the kinetic-energy guard's window
//   layout                    (particles, engine ranks, deformable particles): another scene is refused

template <class T>
void append(std::vector<double>& out, const T* p, std::size_t n) {
  for (std::size_t k = 0; k < n; ++k) out.push_back(static_cast<double>(p[k]));
}

std::vector<std::int64_t> as_integers(const std::vector<double>& v) { return {v.begin(), v.end()}; }

const std::vector<double>& dataset(output::Checkpoint& c, const std::string& path, const char* name) {
  const auto it = c.real.find(name);
  if (it == c.real.end())
    throw std::runtime_error(path + " has no dataset real/" + name + " (written by another version of the engine?)");
  return it->second;
}
const std::vector<std::int64_t>& integer_dataset(output::Checkpoint& c, const std::string& path, const char* name) {
  const auto it = c.integer.find(name);
  if (it == c.integer.end())
    throw std::runtime_error(path + " has no dataset integer/" + name + " (written by another version of the engine?)");
  return it->second;
}

// ---- writing: each record gathered to rank 0 into the checkpoint ------------------------------------

// A reader of one checkpoint: named datasets, failing with the file and the name.
struct Datasets {
  output::Checkpoint& c;
  const std::string& path;
  const std::vector<double>& real(const char* name) const { return dataset(c, path, name); }
  const std::vector<std::int64_t>& integer(const char* name) const { return integer_dataset(c, path, name); }
};

void put_pd(output::Checkpoint& c, const EngineState& st, MPI_Comm app, int rank) {
  const pd_mpi::DistributedModel* pd = st.scene.pd();
  if (!pd) return;
  const GlobalState g = pd->gather_state(0);
  std::vector<double> detach_local;  // (global id, detach time) of the owned particles
  for (std::size_t i = 0; i < pd->local().size(); ++i)
    if (pd->owned()[i])
      detach_local.insert(detach_local.end(), {static_cast<double>(pd->global_ids()[i]), st.detachment.particle_time[i]});
  const std::vector<double> detach_all = pd_mpi::gather_concat(app, detach_local, 0);
  if (rank != 0) return;
  c.real["pd_time"] = {g.time};
  for (const auto& [name, field] : pd_real_datasets) c.real[name] = g.*field;
  for (const auto& [name, field] : pd_integer_datasets) c.integer[name] = g.*field;
  std::vector<double> det(pd->num_global(), -1.0);
  for (std::size_t k = 0; k + 1 < detach_all.size(); k += 2) det[static_cast<std::size_t>(detach_all[k])] = detach_all[k + 1];
  c.real["pd_detach_time"] = det;
}

// Named per-rank arrays, gathered in rank order (ids and flags as doubles on the way, integers in the file).
struct Gathered {
  MPI_Comm app;
  output::Checkpoint& c;
  void real(const char* name, const std::vector<double>& mine) { c.real[name] = pd_mpi::gather_concat(app, mine, 0); }
  void integer(const char* name, const std::vector<double>& mine) {
    c.integer[name] = as_integers(pd_mpi::gather_concat(app, mine, 0));
  }
};

void put_rigid_and_reaction(Gathered& g, const EngineState& st) {
  const RigidCloud& rigid = st.scene.rigid();
  std::vector<double> ids;
  append(ids, rigid.id.data(), rigid.size());
  g.integer("rigid_id", ids);
  g.real("rigid_x", rigid.x);
  g.real("rigid_v", rigid.v);
  const SolidView& s = st.scene.solid();
  std::vector<double> id, v, d;
  for (std::size_t k = 0; k < st.reaction.size(); ++k) {
    if (!st.reaction.seen()[k]) continue;
    id.push_back(static_cast<double>(s.id[k]));
    append(v, &st.reaction.v_prev()[3 * k], 3);
    append(d, &st.reaction.relaxed()[3 * k], 3);
  }
  g.integer("reaction_id", id);
  g.real("reaction_v_prev", v);
  g.real("reaction_relaxed", d);
}

void put_boxes_and_exits(Gathered& g, const EngineState& st) {
  std::vector<double> count{static_cast<double>(st.announced_boxes.size())}, valid, bmin, bmax;
  for (const Box& b : st.announced_boxes) {
    valid.push_back(b.valid ? 1.0 : 0.0);
    append(bmin, b.min, 3);
    append(bmax, b.max, 3);
  }
  g.integer("boxes_per_rank", count);
  g.integer("boxes_valid", valid);
  g.real("boxes_min", bmin);
  g.real("boxes_max", bmax);
  std::vector<double> id, body, time, x, v, patch, volume;
  for (const ExitRecord& e : st.exits) {
    id.push_back(static_cast<double>(e.id));
    body.push_back(e.body);
    time.push_back(e.time);
    append(x, e.x, 3);
    append(v, e.v, 3);
    patch.push_back(e.patch);
    volume.push_back(e.volume);
  }
  g.integer("exit_id", id);
  g.integer("exit_body", body);
  g.real("exit_time", time);
  g.real("exit_position", x);
  g.real("exit_velocity", v);
  g.integer("exit_patch", patch);
  g.real("exit_volume", volume);
}

// ---- reading: each record back into the live state ----------------------------------------------------

void take_pd(const Datasets& d, const EngineState& st) {
  pd_mpi::DistributedModel* pd = st.scene.pd();
  if (!pd) return;
  GlobalState g;
  g.time = d.real("pd_time").at(0);
  for (const auto& [name, field] : pd_real_datasets) g.*field = d.real(name);
  for (const auto& [name, field] : pd_integer_datasets) g.*field = d.integer(name);
  pd->restore_state(g);
  const auto& det = d.real("pd_detach_time");
  for (std::size_t i = 0; i < pd->local().size(); ++i)
    st.detachment.particle_time[i] = det.at(static_cast<std::size_t>(pd->global_ids()[i]));
}

void take_rigid(const Datasets& d, const EngineState& st) {
  RigidCloud& rigid = st.scene.rigid();
  std::unordered_map<std::int64_t, std::size_t> at;
  for (std::size_t p = 0; p < rigid.size(); ++p) at[rigid.id[p]] = p;
  const auto& id = d.integer("rigid_id");
  const auto& x = d.real("rigid_x");
  const auto& v = d.real("rigid_v");
  for (std::size_t k = 0; k < id.size(); ++k) {
    const auto it = at.find(id[k]);
    if (it == at.end()) continue;
    for (int a = 0; a < 3; ++a) {
      rigid.x[3 * it->second + a] = x.at(3 * k + a);
      rigid.v[3 * it->second + a] = v.at(3 * k + a);
    }
  }
}

// This rank's exit records, whose particles leave the coupling again.
void take_exits(const Datasets& d, const EngineState& st) {
  st.exits.clear();
  const pd_mpi::DistributedModel* pd = st.scene.pd();
  if (!pd) return;
  std::unordered_map<std::int64_t, std::size_t> local_of;  // output id -> local PD index (owned)
  for (std::size_t i = 0; i < pd->local().size(); ++i)
    if (pd->owned()[i]) local_of[st.scene.pd_output_id()[static_cast<std::size_t>(pd->global_ids()[i])]] = i;
  const auto& id = d.integer("exit_id");
  const auto& body = d.integer("exit_body");
  const auto& time = d.real("exit_time");
  const auto& x = d.real("exit_position");
  const auto& v = d.real("exit_velocity");
  const auto& patch = d.integer("exit_patch");
  const auto& volume = d.real("exit_volume");
  std::vector<std::size_t> gone;
  for (std::size_t k = 0; k < id.size(); ++k) {
    const auto it = local_of.find(id[k]);
    if (it == local_of.end()) continue;
    ExitRecord e;
    e.id = id[k];
    e.body = static_cast<int>(body.at(k));
    e.time = time.at(k);
    for (int a = 0; a < 3; ++a) {
      e.x[a] = x.at(3 * k + a);
      e.v[a] = v.at(3 * k + a);
    }
    e.patch = static_cast<int>(patch.at(k));
    e.volume = volume.at(k);
    st.exits.push_back(e);
    gone.push_back(it->second);
  }
  st.scene.retire_local(gone);
}

void take_reaction(const Datasets& d, const EngineState& st) {
  st.reaction.resize(st.scene.solid().size());
  std::unordered_map<std::int64_t, std::size_t> at;
  const SolidView& s = st.scene.solid();
  for (std::size_t p = 0; p < s.size(); ++p) at[s.id[p]] = p;
  const auto& id = d.integer("reaction_id");
  const auto& v = d.real("reaction_v_prev");
  const auto& r = d.real("reaction_relaxed");
  for (std::size_t k = 0; k < id.size(); ++k) {
    const auto it = at.find(id[k]);
    if (it != at.end()) st.reaction.restore(it->second, &v.at(3 * k), &r.at(3 * k));
  }
}

// The active boxes this rank announced (same number of engine ranks only; otherwise they are rebuilt around the
// particles, which exchanges the same cells near the bodies).
std::vector<Box> take_boxes(const Datasets& d, int rank) {
  const auto& per_rank = d.integer("boxes_per_rank");
  const auto& valid = d.integer("boxes_valid");
  const auto& bmin = d.real("boxes_min");
  const auto& bmax = d.real("boxes_max");
  std::size_t first = 0;
  for (int r = 0; r < rank; ++r) first += static_cast<std::size_t>(per_rank.at(r));
  std::vector<Box> boxes;
  for (std::size_t b = first; b < first + static_cast<std::size_t>(per_rank.at(rank)); ++b) {
    Box bx;
    bx.valid = valid.at(b) > 0;
    for (int a = 0; a < 3; ++a) {
      bx.min[a] = bmin.at(3 * b + a);
      bx.max[a] = bmax.at(3 * b + a);
    }
    boxes.push_back(bx);
  }
  return boxes;
}

}  // namespace

EngineCheckpoints::EngineCheckpoints(MPI_Comm app, std::string dir, std::string run, int keep)
    : app_(app), dir_(std::move(dir)), run_(std::move(run)), keep_(keep) {
  MPI_Comm_rank(app_, &rank_);
  MPI_Comm_size(app_, &size_);
}

void EngineCheckpoints::write(double t, long step, const EngineState& st) const {
  output::Checkpoint c;
  c.time = t;
  c.step = step;
  c.run = run_;
  put_pd(c, st, app_, rank_);
  Gathered g{app_, c};
  put_rigid_and_reaction(g, st);
  put_boxes_and_exits(g, st);
  if (rank_ != 0) return;
  c.real["ke_history"] = st.kinetic_energy.history();
  for (const auto& [name, field] : scalar_datasets) c.real[name] = {st.scalars.*field};
  c.integer["layout"] = {static_cast<std::int64_t>(st.scene.global_particles()), size_,
                         static_cast<std::int64_t>(st.scene.pd() ? st.scene.pd()->num_global() : 0)};
  const std::string path = output::checkpoint_path(dir_, run_, step);
  try {
    output::write_checkpoint(path, c);
  } catch (const std::exception& e) {
    coupling::abort_job(side, e.what(), 5);
  }
  // Keep the newest run.checkpoint_keep.
  const auto all = output::list_checkpoints(dir_, run_);
  std::error_code ec;
  for (std::size_t k = 0; k + static_cast<std::size_t>(keep_) < all.size(); ++k) fs::remove(all[k].path, ec);
  std::printf("[tfsi engine] checkpoint at t = %.9g s (step %ld): %s\n", t, step, path.c_str());
  std::fflush(stdout);
}

output::Checkpoint EngineCheckpoints::read(double t0, std::string& path) const {
  const auto all = output::list_checkpoints(dir_, run_);
  const output::CheckpointEntry* hit = nullptr;
  for (const auto& e : all)
    if (std::fabs(e.time - t0) <= 1e-9 * std::max(1.0, std::fabs(t0))) hit = &e;
  if (!hit) {
    std::string have;
    for (const auto& e : all) have += (have.empty() ? "" : ", ") + std::to_string(e.time);
    coupling::abort_job(side, "--restart: no checkpoint of run '" + run_ + "' at the fluid's start time t = " +
                                  std::to_string(t0) + " s in " + dir_ +
                                  (have.empty() ? " (none there)" : " (have t = " + have + " s)") +
                                  "; start the fluid from a checkpoint time (controlDict startFrom latestTime, or "
                                  "startTime <t>)",
                        2);
  }
  path = hit->path;
  try {
    return output::read_checkpoint(path);
  } catch (const std::exception& e) {
    coupling::abort_job(side, std::string("--restart: ") + e.what(), 2);
  }
}

long EngineCheckpoints::restore(double t0, const EngineState& st, std::vector<Box>& restored_boxes) const {
  std::string path;
  output::Checkpoint c = read(t0, path);
  const Scene& scene = st.scene;
  const std::int64_t n_pd = scene.pd() ? static_cast<std::int64_t>(scene.pd()->num_global()) : 0;
  const auto layout = c.integer["layout"];
  if (layout.size() != 3 || layout[0] != static_cast<std::int64_t>(scene.global_particles()) || layout[2] != n_pd)
    coupling::abort_job(side, "--restart: " + path + " holds another scene (" +
                                  (layout.size() == 3 ? std::to_string(layout[0]) + " particles, " +
                                                            std::to_string(layout[2]) + " deformable"
                                                      : std::string("no layout")) +
                                  "; this config makes " + std::to_string(scene.global_particles()) + ", " +
                                  std::to_string(n_pd) + ")",
                        2);
  try {
    const Datasets d{c, path};
    take_pd(d, st);
    take_rigid(d, st);
    st.scene.refresh();
    take_exits(d, st);
    take_reaction(d, st);
    for (const auto& [name, field] : scalar_datasets) st.scalars.*field = d.real(name).at(0);
    st.kinetic_energy.history() = d.real("ke_history");
    restored_boxes = layout[1] == size_ ? take_boxes(d, rank_) : std::vector<Box>{};
  } catch (const std::exception& e) {
    coupling::abort_job(side, "--restart: " + path + ": " + e.what(), 2);
  }
  if (rank_ == 0)
    std::printf("[tfsi engine] restart from %s: t = %.9g s, step %lld\n", path.c_str(), c.time,
                static_cast<long long>(c.step));
  return static_cast<long>(c.step);
}

}  // namespace tfsi::engine
