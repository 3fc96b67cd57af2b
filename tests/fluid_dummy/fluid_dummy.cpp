// tfsi-fluid-dummy: a stand-in for the fluid program of a coupled job, like preCICE's solver dummies. It
// speaks the protocol through the same tfsi::coupling::FluidEndpoint as the OpenFOAM adapter, on a synthetic
// Cartesian mesh with a prescribed velocity field, so that the engine's loop (its guards, the reaction
// corrections, checkpoint/restart, regroups) runs under ctest without OpenFOAM:
//
//   mpirun -np F tfsi-fluid-dummy [options] : -np M tfsi-engine run CONFIG.yaml [--restart]
//
// The mesh is the box [--lo, --hi] with --cells nx ny nz cells, split along x into F slabs. Its boundary is the
// wall patch "walls", except the side named by --outlet (x-, x+, y-, y+, z- or z+), the open patch "outlet". The velocity is
// u = ramp(t) (--flow + --shear (z - lo_z) e_x), ramp(t) = min(1, t / --ramp). The fluid does not respond to the
// forcing; the forcing coefficient the engine's reaction velocity and diagnostics need is that of a row with
// A_P = 1/dt (c/V = g/(1 - g)/dt with g capped at the engine's g_max). Time runs from --start to --end in steps
// of --dt; every time that is a multiple of --write-interval after the start is flagged as written (the
// engine checkpoints there). With --state-dir the dummy writes, at those times, what OpenFOAM would write of the
// coupling's fields (alpha_s, U_s, g_s and the forcing coefficient) and reads them back when it starts from a
// time it wrote, so that a restarted job continues exactly like an uninterrupted one. With --remesh-every N the
// mesh changes before every N-th step, from the --cells grid to one twice as fine in every direction and back (as
// an adaptive refinement would: the engine is told, Command::remesh); the coupling's fields are carried over to
// the new cells by the old cell under each new centre (a restart always starts on the --cells grid).
#include "tfsi/coupling/cell_fields.hpp"
#include "tfsi/coupling/fluid_endpoint.hpp"
#include "tfsi/coupling/protocol.hpp"

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace cpl = tfsi::coupling;

namespace {

struct Options {
  double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
  long cells[3] = {10, 10, 10};
  double start = 0, end = 1, dt = 0.01, write_interval = 0;
  double flow[3] = {0, 0, 0};
  double shear = 0, ramp = 0;
  long fail_step = -1;
  long dt_change_step = -1;  // --dt-change STEP FACTOR: announce dt * FACTOR from that step on (a guard test)
  double dt_factor = 1;
  std::string state_dir;
  long remesh_every = 0;  // --remesh-every N: the mesh alternates between --cells and twice as fine every N steps
  int outlet_axis = -1, outlet_side = 0;  // --outlet: the open side of the box (axis, 0 = low / 1 = high)
};

[[noreturn]] void usage(const char* why) {
  std::fprintf(stderr,
               "tfsi-fluid-dummy: %s\nusage: tfsi-fluid-dummy [--lo x y z] [--hi x y z] [--cells nx ny nz] [--start T0] "
               "[--end T] [--dt DT] [--write-interval W] [--flow ux uy uz] [--shear S] [--ramp T] [--fail-step N]\n"
               "       [--outlet x-|x+|y-|y+|z-|z+] [--state-dir DIR] [--dt-change STEP FACTOR] [--remesh-every N]\n",
               why);
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  auto num = [&](int& i) {
    if (++i >= argc) usage((std::string("missing value after ") + argv[i - 1]).c_str());
    char* end = nullptr;
    const double v = std::strtod(argv[i], &end);
    if (*end) usage((std::string("not a number: ") + argv[i]).c_str());
    return v;
  };
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--lo") for (double& v : o.lo) v = num(i);
    else if (a == "--hi") for (double& v : o.hi) v = num(i);
    else if (a == "--cells") for (long& v : o.cells) v = static_cast<long>(num(i));
    else if (a == "--flow") for (double& v : o.flow) v = num(i);
    else if (a == "--start") o.start = num(i);
    else if (a == "--end") o.end = num(i);
    else if (a == "--dt") o.dt = num(i);
    else if (a == "--write-interval") o.write_interval = num(i);
    else if (a == "--shear") o.shear = num(i);
    else if (a == "--ramp") o.ramp = num(i);
    else if (a == "--fail-step") o.fail_step = static_cast<long>(num(i));
    else if (a == "--remesh-every") o.remesh_every = static_cast<long>(num(i));
    else if (a == "--dt-change") {
      o.dt_change_step = static_cast<long>(num(i));
      o.dt_factor = num(i);
    }
    else if (a == "--outlet") {
      if (++i >= argc) usage("missing value after --outlet");
      const std::string side = argv[i];
      if (side.size() != 2 || side[0] < 'x' || side[0] > 'z' || (side[1] != '-' && side[1] != '+'))
        usage(("--outlet: expected x-, x+, y-, y+, z- or z+, got " + side).c_str());
      o.outlet_axis = side[0] - 'x';
      o.outlet_side = side[1] == '+' ? 1 : 0;
    }
    else if (a == "--state-dir") {
      if (++i >= argc) usage("missing value after --state-dir");
      o.state_dir = argv[i];
    }
    else usage(("unknown option " + a).c_str());
  }
  if (!(o.dt > 0) || !(o.end > o.start)) usage("need --dt > 0 and --end > --start");
  return o;
}

