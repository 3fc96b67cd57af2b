#!/usr/bin/python3
"""Time-step convergence of the Tobin clot (issue 19): the fluid step set by the fluid, not by the PD.

The PD sub-cycles inside a fluid step, so the fluid's step can be as large as the flow allows. This runs the
clot under a constant 5 L/min (reached over the first 0.02 s, k_a = 4 kPa, the demo's clot) at two coarse
resolutions and the steps `--dt` (default 5e-5, 1e-4, 2e-4, 5e-4 s), and reports against the smallest step,
as error against cost:
  - the detachment time (d_G >= 0.9),
  - the force (32) on the clot: its mean drag over 0.02-0.04 s (the attached clot at full flow) and the RMS
    difference of F_x(t) over [0, min t_det] relative to the reference's largest |F_x|,
  - the d_G(t) curve: the largest difference over [0, t_end],
with the Courant number of each step, the wall time and the PD sub-steps per fluid step. A PNG with d_G(t)
and F_x(t) of every run.

usage: dt_study.py [--res coarse medium] [--dt 5e-5 1e-4 2e-4 5e-4] [--t-end 0.1] [--out DIR] [--plot FILE.png]
"""
import argparse
import json
import math
import os
import re
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "common"))
import foamcase as fc  # noqa: E402

# (d_p, n cells per quarter circumference, axial cell size): the demo's and tobin.py's default resolutions.
RESOLUTIONS = {"coarse": (0.8e-3, 8, 1e-3), "medium": (0.5e-3, 16, 0.5e-3)}
R = 12.7e-3 / 2
Q = 5.0 / 60e3  # 5 L/min in m^3/s
U_PEAK = 2 * Q / (math.pi * R * R)  # tobin.py's velocity scale of the jet over the clot


def run(res, dt, t_end, out, reaction_time=None, solid_force="auto"):
    dp, n, dx = RESOLUTIONS[res]
    d = os.path.join(out, f"{res}_dt{dt:g}" + (f"_rt{reaction_time:g}" if reaction_time else "")
                     + (f"_{solid_force}" if solid_force != "auto" else ""))
    extra = ["--reaction-time", str(reaction_time)] if reaction_time else []
    if solid_force != "auto":
        extra += ["--solid-force", solid_force]
    t0 = time.time()
    p = subprocess.run([sys.executable, os.path.join(HERE, "..", "tobin", "tobin.py"), "--flow", "5", "--ka", "4e3",
                        "--dp", str(dp), "--n", str(n), "--dx", str(dx), "--dt", str(dt), "--t-end", str(t_end),
                        "--output-interval", "0.005", "--out", d] + extra, capture_output=True, text=True)
    wall = time.time() - t0
    name = "tobin_ka4k_5" + (f"_{solid_force}" if solid_force != "auto" else "") \
        + (f"_rt{reaction_time:g}".replace(".", "p") if reaction_time else "")
    run_dir = os.path.join(d, name)
    row = dict(res=res, dp=dp, dt=dt, courant=U_PEAK * dt / min(dx, 0.5 * math.pi * R / n), wall=wall, ok=p.returncode == 0)
    if p.returncode:
        tail = (p.stdout + p.stderr).strip().splitlines()[-6:]
        row["failure"] = " / ".join(tail)
        return row, None
    csv = np.genfromtxt(os.path.join(run_dir, "output", f"{name}_coupling.csv"), delimiter=",", names=True)
    csv = csv[csv["dt"] > 0]
    summary = json.load(open(os.path.join(run_dir, "output", f"{name}_summary.json")))
    log = open(os.path.join(run_dir, "log.tfsi")).read()
    cost = fc.engine_cost(log) or [float("nan")] * 4
    t = csv["time"] + csv["dt"]  # the force and damage of a row belong to the end of its step
    full = (t > 0.02) & (t < 0.04)
    row.update(t_det=summary["detach_time"], steps=int(summary["steps"]), cells=None,
               drag=float(np.mean(csv["solid_fx"][full])) if full.any() else float("nan"),
               substeps=float(np.mean(csv["pd_substeps"])), step_ms=sum(cost), fluid_ms=cost[0], pd_ms=cost[2])
    return row, dict(t=t, fx=csv["solid_fx"], dg=csv["surface_damage"])


def compare(rows, series):
    """Errors of each run against the smallest step of its resolution."""
    for res in dict.fromkeys(r["res"] for r in rows):
        group = [r for r in rows if r["res"] == res and r["ok"]]
        if not group:
            continue
        ref = min(group, key=lambda r: r["dt"])
        s_ref = series[(res, ref["dt"])]
        for r in group:
            s = series[(res, r["dt"])]
            r["ref_dt"] = ref["dt"]
            r["t_det_err"] = (r["t_det"] - ref["t_det"]) if (r["t_det"] > 0 and ref["t_det"] > 0) else float("nan")
            r["drag_err"] = 100 * (r["drag"] / ref["drag"] - 1)
            t_hi = min(x for x in (ref["t_det"], r["t_det"], s_ref["t"][-1], s["t"][-1]) if x > 0)
            tt = np.linspace(0.0, t_hi, 400)
            f_ref = np.interp(tt, s_ref["t"], s_ref["fx"])
            f = np.interp(tt, s["t"], s["fx"])
            r["fx_rms_err"] = 100 * float(np.sqrt(np.mean((f - f_ref) ** 2)) / np.max(np.abs(f_ref)))
            t_all = np.linspace(0.0, min(s_ref["t"][-1], s["t"][-1]), 800)
            r["dg_max_err"] = float(np.max(np.abs(np.interp(t_all, s["t"], s["dg"]) - np.interp(t_all, s_ref["t"], s_ref["dg"]))))


