// The engine's time loop: a recipe of named stages (docs/architecture.md, "The engine loop"). Each stage
// lives in a module of its own: fluid_link (the protocol), scene (the particles), pmesh_transfer (F, F',
// B', B), fluid_force (32), guards, detachment, particle_output, engine_checkpoint and run_log.
#include "coupled_run.hpp"

#include "detachment.hpp"
#include "domain_exits.hpp"
#include "engine_checkpoint.hpp"
#include "fluid_force.hpp"
#include "fluid_link.hpp"
#include "guards.hpp"
#include "interrupt.hpp"
#include "particle_output.hpp"
#include "pmesh_transfer.hpp"
#include "rigid_cloud.hpp"
#include "rigid_projection.hpp"
#include "run_log.hpp"
#include "scene.hpp"
#include "tfsi/coupling/protocol.hpp"
#include "tfsi/output/checkpoint.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace tfsi::engine {

namespace cpl = tfsi::coupling;
namespace fs = std::filesystem;

namespace {

const char* const side = "tfsi engine";

// Test hooks (environment): the engine throws when it reaches step TFSI_FAULT_ENGINE_STEP (failure tests);
// TFSI_TEST_REGROUP_EVERY_STEP adds a regroup phase after every step (protocol stress test).
struct TestHooks {
  long fault_step = -1;
  bool regroup_every_step = false;
  TestHooks() {
    if (const char* f = std::getenv("TFSI_FAULT_ENGINE_STEP")) fault_step = std::atol(f);
    regroup_every_step = std::getenv("TFSI_TEST_REGROUP_EVERY_STEP") != nullptr;
  }
};

// What one step of the loop carries from stage to stage.
struct Step {
  long index = 0;            // steps taken before this one
  cpl::StepHeader fluid;     // the fluid's state at fluid.time and the step fluid.dt about to be taken
  bool stop = false;         // the fluid ended the run: no velocities in this message
  std::vector<double> body_forces;  // (32) summed per body, 3 per body (all ranks)
  double solid_power = 0;           // v . b_h V summed (A10)
  int pd_substeps = 0;
  bool regroup_here = false;        // this rank's bodies left their announced boxes
};

class CoupledRun {
 public:
  CoupledRun(const config::RunConfig& cfg, MPI_Comm app, MPI_Comm inter, bool restart)
      : cfg_(cfg), app_(app), link_(app, inter, cfg.coupling.timeout_s), restart_(restart),
        reaction_(cfg.coupling.internal_fluid, cfg.coupling.reaction_relaxation, cfg.coupling.reaction_time) {
    MPI_Comm_rank(app_, &rank_);
    MPI_Comm_size(app_, &size_);
  }

  int run() {
    start();
    while (true) {
      Step s = receive_fluid();                     // the fluid's velocity at t (or its stop)
      check_interrupt(s);                           // SIGINT / SIGTERM: ask the fluid to write and stop
      if (s.fluid.write_time > 0) checkpoint_if_due(s);  // OpenFOAM wrote t: a restart point of the job
      if (s.stop) return finish(s);
      check_time_step(s);
      check_domain(s);                              // every free particle still on the fluid mesh, or exited
      fluid_force(s);                               // I_f->s = F' o F (41) at the particles, (32)
      log_step(s);
      inject_fault(s);
      advance_solid(s);                             // prescribed motion, PD sub-cycles to t + dt
      check_solid(s);                               // sub-steps, finite and bounded motion, kinetic energy
      send_solid(s);                                // B' (40), B (37) to the fluid
      ++step_;
      output_->write(*scene_, detachment_, s.fluid.time + s.fluid.dt, step_);
      regroup_if_needed(s);
      report_progress(s);
    }
  }

 private:
  // ---- stages ---------------------------------------------------------------------------------------

  void start() {
    install_interrupt_handlers();
    handshake();
    const FluidBoundary boundary = link_.receive_boundary(wants_wall_faces());
    exit_boundary_ = ExitBoundary(boundary, cfg_);
    scene_ = std::make_unique<Scene>(cfg_, app_, hello_.start_time, boundary);
    announce_exits();
    reaction_.resize(scene_->solid().size());
    detachment_.reset(*scene_);
    checkpoints_ = std::make_unique<EngineCheckpoints>(app_, (fs::path(cfg_.run.output_dir) / "checkpoints").string(),
                                                       cfg_.run.name, cfg_.run.checkpoint_keep);
    std::vector<Box> restored_boxes;
    if (restart_) {
      EngineScalars scalars;
      step_ = checkpoints_->restore(hello_.start_time, state(scalars), restored_boxes);
      take(scalars);
    }
    first_step_ = step_;
    count_exits();
    open_output();
    regroup(restart_ ? &restored_boxes : nullptr);
    if (!restart_)
      output_->write(*scene_, detachment_, hello_.start_time, 0);
    else if (output_->last_file_time() < hello_.start_time - 1e-9 * std::max(1.0, std::fabs(hello_.start_time)))
      output_->write(*scene_, detachment_, hello_.start_time, step_, /*final_output=*/true);
    if (restart_) output_->write_exits(exits_);  // the table as of the checkpoint
    if (!scene_->anchors().empty() || !restart_) output_->write_anchors(*scene_, app_);
    progress_ = std::make_unique<Progress>(cfg_, first_step_, hello_.end_time);
    wall0_ = std::chrono::steady_clock::now();
  }

