// Table 2 of the paper on this machine: weight construction t_w and one application of F and B
// for a CFD mesh mapped to a ~1,000,000-voxel pMesh on one core, beside a memory copy that moves the
// same number of bytes (read + write) as each operator.
//   tfsi_interp_bench CASE_DIR [N_pMesh = 1000000] [repeats = 5]
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "polymesh_reader.hpp"
#include "tfsi/interp/interp.hpp"

using namespace tfsi::interp;
using Clock = std::chrono::steady_clock;

namespace {

double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// The machine is shared: other jobs preempt this one in the middle of a 5-50 ms kernel. Timings are
// therefore the best over the repeats of this thread's CPU time (CLOCK_THREAD_CPUTIME_ID), which leaves out
// the time spent descheduled but keeps cache and memory-bandwidth contention. TFSI_BENCH_WALL=1 uses
// wall-clock time instead.
double now_s() {
  static const bool wall = std::getenv("TFSI_BENCH_WALL") != nullptr;
  if (wall) return std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

template <class Fn>
double best_of(int repeats, Fn&& fn) {
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    const double t0 = now_s();
    fn();
    best = std::min(best, now_s() - t0);
  }
  return best;
}

// A memcpy of bytes/2 from one buffer to another: it reads and writes `bytes` in all.
struct Copy {
  std::vector<char> a, b;
  explicit Copy(std::size_t bytes) : a(bytes / 2, 1), b(bytes / 2, 0) { run(); }
  void run() {
    static volatile char sink = 0;
    std::memcpy(b.data(), a.data(), a.size());
    sink = sink + b[b.size() / 2];
  }
};

// An operator and the copy of its bytes, timed alternately (op, copy, op, copy, ...) so that both see
// the same load of the shared machine; the best of each.
struct Paired {
  double op = 1e300, copy = 1e300;
};
template <class Fn>
Paired paired(int repeats, std::size_t bytes, Fn&& fn) {
  Copy c(bytes);
  Paired p;
  fn();  // warm up
  for (int r = 0; r < std::max(repeats, 10); ++r) {
    double t0 = now_s();
    fn();
    p.op = std::min(p.op, now_s() - t0);
    t0 = now_s();
    c.run();
    p.copy = std::min(p.copy, now_s() - t0);
  }
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s CASE_DIR [N_pMesh] [repeats]\n", argv[0]);
    return 2;
  }
  const double target = argc > 2 ? std::atof(argv[2]) : 1e6;
  const int repeats = argc > 3 ? std::atoi(argv[3]) : 5;

  const auto t_read0 = Clock::now();
  const auto mesh = tfsi::polymesh::read_polymesh(argv[1]);
  const auto geo = tfsi::polymesh::cell_geometry(mesh);
  const double t_read = seconds(t_read0, Clock::now());
  const CellsView cells = geo.view();
  const CellStats st = cell_stats(cells);
  const double vbox = (st.hi[0] - st.lo[0]) * (st.hi[1] - st.lo[1]) * (st.hi[2] - st.lo[2]);
  const Lattice lattice = make_lattice(st.lo, st.hi, std::cbrt(vbox / target), true);

  // Weight construction (one-time cost): pMesh voxelisation, then the CSR weights both ways.
  PMesh pm;
  MeshWeights w;
  double t_pmesh = 1e300, t_weights = 1e300;
  for (int r = 0; r < std::max(1, (repeats + 1) / 2); ++r) {
    const double t0 = now_s();
    pm = build_pmesh(lattice, cells);
    const double t1 = now_s();
    w = build_weights(pm, cells);
    const double t2 = now_s();
    t_pmesh = std::min(t_pmesh, t1 - t0);
    t_weights = std::min(t_weights, t2 - t1);
  }

  std::string name = argv[1];
  while (!name.empty() && name.back() == '/') name.pop_back();
  name = name.substr(name.find_last_of('/') + 1);
  std::printf("%-8s N_CFD %zu  N_faces %zu  N_pMesh %d  nnz %lld  (mesh read %.2f s)\n", name.c_str(), cells.n,
              mesh.n_faces(), pm.size(), static_cast<long long>(w.nnz()), t_read);
  std::printf("%-8s SIMD kernels for 3 components: %s\n", name.c_str(), simd_kernels() ? "AVX2+FMA" : "off");
  std::printf("%-8s t_pmesh %.3f s  t_w %.3f s  t_pmesh+t_w %.3f s\n", name.c_str(), t_pmesh, t_weights,
              t_pmesh + t_weights);

