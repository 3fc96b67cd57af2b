#include "coupled_run.hpp"

#include "pd_material.hpp"
#include "pmesh_transfer.hpp"
#include "rigid_cloud.hpp"
#include "rigid_projection.hpp"
#include "wall_anchors.hpp"
#include "tfsi/coupling/protocol.hpp"
#include "tfsi/output/checkpoint.hpp"
#include "tfsi/output/particle_writer.hpp"
#include "tfsi/pd/mat3.hpp"
#include "tfsi/pd_mpi/distributed_model.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace tfsi::engine {

namespace cpl = tfsi::coupling;
namespace fs = std::filesystem;

namespace {

const char* const side = "tfsi engine";

struct MeshTotals {
  double cells = 0;
  double volume = 0;
};

class EngineRun {
 public:
  EngineRun(const config::RunConfig& cfg, MPI_Comm app, MPI_Comm inter, bool restart)
      : cfg_(cfg), app_(app), inter_(inter), timeout_(cfg.coupling.timeout_s), restart_(restart) {
    MPI_Comm_rank(app_, &rank_);
    MPI_Comm_size(app_, &size_);
    MPI_Comm_remote_size(inter_, &n_fluid_);
    // Fault injection for the failure tests: the engine throws when it reaches this step.
    if (const char* f = std::getenv("TFSI_FAULT_ENGINE_STEP")) fault_step_ = std::atol(f);
    // Protocol stress test: a regroup phase after every step, the last one (before the stop) included.
    regroup_every_step_ = std::getenv("TFSI_TEST_REGROUP_EVERY_STEP") != nullptr;
  }

  int run() {
    handshake();
    make_particles();
    long step = 0;
    if (restart_) step = restore_checkpoint();
    open_output(step);
    regroup(restart_ ? &restored_boxes_ : nullptr);
    if (!restart_)
      write_output(hello_.start_time, 0);
    else if (writer_->last_output_time() < hello_.start_time - 1e-9 * std::max(1.0, std::fabs(hello_.start_time)))
      write_output(hello_.start_time, step, /*final_output=*/true);
    const auto wall0 = std::chrono::steady_clock::now();
    auto last_print = wall0;
    const long step0 = step;
    step0_ = step0;
    double t = hello_.start_time;
    using clock = std::chrono::steady_clock;
    auto lap = [](clock::time_point& t0) {
      const auto t1 = clock::now();
      const double d = std::chrono::duration<double>(t1 - t0).count();
      t0 = t1;
      return d;
    };
    while (true) {
      auto t0 = clock::now();
      const cpl::StepHeader h = receive_velocity();
      cost_.wait += lap(t0);  // the fluid's step (its solve and its side of the exchange)
      const bool stop = static_cast<cpl::Command>(static_cast<int>(h.command)) == cpl::Command::stop;
      // OpenFOAM has just written this time: the engine's state is of the same instant (before the forces
      // of this step touch the reaction-force history), so this is where a restart can pick up.
      if (h.write_time > 0) write_checkpoint_if_due(h.time, step);
      // Diagnostics of the fluid state at h.time: the fluid's forcing (in h) and the hydrodynamic force (32)
      // on the particles, from the velocities just received (a stop message carries none).
      const Forces forces = stop ? Forces(cfg_.bodies.size()) : hydrodynamic_forces(h.dt);
      cost_.transfer += lap(t0);  // F, F' (41) and the force (32)
      if (!stop) check_inside_fluid(step, h.time);
      log_row(step, h.time, stop ? 0.0 : h.dt, h, forces);
      cost_.other += lap(t0);
      if (stop) {
        acknowledge_stop();
        write_output(h.time, step, /*final_output=*/true);
        write_summary(step, h, wall0);
        print_cost(step);
        if (rank_ == 0) {
          std::printf("[tfsi engine] stop received at t = %g s after %ld steps; output in %s\n", h.time, step,
                      cfg_.run.output_dir.c_str());
        }
        return 0;
      }
      t = h.time;
      const double dt = h.dt;
      if (fault_step_ >= 0 && step == fault_step_)
        throw std::runtime_error("fault injected by TFSI_FAULT_ENGINE_STEP=" + std::to_string(fault_step_) +
                                 " at step " + std::to_string(step) + ", t = " + std::to_string(t) + " s");
      // Advance the solid from t to t + dt (prescribed motion: no PD solve), then B' and B, eqs. (40), (37).
      advance_prescribed(cloud_, cfg_.bodies, t, dt);
      cost_.other += lap(t0);
      last_subcycles_ = advance_pd(t, dt);  // uses up_ from hydrodynamic_forces at time t
      cost_.pd += lap(t0);
      check_substeps(step + 1, t + dt);
      if (!static_solid_) refresh_solid();  // a static scene's particles never move: solid_ holds
      track_detachment(t + dt);
      check_finite(step + 1, t + dt);
      check_kinetic_energy(step + 1, t + dt);
      const int regroup_here = (regroup_every_step_ || !inside_announced()) ? 1 : 0;
      cost_.other += lap(t0);
      // Static scene: the fields of the first answer hold for the whole run; the fluid does not wait for more.
      if (!static_solid_ || step == step0) send_solid(regroup_here);
      cost_.transfer += lap(t0);  // B', B (40), (37) and the send
      ++step;
      write_output(t + dt, step);
      cost_.other += lap(t0);
      int regroup_any = 0;
      MPI_Allreduce(&regroup_here, &regroup_any, 1, MPI_INT, MPI_MAX, app_);
      if (regroup_any) regroup();
      cost_.transfer += lap(t0);

      const auto now = std::chrono::steady_clock::now();
      if (rank_ == 0 && cfg_.run.progress != config::ProgressMode::Off &&
          std::chrono::duration<double>(now - last_print).count() > 1.0) {
        last_print = now;
        const double wall = std::chrono::duration<double>(now - wall0).count();
        const double rate = (step - step0) / std::max(wall, 1e-9);
        const double eta = (hello_.end_time - (t + dt)) / std::max(dt, 1e-300) / std::max(rate, 1e-9);
        char pd_part[160] = "";
        if (pd_)
          std::snprintf(pd_part, sizeof pd_part, "  PD sub-steps %d  max damage %.3f%s", last_subcycles_, max_damage_,
                        has_walls_ ? ("  d_G " + std::to_string(clot_dg_).substr(0, 5)).c_str() : "");
        std::printf("[tfsi engine] t = %.6g s  step %ld  %.1f steps/s  ETA %.0f s  cells %ld  slip %.3g m/s%s\n",
                    t + dt, step, rate, eta, exchanged_total_, h.solid_slip, pd_part);
        std::fflush(stdout);
      }
    }
  }

 private:
  void handshake() {
    cpl::recv_from_remote_leader(inter_, app_, &hello_, sizeof hello_, cpl::tag_hello, timeout_,
                                 "the fluid's hello");
    cpl::EngineHello eh;
    eh.n_engine_ranks = size_;
    const auto& s = cfg_.forcing.sharpening;
    switch (s.type) {
      case config::SharpeningType::Power: eh.sharpening = 1; eh.sharpening_parameter = s.exponent; break;
      case config::SharpeningType::Tanh:
        eh.sharpening = 2;
        eh.sharpening_parameter = s.width;
        eh.sharpening_threshold = s.threshold;
        break;
      case config::SharpeningType::None: eh.sharpening = 0; break;
    }
    eh.timeout_s = timeout_;
    eh.solid_force = cfg_.coupling.reaction_force ? 1 : 0;
    static_solid_ = !regroup_every_step_;
    for (const auto& b : cfg_.bodies) static_solid_ = static_solid_ && b.kind == config::BodyKind::Static;
    eh.static_solid = static_solid_ ? 1 : 0;
    std::snprintf(eh.run_name, sizeof eh.run_name, "%s", cfg_.run.name.c_str());
    cpl::send_to_remote_leader(inter_, app_, &eh, sizeof eh, cpl::tag_engine_hello, timeout_,
                               "the fluid (engine hello)");
    if (hello_.version != cpl::protocol_version)
      cpl::abort_job(side, "protocol version mismatch: engine " + std::to_string(cpl::protocol_version) +
                               ", adapter " + std::to_string(hello_.version) + " (rebuild both with setup.sh)",
                     3);
    if (hello_.n_fluid_ranks != n_fluid_)
      cpl::abort_job(side, "the fluid reports " + std::to_string(hello_.n_fluid_ranks) +
                               " ranks but the intercommunicator has " + std::to_string(n_fluid_), 3);
    output_interval_ = cfg_.run.output_interval ? *cfg_.run.output_interval : hello_.write_interval;
    if (rank_ == 0)
      std::printf("[tfsi engine] run '%s': %d engine rank(s), %d fluid rank(s), case %s, t = [%g, %g] s, "
                  "dt = %g s, output every %g s\n",
                  cfg_.run.name.c_str(), size_, n_fluid_, hello_.case_dir, hello_.start_time, hello_.end_time,
                  hello_.dt, output_interval_);
  }

