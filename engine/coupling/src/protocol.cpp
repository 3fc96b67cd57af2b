#include "tfsi/coupling/protocol.hpp"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include <sched.h>
#include <unistd.h>

namespace tfsi::coupling {

namespace {
// How a waiting side waits (wait_all): spin while every rank of the job on this node has a core of its own,
// else back off with sleeps of at most cap_us microseconds. Set once by connect().
WaitPolicy policy{1000, "sleeps of up to 1000 us (before connect)"};

// Ranks of the job on this node, from the launcher's environment (no collective call, so a program of
// another build cannot hang on it): Open MPI's OMPI_COMM_WORLD_LOCAL_SIZE, Slurm's SLURM_STEP_TASKS_PER_NODE /
// SLURM_TASKS_PER_NODE (their first count), else the whole world (one node).
int ranks_on_this_node() {
  for (const char* name : {"OMPI_COMM_WORLD_LOCAL_SIZE", "SLURM_STEP_TASKS_PER_NODE", "SLURM_TASKS_PER_NODE"})
    if (const char* v = std::getenv(name))
      if (const int n = std::atoi(v); n > 0) return n;
  int world = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &world);
  return world;
}
}  // namespace

std::array<double, header_size> StepHeader::pack() const {
  return {command, time_index, time, dt, regroup, n_cells, solid_slip, solid_cells,
          fluid_force[0], fluid_force[1], fluid_force[2], fluid_power, write_time, stop_request, solid_volume};
}

StepHeader StepHeader::unpack(const double* p) {
  StepHeader h;
  h.command = p[0];
  h.time_index = p[1];
  h.time = p[2];
  h.dt = p[3];
  h.regroup = p[4];
  h.n_cells = p[5];
  h.solid_slip = p[6];
  h.solid_cells = p[7];
  for (int k = 0; k < 3; ++k) h.fluid_force[k] = p[8 + k];
  h.fluid_power = p[11];
  h.write_time = p[12];
  h.stop_request = p[13];
  h.solid_volume = p[14];
  return h;
}

const WaitPolicy& wait_policy() { return policy; }

WaitPolicy choose_wait_policy(int ranks_on_node, int cores_on_node, const char* cap_env) {
  WaitPolicy p;
  char buf[160];
  if (cap_env && *cap_env) {
    p.cap_us = std::max(0L, std::atol(cap_env));
    std::snprintf(buf, sizeof buf, "%s (TFSI_WAIT_SLEEP_CAP_US=%s)", p.spin() ? "spin" : "sleeps", cap_env);
  } else {
    p.cap_us = ranks_on_node <= cores_on_node ? 0 : 1000;
    std::snprintf(buf, sizeof buf, "%s (%d ranks of the job on the %d cores of this node)",
                  p.spin() ? "spin, yielding to other work" : "back off with sleeps of up to 1 ms", ranks_on_node,
                  cores_on_node);
  }
  p.description = buf;
  return p;
}

MPI_Comm split_app_world() {
  int* appnum = nullptr;
  int found = 0, rank = 0;
  MPI_Comm_get_attr(MPI_COMM_WORLD, MPI_APPNUM, &appnum, &found);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  // Launchers without MPMD application contexts (srun --multi-prog, one mpirun of a wrapper) set
  // TFSI_APPNUM per rank instead; it wins over MPI_APPNUM (docs/cluster.md).
  int colour = found ? *appnum : 0;
  if (const char* env = std::getenv("TFSI_APPNUM")) colour = std::atoi(env);
  MPI_Comm app = MPI_COMM_NULL;
  MPI_Comm_split(MPI_COMM_WORLD, colour, rank, &app);
  return app;
}

MPI_Comm connect(MPI_Comm app_comm, int my_app) {
  // World rank of each app's leader: one MIN-reduction over the real world, the same call on both sides.
  int world_rank = 0, app_rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &world_rank);
  MPI_Comm_rank(app_comm, &app_rank);
  int leaders[2] = {INT_MAX, INT_MAX};
  if (app_rank == 0 && (my_app == fluid_app || my_app == engine_app)) leaders[my_app] = world_rank;
  int global[2];
  MPI_Allreduce(leaders, global, 2, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  if (global[0] == INT_MAX || global[1] == INT_MAX) {
    abort_job(my_app == fluid_app ? "tfsi adapter" : "tfsi engine",
              "the MPMD job lacks a fluid or an engine program: launch it as "
              "`mpirun -np N pimpleFoam ... : -np M tfsi-engine run.yaml` (see `tfsi run --help`)",
              3);
  }
  policy = choose_wait_policy(ranks_on_this_node(), static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN)),
                              std::getenv("TFSI_WAIT_SLEEP_CAP_US"));
  const int remote_leader = global[my_app == fluid_app ? engine_app : fluid_app];
  MPI_Comm inter = MPI_COMM_NULL;
  MPI_Intercomm_create(app_comm, 0, MPI_COMM_WORLD, remote_leader, 4242, &inter);
  return inter;
}