  void handshake() {
    cpl::EngineHello eh;
    eh.n_engine_ranks = size_;
    const auto& s = cfg_.forcing.sharpening;
    switch (s.type) {
      case config::SharpeningType::Power:
        eh.sharpening = cpl::Sharpening::power;
        eh.sharpening_parameter = s.exponent;
        break;
      case config::SharpeningType::Tanh:
        eh.sharpening = cpl::Sharpening::tanh;
        eh.sharpening_parameter = s.width;
        eh.sharpening_threshold = s.threshold;
        break;
      case config::SharpeningType::None: eh.sharpening = cpl::Sharpening::none; break;
    }
    eh.timeout_s = cfg_.coupling.timeout_s;
    eh.solid_force = cfg_.coupling.reaction_force ? cpl::SolidForce::reaction : cpl::SolidForce::slip;
    eh.g_max = cfg_.coupling.reaction_force ? 0.9 : 1 - 1e-6;  // see EngineHello::g_max
    bool all_static = !hooks_.regroup_every_step;
    for (const auto& b : cfg_.bodies) all_static = all_static && b.kind == config::BodyKind::Static;
    static_solid_ = all_static;
    eh.static_solid = static_solid_ ? 1 : 0;
    eh.wall_faces = wants_wall_faces() ? 1 : 0;
    std::snprintf(eh.run_name, sizeof eh.run_name, "%s", cfg_.run.name.c_str());
    hello_ = link_.exchange_hellos(eh);
    output_interval_ = cfg_.run.output_interval ? *cfg_.run.output_interval : hello_.write_interval;
    if (rank_ == 0)
      std::printf("[tfsi engine] run '%s': %d engine rank(s), %d fluid rank(s), case %s, t = [%g, %g] s, "
                  "dt = %g s, output every %g s\n",
                  cfg_.run.name.c_str(), size_, link_.fluid_ranks(), hello_.case_dir, hello_.start_time,
                  hello_.end_time, hello_.dt, output_interval_);
    if (rank_ == 0)
      std::printf("[tfsi engine] coupling waits: %s\n", cpl::wait_policy().description.c_str());
  }

  // A deformable body and a wall made of mesh patches: the fluid sends its wall faces at start-up.
  bool wants_wall_faces() const {
    bool deformable = false, patches = false;
    for (const auto& b : cfg_.bodies) deformable = deformable || b.kind == config::BodyKind::Deformable;
    for (const auto& w : cfg_.walls) patches = patches || !w.patches.empty();
    return deformable && patches;
  }

  Step receive_fluid() {
    CostSplit::Clock clock(cost_);
    Step s;
    s.index = step_;
    s.fluid = link_.receive_step(cells_);
    while (command(s.fluid) == cpl::Command::remesh) {  // the fluid's mesh changed while it solves its step
      clock.lap(CostSplit::wait);
      answer_remesh();
      clock.lap(CostSplit::transfer);
      s.fluid = link_.receive_step(cells_);
    }
    s.stop = command(s.fluid) == cpl::Command::stop;
    s.body_forces.assign(3 * cfg_.bodies.size(), 0.0);
    clock.lap(CostSplit::wait);  // the fluid's step (its solve and its side of the exchange)
    return s;
  }

  // The fluid's mesh changed (adaptive refinement, docs/refinement.md): regroup on its new cells and answer with the
  // solid fields of the particles as they are (at the end of the step the fluid is solving) on them.
  void answer_remesh() {
    regroup(nullptr, /*remesh=*/true);
    ++remeshes_;
    std::vector<std::vector<double>> sums;
    const SolidView& solid = scene_->solid();
    transfer_.solid_partial_sums(solid.x.data(), solid.v.data(), solid.size(), sums);  // B' (40), B (37)
    link_.send_solid(sums, false, stop_requested_);
  }

  // The fluid velocity at the particles and the force (32) on each body, from the velocities just received.
  void fluid_force(Step& s) {
    CostSplit::Clock clock(cost_);
    const SolidView& solid = scene_->solid();
    const std::size_t n = solid.size();
    target_.assign(3 * n, 0.0);
    transfer_.fluid_to_particles(link_.velocities(), solid.x.data(), n, target_.data());  // F' o F (41)
    const double dt = s.fluid.dt;
    if (cfg_.coupling.reaction_force) reaction_corrections(dt);
    const double scale = dt > 0 ? cfg_.fluid.rho / dt * std::pow(cfg_.particles.spacing, 3) : 0.0;
    std::vector<double> local = local_force_sums(target_.data(), solid.v.data(), solid.body.data(), n,
                                                 cfg_.bodies.size(), scale);
    std::vector<double> global(local.size());
    MPI_Allreduce(local.data(), global.data(), static_cast<int>(local.size()), MPI_DOUBLE, MPI_SUM, app_);
    std::copy(global.begin(), global.end() - 1, s.body_forces.begin());
    s.solid_power = global.back();
    clock.lap(CostSplit::transfer);  // F, F' (41) and the force (32)
  }

