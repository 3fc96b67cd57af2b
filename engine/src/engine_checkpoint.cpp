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
  const Scene& scene = st.scene;
  if (const pd_mpi::DistributedModel* pd = scene.pd()) {
    const GlobalState g = pd->gather_state(0);
    std::vector<double> detach_local;  // (global id, detach time) of the owned particles
    for (std::size_t i = 0; i < pd->local().size(); ++i)
      if (pd->owned()[i])
        detach_local.insert(detach_local.end(),
                            {static_cast<double>(pd->global_ids()[i]), st.detachment.particle_time[i]});
    const std::vector<double> detach_all = pd_mpi::gather_concat(app_, detach_local, 0);
    if (rank_ == 0) {
      c.real["pd_time"] = {g.time};
      for (const auto& [name, field] : pd_real_datasets) c.real[name] = g.*field;
      for (const auto& [name, field] : pd_integer_datasets) c.integer[name] = g.*field;
      std::vector<double> det(pd->num_global(), -1.0);
      for (std::size_t k = 0; k + 1 < detach_all.size(); k += 2)
        det[static_cast<std::size_t>(detach_all[k])] = detach_all[k + 1];
      c.real["pd_detach_time"] = det;
    }
  }
  const RigidCloud& rigid = scene.rigid();
  std::vector<double> rigid_id;
  append(rigid_id, rigid.id.data(), rigid.size());
  const SolidView& s = scene.solid();
  std::vector<double> reaction_id, reaction_v, reaction_d;
  for (std::size_t k = 0; k < st.reaction.size(); ++k) {
    if (!st.reaction.seen()[k]) continue;
    reaction_id.push_back(static_cast<double>(s.id[k]));
    append(reaction_v, &st.reaction.v_prev()[3 * k], 3);
    append(reaction_d, &st.reaction.relaxed()[3 * k], 3);
  }
  std::vector<double> box_count{static_cast<double>(st.announced_boxes.size())}, box_valid, box_min, box_max;
  for (const Box& b : st.announced_boxes) {
    box_valid.push_back(b.valid ? 1.0 : 0.0);
    append(box_min, b.min, 3);
    append(box_max, b.max, 3);
  }
  const auto gather = [&](const std::vector<double>& v) { return pd_mpi::gather_concat(app_, v, 0); };
  const std::vector<double> g_rigid_id = gather(rigid_id), g_rigid_x = gather(rigid.x), g_rigid_v = gather(rigid.v);
  const std::vector<double> g_reaction_id = gather(reaction_id), g_reaction_v = gather(reaction_v),
                            g_reaction_d = gather(reaction_d);
  const std::vector<double> g_box_count = gather(box_count), g_box_valid = gather(box_valid),
                            g_box_min = gather(box_min), g_box_max = gather(box_max);
  const std::vector<ExitRecord> exits = gather_exits(st.exits, app_);
  if (rank_ != 0) return;
  std::vector<double> exit_id, exit_body, exit_time, exit_x, exit_v, exit_patch, exit_volume;
  for (const ExitRecord& e : exits) {
    exit_id.push_back(static_cast<double>(e.id));
    exit_body.push_back(e.body);
    exit_time.push_back(e.time);
    append(exit_x, e.x, 3);
    append(exit_v, e.v, 3);
    exit_patch.push_back(e.patch);
    exit_volume.push_back(e.volume);
  }
  c.integer["exit_id"] = as_integers(exit_id);
  c.integer["exit_body"] = as_integers(exit_body);
  c.real["exit_time"] = exit_time;
  c.real["exit_position"] = exit_x;
  c.real["exit_velocity"] = exit_v;
  c.integer["exit_patch"] = as_integers(exit_patch);
  c.real["exit_volume"] = exit_volume;
  c.integer["rigid_id"] = as_integers(g_rigid_id);
  c.real["rigid_x"] = g_rigid_x;
  c.real["rigid_v"] = g_rigid_v;
  c.integer["reaction_id"] = as_integers(g_reaction_id);
  c.real["reaction_v_prev"] = g_reaction_v;
  c.real["reaction_relaxed"] = g_reaction_d;
  c.integer["boxes_per_rank"] = as_integers(g_box_count);
  c.integer["boxes_valid"] = as_integers(g_box_valid);
  c.real["boxes_min"] = g_box_min;
  c.real["boxes_max"] = g_box_max;
  c.real["ke_history"] = st.kinetic_energy.history();
  for (const auto& [name, field] : scalar_datasets) c.real[name] = {st.scalars.*field};
  c.integer["layout"] = {static_cast<std::int64_t>(scene.global_particles()), size_,
                         static_cast<std::int64_t>(scene.pd() ? scene.pd()->num_global() : 0)};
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

