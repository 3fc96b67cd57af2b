#!/usr/bin/python3
"""Drag of a static sphere (paper Section 3.4, Table 1): mean Cd at Re = 100 / 250.

10 D cube (x, y, z in [-5, 5] D, the sphere of D = 1 m at the centre), uniform inflow U = 1 m/s at x = -5 D,
zero-gradient outflow at x = 5 D, slip walls on the four sides (the paper's set-up), nu = U D / Re. The sphere
is a static particle cloud of D/n (no PD solve), felt by the fluid only through the direct forcing; Cd comes
from the forcing itself, eq. (43) with A = pi D^2 / 4, written by the engine every step.
Mesh: a uniform hexahedral base mesh refined 2:1 (topoSet + refineMesh, hexRef8) in nested boxes around the
sphere, so that the cells are cubes of D/n (aligned with the particle lattice: faces at multiples of D/n)
on about [-0.7, 0.8] x [-0.7, 0.7]^2 D and double in size in each coarser box (the cells at a level change are
split-hex polyhedra). A graded blockMesh would carry the fine spacing out to the boundaries in slabs: 3-4 times
the cells for the same spacing at the sphere. Mean Cd over the last quarter of the
run, 20 D/U at Re 100 and 30 D/U at Re 250 (both steady wakes; the drift over that window is reported).
Reference: Table 1 of the paper, 1.11 (Re 100) and 0.75 (Re 250), and the correlations and digitised data of
`benchmarks/reference/sphere_drag_reference.csv` (Schiller-Naumann 1.092 / 0.735, Johnson & Patel 1999 1.102
at Re 100).

usage: sphere_drag.py [--re 100 250] [--n 8 12 16 24] [--t-end T] [--out DIR] [--plot FILE.png] [--reuse]
                      [--assert-cd LO HI]
"""
import argparse
import csv
import math
import os
import shutil
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
import foamcase as fc  # noqa: E402

D, U, HALF = 1.0, 1.0, 5.0
PAPER = {100: 1.11, 250: 0.75}
T_END = {100: 20.0, 250: 30.0}  # simulated time in D/U: the longer wake at Re 250 takes longer to settle
# Refinement boxes (x0, x1, half width in y and z), in D, finest first: the finest holds the sphere, its
# active margin (2 d_p) and a little of the near wake; each coarser box adds a margin of several of its cells.
BOXES = [(-0.7, 0.8, 0.7), (-1.2, 1.7, 1.2), (-2.0, 3.0, 2.0), (-3.3, 5.0, 3.3)]


def refinement_levels(n):
    """Number of 2:1 refinement levels L and base spacing h0 = 2^L D / n: the largest L <= len(BOXES) for which
    the 10 D cube holds a whole number of base cells not coarser than 1.2 D."""
    for levels in range(len(BOXES), 0, -1):
        h0 = 2 ** levels * D / n
        cells = 2 * HALF / h0
        if h0 <= 1.2 and abs(cells - round(cells)) < 1e-9:
            return levels, h0
    raise SystemExit(f"D/{n}: no refinement hierarchy fits the 10 D cube")


def write_base_mesh(case, h0):
    nb = round(2 * HALF / h0)
    v = [(x, y, z) for z in (-HALF, HALF) for y in (-HALF, HALF) for x in (-HALF, HALF)]
    verts = " ".join(f"({x} {y} {z})" for x, y, z in [v[0], v[1], v[3], v[2], v[4], v[5], v[7], v[6]])
    fc.write(f"{case}/system/blockMeshDict", fc.HEADER % ("dictionary", "blockMeshDict") + f"""
vertices ( {verts} );
blocks ( hex (0 1 2 3 4 5 6 7) ({nb} {nb} {nb}) simpleGrading (1 1 1) );
boundary
(
    inlet  {{ type patch; faces ( (0 4 7 3) ); }}
    outlet {{ type patch; faces ( (1 2 6 5) ); }}
    sides  {{ type patch; faces ( (0 1 5 4) (3 7 6 2) (0 3 2 1) (4 5 6 7) ); }}
);
""")