  // coupling.solid_force = reaction: the internal-fluid increment and the relaxation (fluid_force.hpp).
  void reaction_corrections(double dt) {
    const SolidView& solid = scene_->solid();
    std::vector<double> increment;
    std::vector<char> seen;
    reaction_.increments(solid.v.data(), increment, seen);
    if (reaction_.internal() == config::InternalFluid::Rigid) {
      // Collective on every step, also on a rank without particles.
      std::vector<RigidMoments> local = ReactionFilter::moments(solid.x.data(), solid.body.data(),
                                                                cfg_.bodies.size(), increment, seen);
      std::vector<RigidMoments> global(local.size());
      MPI_Allreduce(local.data()->data(), global.data()->data(), static_cast<int>(local.size()) * RigidMoments::size,
                    MPI_DOUBLE, MPI_SUM, app_);
      std::vector<RigidIncrement> fits(global.size());
      for (std::size_t b = 0; b < global.size(); ++b) fits[b] = rigid_fit(global[b]);
      ReactionFilter::project(solid.x.data(), solid.body.data(), fits, increment, seen);
    }
    reaction_.relax(solid.v.data(), increment, target_.data(), dt);
  }

  // Every free particle still on the fluid mesh, or gone through an exit patch: then it is taken out of the coupling
  // and recorded; a particle lost any other way (through a wall without anchors, or a body placed outside the mesh)
  // ends the run. Checked right after a regroup could have moved the active region, when the stencil is current, and
  // before the force (32) so that particles gone feel none.
  void check_domain(const Step& s) {
    CostSplit::Clock clock(cost_);
    const bool first = s.index == first_step_;
    if (scene_->all_static() && !first) return;  // nothing moves
    const SolidView& solid = scene_->solid();
    coverage_.resize(solid.size());
    transfer_.coverage(solid.x.data(), solid.size(), coverage_.data());
    check_rigid_bodies(s, first);
    if (!scene_->pd()) return;
    std::vector<char> keep(solid.size(), 1);
    std::vector<long> left_now(cfg_.bodies.size(), 0);
    fail_collectively(find_exits(s, keep, left_now), s.fluid.time, s.index);
    if (std::find(keep.begin(), keep.end(), 0) != keep.end()) {
      scene_->retire(keep);
      reaction_.keep(keep);
    }
    record_exits(left_now, s.fluid.time);
    clock.lap(CostSplit::other);
  }

  // The particles that left this step (keep[k] = 0, counted per body in left_now, recorded in exits_), or the
  // failure of one that did not leave through an exit patch.
  std::optional<GuardFailure> find_exits(const Step& s, std::vector<char>& keep, std::vector<long>& left_now) {
    const SolidView& solid = scene_->solid();
    const double d = cfg_.particles.spacing;
    const auto leave = [&](std::size_t k, int patch) {
      ExitRecord e;
      e.id = solid.id[k];
      e.body = solid.body[k];
      e.time = s.fluid.time;
      std::copy(&solid.x[3 * k], &solid.x[3 * k] + 3, e.x);
      std::copy(&solid.v[3 * k], &solid.v[3 * k] + 3, e.v);
      e.patch = patch;
      e.volume = d * d * d;
      exits_.push_back(e);
      keep[k] = 0;
      ++left_now[static_cast<std::size_t>(e.body)];
    };
    // A particle whose centre has crossed an exit patch has left: waiting until no voxel is under it would never
    // end, since the fluid velocity it is drawn to, F' (39), falls with the part of it still on the pMesh.
    for (std::size_t k = scene_->rigid_count(); k < solid.size(); ++k)
      if (coverage_[k] < 1.0 && scene_->is_free(k))
        if (const int patch = exit_boundary_.patch_beyond(&solid.x[3 * k], 0.0, d); patch >= 0) leave(k, patch);
    for (const std::size_t k : lost_particles(*scene_, coverage_, [this](const double* x) { return inside_some_cell(x); })) {
      if (!keep[k]) continue;
      const int patch = exit_boundary_.patch_left_through(&solid.x[3 * k], d);
      if (patch < 0)
        return lost_particle_failure(cfg_, solid, k, {s.index, s.fluid.time}, exit_boundary_.exit_patch_list());
      leave(k, patch);
    }
    return std::nullopt;
  }