long EngineCheckpoints::restore(double t0, const EngineState& st, std::vector<Box>& restored_boxes) const {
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
  output::Checkpoint c;
  try {
    c = output::read_checkpoint(hit->path);
  } catch (const std::exception& e) {
    coupling::abort_job(side, std::string("--restart: ") + e.what(), 2);
  }
  Scene& scene = st.scene;
  pd_mpi::DistributedModel* pd = scene.pd();
  const std::int64_t n_pd = pd ? static_cast<std::int64_t>(pd->num_global()) : 0;
  const auto layout = c.integer["layout"];
  if (layout.size() != 3 || layout[0] != static_cast<std::int64_t>(scene.global_particles()) || layout[2] != n_pd)
    coupling::abort_job(side, "--restart: " + hit->path + " holds another scene (" +
                                  (layout.size() == 3 ? std::to_string(layout[0]) + " particles, " +
                                                            std::to_string(layout[2]) + " deformable"
                                                      : std::string("no layout")) +
                                  "; this config makes " + std::to_string(scene.global_particles()) + ", " +
                                  std::to_string(n_pd) + ")",
                        2);
  try {
    if (pd) {
      GlobalState g;
      g.time = dataset(c, hit->path, "pd_time").at(0);
      for (const auto& [name, field] : pd_real_datasets) g.*field = c.real[name];
      for (const auto& [name, field] : pd_integer_datasets) g.*field = c.integer[name];
      pd->restore_state(g);
      const auto& det = dataset(c, hit->path, "pd_detach_time");
      for (std::size_t i = 0; i < pd->local().size(); ++i)
        st.detachment.particle_time[i] = det.at(static_cast<std::size_t>(pd->global_ids()[i]));
    }
    RigidCloud& rigid = scene.rigid();
    std::unordered_map<std::int64_t, std::size_t> rigid_at;
    for (std::size_t p = 0; p < rigid.size(); ++p) rigid_at[rigid.id[p]] = p;
    const auto& rid = integer_dataset(c, hit->path, "rigid_id");
    const auto& rx = dataset(c, hit->path, "rigid_x");
    const auto& rv = dataset(c, hit->path, "rigid_v");
    for (std::size_t k = 0; k < rid.size(); ++k) {
      const auto it = rigid_at.find(rid[k]);
      if (it == rigid_at.end()) continue;
      for (int a = 0; a < 3; ++a) {
        rigid.x[3 * it->second + a] = rx.at(3 * k + a);
        rigid.v[3 * it->second + a] = rv.at(3 * k + a);
      }
    }
    scene.refresh();
    // The particles that had left the domain: this rank's records, and out of the coupling again.
    st.exits.clear();
    if (pd) {
      std::unordered_map<std::int64_t, std::size_t> local_of;  // output id -> local PD index (owned)
      for (std::size_t i = 0; i < pd->local().size(); ++i)
        if (pd->owned()[i]) local_of[scene.pd_output_id()[static_cast<std::size_t>(pd->global_ids()[i])]] = i;
      const auto& eid = integer_dataset(c, hit->path, "exit_id");
      const auto& ebody = integer_dataset(c, hit->path, "exit_body");
      const auto& etime = dataset(c, hit->path, "exit_time");
      const auto& ex = dataset(c, hit->path, "exit_position");
      const auto& ev = dataset(c, hit->path, "exit_velocity");
      const auto& epatch = integer_dataset(c, hit->path, "exit_patch");
      const auto& evol = dataset(c, hit->path, "exit_volume");
      std::vector<std::size_t> gone;
      for (std::size_t k = 0; k < eid.size(); ++k) {
        const auto it = local_of.find(eid[k]);
        if (it == local_of.end()) continue;
        ExitRecord e;
        e.id = eid[k];
        e.body = static_cast<int>(ebody.at(k));
        e.time = etime.at(k);
        for (int a = 0; a < 3; ++a) {
          e.x[a] = ex.at(3 * k + a);
          e.v[a] = ev.at(3 * k + a);
        }
        e.patch = static_cast<int>(epatch.at(k));
        e.volume = evol.at(k);
        st.exits.push_back(e);
        gone.push_back(it->second);
      }
      scene.retire_local(gone);
      st.reaction.resize(scene.solid().size());
    }
    std::unordered_map<std::int64_t, std::size_t> coupled_at;
    const SolidView& s = scene.solid();
    for (std::size_t p = 0; p < s.size(); ++p) coupled_at[s.id[p]] = p;
    const auto& qid = integer_dataset(c, hit->path, "reaction_id");
    const auto& qv = dataset(c, hit->path, "reaction_v_prev");
    const auto& qd = dataset(c, hit->path, "reaction_relaxed");
    for (std::size_t k = 0; k < qid.size(); ++k) {
      const auto it = coupled_at.find(qid[k]);
      if (it != coupled_at.end()) st.reaction.restore(it->second, &qv.at(3 * k), &qd.at(3 * k));
    }
    for (const auto& [name, field] : scalar_datasets) st.scalars.*field = dataset(c, hit->path, name).at(0);
    st.kinetic_energy.history() = dataset(c, hit->path, "ke_history");
    // The active boxes this rank announced (same number of engine ranks only; otherwise they are rebuilt
    // around the particles, which exchanges the same cells near the bodies).
    restored_boxes.clear();
    if (layout[1] == size_) {
      const auto& per_rank = integer_dataset(c, hit->path, "boxes_per_rank");
      const auto& valid = integer_dataset(c, hit->path, "boxes_valid");
      const auto& bmin = dataset(c, hit->path, "boxes_min");
      const auto& bmax = dataset(c, hit->path, "boxes_max");
      std::size_t first = 0;
      for (int r = 0; r < rank_; ++r) first += static_cast<std::size_t>(per_rank.at(r));
      for (std::size_t b = first; b < first + static_cast<std::size_t>(per_rank.at(rank_)); ++b) {
        Box bx;
        bx.valid = valid.at(b) > 0;
        for (int a = 0; a < 3; ++a) {
          bx.min[a] = bmin.at(3 * b + a);
          bx.max[a] = bmax.at(3 * b + a);
        }
        restored_boxes.push_back(bx);
      }
    }
  } catch (const std::exception& e) {
    coupling::abort_job(side, "--restart: " + hit->path + ": " + e.what(), 2);
  }
  if (rank_ == 0)
    std::printf("[tfsi engine] restart from %s: t = %.9g s, step %lld\n", hit->path.c_str(), c.time,
                static_cast<long long>(c.step));
  return static_cast<long>(c.step);
}

}  // namespace tfsi::engine
