#!/usr/bin/python3
"""Cylinder oscillating in fluid at rest (paper Section 3.3) against Dütsch et al. (1998).

D = 1 m, u_x(t) = -u_m cos(2 pi f t), u_m = 0.1 m/s, f = 0.02 Hz, nu = 1e-3 (Re = 100, KC = 5), 2D, four
cycles. The cylinder is a cloud of prescribed-motion particles of D/n (no PD solve); the fluid feels it only
through the direct forcing. The mesh is uniform (D/n, aligned with the particles) on [-2, 2]^2 and graded out
to a no-slip box at +-8 D. u and v are sampled on the lines x/D = -0.6, 0, 0.6, 1.2 (lab frame, the
cylinder oscillates about the origin) at the phases 180 and 210 degrees of the fourth cycle and compared
with the digitised profiles in ../shared/reference/dutsch1998_oscillating_cylinder_profiles.csv (grade B:
one digitisation of a re-plot; a few per cent of digitisation error are expected). The error of a profile
is reported relative to the reference peak velocity of that profile (its maximum and its RMS over the
reference points); the table gives the median over the 16 profiles.

usage: oscillating_cylinder.py [--n 10 25] [--out DIR] [--plot FILE.png] [--assert-rms E]
"""
import argparse
import csv
import math
import os
import shutil
import sys
from collections import defaultdict

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
import foamcase as fc  # noqa: E402

D, UM, F, NU = 1.0, 0.1, 0.02, 1e-3
T = 1.0 / F
CORE, FAR = 2.0, 8.0
PHASES = (180, 210)
CYCLE = 3  # sample in the fourth cycle (0-based 3)


def make_case(case, n, dt_steps_per_period):
    dx = D / n
    nc = round(2 * CORE / dx)
    no = max(8, round(n * 0.8))           # graded cells from the core to the far boundary
    dt = T / dt_steps_per_period
    t_end = (CYCLE + 1) * T
    lines = [-FAR, -CORE, CORE, FAR]
    fc.blockmesh_3x3(case, lines, lines, [no, nc, no], [no, nc, no], [1 / 8, 1, 8], [1 / 8, 1, 8], dx,
                     {"farfield": ("wall", ["bottom", "top", "left", "right"])}, core_first=True)
    sample_steps = [round((CYCLE + ph / 360.0) * dt_steps_per_period) for ph in PHASES]
    step_gcd = math.gcd(*sample_steps)
    fc.control_dict(case, t_end, dt, "timeStep", step_gcd)
    fc.write_common(case, NU)
    fc.write(f"{case}/0/U", fc.HEADER % ("volVectorField", "U") + """
dimensions [0 1 -1 0 0 0 0]; internalField uniform (0 0 0);
boundaryField { farfield { type noSlip; } frontAndBack { type empty; } }
""")
    fc.write(f"{case}/0/p", fc.HEADER % ("volScalarField", "p") + """
dimensions [0 2 -2 0 0 0 0]; internalField uniform 0;
boundaryField { farfield { type zeroGradient; } frontAndBack { type empty; } }
""")
    return dict(dx=dx, nc=nc, dt=dt, t_end=t_end, sample_times=[s * dt for s in sample_steps])


def make_config(path, name, dx):
    fc.write(path, f"""version: 1
run: {{name: {name}, output_dir: output, progress: plain}}
fluid: {{rho: 1000}}
particles: {{spacing: {dx}}}
forcing: {{sharpening: {{type: power, exponent: 1.2}}}}
bodies:
  - name: cylinder
    kind: prescribed
    shape: {{type: cylinder, base: [0, 0, 0], axis: [0, 0, {dx}], radius: {D / 2}}}
    motion: {{amplitude: [{-UM}, 0, 0], frequency: {F}}}
""")


def reference():
    with open(os.path.join(fc.SHARED, "reference", "dutsch1998_oscillating_cylinder_profiles.csv")) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    prof = defaultdict(list)
    for r in rows:
        if int(r["phase_deg"]) in PHASES:
            prof[(r["component"], int(r["phase_deg"]), float(r["x_over_D"]))].append(
                (float(r["y_over_D"]), float(r["value_over_Um"])))
    return {k: np.array(sorted(v)) for k, v in prof.items()}


def time_dir(case, t):
    dirs = [d for d in os.listdir(case) if d.replace(".", "", 1).replace("e-", "", 1).isdigit()]
    return os.path.join(case, min(dirs, key=lambda d: abs(float(d) - t)))