// This rank's slab of the Cartesian mesh, as flat buffers.
struct Mesh {
  std::vector<double> centre, volume, bb_min, bb_max;
  cpl::LocalCells view() const {
    cpl::LocalCells c;
    c.n = volume.size();
    c.centre = centre.data();
    c.volume = volume.data();
    c.bb_min = bb_min.data();
    c.bb_max = bb_max.data();
    for (double v : volume) c.total_volume += v;
    return c;
  }
};

// The slab of the grid with factor * --cells cells (the slab boundaries are those of factor 1, so that a cell of
// one grid lies on the same rank as the cells of the other under it).
Mesh make_mesh(const Options& o, int rank, int ranks, long factor = 1) {
  Mesh m;
  double h[3];
  long n[3];
  for (int k = 0; k < 3; ++k) {
    n[k] = factor * o.cells[k];
    h[k] = (o.hi[k] - o.lo[k]) / n[k];
  }
  const long i0 = factor * (o.cells[0] * rank / ranks), i1 = factor * (o.cells[0] * (rank + 1) / ranks);
  for (long i = i0; i < i1; ++i)
    for (long j = 0; j < n[1]; ++j)
      for (long k = 0; k < n[2]; ++k) {
        const long ijk[3] = {i, j, k};
        for (int a = 0; a < 3; ++a) {
          const double lo = o.lo[a] + ijk[a] * h[a];
          m.bb_min.push_back(lo);
          m.bb_max.push_back(lo + h[a]);
          m.centre.push_back(lo + 0.5 * h[a]);
        }
        m.volume.push_back(h[0] * h[1] * h[2]);
      }
  return m;
}

