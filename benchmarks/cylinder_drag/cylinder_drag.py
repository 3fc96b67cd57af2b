#!/usr/bin/python3
"""Drag of a static cylinder (paper Section 3.4, Table 1): mean Cd and Strouhal number at Re = 100 / 200.

2D channel 30 D x 15 D (x from -10 D to 20 D, no-slip walls at y = +-7.5 D), uniform inflow U = 1 m/s,
D = 1 m, nu = U D / Re. The cylinder is a static particle cloud of D/n (no PD solve), felt by the fluid
only through the direct forcing; Cd and Cl come from the forcing itself, eq. (43), written by the engine
every step. The mesh is uniform D/n (aligned with the particles) on [-2, 4] x [-2, 2] D and graded to
the outer boundaries. A 5 % cross flow in the initial field breaks the symmetry so that shedding starts
early. Mean Cd over the last third of the run; St from the zero crossings of Cl.
With --n N+L (or --amr L for every N) the mesh is D/N and refined L levels around the cylinder (docs/refinement.md: the fluid refines
the cells within coupling.active_margin of the particles, --amr-margin in D): the particles and the finest cells
are D/(n 2^L), and the step is that of the finest cells; a 2D cell split by hexRef8 is also split across the
depth, so the case is one base cell (D/n) deep and the cylinder's particles fill it.
Reference: Table 1 of the paper (`benchmarks/reference/cylinder_unbounded_cd_st.csv`, grade C): Cd = 1.39
(Re 100) and 1.37 (Re 200) for this set-up, literature 1.35-1.45 and 1.36-1.43.

usage: cylinder_drag.py [--re 100] [--n 10 25 10+2] [--amr L] [--amr-margin M] [--t-end 150] [--out DIR] [--plot FILE.png]
                        [--json FILE]
"""
import argparse
import os
import shutil
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
import foamcase as fc  # noqa: E402

D, U = 1.0, 1.0
XL = [-10.0, -2.0, 4.0, 20.0]
YL = [-7.5, -2.0, 2.0, 7.5]
PAPER = {100: 1.39, 200: 1.37}


def make_case(case, n, re_number, t_end, p_solver="pcg", levels=0):
    dx = D / n
    nu = U * D / re_number
    dt = 0.4 * dx / 2 ** levels / U
    ncx = round((XL[2] - XL[1]) / dx)
    ncy = round((YL[2] - YL[1]) / dx)
    nxo = [max(6, round(n * 0.9)), ncx, max(8, round(n * 1.3))]
    nyo = [max(6, round(n * 0.7)), ncy, max(6, round(n * 0.7))]
    fc.blockmesh_3x3(case, XL, YL, nxo, nyo, [1 / 10, 1, 12], [1 / 8, 1, 8], dx,
                     {"inlet": ("patch", ["left"]), "outlet": ("patch", ["right"]), "walls": ("wall", ["bottom", "top"])})
    fc.control_dict(case, t_end, dt, "runTime", t_end)
    fc.write_common(case, nu, p_solver=p_solver)
    fc.write(f"{case}/0/U", fc.HEADER % ("volVectorField", "U") + f"""
dimensions [0 1 -1 0 0 0 0]; internalField uniform ({U} {0.05 * U} 0);  // a small cross flow starts the shedding
boundaryField {{ inlet {{ type fixedValue; value uniform ({U} 0 0); }} outlet {{ type zeroGradient; }}
                 walls {{ type noSlip; }} frontAndBack {{ type empty; }} }}
""")
    fc.write(f"{case}/0/p", fc.HEADER % ("volScalarField", "p") + """
dimensions [0 2 -2 0 0 0 0]; internalField uniform 0;
boundaryField { inlet { type zeroGradient; } outlet { type fixedValue; value uniform 0; }
                walls { type zeroGradient; } frontAndBack { type empty; } }
""")
    return dict(dx=dx, dt=dt)


def make_config(path, name, dx, levels=0, margin=None):
    """dx: the base cells (and the depth); the particles are dx / 2^levels."""
    fc.write(path, fc.rigid_config(name, dx / 2 ** levels, f"""  - name: cylinder
    kind: static
    shape: {{type: cylinder, base: [0, 0, 0], axis: [0, 0, {dx}], radius: {D / 2}}}
""", diagnostics=f"reference_velocity: {U}, reference_area: {D * dx}, drag_direction: [1, 0, 0], "
                 "lift_direction: [0, 1, 0]",
        extra=fc.refinement_yaml(levels, margin=None if margin is None else margin * D)))


def strouhal(t, cl):
    """Frequency of Cl from its upward zero crossings, times D/U."""
    s = np.sign(cl - cl.mean())
    up = np.where((s[:-1] < 0) & (s[1:] >= 0))[0]
    if len(up) < 3:
        return float("nan")
    tc = t[up]
    return float(D / U / np.mean(np.diff(tc)))


