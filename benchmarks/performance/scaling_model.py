#!/usr/bin/python3
"""The step model of engine/launcher/tfsi_split.py checked against the 2-rank points measured here, then its
prediction for the paper's full-resolution Tobin run on 12-64 cores (issue 19).

Checks (each: the model's 2-rank time from the measured 1-rank time, against the measured 2-rank time):
  fluid   pimpleFoam alone at 677,120 cells, 1 and 2 ranks (solvers.py --json: each pressure/momentum pair);
  fluid   the coupled Tobin d_p 0.5 mm, 1 + 1 against 2 + 1 ranks (cores.py --json, the 'fluid' part of a step);
  PD      the distributed PD model on 19,683 particles (the paper clot's size) and 195,112, 1 and 2 ranks
          (bench_pd_mpi, run here; slabs with ghost layers of 2 horizons).
Prediction: for the paper case (T_f1, T_p1 and sub-steps from the paper-resolution window, cores.py --case paper
--json, or the defaults below), the best split for 12, 24, 48 and 64 cores, the step time, and the wall time
and core-hours of 1 s simulated at the window's dt, against the paper's 96 core-hours (8 h on 12 cores).

usage: scaling_model.py [--solvers solvers.json] [--cores cores.json] [--paper paper.json] [--no-pd-bench]
"""
import argparse
import json
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(REPO, "engine", "launcher"))
import tfsi_split as model  # noqa: E402

PAPER_CELLS, PAPER_CROSS, PAPER_PARTICLES, PAPER_LAYERS = 677120, 3680, 19188, 71  # clot 14.2 mm long at 0.2 mm
TOBIN05_CELLS, TOBIN05_CROSS = 42048, 576


