#!/usr/bin/python3
"""Error against cost: adaptive refinement around the bodies (docs/refinement.md) against uniform meshes, on three
cases, each run by its own benchmark script in the same call:

  cylinder      drag of the static cylinder at Re 100 and 200 (benchmarks/cylinder_drag): mean Cd against the
                paper's 1.39 / 1.37; uniform D/N against D/10 refined 1 and 2 levels (D/20, D/40) around it
  oscillating   the cylinder oscillating in fluid at rest (benchmarks/oscillating_cylinder): median RMS profile
                error / peak against the body-fitted moving O-grid (nt 36); uniform D/25 against D/25 refined 1
                level (D/50) where the cylinder is, and the static band at D/50 along its path
  tobin         the Tobin clot at 5 L/min (benchmarks/tobin): the heterogeneous clot at k_a 25 kPa, attached for
                0.4 s (its axial force over 0.03-0.4 s), and the homogeneous one at 4 kPa, which detaches and leaves
                through the outlet (its detachment time, and its force over 0.03-0.05 s); uniform d_p 0.4 mm
                (80,960 cells) against a 0.8 mm base mesh refined 1 level (0.4 mm) around the clot, at the same step

Prints one table (cells: the largest count of the run and its mean over the steps; wall time and cores) and, with
--plot PREFIX, PREFIX_error_time.png (error against wall time, per case) and PREFIX_cells.png (the cell count of the
refining runs over time). --reuse takes the results an earlier call left in --out instead of running again.

usage: amr_vs_uniform.py [--cases cylinder oscillating tobin] [--re 100 200] [--out DIR] [--reuse] [--plot PREFIX]
Uniform D/40 at Re 200 alone takes about an hour on 2 cores; the whole set about 3 hours.
"""
import argparse
import csv
import json
import os
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
BENCH = os.path.dirname(HERE)
REPO = os.path.dirname(BENCH)
PY = "/usr/bin/python3"
PAPER_CD = {100: 1.39, 200: 1.37}

CYLINDER = {100: ["10", "25", "10+1", "10+2"], 200: ["10", "25", "40", "10+2", "20+1"]}
CYLINDER_T_END = {100: 150, 200: 100}
OSCILLATING = ["10", "25", "25:50", "10+1", "25+1"]
TOBIN_LEVELS = ["0", "1"]  # refinement levels; --n 20 --dp 0.4e-3 are the finest cells either way
TOBIN = {  # the attached heterogeneous clot (its drag), and a weakly adhering one that detaches and leaves
    "attached": ["--hetero", "--ka", "25e3", "--flow", "5", "--dp", "0.4e-3", "--n", "20", "--courant", "0.8",
                 "--t-end", "0.4"],
    "detaching": ["--ka", "4e3", "--flow", "5", "--dp", "0.4e-3", "--n", "20", "--courant", "0.8", "--t-end", "0.15",
                  "--stop-when", "bodies_left"],
}


def run(cmd, json_path, reuse):
    if reuse and os.path.exists(json_path):
        return json.load(open(json_path))
    print("  " + " ".join(cmd), flush=True)
    p = subprocess.run(cmd)
    if p.returncode != 0 or not os.path.exists(json_path):
        sys.exit(f"failed ({p.returncode}): {' '.join(cmd)}")
    return json.load(open(json_path))


def coupling_csv(run_dir, name):
    rows = list(csv.DictReader(open(os.path.join(run_dir, "output", f"{name}_coupling.csv"))))
    return {k: np.array([float(r[k]) for r in rows if float(r["dt"]) > 0]) for k in ("time", "fluid_cells", "solid_fx")}


def cylinder(out, res, reuse):
    rows = []
    for re_number in res:
        for spec in CYLINDER[re_number]:
            tag = spec.replace("+", "amr")
            path = os.path.join(out, f"cylinder_re{re_number}_{tag}.json")
            r = run([PY, os.path.join(BENCH, "cylinder_drag", "cylinder_drag.py"), "--re", str(re_number), "--n", spec,
                     "--t-end", str(CYLINDER_T_END[re_number]), "--out", os.path.join(out, "cylinder"),
                     "--json", path], path, reuse)[0]
            ref = PAPER_CD[re_number]
            n, levels = r["n"], r["levels"]
            mesh = f"D/{n}" + (f" + {levels} level{'s' if levels > 1 else ''} (D/{n * 2 ** levels})" if levels else "")
            rows.append(dict(group=f"cylinder Re {re_number}", mesh=mesh, amr=bool(levels), cells=r["cells"],
                             mean_cells=r["mean_cells"], measure=f"Cd {r['cd']:.3f}", ref=f"{ref}",
                             error=abs(r["cd"] - ref) / ref, wall_s=r["wall_s"], cores=r["cores"], run_dir=r["run_dir"],
                             name=r["name"]))
    return rows


def oscillating(out, reuse):
    path = os.path.join(out, "oscillating.json")
    res = run([PY, os.path.join(BENCH, "oscillating_cylinder", "oscillating_cylinder.py"), "--n", *OSCILLATING,
               "--reference", "bodyfitted", "--bf-nt", "24", "36", "--out", os.path.join(out, "oscillating"),
               "--json", path], path, reuse)
    return [dict(group="oscillating cylinder", mesh=r["label"], amr=" level" in r["label"], cells=r["cells"],
                 mean_cells=r["mean_cells"], measure=f"median RMS / peak {r['bf_rms']:.4f}", ref="body-fitted nt 36",
                 error=r["bf_rms"], wall_s=r["wall_s"], cores=r["cores"], run_dir=r["run_dir"], name=r["name"])
            for r in res]


