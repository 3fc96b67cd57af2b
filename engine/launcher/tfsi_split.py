#!/usr/bin/python3
"""How many fluid and engine ranks for C cores: the cost model of a coupled step (docs/performance.md, "A model
of the step").

A coupled step is sequential: the fluid solves while the engine waits, then the engine transfers and runs the
PD sub-steps while the fluid waits. On N fluid ranks and M engine ranks, each with a core of its own:

  T(N, M) = T_fluid(N) + T_transfer / M + T_pd(M)

  T_fluid(N) = T_f1 / N + H_f (6 alpha + 8 F(N) / B) + R_f alpha ceil(log2 N)
      T_f1: one rank's fluid step; F(N): halo faces of a rank (the larger of a slab's cross-section and
      6 (cells / N)^(2/3)); H_f halo swaps and R_f global reductions per step: 8 and 2 per pressure iteration
      (GAMG V-cycle: a swap per level and sweep) plus 30 and 20 for momentum and the rest;
  T_pd(M) = T_p1 (P / M + G(M)) / P + S (2 alpha + 24 G(M) / B + alpha ceil(log2 M))
      T_p1: one rank's PD per fluid step; P deformable particles; S sub-steps; G(M) the ghosts a rank also
      computes (slabs along the body's longest side with ghost layers of 2 horizons on each inner side: the
      engine's decomposition, pd_mpi), at most P - P / M.
alpha (message latency) and B (bandwidth) default to 2 us and 10 GB/s (shared memory or InfiniBand).

Two layouts on C cores: disjoint, N + M = C (each rank a core of its own, idle while the other side works), or
shared, N = C fluid ranks and M engine ranks on the same cores (more ranks than cores: the waiting side backs off
and yields, so each phase has every core; measured here, 2 + 1 ranks on 2 cores ran the paper case 1.94x faster
than 1 + 1). The split is the layout and (N, M) of the smallest T. The model assumes compute scales with the
ranks; on many-core nodes a memory-bound fluid solve gains less (docs/performance.md gives the measured checks).

  tfsi_split.py --cores C --fluid-step T_f1 --pd-step T_p1 --cells N --particles P --substeps S
                [--length-layers L] [--transfer T_x] [--iterations I] [--alpha A] [--bandwidth B] [--json]
  tfsi_split.py suggest --cores C [C ...] --cells N --dt DT --info ENGINE_INFO.txt [--run RUN_DIR]
      what `tfsi info --cores` prints: T_f1 and T_p1 from the cost line of a run of the same case (RUN_DIR/log.tfsi,
      scaled to one rank) and its mean sub-steps, or else from the unit costs measured on the Tobin clot here
      (FLUID_S_PER_CELL, PD_S_PER_BOND_SUBSTEP, DEFAULT_SUBSTEPS), with the particles and bonds of `tfsi-engine info`.
"""
import argparse
import json
import math
import sys

import os
import re

ALPHA, BANDWIDTH = 2e-6, 10e9
# Unit costs on one core of the 2-core development machine (docs/performance.md): pimpleFoam with GAMG (DIC) for p
# and PBiCGStab for U, 2 correctors and a non-orthogonal corrector, at the paper's 677,120 cells and dt 5e-5 s
# (4.5 s per step); the NOSB-PD of the Tobin clot at d_p 0.2 mm (19,188 particles, 1.47e6 bonds): 0.28 s per
# fluid step of 11 sub-steps.
FLUID_S_PER_CELL = 6.6e-6
PD_S_PER_BOND_SUBSTEP = 1.7e-8
DEFAULT_SUBSTEPS = 11
# The PD sub-step of the Tobin clot, per metre of particle spacing: 4.5e-6 s at d_p 0.2 mm (the paper-resolution
# window), 1.2e-5 s at 0.5 mm and 1.3e-5 s at 0.8 mm (the dt study): sub-steps ~ dt / (this x d_p).
SUBSTEP_S_PER_M = 2.25e-2
HORIZON_LAYERS = 3  # the horizon in particle spacings (the engine's default 3 d_p)


def halo_faces(cells, n, cross_section=None):
    """Halo faces of one of n fluid ranks: a slab's cross-section for 2 ranks (a tube cut across), else the
    surface of a cube-shaped part."""
    if n <= 1:
        return 0.0
    cube = 6.0 * (cells / n) ** (2.0 / 3.0)
    if n == 2 and cross_section:
        return float(cross_section)
    return max(cube, float(cross_section or 0.0)) if n == 2 else cube


def fluid_step(t_f1, cells, n, iterations=24, alpha=ALPHA, bandwidth=BANDWIDTH, cross_section=None):
    if n <= 1:
        return t_f1
    swaps = 8 * iterations + 30
    reductions = 2 * iterations + 20
    return (t_f1 / n + swaps * (6 * alpha + 8 * halo_faces(cells, n, cross_section) / bandwidth)
            + reductions * alpha * math.ceil(math.log2(n)))