// The patch table and this rank's faces of the outlet (face_stride doubles each).
void send_boundary(cpl::FluidEndpoint& endpoint, const Options& o, const Mesh& m) {
  std::vector<cpl::PatchRecord> table(1);
  std::snprintf(table[0].name, sizeof table[0].name, "walls");
  std::vector<double> faces;
  if (o.outlet_axis >= 0) {
    table.emplace_back();
    std::snprintf(table[1].name, sizeof table[1].name, "outlet");
    table[1].kind = cpl::PatchKind::open;
    const int a = o.outlet_axis;
    const double plane = o.outlet_side ? o.hi[a] : o.lo[a];
    for (std::size_t i = 0; i < m.volume.size(); ++i) {
      const double* lo = &m.bb_min[3 * i];
      const double* hi = &m.bb_max[3 * i];
      if (std::fabs((o.outlet_side ? hi[a] : lo[a]) - plane) > 1e-12 * std::max(1.0, std::fabs(plane))) continue;
      double c[3], n[3] = {0, 0, 0}, r2 = 0;
      for (int k = 0; k < 3; ++k) {
        c[k] = k == a ? plane : 0.5 * (lo[k] + hi[k]);
        if (k != a) r2 += 0.25 * (hi[k] - lo[k]) * (hi[k] - lo[k]);
      }
      n[a] = o.outlet_side ? 1.0 : -1.0;
      faces.insert(faces.end(), {1.0, c[0], c[1], c[2], n[0], n[1], n[2], std::sqrt(r2)});
    }
  }
  // The wall patch's faces (every boundary face of this rank's cells but the outlet's), two triangles each.
  std::vector<double> walls;
  if (endpoint.wants_wall_faces())
    for (std::size_t i = 0; i < m.volume.size(); ++i)
      for (int a = 0; a < 3; ++a)
        for (int side = 0; side < 2; ++side) {
          const double* lo = &m.bb_min[3 * i];
          const double* hi = &m.bb_max[3 * i];
          const double plane = side ? o.hi[a] : o.lo[a];
          if (std::fabs((side ? hi[a] : lo[a]) - plane) > 1e-12 * std::max(1.0, std::fabs(plane))) continue;
          if (a == o.outlet_axis && side == o.outlet_side) continue;
          const int b = (a + 1) % 3, c = (a + 2) % 3;
          double q[4][3];
          for (int k = 0; k < 4; ++k) {
            q[k][a] = plane;
            q[k][b] = (k == 1 || k == 2) ? hi[b] : lo[b];
            q[k][c] = (k >= 2) ? hi[c] : lo[c];
          }
          static constexpr int triangles[2][3] = {{0, 1, 2}, {0, 2, 3}};
          for (const auto& t : triangles) {
            walls.push_back(0.0);
            for (int k = 0; k < 3; ++k) walls.insert(walls.end(), q[t[k]], q[t[k]] + 3);
          }
        }
  endpoint.send_boundary(table, faces, walls);
}

// The fields a restart needs, per rank and write time (binary, this machine's doubles).
std::string state_path(const Options& o, int rank, double t) {
  char name[128];
  std::snprintf(name, sizeof name, "/state_%d_%.9g.bin", rank, t);
  return o.state_dir + name;
}

void write_state(const std::string& path, const cpl::SolidCellFields& s, const std::vector<double>& c) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) cpl::abort_job("tfsi fluid dummy", "cannot write " + path, 5);
  for (const std::vector<double>* v : {&s.alpha, &s.us, &s.g, &c}) std::fwrite(v->data(), sizeof(double), v->size(), f);
  std::fclose(f);
}

bool read_state(const std::string& path, cpl::SolidCellFields& s, std::vector<double>& c) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  bool ok = true;
  for (std::vector<double>* v : {&s.alpha, &s.us, &s.g, &c}) ok = ok && std::fread(v->data(), sizeof(double), v->size(), f) == v->size();
  std::fclose(f);
  if (!ok) cpl::abort_job("tfsi fluid dummy", "truncated state file " + path, 5);
  return true;
}

// The stand-in fluid of one rank: its slab of the mesh, the prescribed velocity and the coupling's fields.
class DummyFluid {
 public:
  DummyFluid(const Options& o, MPI_Comm app, cpl::FluidEndpoint& endpoint, int rank, int ranks)
      : o_(o), app_(app), endpoint_(endpoint), rank_(rank), ranks_(ranks), mesh_(make_mesh(o, rank, ranks)),
        cells_(mesh_.view()) {
    const std::size_t n = cells_.n;
    solid_.alpha.assign(n, 0.0);
    solid_.us.assign(3 * n, 0.0);
    solid_.g.assign(n, 0.0);
    u_.assign(3 * n, 0.0);
    c_.assign(n, 0.0);
    sent_.assign(3 * n, 0.0);
  }