  void make_particles() {
    const RigidCloud all = make_rigid_cloud(cfg_.bodies, cfg_.particles.spacing);
    if (all.size() == 0)
      cpl::abort_job(side, "the bodies of " + cfg_.source_file + " hold no particle at spacing " +
                               std::to_string(cfg_.particles.spacing) + " m (shapes smaller than d_p?)",
                     2);
    n_particles_global_ = all.size();
    // Static and prescribed particles: slabs of equal count. Deformable ones: one distributed PD model.
    RigidCloud rigid;
    rigid.spacing = all.spacing;
    std::vector<double> x_def;
    for (std::size_t p = 0; p < all.size(); ++p) {
      const bool deformable = cfg_.bodies[all.body[p]].kind == config::BodyKind::Deformable;
      if (deformable) {
        x_def.insert(x_def.end(), all.x0.begin() + 3 * p, all.x0.begin() + 3 * p + 3);
        def_body_.push_back(all.body[p]);
        def_id_.push_back(all.id[p]);
        continue;
      }
      rigid.id.push_back(all.id[p]);
      rigid.body.push_back(all.body[p]);
      rigid.x0.insert(rigid.x0.end(), all.x0.begin() + 3 * p, all.x0.begin() + 3 * p + 3);
    }
    rigid.x = rigid.x0;
    rigid.v.assign(rigid.x0.size(), 0.0);
    cloud_ = partition_slabs(rigid, rank_, size_);
    set_prescribed_velocity(cloud_, cfg_.bodies, hello_.start_time);
    if (!x_def.empty()) make_pd_model(x_def);
    if (!cfg_.walls.empty() && !pd_ && rank_ == 0)
      std::printf("[tfsi engine] walls ignored: no deformable body to anchor or collide\n");
    refresh_solid();
    if (rank_ == 0)
      std::printf("[tfsi engine] %zu particles of %g m in %zu bod%s: %zu static/prescribed (no PD), %zu deformable "
                  "(NOSB-PD, horizon %g d_p)\n",
                  n_particles_global_, cfg_.particles.spacing, cfg_.bodies.size(),
                  cfg_.bodies.size() == 1 ? "y" : "ies", rigid.size(), x_def.size() / 3,
                  cfg_.particles.horizon_ratio);
  }

  // The deformable bodies as one distributed NOSB-PD model: per-particle materials (body, then regions),
  // clamped particles held at rest, and the wall anchors with their adhesive bonds (46)-(49).
  void make_pd_model(const std::vector<double>& x_def) {
    pd::Options opt;
    opt.dp = cfg_.particles.spacing;
    opt.horizon_factor = cfg_.particles.horizon_ratio;
    opt.damping = cfg_.pd.damping;
    opt.courant = cfg_.pd.courant;
    opt.collision_radius_factor = cfg_.pd.collision_radius;
    opt.contact_damping = cfg_.pd.contact_damping;
    opt.stability = cfg_.pd.stability;
    opt.stabilisation_scale = cfg_.pd.stabilisation_scale;
    pd_ = std::make_unique<pd_mpi::DistributedModel>(app_, x_def, opt, pd_material(cfg_.bodies[def_body_[0]].material));
    pd::Model& m = pd_->local();
    region_.assign(m.size(), 0.0);
    std::vector<std::size_t> clamped;
    for (std::size_t i = 0; i < m.size(); ++i) {
      const int body = def_body_[static_cast<std::size_t>(pd_->global_ids()[i])];
      const config::BodySpec& b = cfg_.bodies[static_cast<std::size_t>(body)];
      const config::Vec3 x{m.reference_positions()[3 * i], m.reference_positions()[3 * i + 1],
                           m.reference_positions()[3 * i + 2]};
      const config::MaterialSpec* mat = &b.material;
      region_[i] = 0;
      for (std::size_t r = 0; r < b.regions.size(); ++r)
        if (config::contains(b.regions[r].shape, x)) {
          mat = &b.regions[r].material;
          region_[i] = static_cast<double>(r + 1);
        }
      m.set_material(i, pd_material(*mat));
      if (b.clamp && config::contains(*b.clamp, x)) clamped.push_back(i);
    }
    if (!clamped.empty()) m.set_prescribed(clamped, [](double, const pd::Vec3&) { return pd::Vec3{0.0, 0.0, 0.0}; });
    std::vector<double> anchors;
    for (const auto& w : cfg_.walls) {
      const std::vector<double> a = make_wall_anchors(w, cfg_.particles.spacing);
      if (rank_ == 0)
        std::printf("[tfsi engine] wall '%s': %zu anchor particles (layer %g m)\n", w.name.c_str(), a.size() / 3,
                    w.thickness);
      anchors.insert(anchors.end(), a.begin(), a.end());
    }
    if (!anchors.empty()) m.add_anchors(anchors, std::pow(cfg_.particles.spacing, 3));
    long counts[3] = {0, 0, 0}, global[3];
    for (std::size_t i = 0; i < m.size(); ++i) {
      if (!pd_->owned()[i]) continue;
      counts[0] += m.is_prescribed(i) ? 1 : 0;
      counts[1] += m.wall_fraction(i) > 0.0 ? 1 : 0;
    }
    counts[2] = static_cast<long>(m.num_adhesive_bonds());
    MPI_Allreduce(counts, global, 2, MPI_LONG, MPI_SUM, app_);
    has_walls_ = global[1] > 0;
    double mass = 0.0;
    for (std::size_t i = 0; i < m.size(); ++i)
      if (pd_->owned()[i]) mass += m.material(i).rho * m.volumes()[i];
    MPI_Allreduce(&mass, &pd_mass_, 1, MPI_DOUBLE, MPI_SUM, app_);
    detach_time_.assign(m.size(), -1.0);
    if (rank_ == 0 && (global[0] > 0 || !anchors.empty()))
      std::printf("[tfsi engine] deformable: %ld clamped particles, %ld wall particles (adhesive bonds on rank 0: "
                  "%ld)\n",
                  global[0], global[1], counts[2]);
  }

  // Run-time guard: a free deformable particle with no part of its cuboid on the pMesh has left the fluid
  // domain (through an outlet, or through a wall without anchors); also catches bodies placed outside the
  // mesh. Checked right after a regroup could have moved the active region, when the stencil is current.
  void check_inside_fluid(long step, double t) {
    if (!pd_) return;
    const pd::Model& m = pd_->local();
    const std::size_t n0 = cloud_.size(), n = pd_index_.size();
    coverage_.resize(n);
    transfer_.coverage(solid_.x.data() + 3 * n0, n, coverage_.data());
    long bad = -1;
    for (std::size_t k = 0; k < n && bad < 0; ++k)
      if (!m.is_prescribed(pd_index_[k]) && coverage_[k] <= 0.0 && !inside_some_cell(&solid_.x[3 * (n0 + k)]))
        bad = static_cast<long>(k);
    char buf[512] = "";
    if (bad >= 0) {
      const std::size_t q = n0 + static_cast<std::size_t>(bad);
      std::snprintf(buf, sizeof buf,
                    "particle %lld (body '%s') at (%.6g, %.6g, %.6g) m has left the fluid domain (no fluid cell "
                    "under it) at step %ld, t = %.9g s; a last output was written",
                    static_cast<long long>(solid_.id[q]), cfg_.bodies[solid_.body[q]].name.c_str(), solid_.x[3 * q],
                    solid_.x[3 * q + 1], solid_.x[3 * q + 2], step, t);
    }
    fail_collectively(bad >= 0, buf, t, step, 7);
  }

