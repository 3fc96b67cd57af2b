#include "tfsi/coupling/fluid_endpoint.hpp"

#include <algorithm>
#include <string>

namespace tfsi::coupling {

namespace {
const char* const side = "tfsi adapter";
}

FluidEndpoint::FluidEndpoint(MPI_Comm app, MPI_Comm inter, const FluidHello& hello) : app_(app), inter_(inter) {
  send_to_remote_leader(inter_, app_, &hello, sizeof hello, tag_hello, 600, "the engine (hello)");
  recv_from_remote_leader(inter_, app_, &engine_, sizeof engine_, tag_engine_hello, 600, "the engine's hello");
  if (engine_.version != protocol_version)
    abort_job(side, "protocol version mismatch: adapter " + std::to_string(protocol_version) + ", engine " +
                        std::to_string(engine_.version) + " (rebuild both with setup.sh)",
              3);
}

void FluidEndpoint::send_boundary(const std::vector<PatchRecord>& patches, const std::vector<double>& open_faces,
                                  const std::vector<double>& wall_triangles) {
  const std::int64_t count = static_cast<std::int64_t>(patches.size());
  send_to_remote_leader(inter_, app_, &count, sizeof count, tag_patches, timeout(), "the engine (patch count)");
  if (count > 0)
    send_to_remote_leader(inter_, app_, patches.data(), static_cast<int>(count * sizeof(PatchRecord)), tag_patches,
                          timeout(), "the engine (patch table)");
  const std::vector<std::vector<double>> sends(engine_ranks(), open_faces);
  send_all_sized(inter_, sends, tag_faces, timeout(), "the engine (boundary faces)");
  if (!wants_wall_faces()) return;
  const std::vector<std::vector<double>> walls(engine_ranks(), wall_triangles);
  send_all_sized(inter_, walls, tag_wall_faces, timeout(), "the engine (wall faces)");
}

void FluidEndpoint::regroup(const LocalCells& cells) {
  // Engine -> fluid: every engine rank's active boxes (count, then min and max of each).
  std::vector<std::vector<double>> boxes;
  recv_all_sized(inter_, boxes, tag_boxes, timeout(), "the engine's active boxes");
  // Fluid -> engine: totals of this rank's mesh, then the geometry of the cells in each rank's boxes.
  const int n_engine = engine_ranks();
  cell_lists_.assign(n_engine, {});
  std::vector<std::vector<double>> sends(n_engine);
  for (int e = 0; e < n_engine; ++e) {
    const std::vector<double>& b = boxes[e];
    const std::size_t n_boxes = static_cast<std::size_t>(b[0]);
    std::vector<long>& list = cell_lists_[e];
    for (std::size_t i = 0; i < cells.n; ++i) {
      const double* lo = cells.bb_min + 3 * i;
      const double* hi = cells.bb_max + 3 * i;
      for (std::size_t k = 0; k < n_boxes; ++k) {
        const double* q = &b[1 + 6 * k];  // min(3), max(3)
        if (lo[0] <= q[3] && lo[1] <= q[4] && lo[2] <= q[5] && hi[0] >= q[0] && hi[1] >= q[1] && hi[2] >= q[2]) {
          list.push_back(static_cast<long>(i));
          break;
        }
      }
    }
    std::vector<double>& s = sends[e];
    s.reserve(3 + geometry_stride * list.size());
    s.push_back(static_cast<double>(cells.n));
    s.push_back(cells.total_volume);
    s.push_back(static_cast<double>(list.size()));
    for (const long i : list) {
      const double* c = cells.centre + 3 * i;
      const double* lo = cells.bb_min + 3 * i;
      const double* hi = cells.bb_max + 3 * i;
      s.insert(s.end(), {c[0], c[1], c[2], cells.volume[i], lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]});
    }
  }
  send_all_sized(inter_, sends, tag_geometry, timeout(), "the engine (cell geometry)");
  regroup_next_ = false;
}

void FluidEndpoint::mark_exchanged(double* flag, std::size_t n, const int* owner, const int* neighbour,
                                   std::size_t n_faces) const {
  std::fill(flag, flag + n, 0.0);
  for (const std::vector<long>& list : cell_lists_)
    for (const long i : list)
      if (static_cast<std::size_t>(i) < n) flag[i] = refine_exchanged;
  for (std::size_t f = 0; f < n_faces; ++f) {
    double& a = flag[owner[f]];
    double& b = flag[neighbour[f]];
    if (a == refine_exchanged && b == 0.0) b = refine_keep;
    else if (b == refine_exchanged && a == 0.0) a = refine_keep;
  }
}