def run_one(out, re_number, n, t_end, np_fluid, p_solver="pcg", levels=0, margin=None):
    name = f"cyl_re{re_number}_n{n}" + (f"_amr{levels}" + (f"_m{margin:g}" if margin is not None else "")
                                        if levels else "")
    src = os.path.join(out, name + "_src")
    shutil.rmtree(src, ignore_errors=True)
    info = make_case(os.path.join(src, "case"), n, re_number, t_end, p_solver, levels)
    make_config(os.path.join(src, "run.yaml"), name, info["dx"], levels, margin)
    run_dir = os.path.join(out, name)
    wall = fc.run_tfsi(os.path.join(src, "case"), os.path.join(src, "run.yaml"), run_dir, np_fluid)
    d = np.genfromtxt(os.path.join(run_dir, "output", f"{name}_coupling.csv"), delimiter=",", names=True)
    d = d[d["dt"] > 0]
    late = d["time"] > (2.0 / 3.0) * t_end
    cd = float(np.mean(d["cd"][late]))
    st = strouhal(d["time"][late], d["cl"][late])
    cells = int(d["fluid_cells"][-1])  # with --amr: the refined mesh's
    return dict(name=name, re=re_number, n=n, levels=levels, cells=cells, mean_cells=float(np.mean(d["fluid_cells"])),
                cd=cd, st=st, wall_s=wall, cores=np_fluid + 1, t=d["time"], cd_t=d["cd"], cl_t=d["cl"],
                cells_t=d["fluid_cells"], steps=len(d))


def mesh_spec(text):
    """--n item: "N" (uniform D/N) or "N+L" (D/N refined L levels around the cylinder) -> (N, L or None)."""
    n, _, levels = text.partition("+")
    try:
        spec = (int(n), int(levels) if levels else None)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not N or N+L (integers)")
    if spec[0] < 2 or (spec[1] is not None and not 0 <= spec[1] <= 4):
        raise argparse.ArgumentTypeError(f"'{text}': need N >= 2 and 0 <= L <= 4")
    return spec


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--re", type=int, nargs="+", default=[100])
    ap.add_argument("--n", type=mesh_spec, nargs="+", default=[(10, None), (25, None)],
                    help="cells (and particles) per diameter: N uniform, N+L refined L levels around the cylinder")
    ap.add_argument("--amr", type=int, default=0, metavar="L",
                    help="refine L levels around the cylinder (adaptive refinement; --n is then the base mesh)")
    ap.add_argument("--amr-margin", type=float, default=None, metavar="M",
                    help="with --amr: refine the cells within M D of the cylinder (coupling.active_margin)")
    ap.add_argument("--t-end", type=float, default=150.0, help="simulated time in D/U")
    ap.add_argument("--out", default=os.path.join(fc.REPO, "build", "benchmarks", "cylinder_drag"))
    ap.add_argument("--np-fluid", type=int, default=1)
    ap.add_argument("--p-solver", choices=sorted(fc.P_SOLVERS), default="pcg",
                    help="pressure solver (the same solution to the tolerance; gamg was slower than pcg at D/50)")
    ap.add_argument("--plot", default="")
    ap.add_argument("--json", default="", help="write the result table as JSON")
    ap.add_argument("--assert-cd", type=float, nargs=2, default=None, metavar=("LO", "HI"),
                    help="exit 1 unless every mean Cd lies in [LO, HI] (CI)")
    ap.add_argument("--assert-st", type=float, nargs=2, default=None, metavar=("LO", "HI"),
                    help="exit 1 unless every St lies in [LO, HI] (CI)")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rows = []
    print(f"{'case':16s} {'cells':>7s} {'steps':>6s} {'mean Cd':>8s} {'paper':>6s} {'rel err':>8s} {'St':>6s} "
          f"{'wall s':>7s} {'cores':>5s}")
    for re_number in a.re:
        for n, levels in a.n:
            r = run_one(a.out, re_number, n, a.t_end, a.np_fluid, a.p_solver, a.amr if levels is None else levels,
                        a.amr_margin)
            r["run_dir"] = os.path.join(a.out, r["name"])
            rows.append(r)
            ref = PAPER.get(re_number, float("nan"))
            print(f"{r['name']:16s} {r['cells']:7d} {r['steps']:6d} {r['cd']:8.3f} {ref:6.2f} "
                  f"{(r['cd'] - ref) / ref:8.3f} {r['st']:6.3f} {r['wall_s']:7.1f} {r['cores']:5d}", flush=True)
    if a.json:
        import json
        keep = ("name", "re", "n", "levels", "cells", "mean_cells", "cd", "st", "wall_s", "cores", "steps", "run_dir")
        json.dump([{k: r[k] for k in keep} for r in rows], open(a.json, "w"), indent=1)
    if a.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
        for r in rows:
            ax1.plot(r["t"], r["cd_t"], label=f"Re {r['re']}, D/{r['n']}" + (f" + {r['levels']} levels" if r["levels"] else ""))
            ax2.plot(r["t"], r["cl_t"])
        for re_number, ref in PAPER.items():
            if re_number in a.re:
                ax1.axhline(ref, color="k", ls="--", lw=0.8, label=f"paper, Re {re_number}")
        ax1.set_ylabel("Cd (43)")
        ax2.set_ylabel("Cl (43)")
        ax2.set_xlabel("t U / D")
        ax1.set_ylim(0.8, 2.5)
        ax1.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(a.plot, dpi=90)
        print(f"plot: {a.plot}")
    if a.assert_cd or a.assert_st:
        bad = []
        for r in rows:
            if a.assert_cd and not a.assert_cd[0] <= r["cd"] <= a.assert_cd[1]:
                bad.append(f"{r['name']}: mean Cd {r['cd']:.3f} outside {a.assert_cd}")
            if a.assert_st and not a.assert_st[0] <= r["st"] <= a.assert_st[1]:
                bad.append(f"{r['name']}: St {r['st']:.3f} outside {a.assert_st}")
        print("\n".join(bad) if bad else "all bounds hold")
        print(f"{len(rows) - len(set(b.split(':')[0] for b in bad))} passed, {len(set(b.split(':')[0] for b in bad))} failed")
        sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