  // tf: apply_F as built (its scalar form chosen by WeightOptions::ScalarF::automatic); tf_gather and
  // tf_scatter: the scalar F forced to each form (same weights, same result to round-off).
  struct Op { double tf = 0, cf = 0, tb = 0, cb = 0, tf_gather = 0, tf_scatter = 0; };
  auto time_ops = [&](MeshWeights& ww, const char* label) {
    Op scalar;
    for (int ncomp : {1, 3}) {
      std::vector<double> phi(cells.n * std::size_t(ncomp)), psi(std::size_t(pm.size()) * std::size_t(ncomp));
      for (std::size_t i = 0; i < phi.size(); ++i) phi[i] = double(i % 97) * 0.01;
      const std::size_t nnz = std::size_t(ww.nnz());
      // Bytes streamed: row pointers, column indices, weights, input field (once), output field.
      const std::size_t fields = 8 * std::size_t(ncomp) * (cells.n + std::size_t(pm.size()));
      const std::size_t bytes_f = 8 * (std::size_t(pm.size()) + 1) + 12 * nnz + fields;
      const std::size_t bytes_b = 8 * (cells.n + 1) + 12 * nnz + fields;
      const Paired pf = paired(repeats, bytes_f, [&] { apply_F(ww, phi.data(), ncomp, psi.data()); });
      const Paired pb = paired(repeats, bytes_b, [&] { apply_B(ww, psi.data(), ncomp, phi.data()); });
      const double tf = pf.op, cf = pf.copy, tb = pb.op, cb = pb.copy;
      std::printf("%-8s %-8s ncomp %d  t_f %.4f s (copy %.4f s, ratio %.2f)  t_b %.4f s (copy %.4f s, ratio %.2f)  [%.0f, %.0f MB]\n",
                  name.c_str(), label, ncomp, tf, cf, tf / cf, tb, cb, tb / cb, double(bytes_f) * 1e-6,
                  double(bytes_b) * 1e-6);
      if (ncomp == 3 && simd_kernels()) {
        // The same vector F and B with the portable loops (the SIMD kernel switched off), same run.
        set_simd_kernels(false);
        const Paired qf = paired(repeats, bytes_f, [&] { apply_F(ww, phi.data(), ncomp, psi.data()); });
        const Paired qb = paired(repeats, bytes_b, [&] { apply_B(ww, psi.data(), ncomp, phi.data()); });
        set_simd_kernels(true);
        std::printf("%-8s %-8s ncomp 3  portable loops (no SIMD): t_f %.4f s (ratio %.2f)  t_b %.4f s (ratio %.2f)\n",
                    name.c_str(), label, qf.op, qf.op / qf.copy, qb.op, qb.op / qb.copy);
      }
      if (ncomp == 1) {
        scalar = Op{tf, cf, tb, cb, 0, 0};
        const bool as_built = ww.scalar_F_by_scatter;
        ww.scalar_F_by_scatter = false;
        const Paired g = paired(repeats, bytes_f, [&] { apply_F(ww, phi.data(), 1, psi.data()); });
        ww.scalar_F_by_scatter = true;
        const Paired sc = paired(repeats, bytes_f, [&] { apply_F(ww, phi.data(), 1, psi.data()); });
        ww.scalar_F_by_scatter = as_built;
        scalar.tf_gather = g.op / g.copy * cf;  // expressed against this row's copy time
        scalar.tf_scatter = sc.op / sc.copy * cf;
        std::printf("%-8s %-8s ncomp 1  scalar F by voxel rows (gather) %.4f s (ratio %.2f), by cell rows (slab scatter) "
                    "%.4f s (ratio %.2f); as built: %s\n",
                    name.c_str(), label, g.op, g.op / g.copy, sc.op, sc.op / sc.copy, as_built ? "scatter" : "gather");
      }
    }
    return scalar;
  };
  const Op native = time_ops(w, "native");
  Op sorted;
  // The same cells renumbered in lattice order (spatial_order), as the engine can do when it
  // assembles the flat cell list.
  {
    const auto order = spatial_order(lattice, cells);
    tfsi::polymesh::CellGeometry g2;
    g2.centre.resize(3 * cells.n);
    g2.bbox_min.resize(3 * cells.n);
    g2.bbox_max.resize(3 * cells.n);
    g2.volume.resize(cells.n);
    for (std::size_t k = 0; k < cells.n; ++k) {
      const std::size_t c = std::size_t(order[k]);
      g2.volume[k] = geo.volume[c];
      for (std::size_t a = 0; a < 3; ++a) {
        g2.centre[3 * k + a] = geo.centre[3 * c + a];
        g2.bbox_min[3 * k + a] = geo.bbox_min[3 * c + a];
        g2.bbox_max[3 * k + a] = geo.bbox_max[3 * c + a];
      }
    }
    MeshWeights w2 = build_weights(pm, g2.view());
    sorted = time_ops(w2, "sorted");
  }
  // Two engine ranks, each owning half of the lattice along x and receiving the cells whose bounding
  // boxes overlap its half (section 9 of docs/interp.md). Each rank's work is timed alone on this core;
  // the parallel time is the larger of the two (an emulation: no MPI here).
  double r2_build = 0.0, r2_f = 0.0, r2_b = 0.0;
  {
    const index_t cut = lattice.n[0] / 2;
    for (int r = 0; r < 2; ++r) {
      const double x0 = lattice.origin[0] + (r == 0 ? 0 : cut) * lattice.h[0];
      const double x1 = lattice.origin[0] + (r == 0 ? cut : lattice.n[0]) * lattice.h[0];
      tfsi::polymesh::CellGeometry g;
      for (std::size_t i = 0; i < cells.n; ++i) {
        if (!(geo.bbox_max[3 * i] > x0 && geo.bbox_min[3 * i] < x1)) continue;
        g.volume.push_back(geo.volume[i]);
        for (std::size_t a = 0; a < 3; ++a) {
          g.centre.push_back(geo.centre[3 * i + a]);
          g.bbox_min.push_back(geo.bbox_min[3 * i + a]);
          g.bbox_max.push_back(geo.bbox_max[3 * i + a]);
        }
      }
      PMeshOptions box;
      box.box_lo = {r == 0 ? 0 : cut, 0, 0};
      box.box_hi = {r == 0 ? cut : lattice.n[0], 0, 0};
      PMesh part;
      MeshWeights wp;
      double tb = 1e300;
      for (int k = 0; k < std::max(1, repeats / 2); ++k) {
        const double t0 = now_s();
        part = build_pmesh(lattice, g.view(), box);
        wp = build_weights(part, g.view());
        tb = std::min(tb, now_s() - t0);
      }
      std::vector<double> phi(g.volume.size(), 0.5), psi(std::size_t(part.size()));
      const double tf = best_of(repeats, [&] { apply_F(wp, phi.data(), 1, psi.data()); });
      const double tbb = best_of(repeats, [&] { apply_B(wp, psi.data(), 1, phi.data()); });  // np = 2: no copy
      std::printf("%-8s rank %d of 2: %zu cells, %d voxels, t_pmesh+t_w %.3f s, t_f %.4f s, t_b %.4f s\n", name.c_str(), r,
                  g.volume.size(), part.size(), tb, tf, tbb);
      r2_build = std::max(r2_build, tb);
      r2_f = std::max(r2_f, tf);
      r2_b = std::max(r2_b, tbb);
    }
  }
  // One machine-readable line for run_interp_benchmarks.sh.
  std::printf("ROW %s %zu %zu %d %.4f %.4f %.5f %.5f %.5f %.5f %.5f %.5f %.5f %.5f %.4f %.5f %.5f %.5f %.5f %lld\n",
              name.c_str(), cells.n, mesh.n_faces(), pm.size(), t_pmesh, t_weights, native.tf, native.cf, native.tb,
              native.cb, sorted.tf, sorted.cf, sorted.tb, sorted.cb, r2_build, r2_f, r2_b, native.tf_gather,
              native.tf_scatter, static_cast<long long>(w.nnz()));
  return 0;
}
