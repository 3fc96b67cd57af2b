#!/usr/bin/python3
"""Lid-driven cavity with immersed walls (paper Section 3.2, Fig. 6a) against Ghia, Ghia & Shin (1982).

The 1 m cavity's left, right and bottom walls are a cloud of static particles (d_p = 0.02 m, three particles
thick, so that at least one layer of CFD cells is fully solid); the lid is the moving top boundary of the CFD
domain; an outer fluid region of 0.04 m surrounds the immersed walls and ends at zero-gradient dummy walls.
The fluid is held inside by direct forcing alone. For each (Re, N) the script meshes, runs the coupled job
(build/bin/tfsi), samples u(x = 0.5, y) and v(x, y = 0.5), compares them with Ghia's Tables I and II
(read from benchmarks/reference; entries flagged as suspect there are left out), and prints a table with the
leakage flux (sum of |phi| over the dummy walls, m^3/s), the slip (max |u| over fully solid cells, m/s) and
the largest net interface power over the run (W; <= 0 means the coupling only dissipates, Appendix A.4).

usage: cavity.py [--re 100 1000] [--n 40 80] [--out DIR] [--np-fluid 1] [--plot FILE.png]
"""
import argparse
import csv
import json
import os
import re
import shutil
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
import foamcase as fc  # noqa: E402
from foamcase import HEADER, REFERENCE, REPO, write  # noqa: E402

L = 1.0          # cavity size, m
DP = 0.02        # particle spacing, m (paper)
WALL = 3 * DP    # immersed wall thickness
OUTER = 0.04     # outer fluid region beyond the immersed walls
X0, X1 = -WALL - OUTER, L + WALL + OUTER
Y0, Y1 = -WALL - OUTER, L

def make_case(case, re_number, n):
    """n = cells across the cavity; the mesh is uniform and aligned with the particle lattice."""
    dx = L / n
    nx = round((X1 - X0) / dx)
    ny = round((Y1 - Y0) / dx)
    nu = 1.0 * L / re_number
    dt = 0.5 * dx / 1.0                      # Courant number 0.5 at the lid speed
    t_end = {100: 15.0, 400: 30.0, 1000: 50.0, 5000: 150.0}.get(re_number, 50.0)
    # Three blocks along x so that the lid covers the cavity [0, L] only; the top of the immersed walls and
    # of the outer region belongs to the dummy walls.
    nw = round((0 - X0) / dx)
    nc = round(L / dx)
    xs = [X0, 0.0, L, X1]
    verts = []
    for z in (0.0, DP):
        for y in (Y0, Y1):
            for x in xs:
                verts.append(f"({x} {y} {z})")
    # vertex index: x index i (0..3), y index j (0..1), z index k (0..1) -> 8k + 4j + i
    vid = lambda i, j, k: 8 * k + 4 * j + i  # noqa: E731

    def hexb(i, ncells):
        return (f"hex ({vid(i,0,0)} {vid(i+1,0,0)} {vid(i+1,1,0)} {vid(i,1,0)} {vid(i,0,1)} {vid(i+1,0,1)} "
                f"{vid(i+1,1,1)} {vid(i,1,1)}) ({ncells} {ny} 1) simpleGrading (1 1 1)")

    def top(i):
        return f"({vid(i,1,0)} {vid(i,1,1)} {vid(i+1,1,1)} {vid(i+1,1,0)})"

    def bottom(i):
        return f"({vid(i,0,0)} {vid(i+1,0,0)} {vid(i+1,0,1)} {vid(i,0,1)})"
    outer = [top(0), top(2), bottom(0), bottom(1), bottom(2),
             f"({vid(0,0,0)} {vid(0,0,1)} {vid(0,1,1)} {vid(0,1,0)})",
             f"({vid(3,0,0)} {vid(3,1,0)} {vid(3,1,1)} {vid(3,0,1)})"]
    fb = [f"({vid(i,0,0)} {vid(i,1,0)} {vid(i+1,1,0)} {vid(i+1,0,0)})" for i in range(3)] + \
         [f"({vid(i,0,1)} {vid(i+1,0,1)} {vid(i+1,1,1)} {vid(i,1,1)})" for i in range(3)]
    write(f"{case}/system/blockMeshDict", HEADER % ("dictionary", "blockMeshDict") + f"""
vertices ( {' '.join(verts)} );
blocks ( {hexb(0, nw)} {hexb(1, nc)} {hexb(2, nw)} );
boundary
(
    lid {{ type wall; faces ( {top(1)} ); }}
    outer {{ type wall; faces ( {' '.join(outer)} ); }}
    frontAndBack {{ type empty; faces ( {' '.join(fb)} ); }}
);
""")
    info_blocks = (nw, nc)
    fc.control_dict(case, t_end, dt, "runTime", t_end)
    fc.write_common(case, nu)
    write(f"{case}/0/U", HEADER % ("volVectorField", "U") + """
dimensions [0 1 -1 0 0 0 0]; internalField uniform (0 0 0);
boundaryField { lid { type fixedValue; value uniform (1 0 0); } outer { type zeroGradient; } frontAndBack { type empty; } }
""")
    write(f"{case}/0/p", HEADER % ("volScalarField", "p") + """
dimensions [0 2 -2 0 0 0 0]; internalField uniform 0;
boundaryField { lid { type zeroGradient; } outer { type zeroGradient; } frontAndBack { type empty; } }
""")
    return dict(nx=nx, ny=ny, dx=dx, dt=dt, t_end=t_end, nu=nu, blocks=info_blocks)