  // Static and prescribed bodies: on the fluid mesh at the start and not filling all of it, and prescribed ones
  // staying on it (their motion could carry them out, where they would force nothing while reporting a force).
  void check_rigid_bodies(const Step& s, bool first) {
    const SolidView& solid = scene_->solid();
    const std::size_t nb = cfg_.bodies.size();
    std::vector<double> mine(nb, 0.0), covered(nb, 0.0);
    for (std::size_t k = 0; k < scene_->rigid_count(); ++k) mine[static_cast<std::size_t>(solid.body[k])] += coverage_[k];
    MPI_Allreduce(mine.data(), covered.data(), static_cast<int>(nb), MPI_DOUBLE, MPI_SUM, app_);
    const double vp = std::pow(cfg_.particles.spacing, 3);
    std::optional<GuardFailure> failure;
    for (std::size_t b = 0; b < nb && !failure; ++b) {
      const config::BodySpec& body = cfg_.bodies[b];
      if (body.kind == config::BodyKind::Deformable || (!first && body.kind == config::BodyKind::Static)) continue;
      const config::Aabb box = config::bounding_box(body.shape);
      char buf[640];
      if (covered[b] <= 0.0) {
        std::snprintf(buf, sizeof buf,
                      first ? "%s body '%s' overlaps no fluid cell at the start (t = %.9g s): its shape [%g, %g] x [%g, "
                              "%g] x [%g, %g] m lies outside the fluid mesh; check the shape against the mesh (tfsi check "
                              "CASE CONFIG)"
                            : "%s body '%s' has left the fluid mesh at t = %.9g s (its shape at the start: [%g, %g] x "
                              "[%g, %g] x [%g, %g] m): bodies[].motion carries it out; shorten the run or change the "
                              "motion",
                      config::to_string(body.kind).c_str(), body.name.c_str(), s.fluid.time, box.min[0], box.max[0],
                      box.min[1], box.max[1], box.min[2], box.max[2]);
        failure = GuardFailure{buf, 7};
      } else if (first && covered[b] * vp >= 0.999 * totals_.volume) {
        std::snprintf(buf, sizeof buf,
                      "%s body '%s' fills the whole fluid domain (%.4g of the mesh's %.4g m^3): no fluid is left to "
                      "flow; check its shape against the mesh",
                      config::to_string(body.kind).c_str(), body.name.c_str(), covered[b] * vp, totals_.volume);
        failure = GuardFailure{buf, 7};
      }
    }
    fail_collectively(failure, s.fluid.time, s.index);
  }

  void log_step(const Step& s) {
    CostSplit::Clock clock(cost_);
    if (rank_ == 0) {
      StepRow row;
      row.step = s.index;
      row.time = s.fluid.time;
      row.dt = s.stop ? 0.0 : s.fluid.dt;
      row.exchanged_cells = exchanged_total_;
      row.fluid_cells = totals_.cells;
      row.particles = scene_->global_particles();
      row.header = &s.fluid;
      row.body_forces = s.body_forces.data();
      row.solid_power = s.solid_power;
      row.pd_substeps = last_substeps_;
      row.max_damage = detachment_.max_damage;
      row.surface_damage = detachment_.clot_dg;
      csv_.write(cfg_, row);
    }
    clock.lap(CostSplit::other);
  }

  void inject_fault(const Step& s) const {
    if (hooks_.fault_step >= 0 && s.index == hooks_.fault_step)
      throw std::runtime_error("fault injected by TFSI_FAULT_ENGINE_STEP=" + std::to_string(hooks_.fault_step) +
                               " at step " + std::to_string(s.index) + ", t = " + std::to_string(s.fluid.time) + " s");
  }

  // From t to t + dt: prescribed motion (no PD solve), then the deformable bodies under the force (32) with
  // the fluid velocity at time t, times the ramp. The particle velocity in (32) is taken at every PD sub-step
  // and implicitly in (21) (pd::Model::set_drag): the explicit form, with v held at its value at t through the
  // sub-cycles, is unstable for rho_s near rho_f (added mass).
  void advance_solid(Step& s) {
    CostSplit::Clock clock(cost_);
    const double t = s.fluid.time, dt = s.fluid.dt;
    scene_->advance_prescribed(t, dt);
    clock.lap(CostSplit::other);
    const double coeff = dt > 0 ? cfg_.forcing.ramp.factor(t) * cfg_.fluid.rho / dt : 0.0;
    s.pd_substeps = last_substeps_ = scene_->advance_pd(target_.data(), coeff, dt);
    clock.lap(CostSplit::pd);
  }

  void check_solid(Step& s) {
    CostSplit::Clock clock(cost_);
    const StepStamp after{s.index + 1, s.fluid.time + s.fluid.dt};
    if (scene_->pd()) fail_collectively(check_substeps(cfg_, last_substeps_, hello_.dt, after), after.time, after.step);
    if (!scene_->all_static()) scene_->refresh();  // a static scene's particles never move
    detachment_.update(*scene_, after.time, app_);
    if (const auto f = check_motion(cfg_, scene_->solid(), after)) cpl::abort_job(side, f->message, f->code);
    if (scene_->pd()) {
      const double ke = scene_->pd()->kinetic_energy();  // collective: the same on every rank
      fail_collectively(ke_guard_.check(cfg_, ke, scene_->pd_mass(), after), after.time, after.step);
    }
    s.regroup_here = hooks_.regroup_every_step || !inside_announced();
    clock.lap(CostSplit::other);
  }

  void send_solid(const Step& s) {
    CostSplit::Clock clock(cost_);
    // Static scene: the fields of the first answer hold for the whole run (a changed mesh is answered when the fluid
    // reports it, receive_fluid); the fluid does not wait for more.
    if (!static_solid_ || s.index == first_step_) {
      const SolidView& solid = scene_->solid();
      std::vector<std::vector<double>> sums;
      transfer_.solid_partial_sums(solid.x.data(), solid.v.data(), solid.size(), sums);  // B' (40), B (37)
      link_.send_solid(sums, s.regroup_here, stop_requested_);
    }
    clock.lap(CostSplit::transfer);
  }