  // Start-up: the boundary, the coupling fields of the start time if written there (a restart), the regroup.
  void start() {
    send_boundary(endpoint_, o_, mesh_);
    const bool restored = !o_.state_dir.empty() && read_state(state_path(o_, rank_, o_.start), solid_, c_);
    if (restored && rank_ == 0) std::printf("tfsi-fluid-dummy: read the coupling fields of t = %g s\n", o_.start);
    endpoint_.regroup(cells_);
    if (restored) {
      velocity_at(o_.start);
      forcing_ = measure();
    }
  }

  // The time loop, as OpenFOAM's: an exchange before each step, the stop at the end time or when asked.
  double run() {
    double t = o_.start;
    for (long index = 0;; ++index) {
      velocity_at(t);
      cpl::StepHeader h = header(index, t);
      if (t >= o_.end - 0.5 * o_.dt || endpoint_.stop_requested()) {
        if (endpoint_.stop_requested()) {  // written, as OpenFOAM's stopAt writeNow
          h.write_time = 1;
          save(t);
        }
        endpoint_.stop(h, cells_);
        return t;
      }
      if (index == o_.fail_step) cpl::abort_job("tfsi fluid dummy", "fault injected by --fail-step", 9);
      const bool remeshed = o_.remesh_every > 0 && index > 0 && index % o_.remesh_every == 0;
      if (remeshed) {
        remesh();
        velocity_at(t);
      }
      endpoint_.exchange(h, sent_velocity(), cells_, solid_, remeshed);
      solve();
      t += o_.dt;
    }
  }

 private:
  void velocity_at(double time) {
    const double ramp = o_.ramp > 0 ? std::min(1.0, time / o_.ramp) : 1.0;
    for (std::size_t i = 0; i < cells_.n; ++i) {
      const double z = mesh_.centre[3 * i + 2] - o_.lo[2];
      for (int k = 0; k < 3; ++k) u_[3 * i + k] = ramp * (o_.flow[k] + (k == 0 ? o_.shear * z : 0.0));
    }
  }

  // The other grid (factor 1 <-> 2); each new cell takes the coupling fields of the old cell under its centre.
  void remesh() {
    factor_ = factor_ == 1 ? 2 : 1;
    Mesh m = make_mesh(o_, rank_, ranks_, factor_);
    const std::size_t n = m.volume.size();
    cpl::SolidCellFields s;
    s.alpha.resize(n);
    s.us.resize(3 * n);
    s.g.resize(n);
    std::vector<double> c(n);
    const long old_factor = factor_ == 1 ? 2 : 1;
    long dims[3], i0 = old_factor * (o_.cells[0] * rank_ / ranks_);
    for (int k = 0; k < 3; ++k) dims[k] = old_factor * o_.cells[k];
    for (std::size_t i = 0; i < n; ++i) {
      long ijk[3];
      for (int k = 0; k < 3; ++k)
        ijk[k] = std::clamp(static_cast<long>((m.centre[3 * i + k] - o_.lo[k]) / (o_.hi[k] - o_.lo[k]) * dims[k]), 0L,
                            dims[k] - 1);
      const std::size_t old = static_cast<std::size_t>(((ijk[0] - i0) * dims[1] + ijk[1]) * dims[2] + ijk[2]);
      s.alpha[i] = solid_.alpha[old];
      s.g[i] = solid_.g[old];
      c[i] = c_[old];
      for (int k = 0; k < 3; ++k) s.us[3 * i + k] = solid_.us[3 * old + k];
    }
    mesh_ = std::move(m);
    cells_ = mesh_.view();
    solid_ = std::move(s);
    c_ = std::move(c);
    u_.assign(3 * n, 0.0);
    sent_.assign(3 * n, 0.0);
  }