def write_refinement_dicts(case, box):
    x0, x1, w = box
    fc.write(f"{case}/system/topoSetDict", fc.HEADER % ("dictionary", "topoSetDict") + f"""
actions ( {{ name refine; type cellSet; action new; source boxToCell; box ({x0} {-w} {-w}) ({x1} {w} {w}); }} );
""")
    fc.write(f"{case}/system/refineMeshDict", fc.HEADER % ("dictionary", "refineMeshDict") + """
set refine; coordinateSystem global; globalCoeffs { tan1 (1 0 0); tan2 (0 1 0); }
directions (tan1 tan2 normal); useHexTopology yes; geometricCut no; writeMesh no;
""")


def make_mesh(case, n):
    """Base mesh, then refinement in the boxes from the coarsest to the finest (each halves the spacing)."""
    levels, h0 = refinement_levels(n)
    write_base_mesh(case, h0)
    fc.run_foam(case, "blockMesh")
    for box in reversed(BOXES[:levels]):
        write_refinement_dicts(case, box)
        fc.run_foam(case, "topoSet")
        fc.run_foam(case, "refineMesh", "-overwrite", "-dict", "system/refineMeshDict")
    check = fc.run_foam(case, "checkMesh")
    if "Mesh OK" not in check:
        raise SystemExit(f"checkMesh does not pass for D/{n} (log: {case}/log.checkMesh)")
    return levels, h0


def make_case(case, n, re_number, t_end, courant):
    dx = D / n
    nu = U * D / re_number
    dt = courant * dx / U
    fc.control_dict(case, t_end, dt, "runTime", t_end)
    fc.write_common(case, nu)
    levels, h0 = make_mesh(case, n)
    fc.write(f"{case}/0/U", fc.HEADER % ("volVectorField", "U") + f"""
dimensions [0 1 -1 0 0 0 0]; internalField uniform ({U} 0 0);
boundaryField {{ inlet {{ type fixedValue; value uniform ({U} 0 0); }} outlet {{ type zeroGradient; }}
                 sides {{ type slip; }} }}
""")
    fc.write(f"{case}/0/p", fc.HEADER % ("volScalarField", "p") + """
dimensions [0 2 -2 0 0 0 0]; internalField uniform 0;
boundaryField { inlet { type zeroGradient; } outlet { type fixedValue; value uniform 0; }
                sides { type zeroGradient; } }
""")
    return dict(dx=dx, dt=dt, levels=levels, h0=h0)


def make_config(path, name, dx):
    fc.write(path, fc.rigid_config(name, dx, f"""  - name: sphere
    kind: static
    shape: {{type: sphere, centre: [0, 0, 0], radius: {D / 2}}}
""", diagnostics=f"reference_velocity: {U}, reference_area: {math.pi * D * D / 4}, drag_direction: [1, 0, 0], "
                 "lift_direction: [0, 1, 0]"))


def reference():
    """{source: {Re: Cd}} from benchmarks/reference/sphere_drag_reference.csv."""
    out = {}
    with open(os.path.join(fc.REFERENCE, "sphere_drag_reference.csv")) as f:
        for r in csv.DictReader(line for line in f if not line.startswith("#")):
            out.setdefault(r["source"], {})[float(r["Re"])] = float(r["Cd"])
    return out


def schiller_naumann(re_number):
    return 24.0 / re_number * (1.0 + 0.15 * re_number ** 0.687)


def n_cells(case):
    return int(open(os.path.join(case, "constant", "polyMesh", "owner")).read().split("nCells:")[1].split()[0])