void wait_all(std::vector<MPI_Request>& requests, double timeout_s, const std::string& what) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  int done = 0;
  auto pause = std::chrono::microseconds(1);
  while (true) {
    MPI_Testall(static_cast<int>(requests.size()), requests.data(), &done, MPI_STATUSES_IGNORE);
    if (done) return;
    const double waited = std::chrono::duration<double>(clock::now() - start).count();
    if (waited > timeout_s) {
      char buf[256];
      std::snprintf(buf, sizeof buf, "timed out after %.0f s waiting for %s (coupling.timeout_s)",
                    timeout_s, what.c_str());
      abort_job("tfsi", buf, 4);
    }
    // Spinning: the core is this rank's own; sched_yield hands it to any other runnable work on it.
    // Backing off (more ranks than cores): spin briefly, then sleep so an idle side does not steal a core from
    // a working one; sleeps double up to 1 % of the time waited so far (at most cap_us), so waking late adds at
    // most about 1 % to any wait.
    if (policy.spin()) {
      sched_yield();
    } else if (waited > 1e-3) {
      std::this_thread::sleep_for(pause);
      const auto cap = std::min(std::chrono::microseconds(policy.cap_us),
                                std::chrono::microseconds(static_cast<long>(1e4 * waited)));
      pause = std::min(2 * pause, std::max(cap, std::chrono::microseconds(1)));
    }
  }
}

namespace {
int remote_size(MPI_Comm inter) {
  int remote = 0;
  MPI_Comm_remote_size(inter, &remote);
  return remote;
}
}  // namespace

std::vector<MPI_Request> post_all(MPI_Comm inter, const std::vector<std::vector<double>>& sends, int tag) {
  const int remote = remote_size(inter);
  std::vector<MPI_Request> req(remote);
  for (int p = 0; p < remote; ++p)
    MPI_Isend(sends[p].data(), static_cast<int>(sends[p].size()), MPI_DOUBLE, p, tag, inter, &req[p]);
  return req;
}

void send_all(MPI_Comm inter, const std::vector<std::vector<double>>& sends, int tag, double timeout_s,
              const std::string& what) {
  std::vector<MPI_Request> req = post_all(inter, sends, tag);
  wait_all(req, timeout_s, what);
}

void recv_all(MPI_Comm inter, std::vector<std::vector<double>>& recvs, int tag, double timeout_s,
              const std::string& what) {
  const int remote = remote_size(inter);
  std::vector<MPI_Request> req(remote);
  for (int p = 0; p < remote; ++p)
    MPI_Irecv(recvs[p].data(), static_cast<int>(recvs[p].size()), MPI_DOUBLE, p, tag, inter, &req[p]);
  wait_all(req, timeout_s, what);
}

void send_all_sized(MPI_Comm inter, const std::vector<std::vector<double>>& sends, int tag,
                    double timeout_s, const std::string& what) {
  const int remote = remote_size(inter);
  std::vector<std::vector<double>> counts(remote);
  for (int p = 0; p < remote; ++p) counts[p] = {static_cast<double>(sends[p].size())};
  send_all(inter, counts, tag + 1000, timeout_s, what + " (lengths)");
  send_all(inter, sends, tag, timeout_s, what);
}

void recv_all_sized(MPI_Comm inter, std::vector<std::vector<double>>& recvs, int tag, double timeout_s,
                    const std::string& what) {
  const int remote = remote_size(inter);
  std::vector<std::vector<double>> counts(remote, std::vector<double>(1));
  recv_all(inter, counts, tag + 1000, timeout_s, what + " (lengths)");
  recvs.assign(remote, {});
  for (int p = 0; p < remote; ++p) recvs[p].resize(static_cast<std::size_t>(counts[p][0]));
  recv_all(inter, recvs, tag, timeout_s, what);
}

void send_to_remote_leader(MPI_Comm inter, MPI_Comm app, const void* data, int bytes, int tag,
                           double timeout_s, const std::string& what) {
  int rank = 0;
  MPI_Comm_rank(app, &rank);
  if (rank != 0) return;
  std::vector<MPI_Request> req(1);
  MPI_Isend(data, bytes, MPI_BYTE, 0, tag, inter, &req[0]);
  wait_all(req, timeout_s, what);
}

void recv_from_remote_leader(MPI_Comm inter, MPI_Comm app, void* data, int bytes, int tag,
                             double timeout_s, const std::string& what) {
  int rank = 0;
  MPI_Comm_rank(app, &rank);
  if (rank == 0) {
    std::vector<MPI_Request> req(1);
    MPI_Irecv(data, bytes, MPI_BYTE, 0, tag, inter, &req[0]);
    wait_all(req, timeout_s, what);
  }
  MPI_Bcast(data, bytes, MPI_BYTE, 0, app);
}

void abort_job(const std::string& side, const std::string& message, int code) {
  std::fprintf(stderr, "\n[%s] FATAL: %s\n", side.c_str(), message.c_str());
  std::fflush(stderr);
  std::fflush(stdout);
  MPI_Abort(MPI_COMM_WORLD, code);
  std::_Exit(code);
}

}  // namespace tfsi::coupling