def pd_bench(build):
    exe = os.path.join(build, "benchmarks", "pd", "bench_pd_mpi")
    if not os.path.exists(exe):
        return []
    rows = []
    for ranks in (1, 2):
        cmd = ["mpirun", "--oversubscribe", "-np", str(ranks)] + (["--allow-run-as-root"] if os.getuid() == 0 else []) \
            + [exe, "27", "58"]
        out = subprocess.run(cmd, capture_output=True, text=True).stdout
        for line in out.splitlines():
            f = line.split()
            if len(f) >= 4 and f[0].isdigit():
                rows.append(dict(ranks=int(f[0]), particles=int(f[1]), ghosts=float(f[2]), ms=float(f[3])))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--solvers", default="", help="solvers.py --json output")
    ap.add_argument("--cores", default="", help="cores.py --json output (Tobin 0.5 mm)")
    ap.add_argument("--paper", default="", help="cores.py --case paper --json output")
    ap.add_argument("--build", default=os.path.join(REPO, "build"))
    ap.add_argument("--no-pd-bench", action="store_true",
                    help="do not run bench_pd_mpi; check against its numbers in docs/pd.md (a quiet machine)")
    a = ap.parse_args()
    print(f"{'check':46s} | {'1 rank':>9s} | {'2 ranks meas.':>13s} | {'model':>9s} | {'model/meas.':>11s}")
    if a.solvers and os.path.exists(a.solvers):
        rows = json.load(open(a.solvers))
        for r1 in (r for r in rows if r["ranks"] == 1):
            r2 = next((r for r in rows if r["ranks"] == 2 and r["p"] == r1["p"] and r["U"] == r1["U"]), None)
            if not r2:
                continue
            m = model.fluid_step(r1["cpu"], PAPER_CELLS, 2, r1["p_its"], cross_section=PAPER_CROSS)
            print(f"{'fluid 677k cells, ' + r1['p'][:17] + ' / ' + r1['U'][:10]:46s} | {r1['cpu']:7.3f} s | "
                  f"{r2['cpu']:11.3f} s | {m:7.3f} s | {m / r2['cpu']:11.2f}")
    if a.cores and os.path.exists(a.cores):
        rows = {r["layout"]: r for r in json.load(open(a.cores)) if r.get("case") == "tobin"}
        one = next((rows[k] for k in ("1+1", "1+1 sleep", "1+1 spin") if k in rows), None)
        two = next((rows[k] for k in ("2+1", "2+1 ompi", "2+1 yield") if k in rows), None)
        if one and two:
            f1, f2 = one["fluid"], two["fluid"]
            m = 1e3 * model.fluid_step(1e-3 * f1, TOBIN05_CELLS, 2, 24, cross_section=TOBIN05_CROSS)
            print(f"{'fluid, coupled Tobin 0.5 mm (42,048 cells)':46s} | {f1:6.1f} ms | {f2:10.1f} ms | {m:6.1f} ms | "
                  f"{m / f2:11.2f}")
    # bench_pd_mpi on a quiet machine (docs/pd.md): ranks, particles, ghosts per rank, ms per PD step.
    bench = [dict(ranks=1, particles=19683, ghosts=0, ms=11.2), dict(ranks=2, particles=19683, ghosts=4739, ms=8.3),
             dict(ranks=1, particles=195112, ghosts=0, ms=133.0), dict(ranks=2, particles=195112, ghosts=20184, ms=82.0)]
    if not a.no_pd_bench:
        bench = pd_bench(a.build)
    if bench:
        for p in sorted({r["particles"] for r in bench}):
            r1 = next((r for r in bench if r["particles"] == p and r["ranks"] == 1), None)
            r2 = next((r for r in bench if r["particles"] == p and r["ranks"] == 2), None)
            if not (r1 and r2):
                continue
            layers = round(p ** (1 / 3))
            m = 1e3 * model.pd_step(1e-3 * r1["ms"], p, 2, 1, layers)
            label = f"PD sub-step, {p:,} particles (ghosts {r2['ghosts']:.0f}, model {model.ghosts(p, 2, layers):.0f})"
            print(f"{label:46s} | {r1['ms']:6.1f} ms | {r2['ms']:10.1f} ms | {m:6.1f} ms | {m / r2['ms']:11.2f}")
    # The prediction for the paper case.
    t_f1, t_p1, t_x, sub, dt, source = 3.99, 0.403, 0.072, 20, 1e-4, "the window measured here (docs/performance.md)"
    if a.paper and os.path.exists(a.paper):
        p = next((r for r in json.load(open(a.paper)) if r.get("ranks") == "1+1"), None)
        if p:
            t_f1, t_p1, t_x = 1e-3 * p["fluid"], 1e-3 * p["pd"], 1e-3 * p["transfer"]
            sub, dt = p.get("substeps", sub), p.get("dt", dt)
            source = f"the paper-resolution window on 1 + 1 ranks (dt {dt:g} s)"
    print(f"\n# prediction for the paper case, from {source}: T_f1 {t_f1:.3g} s, T_p1 {t_p1:.3g} s, {sub:.3g} sub-steps")
    # The measured 2 + 1 point of the window: the shared layout on 2 cores.
    if a.paper and os.path.exists(a.paper):
        p2 = next((r for r in json.load(open(a.paper)) if r.get("ranks") == "2+1"), None)
        if p2:
            args = model.parser().parse_args(["--cores", "2", "--fluid-step", str(t_f1), "--pd-step", str(t_p1),
                                              "--transfer", str(t_x), "--cells", str(PAPER_CELLS), "--cross-section",
                                              str(PAPER_CROSS), "--particles", str(PAPER_PARTICLES), "--substeps",
                                              str(sub), "--length-layers", str(PAPER_LAYERS)])
            m = model.step(2, 1, args)
            print(f"{'coupled paper case, 2 + 1 ranks sharing 2 cores':46s} | {p['ms_per_step'] / 1e3:7.3f} s | "
                  f"{p2['ms_per_step'] / 1e3:11.3f} s | {m:7.3f} s | {m / (p2['ms_per_step'] / 1e3):11.2f}")
    print(f"{'cores':>5s} | {'split':>22s} | {'step':>8s} | {'1 s wall':>9s} | {'core-h':>7s} | {'/ paper 96':>10s}")
    for c in (2, 12, 24, 48, 64):
        args = model.parser().parse_args(["--cores", str(c), "--fluid-step", str(t_f1), "--pd-step", str(t_p1),
                                          "--transfer", str(t_x), "--cells", str(PAPER_CELLS), "--cross-section",
                                          str(PAPER_CROSS), "--particles", str(PAPER_PARTICLES), "--substeps", str(sub),
                                          "--length-layers", str(PAPER_LAYERS)])
        args.cores = c
        for shared in (False, True):
            n, m, t = model.best_split(args, shared)
            wall_h = t / dt / 3600
            split = f"-n {n} -m {m} " + ("shared" if shared else "a core each")
            print(f"{c:5d} | {split:>22s} | {t:6.3f} s | {wall_h:7.2f} h | {wall_h * c:7.1f} | {wall_h * c / 96:10.2f}")
    print("# model/meas.: the model's 2-rank time over the measured one (1.00: exact). 1 s wall: T / dt steps.")


if __name__ == "__main__":
    main()
