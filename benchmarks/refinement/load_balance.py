#!/usr/bin/python3
"""Load balance of adaptive refinement on several fluid ranks (docs/refinement.md, "Parallel runs").

OpenFOAM v1912 refines in parallel but does not move cells between ranks, so the rank whose subdomain holds the
body holds its fine cells. This runs one refining case on N = 1 and N = 2 fluid ranks (a 'simple' decomposition
into two slabs along x) with a prescribed sphere that starts in the middle of rank 0's slab and moves along x, and
prints, at every written time, each rank's cells, and for the whole run the wall time and the fluid's share of a
step (the engine's cost line). The peer is the same case on a uniform mesh of the base cells, N = 1 and 2, whose
slabs hold equal cell counts.

--split y cuts the box across the sphere's path instead (two slabs along y, the plane through the sphere), so that
both ranks hold half of the refined region all the way.

usage: load_balance.py [--base 48 12 12] [--levels 2] [--t-end 0.1] [--split x|y] [--out DIR]
"""
import argparse
import os
import re
import shutil
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
import foamcase as fc  # noqa: E402

DP = 0.5e-3  # particles and the finest cells


def make_case(case, base, levels, t_end, dt, split="x"):
    h = DP * 2 ** levels
    lx, ly, lz = (n * h for n in base)
    fc.write(f"{case}/system/blockMeshDict", fc.HEADER % ("dictionary", "blockMeshDict") + f"""
vertices ((0 0 0) ({lx} 0 0) ({lx} {ly} 0) (0 {ly} 0) (0 0 {lz}) ({lx} 0 {lz}) ({lx} {ly} {lz}) (0 {ly} {lz}));
blocks (hex (0 1 2 3 4 5 6 7) ({base[0]} {base[1]} {base[2]}) simpleGrading (1 1 1));
boundary
(
    walls {{ type wall; faces ((0 4 7 3) (0 1 5 4) (3 7 6 2) (0 3 2 1) (4 5 6 7)); }}
    outlet {{ type patch; faces ((1 2 6 5)); }}
);
""")
    fc.control_dict(case, t_end, dt, "runTime", t_end / 4)
    fc.write_common(case, 1e-5)
    if split == "y":
        fc.write(f"{case}/system/decomposeParDict", fc.HEADER % ("dictionary", "decomposeParDict") +
                 "numberOfSubdomains 2; method simple; coeffs { n (1 2 1); }\n")
    fc.write(f"{case}/0/U", fc.HEADER % ("volVectorField", "U") + """
dimensions [0 1 -1 0 0 0 0]; internalField uniform (0 0 0);
boundaryField { walls { type noSlip; } outlet { type inletOutlet; inletValue uniform (0 0 0); value uniform (0 0 0); } }
""")
    fc.write(f"{case}/0/p", fc.HEADER % ("volScalarField", "p") + """
dimensions [0 2 -2 0 0 0 0]; internalField uniform 0;
boundaryField { walls { type zeroGradient; } outlet { type fixedValue; value uniform 0; } }
""")
    return lx, ly, lz


def make_config(path, name, levels, centre, radius, speed, dp):
    refine = fc.refinement_yaml(levels, interval=2, buffer_layers=1)
    fc.write(path, fc.rigid_config(name, dp, f"""  - name: sphere
    kind: prescribed
    shape: {{type: sphere, centre: [{centre[0]}, {centre[1]}, {centre[2]}], radius: {radius}}}
    motion: {{velocity: [{speed}, 0, 0]}}
""", extra=refine))


def rank_cells(case, nf):
    """{time: [cells of each rank]} at the written times."""
    out = {}
    for r in range(nf):
        proc = os.path.join(case, f"processor{r}") if nf > 1 else case
        for d in os.listdir(proc):
            try:
                t = float(d)
            except ValueError:
                continue
            owner = os.path.join(proc, d, "polyMesh", "owner")
            if t == 0 or not os.path.exists(owner):
                owner = os.path.join(proc, "constant", "polyMesh", "owner")
            m = re.search(rb"nCells:\s*(\d+)", open(owner, "rb").read(4096))
            out.setdefault(t, [0] * nf)[r] = int(m.group(1))
    return dict(sorted(out.items()))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--base", type=int, nargs=3, default=[48, 12, 12], help="base cells along x, y, z")
    ap.add_argument("--levels", type=int, default=2)
    ap.add_argument("--t-end", type=float, default=0.1)
    ap.add_argument("--split", choices=["x", "y"], default="x", help="the direction of the two slabs (N = 2)")
    ap.add_argument("--out", default=os.path.join(fc.REPO, "build", "benchmarks", "refinement_balance"))
    a = ap.parse_args()
    speed = 0.2
    dt = 0.4 * DP / speed
    h = DP * 2 ** a.levels
    lx, ly, lz = (n * h for n in a.base)
    radius = 6 * DP
    centre = (lx / 4, ly / 2, lz / 2)  # the middle of rank 0's slab
    rows = []
    print(f"{'mesh':10s} {'N':>2s} {'wall s':>7s} {'fluid ms/step':>13s} {'cells per rank at the written times'}")
    for levels in (0, a.levels):
        for nf in (1, 2):
            name = f"lb_l{levels}_n{nf}" + (f"_{a.split}" if nf > 1 and a.split != "x" else "")
            src = os.path.join(a.out, name + "_src")
            shutil.rmtree(src, ignore_errors=True)
            # levels 0: the uniform mesh of the base cells (its particles are the base cells too)
            make_case(os.path.join(src, "case"), a.base, a.levels, a.t_end, dt, a.split)
            make_config(os.path.join(src, "run.yaml"), name, levels, centre, radius, speed,
                        DP if levels else h)
            run_dir = os.path.join(a.out, name)
            t0 = time.time()
            fc.run_tfsi(os.path.join(src, "case"), os.path.join(src, "run.yaml"), run_dir, nf)
            wall = time.time() - t0
            cost = fc.engine_cost(open(os.path.join(run_dir, "log.tfsi")).read())
            cells = rank_cells(os.path.join(run_dir, "case"), nf)
            rows.append((levels, nf, wall, cost, cells))
            per = "  ".join(f"t={t:g}: {'/'.join(str(c) for c in cs)}" for t, cs in cells.items())
            print(f"{'uniform' if levels == 0 else f'{levels} levels':10s} {nf:2d} {wall:7.1f} "
                  f"{cost[0] if cost else float('nan'):13.1f} {per}", flush=True)
    for levels in (0, a.levels):
        one = next(r for r in rows if r[0] == levels and r[1] == 1)
        two = next(r for r in rows if r[0] == levels and r[1] == 2)
        last = list(two[4].values())[-1]
        print(f"{'uniform' if levels == 0 else f'{levels} levels'}: N = 2 takes {two[2] / one[2]:.2f} of N = 1's wall "
              f"time; the fluid's share of a step {two[3][0] / one[3][0]:.2f}; cells rank 0 / rank 1 at the end "
              f"{last[0]} / {last[1]} ({max(last) / (sum(last) / 2):.2f} of the mean)")


if __name__ == "__main__":
    main()