def make_config(path, name):
    # 2D: the mesh is one cell of depth d_p thick and the walls one particle layer deep, so each particle
    # cuboid spans the depth exactly.
    write(path, fc.rigid_config(name, DP, f"""\
  - {{name: left, kind: static, shape: {{type: box, min: [{-WALL}, {-WALL}, 0], max: [0, {L}, {DP}]}}}}
  - {{name: right, kind: static, shape: {{type: box, min: [{L}, {-WALL}, 0], max: [{L + WALL}, {L}, {DP}]}}}}
  - {{name: bottom, kind: static, shape: {{type: box, min: [0, {-WALL}, 0], max: [{L}, 0, {DP}]}}}}
"""))


def patch_flux(path, patch):
    """Sum of |phi| over the faces of one boundary patch."""
    text = open(path).read()
    m = re.search(patch + r"\s*\{[^}]*?value\s+(nonuniform\s+List<scalar>\s*(\d+)\s*\(([^)]*)\)|uniform\s+([-0-9.eE+]+))",
                  text, re.S)
    if m.group(4) is not None:
        return abs(float(m.group(4)))
    return float(np.abs(np.array(m.group(3).split(), dtype=float)).sum())


def ghia(re_number):
    def load(name, col):
        with open(os.path.join(REFERENCE, name)) as f:
            rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
        first = list(rows[0].keys())[0]
        # Entries flagged as suspect for this Re (see ghia1982_discrepancies.csv) are left out.
        rows = [r for r in rows if f"Re{re_number}:" not in (r.get("note") or "")]
        return np.array([float(r[first]) for r in rows]), np.array([float(r[col]) for r in rows])
    yu, uu = load("ghia1982_table1_u_vertical_centreline.csv", f"u_Re{re_number}")
    xv, vv = load("ghia1982_table2_v_horizontal_centreline.csv", f"v_Re{re_number}")
    return yu, uu, xv, vv