  void regroup_if_needed(const Step& s) {
    CostSplit::Clock clock(cost_);
    int here = s.regroup_here ? 1 : 0, any = 0;
    MPI_Allreduce(&here, &any, 1, MPI_INT, MPI_MAX, app_);
    if (any) regroup();
    clock.lap(CostSplit::transfer);
  }

  void report_progress(const Step& s) {
    if (rank_ != 0 || !progress_->due()) return;
    char pd_part[160] = "";
    if (scene_->pd())
      std::snprintf(pd_part, sizeof pd_part, "  PD sub-steps %d  max damage %.3f%s", last_substeps_,
                    detachment_.max_damage,
                    scene_->has_walls() ? ("  d_G " + std::to_string(detachment_.clot_dg).substr(0, 5)).c_str() : "");
    progress_->print(step_, s.fluid.time + s.fluid.dt, s.fluid.dt, exchanged_total_, s.fluid.solid_slip, pd_part);
  }

  int finish(const Step& s) {
    log_step(s);
    link_.acknowledge_stop();
    output_->write(*scene_, detachment_, s.fluid.time, step_, /*final_output=*/true);
    if (any_exits_) output_->write_exits(exits_);
    write_summary(s);
    if (rank_ == 0) {
      print_cost(cost_, step_ - first_step_, transfer_.total_stencil_builds());
      std::printf("[tfsi engine] stop received at t = %g s after %ld steps; output in %s\n", s.fluid.time, step_,
                  cfg_.run.output_dir.c_str());
      if (interrupted_)
        std::printf("[tfsi engine] the run was interrupted by %s at t = %g s; it can be continued with "
                    "tfsi run --restart\n", signal_name(interrupted_), s.fluid.time);
    }
    return interrupted_ ? 128 + interrupted_ : 0;
  }

  // SIGINT or SIGTERM on any engine rank (collective): the fluid is asked to end after its next step, which it
  // writes; the stop then carries OpenFOAM's write flag, and the engine checkpoints that instant whatever the
  // schedule. A static scene, whose steps the engine does not answer, cannot be asked: it ends when killed.
  void check_interrupt(const Step& s) {
    int mine = interrupt_signal(), any = 0;
    MPI_Allreduce(&mine, &any, 1, MPI_INT, MPI_MAX, app_);
    if (!any || interrupted_) return;
    interrupted_ = any;
    if (!stop_requested_) stopped_by_ = signal_name(any);
    stop_requested_ = true;
    if (rank_ == 0)
      std::printf("[tfsi engine] %s received at t = %g s: the fluid is asked to write and stop after its next step; "
                  "a final checkpoint follows\n", signal_name(any), s.fluid.time);
    std::fflush(stdout);
  }

  // The protocol's fixed step: the reaction force, the drag of (32) and the checkpoint times assume the step the
  // fluid announced (a deltaT edited while running, or adjustTimeStep, would break them).
  void check_time_step(const Step& s) {
    if (std::fabs(s.fluid.dt - hello_.dt) <= 1e-9 * hello_.dt) return;
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "the fluid's time step changed from %.9g s to %.9g s at t = %.9g s (adjustTimeStep, or deltaT edited "
                  "while the case runs): the coupling needs a fixed step; set adjustTimeStep no and keep deltaT",
                  hello_.dt, s.fluid.dt, s.fluid.time);
    fail_collectively(GuardFailure{buf, 3}, s.fluid.time, s.index);
  }

  // ---- helpers ----------------------------------------------------------------------------------------

  static cpl::Command command(const cpl::StepHeader& h) { return static_cast<cpl::Command>(static_cast<int>(h.command)); }

  void announce_exits() {
    if (rank_ != 0) return;
    const std::string list = exit_boundary_.exit_patch_list();
    std::printf("[tfsi engine] exits of the fluid domain: %s\n",
                list.empty() ? "none (a particle leaving the mesh ends the run)" : (list + " (" +
                std::to_string(exit_boundary_.exit_faces()) + " faces)").c_str());
    bool deformable = false;
    for (const auto& b : cfg_.bodies) deformable = deformable || b.kind == config::BodyKind::Deformable;
    if (cfg_.run.stop_when == config::StopWhen::BodiesLeft && (!deformable || list.empty()))
      std::printf("[tfsi engine] warning: run.stop_when: bodies_left cannot trigger (%s); the run ends at the "
                  "case's endTime\n",
                  !deformable ? "no deformable body" : "the fluid mesh has no exit patch");
  }

  // After a restart: the per-body counts of the particles gone, from this rank's records (collective).
  void count_exits() {
    std::vector<long> mine(cfg_.bodies.size(), 0);
    for (const ExitRecord& e : exits_) ++mine[static_cast<std::size_t>(e.body)];
    left_.assign(cfg_.bodies.size(), 0);
    MPI_Allreduce(mine.data(), left_.data(), static_cast<int>(mine.size()), MPI_LONG, MPI_SUM, app_);
    for (long n : left_) any_exits_ = any_exits_ || n > 0;
    update_stop_request(hello_.start_time);
  }