void FluidEndpoint::remesh(StepHeader h, const LocalCells& cells, SolidCellFields& out) {
  wait_pending();
  // The engine may be in a regroup phase it asked for in its last answer: answer it (on the new cells) first.
  if (regroup_next_) regroup(cells);
  h.command = static_cast<double>(Command::remesh);
  h.n_cells = 0;
  const auto head = h.pack();
  const std::vector<std::vector<double>> sends(engine_ranks(), std::vector<double>(head.begin(), head.end()));
  send_all(inter_, sends, tag_velocity, timeout(), "the engine (mesh changed)");
  regroup(cells);
  receive_solid(cells, out);
}

void FluidEndpoint::receive_solid(const LocalCells& cells, SolidCellFields& out) {
  const int n_engine = engine_ranks();
  std::vector<std::vector<double>> recvs(n_engine);
  for (int e = 0; e < n_engine; ++e) recvs[e].resize(header_size + solid_stride * cell_lists_[e].size());
  recv_all(inter_, recvs, tag_solid, timeout(), "the engine's solid fields");
  SolidSums sums(cells.n);
  for (int e = 0; e < n_engine; ++e) {
    const StepHeader r = StepHeader::unpack(recvs[e].data());
    if (r.regroup > 0) regroup_next_ = true;
    if (r.stop_request > 0) stop_requested_ = true;
    sums.add(cell_lists_[e].data(), cell_lists_[e].size(), recvs[e].data() + header_size);
  }
  out.alpha.resize(cells.n);
  out.us.resize(3 * cells.n);
  out.g.resize(cells.n);
  sums.finish(sharpening_law(engine_), out.alpha.data(), out.us.data(), out.g.data());
}

bool FluidEndpoint::exchange(StepHeader h, const double* u, const LocalCells& cells, SolidCellFields& out,
                             bool mesh_changed) {
  // An engine-requested regroup reads the current cells, so it serves a changed mesh as well; otherwise a changed
  // mesh not yet told is told now (its answer is overwritten by this step's, or kept by a static scene's).
  bool fresh = false;
  if (regroup_next_) {
    regroup(cells);
  } else if (mesh_changed) {
    remesh(h, cells, out);
    fresh = true;
  }
  const int n_engine = engine_ranks();
  std::vector<std::vector<double>> sends(n_engine);
  for (int e = 0; e < n_engine; ++e) {
    const std::vector<long>& list = cell_lists_[e];
    h.n_cells = static_cast<double>(list.size());
    const auto head = h.pack();
    std::vector<double>& s = sends[e];
    s.assign(head.begin(), head.end());
    s.reserve(header_size + velocity_stride * list.size());
    for (const long i : list) s.insert(s.end(), {u[3 * i], u[3 * i + 1], u[3 * i + 2]});
  }
  // Static scene (EngineHello::static_solid): the first answer holds for the whole run. The velocity still goes
  // to the engine for its force diagnostics, but the fluid waits neither for the engine's step nor for the
  // message to be taken: it stays in flight while the fluid solves the next step.
  if (engine_.static_solid == 1 && have_solid_) {
    wait_pending();  // the previous step's message, long delivered by now
    pending_sends_ = std::move(sends);
    pending_requests_ = post_all(inter_, pending_sends_, tag_velocity);
    return fresh;
  }
  send_all(inter_, sends, tag_velocity, timeout(), "the engine (velocity)");
  receive_solid(cells, out);
  have_solid_ = true;
  return true;
}

void FluidEndpoint::wait_pending() {
  if (pending_requests_.empty()) return;
  wait_all(pending_requests_, timeout(), "the engine to take the velocity");
  pending_requests_.clear();
  pending_sends_.clear();
}

void FluidEndpoint::stop(StepHeader h, const LocalCells& cells, bool mesh_changed) {
  wait_pending();
  // The engine regroups right after flagging it, also after the last step: answer that phase first.
  if (regroup_next_) {
    regroup(cells);
  } else if (mesh_changed) {
    SolidCellFields unused;
    remesh(h, cells, unused);
  }
  h.command = static_cast<double>(Command::stop);
  const auto head = h.pack();
  const int n_engine = engine_ranks();
  std::vector<std::vector<double>> sends(n_engine, std::vector<double>(head.begin(), head.end()));
  std::vector<std::vector<double>> recvs(n_engine, std::vector<double>(header_size));
  send_all(inter_, sends, tag_velocity, timeout(), "the engine (stop)");
  recv_all(inter_, recvs, tag_solid, timeout(), "the engine's stop acknowledgement");
}

}  // namespace tfsi::coupling