def plot(rows, series, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    res_list = list(dict.fromkeys(r["res"] for r in rows if r["ok"]))
    fig, axes = plt.subplots(2, len(res_list), figsize=(4.6 * len(res_list), 6.5), squeeze=False)
    for j, res in enumerate(res_list):
        for r in sorted((r for r in rows if r["res"] == res and r["ok"]), key=lambda r: r["dt"]):
            s = series[(res, r["dt"])]
            lab = f"dt {r['dt']:g} s (Co {r['courant']:.2f})"
            axes[0][j].plot(s["t"], s["dg"], label=lab)
            axes[1][j].plot(s["t"], 1e3 * s["fx"], label=lab, lw=0.8)
        axes[0][j].set_title(f"{res}: d_p = {RESOLUTIONS[res.split()[0]][0] * 1e3:g} mm, 5 L/min, k_a = 4 kPa", fontsize=9)
        axes[0][j].set_ylabel("surface damage d_G")
        axes[1][j].set_ylabel("force (32) on the clot F_x [mN]")
        axes[1][j].set_xlabel("t [s]")
        for ax in axes[:, j]:
            ax.legend(fontsize=7)
            ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=90)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--res", nargs="+", choices=list(RESOLUTIONS), default=list(RESOLUTIONS))
    ap.add_argument("--dt", type=float, nargs="+", default=[5e-5, 1e-4, 2e-4, 5e-4])
    ap.add_argument("--t-end", type=float, default=0.1)
    ap.add_argument("--solid-force", choices=["auto", "slip", "reaction"], default="auto",
                    help="coupling.solid_force (auto: reaction for the deformable clot)")
    ap.add_argument("--reaction-time", type=float, nargs="+", default=[0.0],
                    help="coupling.reaction_time values to run (0: the per-step weight reaction_relaxation = 0.1)")
    ap.add_argument("--out", default=os.path.join(fc.REPO, "build", "benchmarks", "dt_study"))
    ap.add_argument("--plot", default="")
    ap.add_argument("--json", default="")
    a = ap.parse_args()
    t0 = time.time()
    rows, series = [], {}
    for rt in a.reaction_time:
      for res in a.res:
        for dt in sorted(a.dt):
            row, s = run(res, dt, a.t_end, a.out, rt or None, a.solid_force)
            row["res"] = res + (f" tau {rt * 1e3:g} ms" if rt else "") + \
                (f" {a.solid_force}" if a.solid_force != "auto" else "")
            rows.append(row)
            if s is not None:
                series[(row["res"], dt)] = s
            print(f"  {row['res']} dt {dt:g}: " + (f"t_det {row['t_det']:.4f} s, {row['wall']:.0f} s" if row["ok"] else
                                            "failed: " + row["failure"]), flush=True)
    compare(rows, series)
    print(f"\n{'res':16s} {'dt s':>7s} {'Co':>5s} | {'t_det s':>7s} {'err ms':>7s} | {'drag mN':>8s} {'err %':>6s} | "
          f"{'F_x rms %':>9s} | {'max|dG|':>7s} | {'sub':>5s} {'ms/step':>8s} {'wall s':>7s} {'/ ref':>6s}")
    for r in rows:
        if not r["ok"]:
            print(f"{r['res']:16s} {r['dt']:7.2g} {r['courant']:5.2f} | failed: {r['failure'][:90]}")
            continue
        ref_wall = next(x["wall"] for x in rows if x["res"] == r["res"] and x["dt"] == r["ref_dt"])
        print(f"{r['res']:16s} {r['dt']:7.2g} {r['courant']:5.2f} | {r['t_det']:7.4f} {1e3 * r['t_det_err']:7.1f} | "
              f"{1e3 * r['drag']:8.3f} {r['drag_err']:6.2f} | {r['fx_rms_err']:9.2f} | {r['dg_max_err']:7.3f} | "
              f"{r['substeps']:5.1f} {r['step_ms']:8.1f} {r['wall']:7.0f} {r['wall'] / ref_wall:6.2f}")
    print("# errors against the smallest dt of the same resolution. Co: U dt / min cell size with U = 2 Q / (pi R^2)."
          "\n# drag: mean F_x (32) over 0.02-0.04 s; F_x rms: RMS difference of F_x(t) up to the earlier detachment over the"
          "\n# reference's largest |F_x|; max|dG|: largest difference of d_G(t); sub: PD sub-steps per fluid step;"
          "\n# ms/step: the engine's per-step split summed; wall: the whole run (1 fluid + 1 engine rank)."
          f"\n# wall time of this benchmark: {time.time() - t0:.0f} s")
    if a.plot:
        plot(rows, series, a.plot)
        print(f"# plot: {a.plot}")
    if a.json:
        json.dump(rows, open(a.json, "w"), indent=1)


if __name__ == "__main__":
    main()