  // The exits of this step (this rank's count per body): the global tally, a line on rank 0, and with
  // run.stop_when bodies_left the request to end the run once every deformable body has gone (collective).
  void record_exits(const std::vector<long>& mine, double t) {
    std::vector<long> now(mine.size(), 0);
    MPI_Allreduce(mine.data(), now.data(), static_cast<int>(mine.size()), MPI_LONG, MPI_SUM, app_);
    for (std::size_t b = 0; b < now.size(); ++b) {
      if (now[b] == 0) continue;
      left_[b] += now[b];
      any_exits_ = true;
      if (rank_ == 0)
        std::printf("[tfsi engine] t = %.6g s: %ld particle(s) of body '%s' left the fluid domain (%ld of %ld gone)\n",
                    t, now[b], cfg_.bodies[b].name.c_str(), left_[b], scene_->free_particles()[b]);
    }
    update_stop_request(t);
  }

  void update_stop_request(double t) {
    if (cfg_.run.stop_when != config::StopWhen::BodiesLeft || stop_requested_) return;
    bool all_gone = false;
    for (std::size_t b = 0; b < left_.size(); ++b) {
      if (scene_->free_particles()[b] == 0) continue;
      all_gone = left_[b] == scene_->free_particles()[b];
      if (!all_gone) break;
    }
    if (!all_gone) return;
    stop_requested_ = true;
    stopped_by_ = "bodies_left";
    if (rank_ == 0)
      std::printf("[tfsi engine] every deformable body has left the fluid domain at t = %.6g s: the run ends after "
                  "the next step (run.stop_when: bodies_left)\n", t);
  }

  void checkpoint_if_due(const Step& s) {
    const double t = s.fluid.time;
    const bool disabled = cfg_.run.checkpoint_interval && *cfg_.run.checkpoint_interval <= 0;
    if (s.stop && interrupted_ && !disabled) {  // the final checkpoint of an interrupted run, when the fluid wrote
      EngineScalars scalars = scalars_now();
      checkpoints_->write(t, s.index, state(scalars));
      return;
    }
    const double interval = cfg_.run.checkpoint_interval ? *cfg_.run.checkpoint_interval : 0.0;
    if (cfg_.run.checkpoint_interval && interval <= 0) return;  // checkpoint_interval: 0 = none
    const double tol = 1e-9 * std::max(1.0, std::fabs(t));
    if (next_checkpoint_ < 0) next_checkpoint_ = hello_.start_time + interval;
    if (t < next_checkpoint_ - tol) return;
    if (interval > 0)
      while (next_checkpoint_ <= t + tol) next_checkpoint_ += interval;
    else
      next_checkpoint_ = t;  // every OpenFOAM write time
    EngineScalars scalars = scalars_now();
    checkpoints_->write(t, s.index, state(scalars));
  }

  EngineState state(EngineScalars& scalars) {
    return {*scene_, detachment_, reaction_, ke_guard_, announced_, exits_, scalars};
  }
  EngineScalars scalars_now() const {
    EngineScalars e;
    e.clot_detach_time = detachment_.clot_time;
    e.clot_surface_damage = detachment_.clot_dg;
    e.max_damage = detachment_.max_damage;
    e.next_output_time = output_ ? output_->next_time : 0;
    e.last_output_time = output_ ? output_->last_time : -1;
    e.regroups = regroups_;
    e.next_checkpoint_time = next_checkpoint_;
    e.last_pd_substeps = last_substeps_;
    return e;
  }
  void take(const EngineScalars& e) {
    detachment_.clot_time = e.clot_detach_time;
    detachment_.clot_dg = e.clot_surface_damage;
    detachment_.max_damage = e.max_damage;
    restored_next_output_ = e.next_output_time;
    restored_last_output_ = e.last_output_time;
    regroups_ = static_cast<int>(e.regroups);
    next_checkpoint_ = e.next_checkpoint_time;
    last_substeps_ = static_cast<int>(e.last_pd_substeps);
  }

  // Output folder, resolved config, the coupling CSV (kept open on rank 0) and the particle writer. On a
  // restart at the checkpoint's step the CSV keeps its rows before that step and the particle file its outputs
  // up to the restart time: both then read as if the run had never stopped.
  void open_output() {
    const fs::path dir(cfg_.run.output_dir);
    if (rank_ == 0) {
      std::error_code ec;
      fs::create_directories(dir, ec);
      if (ec) cpl::abort_job(side, "cannot create output folder " + dir.string() + ": " + ec.message(), 5);
      std::ofstream(dir / (cfg_.run.name + "_resolved.yaml")) << config::resolved_yaml(cfg_);
      // What a run killed while writing a checkpoint left half-written (restart never reads those:
      // list_checkpoints takes only complete *.h5 files); nothing of this run is being written yet.
      if (const int n = output::remove_interrupted_checkpoints(checkpoints_->dir(), cfg_.run.name))
        std::printf("[tfsi engine] removed %d interrupted checkpoint write(s) of an earlier run\n", n);
      try {
        csv_.open((dir / (cfg_.run.name + "_coupling.csv")).string(), cfg_, restart_, step_);
      } catch (const std::exception& e) {
        cpl::abort_job(side, e.what(), 5);
      }
    }
    MPI_Barrier(app_);
    output_ = std::make_unique<ParticleOutput>(app_, (dir / (cfg_.run.name + ".h5")).string());
    output_->set_interval(output_interval_);
    if (restart_) {
      output_->next_time = restored_next_output_;
      output_->last_time = restored_last_output_;
      output_->resume(hello_.start_time);
    }
  }