def run_one(out, re_number, n, np_fluid):
    name = f"cavity_re{re_number}_n{n}"
    src = os.path.join(out, name + "_src")
    shutil.rmtree(src, ignore_errors=True)
    info = make_case(os.path.join(src, "case"), re_number, n)
    make_config(os.path.join(src, "run.yaml"), name)
    run_dir = os.path.join(out, name)
    wall = fc.run_tfsi(os.path.join(src, "case"), os.path.join(src, "run.yaml"), run_dir, np_fluid)
    case = os.path.join(run_dir, "case")
    tdir = f"{info['t_end']:g}"
    if np_fluid > 1:
        subprocess.run(["reconstructPar", "-latestTime", "-case", case], capture_output=True, check=True)
    U = fc.read_vectors(os.path.join(case, tdir, "U"))
    leak = patch_flux(os.path.join(case, tdir, "phi"), "outer")
    # blockMesh numbers cells block by block, x fastest inside a block: assemble the global (ny, nx) grid.
    nw, nc = info["blocks"]
    parts, start = [], 0
    for w in (nw, nc, nw):
        parts.append(U[start:start + w * info["ny"]].reshape(info["ny"], w, 3))
        start += w * info["ny"]
    grid = np.concatenate(parts, axis=1)
    yu, uu, xv, vv = ghia(re_number)
    xc = X0 + (np.arange(info["nx"]) + 0.5) * info["dx"]
    yc = Y0 + (np.arange(info["ny"]) + 0.5) * info["dx"]
    u_ours = fc.bilinear(grid[:, :, 0], xc, yc, np.full_like(yu, 0.5), yu)
    v_ours = fc.bilinear(grid[:, :, 1], xc, yc, xv, np.full_like(xv, 0.5))
    err = np.concatenate([u_ours - uu, v_ours - vv])
    summary = json.load(open(os.path.join(run_dir, "output", f"{name}_summary.json")))
    log = np.genfromtxt(os.path.join(run_dir, "output", f"{name}_coupling.csv"), delimiter=",", names=True)
    # Static walls take no energy from the flow and give none: the interface power must be <= 0 (A.4).
    max_power = float(np.nanmax(log["power_net"]))
    return dict(name=name, re=re_number, n=n, cells=summary["fluid_cells"], particles=summary["particles"],
                steps=summary["steps"], wall_s=wall, cores=np_fluid + 1, max_err=float(np.abs(err).max()),
                rms_err=float(np.sqrt(np.mean(err ** 2))), leak=leak, slip=summary["solid_slip_final"], max_power=max_power, u=(yu, uu, u_ours), v=(xv, vv, v_ours))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--re", type=int, nargs="+", default=[100, 1000])
    ap.add_argument("--n", type=int, nargs="+", default=[40, 80])
    ap.add_argument("--out", default=os.path.join(REPO, "build", "benchmarks", "cavity"))
    ap.add_argument("--np-fluid", type=int, default=1)
    ap.add_argument("--plot", default="")
    ap.add_argument("--json", default="")
    ap.add_argument("--assert-max-err", type=float, default=None,
                    help="exit 1 unless every case's max |error| against Ghia is below this (CI)")
    ap.add_argument("--assert-leak", type=float, default=None,
                    help="exit 1 unless every case's leakage flux is below this, m^3/s (CI)")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rows = []
    print(f"{'case':24s} {'cells':>7s} {'particles':>9s} {'steps':>6s} {'max|err|':>9s} {'rms err':>8s} "
          f"{'leak flux':>10s} {'slip':>9s} {'max P_net':>10s} {'wall s':>7s} {'cores':>5s}")
    for re_number in a.re:
        for n in a.n:
            r = run_one(a.out, re_number, n, a.np_fluid)
            rows.append(r)
            print(f"{r['name']:24s} {r['cells']:7.0f} {r['particles']:9d} {r['steps']:6d} {r['max_err']:9.4f} "
                  f"{r['rms_err']:8.4f} {r['leak']:10.3g} {r['slip']:9.2g} {r['max_power']:10.3g} {r['wall_s']:7.1f} {r['cores']:5d}", flush=True)
    bad = []
    for r in rows:
        if a.assert_max_err is not None and not r["max_err"] < a.assert_max_err:
            bad.append(f"{r['name']}: max |err| {r['max_err']:.4f} >= {a.assert_max_err}")
        if a.assert_leak is not None and not r["leak"] < a.assert_leak:
            bad.append(f"{r['name']}: leakage {r['leak']:.3g} >= {a.assert_leak}")
        if a.assert_leak is not None and not r["max_power"] <= 0:
            bad.append(f"{r['name']}: the interface power is positive ({r['max_power']:.3g} W): not dissipative")
    if a.json:
        with open(a.json, "w") as f:
            json.dump([{k: v for k, v in r.items() if k not in ("u", "v")} for r in rows], f, indent=1)
    if a.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        res = sorted(set(r["re"] for r in rows))
        fig, axes = plt.subplots(1, len(res), figsize=(5 * len(res), 4.5), squeeze=False)
        for ax, re_number in zip(axes[0], res):
            for r in [r for r in rows if r["re"] == re_number]:
                yu, uu, uo = r["u"]
                xv, vv, vo = r["v"]
                ax.plot(uo, yu, "-", label=f"u(0.5, y), N={r['n']}")
                ax.plot(xv, vo, "--", label=f"v(x, 0.5), N={r['n']}")
            ax.plot(uu, yu, "ko", ms=4, label="Ghia et al. 1982")
            ax.plot(xv, vv, "ks", ms=4, mfc="none")
            ax.set_title(f"Re = {re_number}, immersed walls")
            ax.set_xlabel("u, v / U_lid; position / L")
            ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(a.plot, dpi=100)
        print(f"plot: {a.plot}")
    if a.assert_max_err is not None or a.assert_leak is not None:
        print("\n".join(bad) if bad else "all bounds hold")
        print(f"{len(rows) - len(set(b.split(':')[0] for b in bad))} passed, {len(set(b.split(':')[0] for b in bad))} failed")
        sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
