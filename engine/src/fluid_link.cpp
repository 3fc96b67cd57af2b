#include "fluid_link.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

namespace tfsi::engine {

namespace cpl = tfsi::coupling;

namespace {
const char* const side = "tfsi engine";
}

FluidLink::FluidLink(MPI_Comm app, MPI_Comm inter, double timeout_s) : app_(app), inter_(inter), timeout_(timeout_s) {
  MPI_Comm_remote_size(inter_, &n_fluid_);
}

cpl::FluidHello FluidLink::exchange_hellos(const cpl::EngineHello& mine) {
  cpl::FluidHello hello;
  cpl::recv_from_remote_leader(inter_, app_, &hello, sizeof hello, cpl::tag_hello, timeout_, "the fluid's hello");
  cpl::send_to_remote_leader(inter_, app_, &mine, sizeof mine, cpl::tag_engine_hello, timeout_,
                             "the fluid (engine hello)");
  if (hello.version != cpl::protocol_version)
    cpl::abort_job(side, "protocol version mismatch: engine " + std::to_string(cpl::protocol_version) +
                             ", adapter " + std::to_string(hello.version) + " (rebuild both with setup.sh)",
                   3);
  if (hello.n_fluid_ranks != n_fluid_)
    cpl::abort_job(side, "the fluid reports " + std::to_string(hello.n_fluid_ranks) +
                             " ranks but the intercommunicator has " + std::to_string(n_fluid_),
                   3);
  return hello;
}

std::vector<double> FluidBoundary::triangles_of(const std::vector<std::string>& names,
                                                std::vector<std::string>& unknown) const {
  std::vector<char> want(patch_names.size(), 0);
  for (const std::string& n : names) {
    const auto it = std::find(patch_names.begin(), patch_names.end(), n);
    const std::size_t p = static_cast<std::size_t>(it - patch_names.begin());
    if (it == patch_names.end() || patch_kinds[p] != cpl::PatchKind::wall)
      unknown.push_back(n);
    else
      want[p] = 1;
  }
  std::vector<double> out;
  for (std::size_t k = 0; k + cpl::triangle_stride <= wall_triangles.size(); k += cpl::triangle_stride) {
    const std::size_t p = static_cast<std::size_t>(wall_triangles[k]);
    if (p < want.size() && want[p])
      out.insert(out.end(), wall_triangles.begin() + static_cast<long>(k) + 1,
                 wall_triangles.begin() + static_cast<long>(k) + cpl::triangle_stride);
  }
  return out;
}

std::string FluidBoundary::wall_patch_list() const {
  std::string s;
  for (std::size_t p = 0; p < patch_names.size(); ++p)
    if (patch_kinds[p] == cpl::PatchKind::wall) s += (s.empty() ? "" : ", ") + patch_names[p];
  return s.empty() ? "none" : s;
}

FluidBoundary FluidLink::receive_boundary(bool with_wall_faces) {
  FluidBoundary b;
  std::int64_t count = 0;
  cpl::recv_from_remote_leader(inter_, app_, &count, sizeof count, cpl::tag_patches, timeout_, "the fluid's patch count");
  std::vector<cpl::PatchRecord> table(static_cast<std::size_t>(count));
  if (count > 0)
    cpl::recv_from_remote_leader(inter_, app_, table.data(), static_cast<int>(count * sizeof(cpl::PatchRecord)),
                                 cpl::tag_patches, timeout_, "the fluid's patch table");
  for (const cpl::PatchRecord& r : table) {
    b.patch_names.emplace_back(r.name, strnlen(r.name, sizeof r.name));
    b.patch_kinds.push_back(r.kind);
  }
  std::vector<std::vector<double>> faces;
  cpl::recv_all_sized(inter_, faces, cpl::tag_faces, timeout_, "the fluid's boundary faces");
  for (int f = 0; f < n_fluid_; ++f) {
    if (faces[f].size() % cpl::face_stride != 0)
      cpl::abort_job(side, "malformed boundary message from fluid rank " + std::to_string(f), 3);
    b.open_faces.insert(b.open_faces.end(), faces[f].begin(), faces[f].end());
  }
  if (!with_wall_faces) return b;
  std::vector<std::vector<double>> walls;
  cpl::recv_all_sized(inter_, walls, cpl::tag_wall_faces, timeout_, "the fluid's wall faces");
  for (int f = 0; f < n_fluid_; ++f) {
    if (walls[f].size() % cpl::triangle_stride != 0)
      cpl::abort_job(side, "malformed wall-face message from fluid rank " + std::to_string(f), 3);
    b.wall_triangles.insert(b.wall_triangles.end(), walls[f].begin(), walls[f].end());
  }
  return b;
}

std::vector<FluidCells> FluidLink::regroup(const std::vector<Box>& boxes, MeshTotals& totals) {
  std::vector<double> msg{0.0};  // count, then min and max of each box
  for (const Box& b : boxes) {
    if (!b.valid) continue;
    msg[0] += 1;
    msg.insert(msg.end(), {b.min[0], b.min[1], b.min[2], b.max[0], b.max[1], b.max[2]});
  }
  const std::vector<std::vector<double>> out(n_fluid_, msg);
  cpl::send_all_sized(inter_, out, cpl::tag_boxes, timeout_, "the fluid (active boxes)");
  std::vector<std::vector<double>> geo;
  cpl::recv_all_sized(inter_, geo, cpl::tag_geometry, timeout_, "the fluid's cell geometry");
  std::vector<FluidCells> cells(n_fluid_);
  totals = {};
  for (int f = 0; f < n_fluid_; ++f) {
    const std::vector<double>& g = geo[f];
    totals.cells += g[0];
    totals.volume += g[1];
    const std::size_t n = static_cast<std::size_t>(g[2]);
    if (g.size() != 3 + n * cpl::geometry_stride)
      cpl::abort_job(side, "malformed geometry message from fluid rank " + std::to_string(f), 3);
    FluidCells& c = cells[f];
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
  }
  return cells;
}

cpl::StepHeader FluidLink::receive_step(const std::vector<FluidCells>& cells) {
  velocity_msg_.assign(n_fluid_, {});
  for (int f = 0; f < n_fluid_; ++f)
    velocity_msg_[f].resize(cpl::header_size + cpl::velocity_stride * cells[f].size());
  // A stop message carries the header only: receive with the step size and accept a shorter message.
  std::vector<MPI_Request> req(n_fluid_);
  for (int f = 0; f < n_fluid_; ++f)
    MPI_Irecv(velocity_msg_[f].data(), static_cast<int>(velocity_msg_[f].size()), MPI_DOUBLE, f, cpl::tag_velocity,
              inter_, &req[f]);
  cpl::wait_all(req, timeout_, "the fluid's velocity");
  const cpl::StepHeader h = cpl::StepHeader::unpack(velocity_msg_[0].data());
  for (int f = 0; f < n_fluid_; ++f) {
    const cpl::StepHeader hf = cpl::StepHeader::unpack(velocity_msg_[f].data());
    if (hf.command != h.command || hf.time_index != h.time_index)
      cpl::abort_job(side, "fluid ranks disagree on the step (rank 0 vs rank " + std::to_string(f) + ")", 3);
    for (double v : velocity_msg_[f])
      if (!std::isfinite(v))
        cpl::abort_job(side, "non-finite fluid velocity received from fluid rank " + std::to_string(f) +
                                 " at t = " + std::to_string(h.time) + " s",
                       6);
  }
  return h;
}

std::vector<const double*> FluidLink::velocities() const {
  std::vector<const double*> u(n_fluid_);
  for (int f = 0; f < n_fluid_; ++f) u[f] = velocity_msg_[f].data() + cpl::header_size;
  return u;
}

void FluidLink::send_solid(const std::vector<std::vector<double>>& sums, bool regroup_next, bool stop_request) {
  std::vector<std::vector<double>> out(n_fluid_);
  for (int f = 0; f < n_fluid_; ++f) {
    cpl::StepHeader h;
    h.regroup = regroup_next ? 1 : 0;
    h.stop_request = stop_request ? 1 : 0;
    h.n_cells = static_cast<double>(sums[f].size() / cpl::solid_stride);
    const auto head = h.pack();
    out[f].assign(head.begin(), head.end());
    out[f].insert(out[f].end(), sums[f].begin(), sums[f].end());
  }
  cpl::send_all(inter_, out, cpl::tag_solid, timeout_, "the fluid (solid fields)");
}

void FluidLink::acknowledge_stop() {
  cpl::StepHeader h;
  h.command = static_cast<double>(cpl::Command::stop);
  const auto head = h.pack();
  const std::vector<std::vector<double>> out(n_fluid_, std::vector<double>(head.begin(), head.end()));
  cpl::send_all(inter_, out, cpl::tag_solid, timeout_, "the fluid (stop acknowledgement)");
}

}  // namespace tfsi::engine