def run_one(out, n, steps_per_period, np_fluid):
    name = f"oscyl_n{n}"
    src = os.path.join(out, name + "_src")
    shutil.rmtree(src, ignore_errors=True)
    info = make_case(os.path.join(src, "case"), n, steps_per_period)
    make_config(os.path.join(src, "run.yaml"), name, info["dx"])
    run_dir = os.path.join(out, name)
    wall = fc.run_tfsi(os.path.join(src, "case"), os.path.join(src, "run.yaml"), run_dir, np_fluid)
    case = os.path.join(run_dir, "case")
    nc, dx = info["nc"], info["dx"]
    xc = -CORE + (np.arange(nc) + 0.5) * dx
    ref = reference()
    errors, curves = {}, {}
    for ph, t in zip(PHASES, info["sample_times"]):
        U = fc.read_vectors(os.path.join(time_dir(case, t), "U"))[: nc * nc].reshape(nc, nc, 3)  # core block
        for (comp, p, x), data in ref.items():
            if p != ph:
                continue
            y = data[:, 0]
            ours = fc.bilinear(U[:, :, 0 if comp == "u" else 1], xc, xc, np.full_like(y, x * D), y * D) / UM
            peak = np.abs(data[:, 1]).max()
            errors[(comp, ph, x)] = (float(np.abs(ours - data[:, 1]).max() / peak),
                                     float(np.sqrt(np.mean((ours - data[:, 1]) ** 2)) / peak))
            yy = np.linspace(-1.5, 1.5, 121)
            curves[(comp, ph, x)] = (yy, fc.bilinear(U[:, :, 0 if comp == "u" else 1], xc, xc,
                                                     np.full_like(yy, x * D), yy * D) / UM, data)
    cells = int(open(os.path.join(case, "constant", "polyMesh", "owner")).read().split("nCells:")[1].split()[0])
    return dict(name=name, n=n, cells=cells, wall_s=wall, cores=np_fluid + 1, errors=errors, curves=curves,
                steps=round(info["t_end"] / info["dt"]))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, nargs="+", default=[10, 25], help="cells (and particles) per diameter")
    ap.add_argument("--steps-per-period", type=int, default=600, help="time steps per oscillation period")
    ap.add_argument("--out", default=os.path.join(fc.REPO, "build", "benchmarks", "oscillating_cylinder"))
    ap.add_argument("--np-fluid", type=int, default=1)
    ap.add_argument("--plot", default="")
    ap.add_argument("--assert-rms", type=float, default=None,
                    help="exit 1 unless the median over the profiles of RMS error / profile peak is below this (CI)")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rows = []
    print(f"{'case':12s} {'cells':>7s} {'steps':>6s} {'median max-err':>14s} {'max err':>8s} {'median rms':>10s} "
          f"{'wall s':>7s} {'cores':>5s}")
    for n in a.n:
        r = run_one(a.out, n, a.steps_per_period, a.np_fluid)
        e = np.array(list(r["errors"].values()))
        r["median"], r["max"], r["rms"] = float(np.median(e[:, 0])), float(e[:, 0].max()), float(np.median(e[:, 1]))
        rows.append(r)
        print(f"{r['name']:12s} {r['cells']:7d} {r['steps']:6d} {r['median']:14.3f} {r['max']:8.3f} {r['rms']:10.3f} "
              f"{r['wall_s']:7.1f} {r['cores']:5d}", flush=True)
        for k in sorted(r["errors"]):
            print(f"    {k[0]} phase {k[1]:3d} x/D = {k[2]:5.2f}: max |err| / peak = {r['errors'][k][0]:.3f}, "
                  f"rms / peak = {r['errors'][k][1]:.3f}")
    if a.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(4, 4, figsize=(13, 12), sharey=True)
        xs = (-0.6, 0.0, 0.6, 1.2)
        for col, x in enumerate(xs):
            for row, (comp, ph) in enumerate([("u", 180), ("v", 180), ("u", 210), ("v", 210)]):
                ax = axes[row][col]
                for r in rows:
                    yy, ours, data = r["curves"][(comp, ph, x)]
                    ax.plot(ours, yy, label=f"tfsi D/{r['n']}")
                ax.plot(data[:, 1], data[:, 0], "ko", ms=3, label="Dütsch et al. 1998")
                ax.set_title(f"{comp}/u_m, phase {ph}, x/D = {x}", fontsize=9)
                if row == 0 and col == 0:
                    ax.legend(fontsize=7)
        for ax in axes[-1]:
            ax.set_xlabel("velocity / u_m")
        for ax in axes[:, 0]:
            ax.set_ylabel("y / D")
        fig.tight_layout()
        fig.savefig(a.plot, dpi=80)
        print(f"plot: {a.plot}")
    if a.assert_rms is not None:
        bad = [r for r in rows if not r["rms"] < a.assert_rms]
        for r in bad:
            print(f"{r['name']}: median RMS profile error {r['rms']:.3f} >= {a.assert_rms}")
        print(f"{len(rows) - len(bad)} passed, {len(bad)} failed")
        sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