def same_run(src, run_dir):
    """Did run_dir finish a run of exactly this case and config?"""
    files = ["run.yaml", "case/system/controlDict", "case/system/fvSolution", "case/constant/transportProperties",
             "case/constant/polyMesh/owner"]
    try:
        return os.path.exists(os.path.join(run_dir, "wall_s.txt")) and all(
            open(os.path.join(src, f)).read() == open(os.path.join(run_dir, f)).read() for f in files)
    except OSError:
        return False


def run_one(out, re_number, n, t_end, courant, np_fluid, reuse):
    name = f"sphere_re{re_number}_n{n}"
    src = os.path.join(out, name + "_src")
    shutil.rmtree(src, ignore_errors=True)
    info = make_case(os.path.join(src, "case"), n, re_number, t_end, courant)
    make_config(os.path.join(src, "run.yaml"), name, info["dx"])
    run_dir = os.path.join(out, name)
    if reuse and same_run(src, run_dir):
        wall = float(open(os.path.join(run_dir, "wall_s.txt")).read())
        print(f"  (reusing the finished run in {run_dir})", flush=True)
    else:
        wall = fc.run_tfsi(os.path.join(src, "case"), os.path.join(src, "run.yaml"), run_dir, np_fluid)
        fc.write(os.path.join(run_dir, "wall_s.txt"), f"{wall:.1f}\n")
    d = np.genfromtxt(os.path.join(run_dir, "output", f"{name}_coupling.csv"), delimiter=",", names=True)
    d = d[d["dt"] > 0]
    late = d["time"] > 0.75 * t_end
    q = 0.5 * U * U * math.pi * D * D / 4
    side = np.hypot(d["fluid_fy"], d["fluid_fz"]) / 1000.0 / q  # lateral force coefficient (any direction)
    half = len(d["cd"][late]) // 2
    drift = float(np.mean(d["cd"][late][half:]) - np.mean(d["cd"][late][:half]))
    return dict(name=name, re=re_number, n=n, cells=n_cells(os.path.join(run_dir, "case")), levels=info["levels"],
                cd=float(np.mean(d["cd"][late])), drift=drift, cside=float(np.mean(side[late])),
                particles=int(d["particles"][-1]), wall_s=wall, cpu_s=fluid_cpu_seconds(run_dir), cores=np_fluid + 1,
                t=d["time"], cd_t=d["cd"],
                steps=len(d))


def fluid_cpu_seconds(run_dir):
    """pimpleFoam's own ExecutionTime (CPU seconds of the fluid rank): less sensitive to other jobs than wall time."""
    last = None
    with open(os.path.join(run_dir, "log.tfsi"), errors="replace") as f:
        for line in f:
            if line.startswith("ExecutionTime"):
                last = line
    return float(last.split("=")[1].split()[0]) if last else float("nan")