  void write_summary(const Step& s) {
    const std::vector<ExitRecord> all_exits = gather_exits(exits_, app_);
    const std::vector<Fragment> frags = fragments(*scene_, all_exits, app_);
    if (rank_ != 0) return;
    RunSummary r;
    r.run = cfg_.run.name;
    r.fluid_ranks = link_.fluid_ranks();
    r.engine_ranks = size_;
    r.fluid_cells = totals_.cells;
    r.fluid_volume = totals_.volume;
    r.exchanged_cells = exchanged_total_;
    r.particles = scene_->global_particles();
    r.steps = step_;
    r.end_time = s.fluid.time;
    r.regroups = regroups_;
    r.remeshes = remeshes_;
    r.solid_slip = s.fluid.solid_slip;
    r.solid_cells = s.fluid.solid_cells;
    r.outputs = output_->outputs_written();
    r.surface_damage = detachment_.clot_dg;
    r.detach_time = detachment_.clot_time;
    r.max_damage = detachment_.max_damage;
    r.cost = cost_;
    r.stopped_by = stopped_by_;
    r.exits_json = exits_json(all_exits, frags, cfg_, scene_->free_particles(), exit_boundary_);
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
    engine::write_summary((fs::path(cfg_.run.output_dir) / (cfg_.run.name + "_summary.json")).string(), r);
  }