  // coupling.active_margin must be at least the size of the largest fluid cell that overlaps a body: the pMesh
  // voxels of such a cell's box are only complete (and B's denominator exact) if its neighbours were sent too.
  // Warns once, naming both sizes; the run goes on.
  void check_active_margin() {
    if (warned_margin_) return;
    const std::vector<Box> bodies = body_boxes(solid_, 0.0, cfg_.bodies.size());
    double largest = 0.0;
    for (const FluidCells& c : cells_)
      for (std::size_t i = 0; i < c.size(); ++i) {
        bool touches = false;
        for (const Box& b : bodies) {
          if (!b.valid) continue;
          bool in = true;
          for (int k = 0; k < 3; ++k)
            in = in && c.bb_max[3 * i + k] >= b.min[k] && c.bb_min[3 * i + k] <= b.max[k];
          touches = touches || in;
        }
        if (!touches) continue;
        for (int k = 0; k < 3; ++k) largest = std::max(largest, c.bb_max[3 * i + k] - c.bb_min[3 * i + k]);
      }
    double global = 0.0;
    MPI_Allreduce(&largest, &global, 1, MPI_DOUBLE, MPI_MAX, app_);
    if (global > cfg_.coupling.active_margin * (1 + 1e-9)) {
      warned_margin_ = true;
      if (rank_ == 0)
        std::printf("[tfsi engine] warning: coupling.active_margin = %g m is smaller than the largest fluid cell "
                    "overlapping a body (%g m along an axis): the cells around it are not exchanged, so its pMesh "
                    "voxels and alpha_s can be incomplete; set coupling.active_margin >= %g\n",
                    cfg_.coupling.active_margin, global, global);
    }
  }

  // Is x inside the bounding box of a fluid cell this rank received? Only asked for a particle on no pMesh
  // voxel: it may sit in a hole of the pMesh (a voxel whose cell-box fraction fell below the rule's threshold
  // inside the fluid, docs/interp.md) rather than outside the domain. Brute force: rare.
  bool inside_some_cell(const double* x) {
    for (const FluidCells& c : cells_)
      for (std::size_t i = 0; i < c.size(); ++i)
        if (x[0] >= c.bb_min[3 * i] && x[0] <= c.bb_max[3 * i] && x[1] >= c.bb_min[3 * i + 1] &&
            x[1] <= c.bb_max[3 * i + 1] && x[2] >= c.bb_min[3 * i + 2] && x[2] <= c.bb_max[3 * i + 2]) {
          if (!warned_hole_) {
            warned_hole_ = true;
            std::printf("[tfsi engine] warning: a particle at (%.6g, %.6g, %.6g) m lies on no pMesh voxel but inside "
                        "fluid cells (a hole of the pMesh; it sees no fluid there); reported once\n",
                        x[0], x[1], x[2]);
            std::fflush(stdout);
          }
          return true;
        }
    return false;
  }

  // Run-time guard: more PD sub-steps per fluid step than pd.max_substeps (a stiffening or runaway body).
  void check_substeps(long step, double t) {
    if (!pd_ || last_subcycles_ <= cfg_.pd.max_substeps) return;
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "%d PD sub-steps in one fluid step > pd.max_substeps = %d at step %ld, t = %.9g s (sub-step %.3g s): "
                  "the body stiffened or moves too fast for the particle Courant limit; a last output was written",
                  last_subcycles_, cfg_.pd.max_substeps, step, t, (t > 0 ? hello_.dt : 0.0) / last_subcycles_);
    fail_collectively(true, buf, t, step, 6);
  }

  // The per-step cost split of engine rank 0 (the paper's PD/CFD ratio is PD / fluid here).
  void print_cost(long step) const {
    if (rank_ != 0) return;
    const double n = std::max<double>(1.0, static_cast<double>(step - step0_));
    std::printf("[tfsi engine] cost per step (engine rank 0): fluid %.3g ms, exchange + interpolation %.3g ms, "
                "PD %.3g ms, other %.3g ms; PD / fluid = %.2f\n",
                1e3 * cost_.wait / n, 1e3 * cost_.transfer / n, 1e3 * cost_.pd / n, 1e3 * cost_.other / n,
                cost_.pd / std::max(cost_.wait, 1e-12));
    std::fflush(stdout);
  }