def ghosts(particles, m, length_layers):
    """Particles a rank computes beyond its own: slabs along the body's length (length_layers particle layers),
    2 horizons deep on each inner side (one side for the two end ranks)."""
    if m <= 1:
        return 0.0
    cross = particles / max(length_layers, 1.0)
    sides = 1.0 if m == 2 else 2.0 * (m - 1) / m  # two end ranks with one side, the rest with two, per rank
    return min(sides * 2 * HORIZON_LAYERS * cross, particles - particles / m)


def pd_step(t_p1, particles, m, substeps, length_layers, alpha=ALPHA, bandwidth=BANDWIDTH):
    if m <= 1 or particles <= 0:
        return t_p1
    g = ghosts(particles, m, length_layers)
    return (t_p1 * (particles / m + g) / particles
            + substeps * (2 * alpha + 24 * g / bandwidth + alpha * math.ceil(math.log2(m))))


def step(n, m, a):
    return (fluid_step(a.fluid_step, a.cells, n, a.iterations, a.alpha, a.bandwidth, a.cross_section)
            + a.transfer / m + pd_step(a.pd_step, a.particles, m, a.substeps, a.length_layers, a.alpha, a.bandwidth))


def best_split(a, shared=None):
    """(N, M, T) of the smallest step time: N + M = cores (disjoint), or N = cores with M <= cores engine ranks
    sharing them (shared); shared None: the faster of the two. M at least 1, at most particles / 200."""
    m_cap = max(1, int(a.particles // 200))
    disjoint = [(a.cores - m, m, step(a.cores - m, m, a)) for m in range(1, min(a.cores - 1, m_cap) + 1)]
    together = [(a.cores, m, step(a.cores, m, a)) for m in range(1, min(a.cores, m_cap) + 1)]
    options = disjoint if shared is False else together if shared else disjoint + together
    if not options:
        return (1, 1, step(1, 1, a))
    # Within 1 % of the fastest, the fewest engine ranks (then the fewest ranks): as fast, less to go wrong.
    fastest = min(o[2] for o in options)
    return min((o for o in options if o[2] <= 1.01 * fastest), key=lambda o: (o[1], o[0] + o[1]))


def parser():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cores", type=int, nargs="+", required=True)
    ap.add_argument("--fluid-step", type=float, required=True, help="one fluid rank's time per step [s]")
    ap.add_argument("--pd-step", type=float, required=True, help="one engine rank's PD time per fluid step [s]")
    ap.add_argument("--transfer", type=float, default=0.0, help="one engine rank's transfer time per step [s]")
    ap.add_argument("--cells", type=float, required=True)
    ap.add_argument("--cross-section", type=float, default=None, help="faces across the mesh (slab halo)")
    ap.add_argument("--particles", type=float, required=True, help="deformable particles")
    ap.add_argument("--substeps", type=float, default=10.0, help="PD sub-steps per fluid step")
    ap.add_argument("--length-layers", type=float, default=None,
                    help="particle layers along the body's longest side (default: the cube root of the particles)")
    ap.add_argument("--iterations", type=float, default=24, help="pressure iterations per fluid step")
    ap.add_argument("--alpha", type=float, default=ALPHA)
    ap.add_argument("--bandwidth", type=float, default=BANDWIDTH)
    ap.add_argument("--dt", type=float, default=None, help="fluid time step: also give the wall time of 1 s simulated")
    ap.add_argument("--layout", choices=["best", "disjoint", "shared"], default="best",
                    help="disjoint: N + M = C; shared: N = C and the engine's ranks on the same cores")
    ap.add_argument("--json", action="store_true")
    return ap


def number(pattern, text):
    m = re.search(pattern, text)
    return float(m.group(1)) if m else None


# What a run's log and coupling CSV say about its cost (also read by the benchmarks, benchmarks/common/foamcase.py).
def engine_cost(log_text):
    """The engine's last per-step cost split, (fluid, transfer, PD, other) in ms, or None."""
    m = re.findall(r"cost per step \(engine rank 0\): fluid ([\d.eE+-]+) ms, exchange \+ interpolation ([\d.eE+-]+) "
                   r"ms, PD ([\d.eE+-]+) ms, other ([\d.eE+-]+) ms", log_text)
    return tuple(float(v) for v in m[-1]) if m else None


def engine_ranks(log_text):
    """(fluid ranks, engine ranks) from the engine's start-up line, or None."""
    m = re.search(r"\[tfsi engine\] run '.*?': (\d+) engine rank\(s\), (\d+) fluid rank\(s\)", log_text)
    return (int(m.group(2)), int(m.group(1))) if m else None


def mean_substeps(csv_path):
    """Mean PD sub-steps per fluid step over the coupled steps (dt > 0) of a coupling CSV, or None."""
    rows = [line.rstrip("\n").split(",") for line in open(csv_path)]
    if not rows or "pd_substeps" not in rows[0]:
        return None
    k, k_dt = rows[0].index("pd_substeps"), rows[0].index("dt")
    vals = [float(r[k]) for r in rows[1:] if len(r) > k and float(r[k_dt] or 0) > 0]
    return sum(vals) / len(vals) if vals else None


def measured(run_dir):
    """(T_f1, T_p1, T_x, substeps, source) from a finished run's log.tfsi and coupling CSV, or None."""
    log = os.path.join(run_dir, "log.tfsi")
    if not os.path.isfile(log):
        return None
    text = open(log, errors="replace").read()
    cost, ranks = engine_cost(text), engine_ranks(text)
    if not cost or not ranks:
        return None
    f, x, p = (v * 1e-3 for v in cost[:3])
    n, m = ranks
    substeps = None
    out = os.path.join(run_dir, "output")
    for name in sorted(os.listdir(out)) if os.path.isdir(out) else []:
        if name.endswith("_coupling.csv"):
            substeps = mean_substeps(os.path.join(out, name))
    return f * n, p * m, x * m, substeps, f"measured in {run_dir} on {n} + {m} ranks"


def suggest(argv):
    ap = argparse.ArgumentParser(prog="tfsi_split.py suggest")
    ap.add_argument("--cores", type=int, nargs="+", required=True)
    ap.add_argument("--cells", type=float, required=True)
    ap.add_argument("--dt", type=float, default=None)
    ap.add_argument("--info", required=True, help="the output of tfsi-engine info")
    ap.add_argument("--run", default=None, help="a run folder of the same case and config (its measured costs)")
    a = ap.parse_args(argv)
    info = open(a.info).read()
    deformable = number(r"static/prescribed, ~?([\d.]+) deformable", info) or 0.0
    spacing = number(r"d_p = ([\d.eE+-]+) m", info)
    bonds = number(r"bonds\s+~?([\d.]+)", info) or 0.0
    got = measured(a.run) if a.run else None
    if a.run and not got:
        print(f"  (no cost line in {a.run}/log.tfsi: a finished run of this case is needed; using the unit costs)")
    if got:
        t_f1, t_p1, t_x, sub, source = got
        sub = sub or DEFAULT_SUBSTEPS
    else:
        sub = (max(1.0, math.ceil(a.dt / (SUBSTEP_S_PER_M * spacing))) if a.dt and spacing else DEFAULT_SUBSTEPS)
        t_f1, t_p1, t_x = FLUID_S_PER_CELL * a.cells, PD_S_PER_BOND_SUBSTEP * bonds * sub, 0.0
        source = (f"estimated: {FLUID_S_PER_CELL * 1e6:g} us per cell and {PD_S_PER_BOND_SUBSTEP * 1e9:g} ns per bond and "
                  f"sub-step, {sub:g} sub-steps (the Tobin clot's sub-step for this d_p and dt, docs/performance.md); "
                  f"pass a finished run of this case (--from RUN_DIR) for its own")
    print(f"  rank split (a model of the step, docs/performance.md; {source}):")
    print(f"    one rank each: fluid {1e3 * t_f1:.4g} ms, PD {1e3 * t_p1:.4g} ms per step ({sub:.3g} sub-steps), "
          f"{a.cells:.0f} cells, {deformable:.0f} deformable particles")
    args = ["--cores"] + [str(c) for c in a.cores] + [
        "--fluid-step", str(t_f1), "--pd-step", str(max(t_p1, 0.0)), "--transfer", str(t_x), "--cells", str(a.cells),
        "--particles", str(max(deformable, 1.0)), "--substeps", str(sub)]
    if a.dt:
        args += ["--dt", str(a.dt)]
    return main(args)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "suggest":
        return suggest(argv[1:])
    a = parser().parse_args(argv)
    if a.length_layers is None:
        a.length_layers = max(1.0, a.particles ** (1.0 / 3.0))
    rows = []
    for c in a.cores:
        a.cores = c
        n, m, t = best_split(a, None if a.layout == "best" else a.layout == "shared")
        row = dict(cores=c, fluid_ranks=n, engine_ranks=m, step_s=t, shared=n + m > c)
        if a.dt:
            row["wall_h_per_s"] = t / a.dt / 3600.0
            row["core_h_per_s"] = row["wall_h_per_s"] * c
        rows.append(row)
    if a.json:
        json.dump(rows, sys.stdout, indent=1)
        print()
        return 0
    for r in rows:
        extra = (f"; 1 s simulated: {r['wall_h_per_s']:.2f} h wall, {r['core_h_per_s']:.1f} core-hours"
                 if "wall_h_per_s" in r else "")
        how = "engine ranks sharing the cores" if r["shared"] else "a core each"
        print(f"  {r['cores']:4d} cores: -n {r['fluid_ranks']} -m {r['engine_ranks']}  ({how}; model: {1e3 * r['step_s']:.1f} "
              f"ms per step{extra})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