  // Ends the job from every engine rank consistently: if any rank failed, all write a last particle output,
  // then the first failing rank aborts the whole job (both programs) with its message.
  void fail_collectively(const std::optional<GuardFailure>& failure, double t, long step) {
    int mine = failure ? rank_ : size_, first = size_;
    MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, app_);
    if (first == size_) return;
    int code = failure ? failure->code : 0;
    MPI_Bcast(&code, 1, MPI_INT, first, app_);
    output_->write(*scene_, detachment_, t, step, /*final_output=*/true);
    if (rank_ == 0) print_cost(cost_, step - first_step_, transfer_.total_stencil_builds());
    MPI_Barrier(app_);
    if (rank_ == first) cpl::abort_job(side, failure->message, code);
    MPI_Barrier(app_);  // the abort ends this rank too
    cpl::abort_job(side, "stopped by engine rank " + std::to_string(first), code);
  }

  // The box of each body's particles held by this rank, grown by `margin`; with ahead > 0, the box of the
  // particles' cuboids at x + v ahead (where they will be after `ahead` seconds at their present velocity).
  std::vector<Box> boxes_of_bodies(double margin, double ahead = 0.0) const {
    const SolidView& s = scene_->solid();
    if (ahead <= 0.0)
      return body_boxes(s.x.data(), s.body.data(), s.size(), cfg_.particles.spacing, margin, cfg_.bodies.size());
    std::vector<double> x(s.x.begin(), s.x.end());
    for (std::size_t k = 0; k < x.size(); ++k) x[k] += ahead * s.v[k];
    return body_boxes(x.data(), s.body.data(), s.size(), cfg_.particles.spacing, margin, cfg_.bodies.size());
  }

  // With refinement, how far ahead (in time) each body's region reaches: the fluid refines it before the body
  // arrives (RefinementSection::lead). 0 without refinement.
  double lead_time() const { return cfg_.refinement ? cfg_.refinement->lead(hello_.dt) : 0.0; }

  // The region announced for each body: its particles grown by the active margin, and with refinement also where
  // they will be a lead time ahead.
  std::vector<Box> active_boxes() const {
    std::vector<Box> boxes = boxes_of_bodies(cfg_.coupling.active_margin);
    if (lead_time() > 0.0) {
      const std::vector<Box> ahead = boxes_of_bodies(cfg_.coupling.active_margin, lead_time());
      for (std::size_t b = 0; b < boxes.size(); ++b) boxes[b] = merged(boxes[b], ahead[b]);
    }
    return boxes;
  }

  // Has every body stayed inside the box announced for it at the last regroup? With refinement, also its
  // position half a lead ahead: the region moves on while the fine cells still reach ahead of the body.
  bool inside_announced() const {
    std::vector<Box> now = boxes_of_bodies(0.0);
    if (lead_time() > 0.0) {
      const std::vector<Box> ahead = boxes_of_bodies(0.0, 0.5 * lead_time());
      for (std::size_t b = 0; b < now.size(); ++b) now[b] = merged(now[b], ahead[b]);
    }
    for (std::size_t b = 0; b < now.size(); ++b)
      if (!announced_[b].contains(now[b])) return false;
    return true;
  }

  static Box merged(const Box& a, const Box& b) {
    if (!a.valid) return b;
    if (!b.valid) return a;
    Box m = a;
    for (int k = 0; k < 3; ++k) {
      m.min[k] = std::min(a.min[k], b.min[k]);
      m.max[k] = std::max(a.max[k], b.max[k]);
    }
    return m;
  }

  // One active box per body held by this rank (particle cuboids grown by the margin): cells between bodies,
  // or inside a hollow body, are not exchanged. A restart re-announces the checkpoint's boxes.
  // remesh: the fluid's mesh changed (refinement every few steps): reported on the first few times only.
  void regroup(const std::vector<Box>* saved = nullptr, bool remesh = false) {
    if (saved && saved->size() == cfg_.bodies.size())
      announced_ = *saved;
    else
      announced_ = active_boxes();
    cells_ = link_.regroup(announced_, totals_);
    long exchanged = 0;
    for (const FluidCells& c : cells_) exchanged += static_cast<long>(c.size());
    MPI_Allreduce(&exchanged, &exchanged_total_, 1, MPI_LONG, MPI_SUM, app_);
    check_active_margin();
    transfer_.rebuild(cells_, cfg_.particles.spacing);
    ++regroups_;
    if (rank_ == 0 && remesh && remeshes_ < 3)
      std::printf("[tfsi engine] the fluid mesh changed (%ld%s): now %.0f cells; %ld overlap the active region\n",
                  remeshes_ + 1, remeshes_ == 2 ? ", later changes are not reported" : "", totals_.cells,
                  exchanged_total_);
    else if (rank_ == 0 && !remesh)
      std::printf("[tfsi engine] regroup %d: fluid mesh %.0f cells, volume %.10g m^3; %ld cells overlap the "
                  "active region; pMesh of rank 0: %zu voxels\n",
                  regroups_, totals_.cells, totals_.volume, exchanged_total_, transfer_.voxels());
  }

  // coupling.active_margin must be at least the size of the largest fluid cell that overlaps a body: the pMesh
  // voxels of such a cell's box are only complete (and B's denominator exact) if its neighbours were sent too.
  // Warns once, naming both sizes; the run goes on.
  void check_active_margin() {
    if (warned_margin_) return;
    const std::vector<Box> bodies = boxes_of_bodies(0.0);
    double largest = 0.0;
    for (const FluidCells& c : cells_)
      for (std::size_t i = 0; i < c.size(); ++i) {
        bool touches = false;
        for (const Box& b : bodies) {
          if (!b.valid) continue;
          bool in = true;
          for (int k = 0; k < 3; ++k) in = in && c.bb_max[3 * i + k] >= b.min[k] && c.bb_min[3 * i + k] <= b.max[k];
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

  // ---- state ------------------------------------------------------------------------------------------
  const config::RunConfig& cfg_;
  MPI_Comm app_;
  int rank_ = 0, size_ = 1;
  FluidLink link_;
  bool restart_ = false;
  TestHooks hooks_;
  cpl::FluidHello hello_;
  bool static_solid_ = false;          // every body static: only the first step is answered (EngineHello)
  double output_interval_ = -1;
  std::unique_ptr<Scene> scene_;
  ReactionFilter reaction_;
  Detachment detachment_;
  KineticEnergyGuard ke_guard_;
  PMeshTransfer transfer_;
  std::vector<FluidCells> cells_;      // the cells of the last regroup, per fluid rank
  std::vector<Box> announced_;         // this rank's active boxes of the last regroup
  MeshTotals totals_;
  long exchanged_total_ = 0;
  int regroups_ = 0;
  long remeshes_ = 0;                  // regroups because the fluid's mesh changed (adaptive refinement)
  std::vector<double> target_;         // the target of (32) at the coupled particles, 3 per particle
  ExitBoundary exit_boundary_;         // the fluid mesh's exit patches
  std::vector<ExitRecord> exits_;      // this rank's particles that left the fluid domain
  std::vector<long> left_;             // per body: particles gone (all ranks)
  bool any_exits_ = false;
  bool stop_requested_ = false;        // asked the fluid to end the run (bodies_left, or a signal)
  int interrupted_ = 0;                // SIGINT / SIGTERM received (all ranks agree)
  std::string stopped_by_ = "end_time";
  std::vector<double> coverage_;       // pMesh coverage of the coupled particles
  int last_substeps_ = 0;
  long step_ = 0, first_step_ = 0;     // steps taken; the first step of this run (a restart's checkpoint step)
  double next_checkpoint_ = -1;        // next checkpoint time (-1: not yet set)
  double restored_next_output_ = 0, restored_last_output_ = -1;  // restart: the output schedule
  std::unique_ptr<EngineCheckpoints> checkpoints_;
  std::unique_ptr<ParticleOutput> output_;
  CouplingCsv csv_;                    // rank 0
  std::unique_ptr<Progress> progress_;
  CostSplit cost_;
  std::chrono::steady_clock::time_point wall0_;
  bool warned_hole_ = false;           // a particle was found in a pMesh hole (warned once)
  bool warned_margin_ = false;         // coupling.active_margin below the largest cell at a body (warned once)
};

}  // namespace

int run_coupled(const config::RunConfig& cfg, MPI_Comm app, MPI_Comm inter, bool restart) {
  CoupledRun run(cfg, app, inter, restart);
  return run.run();
}

}  // namespace tfsi::engine