  // Ends the job from every engine rank consistently: if any rank failed, all write a last particle output,
  // then the first failing rank aborts the whole job (both programs) with its message.
  void fail_collectively(bool failed, const char* message, double t, long step, int code) {
    int mine = failed ? rank_ : size_, first = size_;
    MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, app_);
    if (first == size_) return;
    write_output(t, step, /*final_output=*/true);
    print_cost(step);
    MPI_Barrier(app_);
    if (rank_ == first) cpl::abort_job(side, message, code);
    MPI_Barrier(app_);  // the abort ends this rank too
    cpl::abort_job(side, "stopped by engine rank " + std::to_string(first), code);
  }

  // Run-time guards: a non-finite particle position or velocity, or a particle faster than pd.max_speed,
  // ends the job, naming the particle; the particle output written so far stays readable.
  void check_finite(long step, double t) const {
    const double vmax2 = cfg_.pd.max_speed * cfg_.pd.max_speed;
    for (std::size_t p = 0; p < solid_.size(); ++p) {
      const double* v = &solid_.v[3 * p];
      const double v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
      if (std::isfinite(v2) && v2 > vmax2) {
        char buf[512];
        std::snprintf(buf, sizeof buf,
                      "particle %lld (body '%s') moves at %.3g m/s > pd.max_speed = %g m/s at step %ld, t = %.9g s: "
                      "the PD sub-cycling or the coupling is unstable (see docs/architecture.md, 'Current limits')",
                      static_cast<long long>(solid_.id[p]), cfg_.bodies[solid_.body[p]].name.c_str(), std::sqrt(v2),
                      cfg_.pd.max_speed, step, t);
        cpl::abort_job(side, buf, 6);
      }
      for (int k = 0; k < 3; ++k)
        if (!std::isfinite(solid_.x[3 * p + k]) || !std::isfinite(solid_.v[3 * p + k])) {
          char buf[512];
          std::snprintf(buf, sizeof buf,
                        "non-finite %s of particle %lld (body '%s') at step %ld, t = %.9g s: the PD sub-cycling or "
                        "the coupling is unstable (see docs/architecture.md, 'Current limits')",
                        std::isfinite(solid_.x[3 * p + k]) ? "velocity" : "position",
                        static_cast<long long>(solid_.id[p]), cfg_.bodies[solid_.body[p]].name.c_str(), step, t);
          cpl::abort_job(side, buf, 6);
        }
    }
  }

  // Run-time guard: the kinetic energy of the deformable bodies above pd.max_kinetic_energy, or grown by more
  // than pd.kinetic_energy_growth within the last ke_window fluid steps (from at least the floor
  // 0.5 M (1e-3 pd.max_speed)^2): an unstable coupling or sub-cycling, caught while the state is still finite.
  static constexpr std::size_t ke_window = 10;
  void check_kinetic_energy(long step, double t) {
    if (!pd_) return;
    const double ke = pd_->kinetic_energy();  // collective: the same on every rank
    const double floor = 0.5 * pd_mass_ * std::pow(1e-3 * cfg_.pd.max_speed, 2);
    if (ke_history_.size() == ke_window) ke_history_.erase(ke_history_.begin());
    const double oldest = ke_history_.empty() ? floor : std::max(ke_history_.front(), floor);
    ke_history_.push_back(ke);
    char buf[512] = "";
    bool bad = false;
    if (cfg_.pd.max_kinetic_energy && ke > *cfg_.pd.max_kinetic_energy) {
      bad = true;
      std::snprintf(buf, sizeof buf,
                    "kinetic energy of the deformable bodies %.4g J > pd.max_kinetic_energy = %g J at step %ld, "
                    "t = %.9g s; a last output was written",
                    ke, *cfg_.pd.max_kinetic_energy, step, t);
    } else if (std::isfinite(ke) && ke > cfg_.pd.kinetic_energy_growth * oldest) {
      bad = true;
      std::snprintf(buf, sizeof buf,
                    "kinetic energy of the deformable bodies grew from %.4g J to %.4g J within %zu fluid steps "
                    "(> pd.kinetic_energy_growth = %g) at step %ld, t = %.9g s: the coupling or the PD sub-cycling "
                    "is unstable (docs/stability.md); a last output was written",
                    oldest, ke, ke_history_.size() - 1, cfg_.pd.kinetic_energy_growth, step, t);
    }
    fail_collectively(bad, buf, t, step, 6);
  }

  // solid_: every particle this rank owns (its static/prescribed slab, then its owned PD particles), the
  // one view the transfer, the diagnostics and the output read.
  void refresh_solid() {
    solid_ = cloud_;
    damage_.assign(cloud_.size(), 0.0);
    surface_damage_.assign(cloud_.size(), 0.0);
    pd_index_.clear();
    if (!pd_) return;
    const pd::Model& m = pd_->local();
    const auto& owned = pd_->owned();
    for (std::size_t i = 0; i < m.size(); ++i) {
      if (!owned[i]) continue;
      const std::size_t g = static_cast<std::size_t>(pd_->global_ids()[i]);
      solid_.id.push_back(def_id_[g]);
      solid_.body.push_back(def_body_[g]);
      solid_.x0.insert(solid_.x0.end(), m.reference_positions() + 3 * i, m.reference_positions() + 3 * i + 3);
      solid_.x.insert(solid_.x.end(), m.positions() + 3 * i, m.positions() + 3 * i + 3);
      solid_.v.insert(solid_.v.end(), m.velocities() + 3 * i, m.velocities() + 3 * i + 3);
      damage_.push_back(m.damage()[i]);
      const double f = m.wall_fraction(i);  // d_G(x_P) reaches f once P is fully detached
      surface_damage_.push_back(f > 0.0 ? m.surface_damage()[i] / f : 0.0);
      pd_index_.push_back(i);
    }
  }

  // After a step to time t: the clot's surface damage (52) (normalised), the first time each wall particle's
  // d_G(x_P) reaches 0.9 (Fig. 13(b)) and the clot's detachment time (d_G >= 0.9).
  void track_detachment(double t) {
    if (!pd_) return;
    double dmax = 0.0;
    for (double d : damage_) dmax = std::max(dmax, d);
    MPI_Allreduce(&dmax, &max_damage_, 1, MPI_DOUBLE, MPI_MAX, app_);
    if (!has_walls_) return;
    clot_dg_ = pd_->clot_surface_damage();
    for (std::size_t k = 0; k < pd_index_.size(); ++k) {
      const std::size_t i = pd_index_[k];
      if (detach_time_[i] < 0 && surface_damage_[cloud_.size() + k] >= detach_threshold) detach_time_[i] = t;
    }
    if (clot_detach_time_ < 0 && clot_dg_ >= detach_threshold) {
      clot_detach_time_ = t;
      if (rank_ == 0)
        std::printf("[tfsi engine] clot detached: surface damage d_G = %.3f >= %.1f at t = %.6g s\n", clot_dg_,
                    detach_threshold, t);
    }
  }

  // Deformed volume J V of every owned PD particle of solid_ (J = det F of the PD deformation gradient (10);
  // 0 for the rigid-cloud particles): summed over a region it is the region's current volume.
  std::vector<double> deformed_volumes() const {
    std::vector<double> out(solid_.size(), 0.0);
    if (!pd_) return out;
    const pd::Model& m = pd_->local();
    for (std::size_t k = 0; k < pd_index_.size(); ++k)
      out[cloud_.size() + k] = pd::m3::det(m.deformation_gradient() + 9 * pd_index_[k]) * m.volumes()[pd_index_[k]];
    return out;
  }

  // von Mises stress of the Cauchy stress sigma = P F^T / J at every owned PD particle of solid_.
  std::vector<double> von_mises() const {
    std::vector<double> out(solid_.size(), 0.0);
    if (!pd_) return out;
    const pd::Model& m = pd_->local();
    for (std::size_t k = 0; k < pd_index_.size(); ++k) {
      const double* P = m.stress() + 9 * pd_index_[k];
      const double* F = m.deformation_gradient() + 9 * pd_index_[k];
      const double J = pd::m3::det(F);
      if (!(J > 0.0)) continue;
      double sg[9];
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
          sg[3 * a + b] = (P[3 * a] * F[3 * b] + P[3 * a + 1] * F[3 * b + 1] + P[3 * a + 2] * F[3 * b + 2]) / J;
      const double tr = (sg[0] + sg[4] + sg[8]) / 3.0;
      double ss = 0.0;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
          const double d = sg[3 * a + b] - (a == b ? tr : 0.0);
          ss += d * d;
        }
      out[cloud_.size() + k] = std::sqrt(1.5 * ss);
    }
    return out;
  }

  // Advance the deformable bodies from t to t + dt under the fluid force (32), b = rho_f (u_f - v)/dt per
  // unit volume with u_f = I_f->s[u_f] at the particles (at time t), times the ramp. The particle velocity v
  // in (32) is taken at every PD sub-step and implicitly in (21) (pd::Model::set_drag): the explicit form,
  // with v held at its value at t through the sub-cycles, is unstable for rho_s near rho_f (added mass).
  int advance_pd(double t, double dt) {
    if (!pd_) return 0;
    pd::Model& m = pd_->local();
    std::vector<double> u(m.velocities(), m.velocities() + 3 * m.size()), c(m.size(), 0.0);
    const double coeff = dt > 0 ? cfg_.forcing.ramp.factor(t) * cfg_.fluid.rho / dt : 0.0;
    const auto& owned = pd_->owned();
    std::size_t k = cloud_.size();  // PD particles follow the rigid ones in solid_ and up_
    for (std::size_t i = 0; i < m.size(); ++i) {
      if (!owned[i]) continue;  // ghosts: no drag (their state comes from their owners)
      for (int a = 0; a < 3; ++a) u[3 * i + a] = up_[3 * k + a];
      c[i] = coeff;
      ++k;
    }
    m.set_drag(u.data(), c.data());
    return pd_->advance(dt);
  }

  // Output folder, resolved config, the coupling CSV (kept open on rank 0) and the particle writer. On a
  // restart at step `step0` the CSV keeps its rows before that step and the particle file its outputs up to
  // the restart time: both then read as if the run had never stopped.
  void open_output(long step0 = 0) {
    const fs::path dir(cfg_.run.output_dir);
    if (rank_ == 0) {
      std::error_code ec;
      fs::create_directories(dir, ec);
      if (ec) cpl::abort_job(side, "cannot create output folder " + dir.string() + ": " + ec.message(), 5);
      std::ofstream(dir / (cfg_.run.name + "_resolved.yaml")) << config::resolved_yaml(cfg_);
      // What a run killed while writing a checkpoint left half-written (restart never reads those:
      // list_checkpoints takes only complete *.h5 files); nothing of this run is being written yet.
      if (const int n = output::remove_interrupted_checkpoints(checkpoint_dir(), cfg_.run.name))
        std::printf("[tfsi engine] removed %d interrupted checkpoint write(s) of an earlier run\n", n);
      const fs::path csv_path = dir / (cfg_.run.name + "_coupling.csv");
      std::string kept;
      if (restart_) {
        std::ifstream in(csv_path);
        std::string line;
        bool header = true;
        while (std::getline(in, line)) {
          if (!header && std::atol(line.c_str()) >= step0) break;
          kept += line + "\n";
          header = false;
        }
      }
      if (kept.empty()) {
        std::ostringstream h;
        h << "step,time,dt,exchanged_cells,particles,solid_slip,solid_cells,"
             "fluid_fx,fluid_fy,fluid_fz,solid_fx,solid_fy,solid_fz,power_fluid,power_solid,power_net,cd,cl,"
             "pd_substeps,max_damage,surface_damage";
        for (const auto& b : cfg_.bodies) h << "," << b.name << "_fx," << b.name << "_fy," << b.name << "_fz";
        kept = h.str() + "\n";
      }
      const fs::path tmp = csv_path.string() + ".tmp";
      std::ofstream(tmp, std::ios::trunc) << kept;
      fs::rename(tmp, csv_path, ec);
      if (ec) cpl::abort_job(side, "cannot write " + csv_path.string() + ": " + ec.message(), 5);
      csv_.open(csv_path, std::ios::app);
    }
    MPI_Barrier(app_);
    writer_ = std::make_unique<output::ParticleWriter>(app_, (dir / (cfg_.run.name + ".h5")).string());
    if (restart_) writer_->resume(hello_.start_time);
  }

  // ---- checkpoint / restart (docs/checkpoint.md) --------------------------------------------------

  // Gathers every rank's `local` on rank 0 (rank order); empty elsewhere.
  std::vector<double> gather_to_root(const std::vector<double>& local) const {
    return pd_mpi::gather_concat(app_, local, 0);
  }

  // The checkpoint datasets of the PD state (docs/checkpoint.md): one list for writing and for reading.
  using GlobalState = pd_mpi::DistributedModel::GlobalState;
  static constexpr std::pair<const char*, std::vector<double> GlobalState::*> pd_real_datasets[] = {
      {"pd_y", &GlobalState::y},          {"pd_v", &GlobalState::v},
      {"pd_a", &GlobalState::a},          {"pd_b", &GlobalState::b},
      {"pd_drag_u", &GlobalState::drag_u}, {"pd_drag_c", &GlobalState::drag_c},
      {"pd_bond_factor", &GlobalState::bond_factor}, {"pd_adhesive_factor", &GlobalState::adhesive_factor}};
  static constexpr std::pair<const char*, std::vector<std::int64_t> GlobalState::*> pd_integer_datasets[] = {
      {"pd_bond_offsets", &GlobalState::bond_offsets}, {"pd_bond_neighbour", &GlobalState::bond_neighbour},
      {"pd_adhesive_offsets", &GlobalState::adhesive_offsets}, {"pd_adhesive_anchor", &GlobalState::adhesive_anchor}};

  std::string checkpoint_dir() const { return (fs::path(cfg_.run.output_dir) / "checkpoints").string(); }

  void write_checkpoint_if_due(double t, long step) {
    const double interval = cfg_.run.checkpoint_interval ? *cfg_.run.checkpoint_interval : 0.0;
    if (cfg_.run.checkpoint_interval && interval <= 0) return;  // checkpoint_interval: 0 = none
    const double tol = 1e-9 * std::max(1.0, std::fabs(t));
    if (next_checkpoint_ < 0) next_checkpoint_ = hello_.start_time + interval;
    if (t < next_checkpoint_ - tol) return;
    if (interval > 0)
      while (next_checkpoint_ <= t + tol) next_checkpoint_ += interval;
    else
      next_checkpoint_ = t;  // every OpenFOAM write time
    write_checkpoint(t, step);
  }

  // The engine state at time t, before the step from t: everything the time loop carries from one step to
  // the next (the PD model, the rigid particles, the detachment record, the reaction-force history, the
  // output and regroup schedule). Gathered to rank 0, written there atomically.
  void write_checkpoint(double t, long step) {
    output::Checkpoint c;
    c.time = t;
    c.step = step;
    c.run = cfg_.run.name;
    if (pd_) {
      const auto g = pd_->gather_state(0);
      std::vector<double> dt_local;  // (gid, detach time) of the owned particles
      for (std::size_t i = 0; i < pd_->local().size(); ++i)
        if (pd_->owned()[i]) dt_local.insert(dt_local.end(), {static_cast<double>(pd_->global_ids()[i]), detach_time_[i]});
      const std::vector<double> dt_all = gather_to_root(dt_local);
      if (rank_ == 0) {
        c.real["pd_time"] = {g.time};
        for (const auto& [name, field] : pd_real_datasets) c.real[name] = g.*field;
        for (const auto& [name, field] : pd_integer_datasets) c.integer[name] = g.*field;
        std::vector<double> det(pd_->num_global(), -1.0);
        for (std::size_t k = 0; k + 1 < dt_all.size(); k += 2) det[static_cast<std::size_t>(dt_all[k])] = dt_all[k + 1];
        c.real["pd_detach_time"] = det;
      }
    }
    std::vector<double> rigid;  // id, x(3), v(3) of this rank's static / prescribed particles
    for (std::size_t p = 0; p < cloud_.size(); ++p) {
      rigid.push_back(static_cast<double>(cloud_.id[p]));
      rigid.insert(rigid.end(), cloud_.x.begin() + 3 * p, cloud_.x.begin() + 3 * p + 3);
      rigid.insert(rigid.end(), cloud_.v.begin() + 3 * p, cloud_.v.begin() + 3 * p + 3);
    }
    std::vector<double> reaction;  // id, v_prev(3), relaxed difference(3)
    for (const auto& [id, v] : v_prev_) {
      const auto d = d_relaxed_.find(id);
      reaction.push_back(static_cast<double>(id));
      reaction.insert(reaction.end(), v.begin(), v.end());
      for (int k = 0; k < 3; ++k) reaction.push_back(d != d_relaxed_.end() ? d->second[k] : 0.0);
    }
    std::vector<double> boxes{static_cast<double>(announced_.size())};  // this rank's announced boxes
    for (const Box& b : announced_) boxes.insert(boxes.end(), {b.valid ? 1.0 : 0.0, b.min[0], b.min[1], b.min[2], b.max[0], b.max[1], b.max[2]});
    const std::vector<double> rigid_all = gather_to_root(rigid), reaction_all = gather_to_root(reaction);
    const std::vector<double> boxes_all = gather_to_root(boxes);
    if (rank_ != 0) return;
    c.real["rigid"] = rigid_all;
    c.real["reaction"] = reaction_all;
    c.real["boxes"] = boxes_all;
    c.real["ke_history"] = ke_history_;
    c.real["engine"] = {clot_detach_time_, clot_dg_, max_damage_, next_output_, last_output_time_,
                        static_cast<double>(regroups_), next_checkpoint_, static_cast<double>(last_subcycles_)};
    c.integer["layout"] = {static_cast<std::int64_t>(n_particles_global_), size_,
                           static_cast<std::int64_t>(pd_ ? pd_->num_global() : 0)};
    const std::string path = output::checkpoint_path(checkpoint_dir(), cfg_.run.name, step);
    try {
      output::write_checkpoint(path, c);
    } catch (const std::exception& e) {
      cpl::abort_job(side, e.what(), 5);
    }
    // Keep the newest run.checkpoint_keep.
    auto all = output::list_checkpoints(checkpoint_dir(), cfg_.run.name);
    std::error_code ec;
    for (std::size_t k = 0; k + static_cast<std::size_t>(cfg_.run.checkpoint_keep) < all.size(); ++k)
      fs::remove(all[k].path, ec);
    std::printf("[tfsi engine] checkpoint at t = %.9g s (step %ld): %s\n", t, step, path.c_str());
    std::fflush(stdout);
  }

  // Restart: the checkpoint whose time is the fluid's start time; returns its step number.
  long restore_checkpoint() {
    const double t0 = hello_.start_time;
    const auto all = output::list_checkpoints(checkpoint_dir(), cfg_.run.name);
    const output::CheckpointEntry* hit = nullptr;
    for (const auto& e : all)
      if (std::fabs(e.time - t0) <= 1e-9 * std::max(1.0, std::fabs(t0))) hit = &e;
    if (!hit) {
      std::string have;
      for (const auto& e : all) have += (have.empty() ? "" : ", ") + std::to_string(e.time);
      cpl::abort_job(side, "--restart: no checkpoint of run '" + cfg_.run.name + "' at the fluid's start time t = " +
                               std::to_string(t0) + " s in " + checkpoint_dir() +
                               (have.empty() ? " (none there)" : " (have t = " + have + " s)") +
                               "; start the fluid from a checkpoint time (controlDict startFrom latestTime, or "
                               "startTime <t>)",
                     2);
    }
    output::Checkpoint c;
    try {
      c = output::read_checkpoint(hit->path);
    } catch (const std::exception& e) {
      cpl::abort_job(side, std::string("--restart: ") + e.what(), 2);
    }
    const auto& layout = c.integer["layout"];
    const std::int64_t n_pd = pd_ ? static_cast<std::int64_t>(pd_->num_global()) : 0;
    if (layout.size() != 3 || layout[0] != static_cast<std::int64_t>(n_particles_global_) || layout[2] != n_pd)
      cpl::abort_job(side, "--restart: " + hit->path + " holds another scene (" +
                               (layout.size() == 3 ? std::to_string(layout[0]) + " particles, " + std::to_string(layout[2]) + " deformable" : std::string("no layout")) +
                               "; this config makes " + std::to_string(n_particles_global_) + ", " + std::to_string(n_pd) + ")",
                     2);
    try {
      if (pd_) {
        GlobalState g;
        g.time = c.real["pd_time"].at(0);
        for (const auto& [name, field] : pd_real_datasets) g.*field = c.real[name];
        for (const auto& [name, field] : pd_integer_datasets) g.*field = c.integer[name];
        pd_->restore_state(g);
        const auto& det = c.real["pd_detach_time"];
        for (std::size_t i = 0; i < pd_->local().size(); ++i)
          detach_time_[i] = det.at(static_cast<std::size_t>(pd_->global_ids()[i]));
      }
    } catch (const std::exception& e) {
      cpl::abort_job(side, "--restart: " + hit->path + ": " + e.what(), 2);
    }
    std::unordered_map<std::int64_t, std::size_t> where;
    for (std::size_t p = 0; p < cloud_.size(); ++p) where[cloud_.id[p]] = p;
    const auto& rigid = c.real["rigid"];
    for (std::size_t k = 0; k + 7 <= rigid.size(); k += 7) {
      const auto it = where.find(static_cast<std::int64_t>(rigid[k]));
      if (it == where.end()) continue;
      for (int a = 0; a < 3; ++a) {
        cloud_.x[3 * it->second + a] = rigid[k + 1 + a];
        cloud_.v[3 * it->second + a] = rigid[k + 4 + a];
      }
    }
    refresh_solid();
    std::unordered_map<std::int64_t, int> mine;
    for (std::size_t p = 0; p < solid_.size(); ++p) mine[solid_.id[p]] = 1;
    const auto& reaction = c.real["reaction"];
    for (std::size_t k = 0; k + 7 <= reaction.size(); k += 7) {
      const std::int64_t id = static_cast<std::int64_t>(reaction[k]);
      if (!mine.count(id)) continue;
      v_prev_[id] = {reaction[k + 1], reaction[k + 2], reaction[k + 3]};
      d_relaxed_[id] = {reaction[k + 4], reaction[k + 5], reaction[k + 6]};
    }
    const auto& e = c.real["engine"];
    clot_detach_time_ = e.at(0);
    clot_dg_ = e.at(1);
    max_damage_ = e.at(2);
    next_output_ = e.at(3);
    last_output_time_ = e.at(4);
    regroups_ = static_cast<int>(e.at(5));
    next_checkpoint_ = e.at(6);
    last_subcycles_ = static_cast<int>(e.at(7));
    ke_history_ = c.real["ke_history"];
    // The active boxes this rank announced (same number of engine ranks only; otherwise they are rebuilt
    // around the particles, which exchanges the same cells near the bodies).
    restored_boxes_.clear();
    const auto& boxes = c.real["boxes"];
    if (layout[1] == size_) {
      std::size_t k = 0;
      for (int r = 0; r <= rank_ && k < boxes.size(); ++r) {
        const std::size_t nb = static_cast<std::size_t>(boxes[k++]);
        for (std::size_t b = 0; b < nb; ++b, k += 7) {
          if (r != rank_) continue;
          Box bx;
          bx.valid = boxes[k] > 0;
          for (int a = 0; a < 3; ++a) {
            bx.min[a] = boxes[k + 1 + a];
            bx.max[a] = boxes[k + 4 + a];
          }
          restored_boxes_.push_back(bx);
        }
      }
    }
    if (rank_ == 0)
      std::printf("[tfsi engine] restart from %s: t = %.9g s, step %lld\n", hit->path.c_str(), c.time,
                  static_cast<long long>(c.step));
    return static_cast<long>(c.step);
  }

  // Has every body stayed inside the box announced for it at the last regroup?
  bool inside_announced() const {
    const std::vector<Box> now = body_boxes(solid_, 0.0, cfg_.bodies.size());
    for (std::size_t b = 0; b < now.size(); ++b)
      if (!announced_[b].contains(now[b])) return false;
    return true;
  }

  void regroup(const std::vector<Box>* saved = nullptr) {
    // One active box per body held by this rank (particle cuboids grown by the margin): cells between
    // bodies, or inside a hollow body, are not exchanged. A restart re-announces the checkpoint's boxes.
    if (saved && saved->size() == cfg_.bodies.size())
      announced_ = *saved;
    else
      announced_ = body_boxes(solid_, cfg_.coupling.active_margin, cfg_.bodies.size());
    std::vector<double> msg{0.0};
    for (const Box& b : announced_) {
      if (!b.valid) continue;
      msg[0] += 1;
      msg.insert(msg.end(), {b.min[0], b.min[1], b.min[2], b.max[0], b.max[1], b.max[2]});
    }
    std::vector<std::vector<double>> boxes(n_fluid_, msg);
    cpl::send_all_sized(inter_, boxes, cpl::tag_boxes, timeout_, "the fluid (active boxes)");
    std::vector<std::vector<double>> geo;
    cpl::recv_all_sized(inter_, geo, cpl::tag_geometry, timeout_, "the fluid's cell geometry");
    cells_.assign(n_fluid_, {});
    totals_ = {};
    long exchanged = 0;
    for (int f = 0; f < n_fluid_; ++f) {
      const std::vector<double>& g = geo[f];
      totals_.cells += g[0];
      totals_.volume += g[1];
      const std::size_t n = static_cast<std::size_t>(g[2]);
      if (g.size() != 3 + n * cpl::geometry_stride)
        cpl::abort_job(side, "malformed geometry message from fluid rank " + std::to_string(f), 3);
      FluidCells& c = cells_[f];
      c.centre.resize(3 * n);
      c.volume.resize(n);
      c.bb_min.resize(3 * n);
      c.bb_max.resize(3 * n);
      for (std::size_t i = 0; i < n; ++i) {
        const double* q = &g[3 + i * cpl::geometry_stride];
        c.volume[i] = q[3];
        for (int k = 0; k < 3; ++k) {
          c.centre[3 * i + k] = q[k];
          c.bb_min[3 * i + k] = q[4 + k];
          c.bb_max[3 * i + k] = q[7 + k];
        }
      }
      exchanged += static_cast<long>(n);
    }
    MPI_Allreduce(&exchanged, &exchanged_total_, 1, MPI_LONG, MPI_SUM, app_);
    check_active_margin();
    transfer_.rebuild(cells_, cfg_.particles.spacing);
    ++regroups_;
    if (rank_ == 0)
      std::printf("[tfsi engine] regroup %d: fluid mesh %.0f cells, volume %.10g m^3; %ld cells overlap the "
                  "active region; pMesh of rank 0: %zu voxels\n",
                  regroups_, totals_.cells, totals_.volume, exchanged_total_, transfer_.voxels());
  }

  cpl::StepHeader receive_velocity() {
    std::vector<std::vector<double>>& msg = velocity_msg_;
    msg.assign(n_fluid_, {});
    for (int f = 0; f < n_fluid_; ++f) msg[f].resize(cpl::header_size + cpl::velocity_stride * cells_[f].size());
    // A stop message carries the header only: receive with the step size and accept a shorter message.
    recv_velocity_phase(msg);
    const cpl::StepHeader h = cpl::StepHeader::unpack(msg[0].data());
    for (int f = 0; f < n_fluid_; ++f) {
      const cpl::StepHeader hf = cpl::StepHeader::unpack(msg[f].data());
      if (hf.command != h.command || hf.time_index != h.time_index)
        cpl::abort_job(side, "fluid ranks disagree on the step (rank 0 vs rank " + std::to_string(f) + ")", 3);
      for (double v : msg[f])
        if (!std::isfinite(v))
          cpl::abort_job(side, "non-finite fluid velocity received from fluid rank " + std::to_string(f) +
                                   " at t = " + std::to_string(h.time) + " s",
                         6);
    }
    return h;
  }

  void recv_velocity_phase(std::vector<std::vector<double>>& msg) {
    std::vector<MPI_Request> req(n_fluid_);
    for (int f = 0; f < n_fluid_; ++f)
      MPI_Irecv(msg[f].data(), static_cast<int>(msg[f].size()), MPI_DOUBLE, f, cpl::tag_velocity, inter_, &req[f]);
    cpl::wait_all(req, timeout_, "the fluid's velocity");
  }

  void send_solid(int regroup) {
    // B' (40) then B (37) through this rank's pMesh: partial sums per received cell.
    std::vector<std::vector<double>> sums;
    transfer_.solid_partial_sums(solid_.x.data(), solid_.v.data(), solid_.size(), sums);
    std::vector<std::vector<double>> out(n_fluid_);
    for (int f = 0; f < n_fluid_; ++f) {
      cpl::StepHeader h;
      h.regroup = regroup;
      h.n_cells = static_cast<double>(cells_[f].size());
      const auto head = h.pack();
      out[f].assign(head.begin(), head.end());
      out[f].insert(out[f].end(), sums[f].begin(), sums[f].end());
    }
    cpl::send_all(inter_, out, cpl::tag_solid, timeout_, "the fluid (solid fields)");
  }

  void acknowledge_stop() {
    cpl::StepHeader h;
    h.command = static_cast<double>(cpl::Command::stop);
    const auto head = h.pack();
    std::vector<std::vector<double>> out(n_fluid_, std::vector<double>(head.begin(), head.end()));
    cpl::send_all(inter_, out, cpl::tag_solid, timeout_, "the fluid (stop acknowledgement)");
  }

  // Force on each body from the fluid by (32), b_h = rho_f (I_f->s[u_f] - u_s)/dt per unit volume, summed
  // over its particles, and the solid-side interface power sum v . b_h V, eq. (A10).
  struct Forces {
    explicit Forces(std::size_t n_bodies) : body(3 * n_bodies, 0.0) {}
    std::vector<double> body;  // 3 per body
    double power = 0;
  };

  Forces hydrodynamic_forces(double dt) {
    Forces out(cfg_.bodies.size());
    const std::size_t n = solid_.size();
    std::vector<const double*> u(n_fluid_);
    for (int f = 0; f < n_fluid_; ++f) u[f] = velocity_msg_[f].data() + cpl::header_size;
    std::vector<double>& up = up_;
    up.assign(3 * n, 0.0);
    transfer_.fluid_to_particles(u, solid_.x.data(), n, up.data());  // I_f->s = F' o F (41)
    if (cfg_.coupling.reaction_force) add_reaction_corrections(up);
    const double vp = std::pow(cfg_.particles.spacing, 3);
    const double scale = dt > 0 ? cfg_.fluid.rho / dt * vp : 0.0;
    std::vector<double> local(out.body.size() + 1, 0.0);
    for (std::size_t p = 0; p < n; ++p)
      for (int k = 0; k < 3; ++k) {
        const double fk = scale * (up[3 * p + k] - solid_.v[3 * p + k]);  // (32) times V_p
        local[3 * static_cast<std::size_t>(solid_.body[p]) + k] += fk;
        local.back() += solid_.v[3 * p + k] * fk;
      }
    std::vector<double> global(local.size());
    MPI_Allreduce(local.data(), global.data(), static_cast<int>(local.size()), MPI_DOUBLE, MPI_SUM, app_);
    std::copy(global.begin(), global.end() - 1, out.body.begin());
    out.power = global.back();
    return out;
  }

  // coupling.solid_force = reaction: the fluid sent u_r, whose (32) is minus the direct forcing (Uhlmann 2005).
  // Two corrections make it usable at rho_s ~ rho_f (the beam of Section 3.5 blew up without them):
  //  * internal fluid: the forcing of the last step also accelerated the fluid inside the body with it,
  //    rho_f (v^n - v^(n-1))/dt per unit volume, which is no force of the fluid on the body (Kempe & Froehlich
  //    2012, the terms rho_f d/dt int_body u dV and rho_f d/dt int_body r x u dV): coupling.internal_fluid
  //    rigid (default) adds the rigid-body part of v^n - v^(n-1) over the body (rigid_projection.hpp) to the
  //    target of (32), particle adds each particle's own. Fed back per particle, the one-step-old increment of a
  //    very soft body (the heterogeneous clot's G 250 Pa region) drove a slowly growing deformation; the rigid
  //    part carries the whole-body inertia the term is for and none of the deformation;
  //  * under-relaxation of the force: the target's excess over v, d = u_r - v, is relaxed in time,
  //    d <- (1 - w) d_prev + w d with w = coupling.reaction_relaxation. Explicitly fed back, the interior
  //    pressure of a deforming body (rAU -> 0 in fully solid cells) gives a mode that flips sign every step and
  //    grows about 1.6 times per step (measured); relaxed, its factor is 1 - 2.6 w (-0.3 for w = 0.5; w = 0.7
  //    was marginal on the coarse beam). The steady force is unchanged. w = 0.5 still let the mode ring on a
  //    wall-attached clot as the flow grew (force fluctuations 2-5x the mean lift, which peeled the adhesion)
  //    and made the very soft region of the heterogeneous clot unstable at 0.19 s; w = 0.1 (default) keeps the
  //    attached clot's force smooth and leaves the beam's steady deflection unchanged (with internal_fluid
  //    particle it only delayed the soft region's instability to about 0.9 s; docs/validation.md, stability.md).

  void add_reaction_corrections(std::vector<double>& up) {
    const bool first = v_prev_.empty();  // the exchange before the first solve: no forcing applied yet
    const config::InternalFluid internal = cfg_.coupling.internal_fluid;
    // v^n - v^(n-1) of every particle seen at the last exchange (zero, and not counted, for a new one; zero
    // for all with internal_fluid none).
    const std::size_t n = solid_.size();
    std::vector<double> inc(3 * n, 0.0);
    std::vector<char> seen(n, 0);
    if (internal != config::InternalFluid::None)
      for (std::size_t p = 0; p < n; ++p) {
        const auto prev = v_prev_.find(solid_.id[p]);
        if (prev == v_prev_.end()) continue;
        seen[p] = 1;
        for (int k = 0; k < 3; ++k) inc[3 * p + k] = solid_.v[3 * p + k] - prev->second[k];
      }
    // internal_fluid rigid: per body the rigid-body part of the increments over all its particles (all ranks;
    // collective on every step, also on a rank without particles, whose `first` stays true).
    std::vector<RigidIncrement> rigid(cfg_.bodies.size());
    if (internal == config::InternalFluid::Rigid) {
      std::vector<RigidMoments> local(cfg_.bodies.size()), global(cfg_.bodies.size());
      for (std::size_t p = 0; p < n; ++p)
        if (seen[p]) local[static_cast<std::size_t>(solid_.body[p])].add(&solid_.x[3 * p], &inc[3 * p]);
      MPI_Allreduce(local.data()->data(), global.data()->data(),
                    static_cast<int>(local.size()) * RigidMoments::size, MPI_DOUBLE, MPI_SUM, app_);
      for (std::size_t b = 0; b < global.size(); ++b) rigid[b] = rigid_fit(global[b]);
      for (std::size_t p = 0; p < n; ++p)
        if (seen[p]) {
          const auto r = rigid[static_cast<std::size_t>(solid_.body[p])].at(&solid_.x[3 * p]);
          std::copy(r.begin(), r.end(), inc.begin() + 3 * p);
        }
    }
    const double w = cfg_.coupling.reaction_relaxation;
    for (std::size_t p = 0; p < n; ++p) {
      const double* v = &solid_.v[3 * p];
      std::array<double, 3>& d = d_relaxed_[solid_.id[p]];  // zero for a particle not seen before
      for (int k = 0; k < 3; ++k) {
        const double dk = (first ? 0.0 : up[3 * p + k] - v[k]) + inc[3 * p + k];  // + the inner fluid's
        d[k] = (1 - w) * d[k] + w * dk;
        up[3 * p + k] = v[k] + d[k];
      }
      v_prev_[solid_.id[p]] = {v[0], v[1], v[2]};
    }
  }

  void log_row(long step, double t, double dt, const cpl::StepHeader& h, const Forces& forces) {
    if (rank_ != 0) return;
    // Fluid side: the force of the fluid on the bodies is minus what the forcing applied to the fluid.
    const double rho = cfg_.fluid.rho;
    double fb[3], fs[3] = {0, 0, 0};
    for (int k = 0; k < 3; ++k) fb[k] = -rho * h.fluid_force[k];
    for (std::size_t b = 0; b < cfg_.bodies.size(); ++b)
      for (int k = 0; k < 3; ++k) fs[k] += forces.body[3 * b + k];
    const double pf = rho * h.fluid_power, ps = forces.power;
    double cd = NAN, cl = NAN;
    const auto& dg = cfg_.diagnostics;
    if (dg.coefficients()) {
      // (43): Cd = -sum rho_f (f . u_hat) V / (1/2 rho_f U0^2 A), f the forcing on the fluid.
      const double q = 0.5 * rho * *dg.reference_velocity * *dg.reference_velocity * *dg.reference_area;
      cd = (fb[0] * dg.drag_direction[0] + fb[1] * dg.drag_direction[1] + fb[2] * dg.drag_direction[2]) / q;
      cl = (fb[0] * dg.lift_direction[0] + fb[1] * dg.lift_direction[1] + fb[2] * dg.lift_direction[2]) / q;
    }
    std::ofstream& csv = csv_;
    char line[1024];
    std::snprintf(line, sizeof line,
                  "%ld,%.12g,%.12g,%ld,%zu,%.12g,%.0f,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g",
                  step, t, dt, exchanged_total_, n_particles_global_, h.solid_slip, h.solid_cells, fb[0], fb[1],
                  fb[2], fs[0], fs[1], fs[2], pf, ps, pf + ps, cd, cl);
    csv << line;
    std::snprintf(line, sizeof line, ",%d,%.8g,%.8g", last_subcycles_, max_damage_, clot_dg_);
    csv << line;
    for (std::size_t b = 0; b < cfg_.bodies.size(); ++b)
      for (int k = 0; k < 3; ++k) {
        std::snprintf(line, sizeof line, ",%.10g", forces.body[3 * b + k]);
        csv << line;
      }
    csv << "\n";
    csv.flush();  // readable up to the last step if the job dies
  }

  void write_output(double t, long step, bool final_output = false) {
    const bool due = output_interval_ <= 0 ? false
                                           : t >= next_output_ - 1e-9 * std::max(1.0, std::fabs(t));
    if (!(due || final_output || step == 0)) return;
    if (final_output && last_output_time_ == t && writer_->outputs_written() > 0) return;
    std::vector<double> disp(solid_.x.size());
    for (std::size_t k = 0; k < disp.size(); ++k) disp[k] = solid_.x[k] - solid_.x0[k];
    std::vector<double> body(solid_.body.begin(), solid_.body.end());
    output::ParticleView view;
    view.count = solid_.size();
    view.id = solid_.id.data();
    view.position = solid_.x.data();
    view.velocity = solid_.v.data();
    view.displacement = disp.data();
    view.damage = damage_.data();
    view.extra.push_back({"body", body.data(), 1});
    std::vector<double> vm, jv, detach, region(solid_.size(), 0.0);
    if (pd_) {
      vm = von_mises();
      view.extra.push_back({"von_mises", vm.data(), 1});
      jv = deformed_volumes();
      view.extra.push_back({"deformed_volume", jv.data(), 1});
      for (std::size_t k = 0; k < pd_index_.size(); ++k) region[cloud_.size() + k] = region_[pd_index_[k]];
      view.extra.push_back({"region", region.data(), 1});
      if (has_walls_) {
        detach.assign(solid_.size(), -1.0);
        for (std::size_t k = 0; k < pd_index_.size(); ++k) detach[cloud_.size() + k] = detach_time_[pd_index_[k]];
        view.extra.push_back({"surface_damage", surface_damage_.data(), 1});
        view.extra.push_back({"detach_time", detach.data(), 1});
      }
    }
    writer_->write(t, step, view);
    last_output_time_ = t;
    if (output_interval_ > 0)
      while (next_output_ <= t + 1e-9 * std::max(1.0, std::fabs(t))) next_output_ += output_interval_;
  }

  void write_summary(long steps, const cpl::StepHeader& h, std::chrono::steady_clock::time_point wall0) {
    if (rank_ != 0) return;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    std::ofstream js(fs::path(cfg_.run.output_dir) / (cfg_.run.name + "_summary.json"));
    char buf[1024];
    std::snprintf(buf, sizeof buf,
                  "{\n  \"run\": \"%s\",\n  \"fluid_ranks\": %d,\n  \"engine_ranks\": %d,\n"
                  "  \"fluid_cells\": %.0f,\n  \"fluid_volume\": %.15g,\n  \"exchanged_cells\": %ld,\n"
                  "  \"particles\": %zu,\n  \"steps\": %ld,\n  \"end_time\": %.12g,\n  \"regroups\": %d,\n"
                  "  \"solid_slip_final\": %.12g,\n  \"solid_cells\": %.0f,\n  \"outputs\": %zu,\n"
                  "  \"surface_damage_final\": %.8g,\n  \"detach_time\": %.8g,\n  \"max_damage_final\": %.8g,\n"
                  "  \"cost_fluid_s\": %.4f,\n  \"cost_transfer_s\": %.4f,\n  \"cost_pd_s\": %.4f,\n"
                  "  \"cost_other_s\": %.4f,\n  \"wall_s\": %.3f\n}\n",
                  cfg_.run.name.c_str(), n_fluid_, size_, totals_.cells, totals_.volume, exchanged_total_,
                  n_particles_global_, steps, h.time, regroups_, h.solid_slip, h.solid_cells,
                  writer_->outputs_written(), clot_dg_, clot_detach_time_, max_damage_, cost_.wait, cost_.transfer,
                  cost_.pd, cost_.other, wall);
    js << buf;
  }

  const config::RunConfig& cfg_;
  MPI_Comm app_, inter_;
  double timeout_;
  int rank_ = 0, size_ = 1, n_fluid_ = 0;
  cpl::FluidHello hello_;
  double output_interval_ = -1, next_output_ = 0, last_output_time_ = -1;
  RigidCloud cloud_;                                   // this rank's static and prescribed particles
  std::unique_ptr<pd_mpi::DistributedModel> pd_;        // the deformable particles (all ranks), or none
  std::vector<int> def_body_;                           // per global PD particle: its body
  std::vector<std::int64_t> def_id_;                    // per global PD particle: its output id
  RigidCloud solid_;                                    // every particle this rank owns (see refresh_solid)
  std::vector<double> damage_;                          // point damage (16) of solid_, 0 for rigid particles
  std::vector<double> surface_damage_;                  // d_G(x_P) (52) of solid_ over its full value, 0 off-wall
  std::vector<std::size_t> pd_index_;                   // local PD index of solid_[cloud_.size() + k]
  std::vector<double> detach_time_;                     // per local PD particle: d_G(x_P) >= 0.9 since (-1: not)
  static constexpr double detach_threshold = 0.9;       // detachment criterion of Section 3.6
  std::vector<double> coverage_;                        // pMesh coverage of the owned PD particles
  std::vector<double> region_;                          // per local PD particle: 0 body material, k regions[k-1]
  bool has_walls_ = false;                              // some deformable particle holds adhesive bonds
  double clot_dg_ = 0, clot_detach_time_ = -1, max_damage_ = 0;
  std::vector<double> up_;                              // I_f->s[u_f] at solid_ (3 per particle)
  std::unordered_map<std::int64_t, std::array<double, 3>> v_prev_;     // solid_force = reaction: v at the last step
  std::unordered_map<std::int64_t, std::array<double, 3>> d_relaxed_;  // and the relaxed u_r - v
  int last_subcycles_ = 0;
  std::size_t n_particles_global_ = 0;
  std::vector<Box> announced_;
  std::vector<FluidCells> cells_;
  PMeshTransfer transfer_;
  std::vector<std::vector<double>> velocity_msg_;  // the last velocity message of each fluid rank
  MeshTotals totals_;
  long exchanged_total_ = 0;
  int regroups_ = 0;
  long fault_step_ = -1;
  bool regroup_every_step_ = false;
  std::unique_ptr<output::ParticleWriter> writer_;
  std::ofstream csv_;                 // rank 0: <name>_coupling.csv
  bool restart_ = false;
  bool static_solid_ = false;
  bool warned_hole_ = false;
  bool warned_margin_ = false;        // coupling.active_margin below the largest cell at a body (warned once)
  // Engine rank 0's wall time per phase of the loop (docs/architecture.md, "Cost split"): waiting for the
  // fluid's step, transfer (F, F', B', B, the force (32), sends, regroups), the PD solve, the rest.
  struct Cost {
    double wait = 0, transfer = 0, pd = 0, other = 0;
  } cost_;
  long step0_ = 0;                    // the first step of this run (a restart's checkpoint step)          // a particle was found in a pMesh hole (warned once)         // every body static: only the first step is answered (EngineHello)
  double pd_mass_ = 0;                // total mass of the deformable bodies
  std::vector<double> ke_history_;    // their kinetic energy over the last fluid steps (guard)
  double next_checkpoint_ = -1;       // next checkpoint time (-1: not yet set)
  std::vector<Box> restored_boxes_;   // restart: this rank's active boxes at the checkpoint
};

}  // namespace

int run_coupled(const config::RunConfig& cfg, MPI_Comm app, MPI_Comm inter, bool restart) {
  EngineRun run(cfg, app, inter, restart);
  return run.run();
}

}  // namespace tfsi::engine