def plot(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    colours = {100: "C0", 250: "C3"}
    ax1.axhspan(-5, 5, color="0.9", label="5 % target band")
    for re_number in sorted({r["re"] for r in rows}):
        rr = sorted([r for r in rows if r["re"] == re_number], key=lambda r: r["n"])
        ref = PAPER[re_number]
        err = [(r["cd"] - ref) / ref * 100 for r in rr]
        ax1.semilogx([r["wall_s"] for r in rr], err, "o-", color=colours.get(re_number),
                     label=f"Re {re_number} vs paper")
        sn = schiller_naumann(re_number)
        ax1.semilogx([r["wall_s"] for r in rr], [(r["cd"] - sn) / sn * 100 for r in rr], "s:",
                     color=colours.get(re_number), ms=3, lw=0.8, label=f"Re {re_number} vs Schiller-Naumann")
        for r, e in zip(rr, err):
            ax1.annotate(f"D/{r['n']}", (r["wall_s"], e), fontsize=7, xytext=(3, 3), textcoords="offset points")
        for i, r in enumerate(rr):
            ls = ["-", "--", "-.", ":"][i % 4]
            ax2.plot(r["t"], r["cd_t"], ls, color=colours.get(re_number), lw=1, label=f"Re {re_number}, D/{r['n']}")
        ax2.axhline(ref, color=colours.get(re_number), lw=0.6)
        ax2.axhline(schiller_naumann(re_number), color=colours.get(re_number), lw=0.6, ls=":")
    ax1.axhline(0, color="k", lw=0.5)
    ax1.set_xlabel("wall time (s), 2 cores shared with other jobs (1 fluid + 1 engine rank)")
    ax1.set_ylabel("(Cd - reference) / reference (%)")
    ax1.set_ylim(-25, 10)
    ax1.legend(fontsize=7)
    ax2.set_xlabel("t U / D")
    ax2.set_ylabel("Cd (43)")
    ax2.set_ylim(0.4, 1.8)
    ax2.legend(fontsize=7, ncol=2)
    ax2.set_title("solid: paper (Table 1), dotted: Schiller-Naumann", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    print(f"plot: {path}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--re", type=int, nargs="+", default=[100, 250])
    ap.add_argument("--n", type=int, nargs="+", default=[8, 12, 16, 24], help="cells (and particles) per diameter")
    ap.add_argument("--t-end", type=float, default=None,
                    help="simulated time in D/U (default: 20 at Re 100, 30 at 250)")
    ap.add_argument("--courant", type=float, default=0.5, help="dt = courant D / (n U)")
    ap.add_argument("--out", default=os.path.join(fc.REPO, "build", "benchmarks", "sphere_drag"))
    ap.add_argument("--np-fluid", type=int, default=1)
    ap.add_argument("--plot", default="")
    ap.add_argument("--reuse", action="store_true",
                    help="take the result of a finished run in --out with identical case and config instead of "
                         "rerunning")
    ap.add_argument("--assert-cd", type=float, nargs=2, default=None, metavar=("LO", "HI"),
                    help="exit 1 unless every mean Cd lies in [LO, HI] (CI)")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    refs = reference()
    rows = []
    print(f"{'case':18s} {'cells':>8s} {'parts':>6s} {'steps':>6s} {'mean Cd':>8s} {'drift':>7s} {'paper':>6s} "
          f"{'rel err':>8s} {'S-N':>6s} {'rel err':>8s} {'C_side':>7s} {'wall s':>7s} {'CPU s':>7s} {'cores':>5s}")
    for re_number in a.re:
        for n in a.n:
            t_end = a.t_end or T_END.get(re_number, 30.0)
            r = run_one(a.out, re_number, n, t_end, a.courant, a.np_fluid, a.reuse)
            rows.append(r)
            ref = PAPER.get(re_number, float("nan"))
            sn = refs["Schiller_Naumann_1933"].get(float(re_number), schiller_naumann(re_number))
            print(f"{r['name']:18s} {r['cells']:8d} {r['particles']:6d} {r['steps']:6d} {r['cd']:8.3f} "
                  f"{r['drift']:7.4f} {ref:6.2f} {(r['cd'] - ref) / ref:8.3f} {sn:6.3f} {(r['cd'] - sn) / sn:8.3f} "
                  f"{r['cside']:7.4f} {r['wall_s']:7.1f} {r['cpu_s']:7.1f} {r['cores']:5d}", flush=True)
    for src, vals in refs.items():
        if "digitised" in src or "Fig" in src:
            print(f"  {src}: " + ", ".join(f"Re {k:g}: {v:.3f}" for k, v in sorted(vals.items()) if k in (100, 250)))
    if a.plot:
        plot(rows, a.plot)
    if a.assert_cd:
        bad = [r for r in rows if not a.assert_cd[0] <= r["cd"] <= a.assert_cd[1]]
        for r in bad:
            print(f"{r['name']}: mean Cd {r['cd']:.3f} outside {a.assert_cd}")
        print(f"{len(rows) - len(bad)} passed, {len(bad)} failed")
        sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