  cpl::StepHeader header(long index, double t) {
    cpl::StepHeader h;
    h.time_index = static_cast<double>(index);
    h.time = t;
    h.dt = o_.dt_change_step >= 0 && index >= o_.dt_change_step ? o_.dt * o_.dt_factor : o_.dt;
    h.solid_slip = forcing_.slip;
    h.solid_cells = static_cast<double>(forcing_.solid_cells);
    for (int k = 0; k < 3; ++k) h.fluid_force[k] = forcing_.force[k];
    h.fluid_power = forcing_.power;
    h.solid_volume = forcing_.solid_volume;
    if (o_.write_interval > 0 && index > 0) {
      const double k = (t - o_.start) / o_.write_interval;
      h.write_time = std::fabs(k - std::round(k)) < 1e-6 ? 1 : 0;
      if (h.write_time) save(t);
    }
    return h;
  }

  // OpenFOAM names a time directory by the time rounded to its precision: so does the dummy.
  void save(double t) const {
    if (!o_.state_dir.empty()) write_state(state_path(o_, rank_, std::stod(std::to_string(t))), solid_, c_);
  }

  const double* sent_velocity() {
    if (!endpoint_.reaction_force()) return u_.data();
    cpl::reaction_velocity(cells_.n, u_.data(), solid_.us.data(), c_.data(), solid_.alpha.data(), o_.dt, sent_.data());
    return sent_.data();
  }

  // The "solve" of the step: the forcing coefficient of a row with A_P = 1/dt, and its diagnostics.
  void solve() {
    const double g_max = endpoint_.engine().g_max;
    for (std::size_t i = 0; i < cells_.n; ++i) {
      const double gi = std::min(solid_.g[i], g_max);
      c_[i] = gi > 0 ? cpl::forcing_coefficient(gi, 1.0 / o_.dt, mesh_.volume[i]) / mesh_.volume[i] : 0.0;
    }
    forcing_ = measure();
  }

  // The forcing's diagnostics over all fluid ranks (the header of the next step carries them).
  cpl::ForcingSums measure() const {
    const cpl::ForcingSums local = cpl::forcing_sums(cells_.n, u_.data(), solid_.us.data(), c_.data(),
                                                     solid_.alpha.data(), mesh_.volume.data());
    double sums[6] = {local.force[0], local.force[1], local.force[2], local.power, static_cast<double>(local.solid_cells),
                      local.solid_volume};
    double global[6];
    cpl::ForcingSums f;
    MPI_Allreduce(sums, global, 6, MPI_DOUBLE, MPI_SUM, app_);
    MPI_Allreduce(&local.slip, &f.slip, 1, MPI_DOUBLE, MPI_MAX, app_);
    for (int k = 0; k < 3; ++k) f.force[k] = global[k];
    f.power = global[3];
    f.solid_cells = static_cast<long>(global[4]);
    f.solid_volume = global[5];
    return f;
  }

  const Options& o_;
  MPI_Comm app_;
  cpl::FluidEndpoint& endpoint_;
  int rank_, ranks_;
  long factor_ = 1;  // the grid: --cells times this
  Mesh mesh_;
  cpl::LocalCells cells_;
  cpl::SolidCellFields solid_;
  std::vector<double> u_, c_, sent_;
  cpl::ForcingSums forcing_;
};

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  const Options o = parse(argc, argv);
  MPI_Comm app = cpl::split_app_world();
  MPI_Comm inter = cpl::connect(app, cpl::fluid_app);
  int rank = 0, ranks = 1;
  MPI_Comm_rank(app, &rank);
  MPI_Comm_size(app, &ranks);
  cpl::FluidHello hello;
  hello.n_fluid_ranks = ranks;
  hello.start_time = o.start;
  hello.end_time = o.end;
  hello.dt = o.dt;
  hello.write_interval = o.write_interval > 0 ? o.write_interval : -1;
  std::snprintf(hello.case_dir, sizeof hello.case_dir, "(fluid dummy)");
  cpl::FluidEndpoint endpoint(app, inter, hello);
  DummyFluid fluid(o, app, endpoint, rank, ranks);
  fluid.start();
  const double t = fluid.run();
  MPI_Comm_free(&inter);
  MPI_Comm_free(&app);
  MPI_Finalize();
  if (rank == 0) std::printf("tfsi-fluid-dummy: stopped cleanly at t = %g s\n", t);
  return 0;
}