def tobin(out, reuse):
    rows = []
    for case, args in TOBIN.items():
        ref = None
        for levels in TOBIN_LEVELS:
            path = os.path.join(out, f"tobin_{case}_amr{levels}.json")
            r = run([PY, os.path.join(BENCH, "tobin", "tobin.py"), *args, "--amr", levels,
                     "--out", os.path.join(out, f"tobin_{case}"), "--json", path], path, reuse)[0]
            d = coupling_csv(r["run_dir"], r["name"])
            window = (d["time"] >= 0.03) & (d["time"] <= (0.4 if case == "attached" else 0.05))
            r["fx"] = float(np.mean(d["solid_fx"][window])) if window.any() else float("nan")
            ref = ref or r  # the uniform run is the reference
            err_f = abs(r["fx"] - ref["fx"]) / abs(ref["fx"])
            err_t = abs(r["t_detach"] - ref["t_detach"]) / ref["t_detach"] if ref["t_detach"] > 0 else 0.0
            t_det = f"t_det {r['t_detach']:.4g} s, " if r["t_detach"] > 0 else ""
            rows.append(dict(group=f"Tobin clot, {case}",
                             mesh="0.4 mm uniform" if levels == "0" else "0.8 mm + 1 level (0.4 mm)",
                             amr=levels != "0", cells=r["cells"], mean_cells=r["mean_cells"],
                             measure=f"{t_det}F_x {r['fx'] * 1e3:.3f} mN", ref="the uniform run",
                             error=max(err_t, err_f), wall_s=r["wall_s"], cores=r["cores"], run_dir=r["run_dir"],
                             name=r["name"]))
    return rows


def plot(rows, prefix):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    groups = list(dict.fromkeys(r["group"] for r in rows))
    fig, axes = plt.subplots(1, len(groups), figsize=(4.2 * len(groups), 3.6), squeeze=False)
    for ax, g in zip(axes[0], groups):
        for amr, style, label in ((False, "o-", "uniform / band"), (True, "s--", "adaptive")):
            rr = sorted((r for r in rows if r["group"] == g and r["amr"] == amr and r["error"] > 0),
                        key=lambda r: r["wall_s"])
            if rr:
                ax.loglog([r["wall_s"] for r in rr], [r["error"] for r in rr], style, label=label)
                for r in rr:
                    ax.annotate(r["mesh"].split(" (")[0], (r["wall_s"], r["error"]), fontsize=6, xytext=(3, 3),
                                textcoords="offset points")
        ref = [r for r in rows if r["group"] == g and not r["amr"] and r["error"] == 0]
        if ref:  # the uniform run is the reference: its wall time, and a third of it (the goal of issue 21)
            ax.axvline(ref[0]["wall_s"], color="C0", lw=1, label="uniform 0.4 mm (the reference)")
            ax.axvline(ref[0]["wall_s"] / 3, color="r", ls=":", lw=1, label="a third of its time")
            ax.set_xlim(ref[0]["wall_s"] / 10, ref[0]["wall_s"] * 2)
        ax.set_title(g, fontsize=9)
        ax.set_xlabel("wall time (s)")
        ax.set_ylabel("relative error")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(prefix + "_error_time.png", dpi=80)
    fig, ax = plt.subplots(figsize=(9, 3.8))
    for r in rows:
        if r["amr"]:
            d = coupling_csv(r["run_dir"], r["name"])
            t = d["time"] / d["time"][-1]
            ax.plot(t, d["fluid_cells"], label=f"{r['group']}: {r['mesh']}")
    ax.set_xlabel("time / run length")
    ax.set_ylabel("fluid cells")
    ax.set_yscale("log")
    ax.legend(fontsize=6, loc="center left", bbox_to_anchor=(1.01, 0.5))
    fig.tight_layout()
    fig.savefig(prefix + "_cells.png", dpi=80)
    print(f"plots: {prefix}_error_time.png, {prefix}_cells.png")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", nargs="+", choices=["cylinder", "oscillating", "tobin"],
                    default=["cylinder", "oscillating", "tobin"])
    ap.add_argument("--re", type=int, nargs="+", choices=[100, 200], default=[100, 200])
    ap.add_argument("--out", default=os.path.join(REPO, "build", "benchmarks", "refinement"))
    ap.add_argument("--reuse", action="store_true")
    ap.add_argument("--plot", default="")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rows = []
    if "cylinder" in a.cases:
        rows += cylinder(a.out, a.re, a.reuse)
    if "oscillating" in a.cases:
        rows += oscillating(a.out, a.reuse)
    if "tobin" in a.cases:
        rows += tobin(a.out, a.reuse)
    print(f"\n{'case':22s} {'mesh':30s} {'cells':>7s} {'mean':>7s} {'result':45s} {'reference':18s} {'error':>7s} "
          f"{'wall s':>7s} {'cores':>5s}")
    for r in rows:
        print(f"{r['group']:22s} {r['mesh']:30s} {r['cells']:7d} {r['mean_cells']:7.0f} {r['measure']:45s} "
              f"{r['ref']:18s} {r['error']:7.3f} {r['wall_s']:7.0f} {r['cores']:5d}")
    if a.plot:
        plot(rows, a.plot)


if __name__ == "__main__":
    main()
