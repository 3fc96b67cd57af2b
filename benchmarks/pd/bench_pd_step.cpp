// Benchmark: time per full NOSB-PD step (damage check, F, Ogden stress, consistent stabilisation,
// pairwise forces, Verlet update) on a simple cubic lattice with delta = 3 dp, one core.
// Usage: bench_pd_step [--influence constant|conical|gaussian|all] [n_side ...]
//   (default 27 and 58: 19,683 and 195,112 particles; --influence all: one row per influence function, the
//   constant w = 1 first as the peer of the others, in the same run)
#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "tfsi/pd/model.hpp"

using namespace tfsi::pd;

namespace {
// What pd/src/nosb_kernels.cpp selects (same test): AVX2+FMA forms unless the CPU lacks them or TFSI_PD_SIMD=0.
bool simd_kernels_expected() {
  const char* e = std::getenv("TFSI_PD_SIMD");
  if (e && std::string(e) == "0") return false;
#if (defined(__GNUC__) || defined(__clang__)) && defined(__x86_64__)
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  return false;
#endif
}
}  // namespace

int main(int argc, char** argv) {
  std::vector<int> sides;
  std::vector<std::pair<std::string, Influence>> ws;
  const std::pair<std::string, Influence> all[] = {
      {"constant", Influence::Constant}, {"conical", Influence::Conical}, {"gaussian", Influence::Gaussian}};
  for (int a = 1; a < argc; ++a) {
    const std::string k = argv[a];
    if (k == "--influence" && a + 1 < argc) {
      const std::string w = argv[++a];
      for (const auto& p : all)
        if (w == "all" || w == p.first) ws.push_back(p);
      continue;
    }
    sides.push_back(std::atoi(argv[a]));
  }
  if (sides.empty()) sides = {27, 58};
  if (ws.empty()) ws.push_back(all[0]);
  std::printf("%10s %9s %8s %9s %11s %11s %11s %13s %13s %11s\n", "particles", "influence", "bonds/p", "build_s",
              "step_ms_min", "step_ms_med", "force_ms", "bond_upd/s", "upd/s(med)", "bytes/part");
  for (int n : sides)
  for (const auto& [wname, w] : ws) {
    const double dp = 2e-4;  // the Tobin clot spacing
    auto pts = lattice_points(Shape::box({0, 0, 0}, {n * dp, n * dp, n * dp}), dp);
    Options opt;
    opt.dp = dp;
    opt.influence = w;
    MaterialParams mp;  // homogeneous clot: Ogden mu 360, beta 7, kappa 1e4
    mp.s1 = 1.5;        // damage active (checked every bond), not triggered
    mp.s2 = 2.0;
    const auto t0 = std::chrono::steady_clock::now();
    Model m(pts, opt, mp);
    const auto t1 = std::chrono::steady_clock::now();
    double* v = m.velocities_mut();
    for (std::size_t i = 0; i < m.size(); ++i) v[3 * i] = 1e-3 * std::sin(1e3 * m.reference_positions()[3 * i + 1]);
    const double dt = m.stable_dt();
    m.step(dt);  // warm-up
    const int reps = m.size() > 100000 ? 8 : 30;
    std::vector<double> ts, tf;
    for (int r = 0; r < reps; ++r) {
      auto a = std::chrono::steady_clock::now();
      m.step(dt);
      auto b = std::chrono::steady_clock::now();
      m.compute_forces();
      auto c = std::chrono::steady_clock::now();
      ts.push_back(std::chrono::duration<double>(b - a).count());
      tf.push_back(std::chrono::duration<double>(c - b).count());
    }
    std::sort(ts.begin(), ts.end());
    std::sort(tf.begin(), tf.end());
    const double step = ts.front(), med = ts[ts.size() / 2], force = tf.front();
    const double nb = static_cast<double>(m.num_bonds());
    std::printf("%10zu %9s %8.1f %9.3f %11.3f %11.3f %11.3f %13.3e %13.3e %11.0f\n", m.size(), wname.c_str(), nb / m.size(),
                std::chrono::duration<double>(t1 - t0).count(), 1e3 * step, 1e3 * med, 1e3 * force, nb / step,
                nb / med, static_cast<double>(m.memory_bytes()) / m.size());
  }
  std::printf("bond_upd/s = bonds / (fastest full step), upd/s(med) with the median; one core, single thread.\n"
              "Bond kernels: %s (TFSI_PD_SIMD=0 forces the portable loops). LAMMPS side by side: "
              "benchmarks/pd/pd_vs_lammps.sh.\n",
              simd_kernels_expected() ? "AVX2+FMA" : "portable");
  return 0;
}
