#!/usr/bin/python3
"""Linear solvers of the fluid step at the paper's resolution (issue 19): the pressure solve by PCG against
GAMG (smoother, coarsest level) and the momentum solve by smoothSolver against PBiCGStab, on 1 and 2 ranks.

The case is the Tobin tube as `benchmarks/tobin/tobin.py --paper` writes it (677,120 cells at n = 40,
d_p = 0.2 mm), solved by pimpleFoam alone (the function object and the fvOption taken out: the forcing
touches about 1 % of the cells and does not change which solver is faster; the coupled cost is measured by
paper_window.py). The flow starts at 5 L/min over `--startup` seconds and is first run `--warm` steps
with the fastest solvers, so every variant starts from the same developed field. Each variant then runs
`--steps` steps from there; the table gives per step: the fluid's CPU time (ExecutionTime differences,
median over the steps after the first), the wall time, the pressure and momentum iterations, and the ratio
to the peer (PCG with the smoothSolver momentum solve, OpenFOAM's tutorial default).

usage: solvers.py [--n 40] [--dp 0.2e-3] [--ranks 1 2] [--steps 6] [--warm 30] [--out DIR] [--json FILE]
"""
import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "common"))
import foamcase as fc  # noqa: E402

ENV = dict(os.environ, WM_PROJECT_DIR=os.environ.get("WM_PROJECT_DIR", "/usr/share/openfoam"))

# Pressure solvers (tolerance 1e-7, relTol 0.01 as in the Tobin case; pFinal relTol 0).
P_VARIANTS = {
    "PCG DIC": "solver PCG; preconditioner DIC;",
    "GAMG GaussSeidel": "solver GAMG; smoother GaussSeidel;",
    "GAMG GaussSeidel, coarsest 200": "solver GAMG; smoother GaussSeidel; nCellsInCoarsestLevel 200;",
    "GAMG DICGaussSeidel": "solver GAMG; smoother DICGaussSeidel;",
    "GAMG DIC, 1 pre / 2 post sweeps": "solver GAMG; smoother DIC; nPreSweeps 1; nPostSweeps 2;",
}
# Momentum solvers (tolerance 1e-9, relTol 0 as in the Tobin case).
U_VARIANTS = {
    "smoothSolver symGaussSeidel": "solver smoothSolver; smoother symGaussSeidel;",
    "PBiCGStab DILU": "solver PBiCGStab; preconditioner DILU;",
}
PEER = ("PCG DIC", "smoothSolver symGaussSeidel")
# The fastest of each kind together: the Tobin cases' default (benchmarks/tobin/tobin.py).
CHOSEN = ("GAMG DIC, 1 pre / 2 post sweeps", "PBiCGStab DILU")


def fv_solution(p, u):
    return fc.HEADER % ("dictionary", "fvSolution") + f"""
solvers
{{
    p {{ {p} tolerance 1e-7; relTol 0.01; }}
    pFinal {{ $p; relTol 0; }}
    "(U|UFinal)" {{ {u} tolerance 1e-9; relTol 0; }}
}}
PIMPLE {{ momentumPredictor yes; nOuterCorrectors 1; nCorrectors 2; nNonOrthogonalCorrectors 1; pRefCell 0; pRefValue 0; }}
"""


def set_control(case, start, end, dt, write_interval):
    fc.write(f"{case}/system/controlDict", fc.HEADER % ("dictionary", "controlDict") + f"""
application pimpleFoam; startFrom startTime; startTime {start}; stopAt endTime; endTime {end};
deltaT {dt}; writeControl runTime; writeInterval {write_interval}; purgeWrite 0; writeFormat binary;
writePrecision 12; timeFormat general; timePrecision 10; runTimeModifiable false;
""")


def pimple(case, ranks):
    cmd = ["pimpleFoam", "-case", case]
    if ranks > 1:
        cmd = ["mpirun", "--oversubscribe", "-np", str(ranks)] + (["--allow-run-as-root"] if os.getuid() == 0 else []) \
            + cmd + ["-parallel"]
    t0 = time.monotonic()
    p = subprocess.run(cmd, capture_output=True, text=True, env=ENV)
    if p.returncode:
        raise SystemExit(f"pimpleFoam failed in {case}:\n{p.stdout[-2000:]}{p.stderr[-2000:]}")
    return p.stdout, time.monotonic() - t0


def per_step(log):
    """Per time step: CPU time increment, clock increment, p and U iterations."""
    steps, cur = [], None
    for line in log.splitlines():
        if line.startswith("Time = "):
            cur = dict(p=0, U=0)
            steps.append(cur)
        m = re.search(r"Solving for (\w+), Initial residual = \S+, Final residual = \S+, No Iterations (\d+)", line)
        if m and cur is not None:
            key = "p" if m.group(1) == "p" else "U"
            cur[key] += int(m.group(2))
        m = re.match(r"ExecutionTime = ([0-9.eE+-]+) s\s+ClockTime = ([0-9.eE+-]+) s", line)
        if m and cur is not None:
            cur["cpu"], cur["clock"] = float(m.group(1)), float(m.group(2))
    steps = [s for s in steps if "cpu" in s]
    out = []
    for a, b in zip(steps, steps[1:]):
        out.append(dict(cpu=b["cpu"] - a["cpu"], p=b["p"], U=b["U"]))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=40, help="cells per quarter circumference (paper: 40)")
    ap.add_argument("--dp", type=float, default=0.2e-3, help="particle spacing = axial cell size (paper: 0.2e-3)")
    ap.add_argument("--dt", type=float, default=5e-5)
    ap.add_argument("--startup", type=float, default=0.001)
    ap.add_argument("--ranks", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--steps", type=int, default=6)
    ap.add_argument("--warm", type=int, default=30)
    ap.add_argument("--out", default=os.path.join(fc.REPO, "build", "benchmarks", "solvers"))
    ap.add_argument("--variants", type=int, nargs="+", default=None,
                    help="run only these variants (indices in the order of the table; the peer always runs)")
    ap.add_argument("--json", default="")
    a = ap.parse_args()
    t_start = time.time()
    os.makedirs(a.out, exist_ok=True)
    src = os.path.join(a.out, "tobin")
    subprocess.run([sys.executable, os.path.join(HERE, "..", "tobin", "tobin.py"), "--write-only", "--dp", str(a.dp),
                    "--n", str(a.n), "--dt", str(a.dt), "--flow", "5", "--startup", str(a.startup),
                    "--ka", "4e3", "--out", src], check=True, capture_output=True)
    case = os.path.join(a.out, "case")
    shutil.rmtree(case, ignore_errors=True)
    shutil.copytree(os.path.join(src, [d for d in os.listdir(src) if d.endswith("_src")][0], "case"), case)
    os.remove(os.path.join(case, "constant", "fvOptions"))
    fc.run_foam(case, "blockMesh")
    cells = int(re.search(r"nCells: (\d+)", open(os.path.join(case, "log.blockMesh")).read()).group(1))
    t_warm = round(a.warm * a.dt, 10)
    set_control(case, 0, t_warm, a.dt, t_warm)
    fc.write(f"{case}/system/fvSolution", fv_solution(P_VARIANTS[CHOSEN[0]], U_VARIANTS[CHOSEN[1]]))
    print(f"# {cells} cells; warming up {a.warm} steps of {a.dt:g} s ...", flush=True)
    pimple(case, 1)
    t_end = round(t_warm + a.steps * a.dt, 10)
    variants = [(p, PEER[1]) for p in P_VARIANTS] + [(PEER[0], u) for u in U_VARIANTS if u != PEER[1]] + [CHOSEN]
    if a.variants:
        variants = [variants[i] for i in a.variants]
        if PEER not in variants:
            variants.insert(0, PEER)
    rows = []
    for ranks in a.ranks:
        if ranks > 1:
            fc.write(f"{case}/system/decomposeParDict", fc.HEADER % ("dictionary", "decomposeParDict") +
                     f"numberOfSubdomains {ranks}; method simple; coeffs {{ n ({ranks} 1 1); }}\n")
            for d in os.listdir(case):
                if d.startswith("processor"):
                    shutil.rmtree(os.path.join(case, d))
            set_control(case, t_warm, t_end, a.dt, t_end)
            fc.run_foam(case, "decomposePar", "-time", f"{t_warm:g}")
        for p, u in variants:
            set_control(case, t_warm, t_end, a.dt, 10 * t_end)  # nothing written
            fc.write(f"{case}/system/fvSolution", fv_solution(P_VARIANTS[p], U_VARIANTS[u]))
            log, wall = pimple(case, ranks)
            st = per_step(log)[1:] or per_step(log)
            row = dict(ranks=ranks, p=p, U=u, cells=cells, steps=len(st) + 1, wall=wall,
                       cpu=statistics.median(s["cpu"] for s in st),
                       p_its=statistics.mean(s["p"] for s in st), U_its=statistics.mean(s["U"] for s in st))
            rows.append(row)
            print(f"  {ranks} rank(s) {p:32s} {u:28s} {row['cpu']:7.3f} s/step  p its {row['p_its']:6.1f}  "
                  f"U its {row['U_its']:5.1f}", flush=True)
    print(f"\n{'ranks':>5s} | {'pressure solver':32s} | {'momentum solver':28s} | {'s/step':>7s} | "
          f"{'p its':>6s} | {'U its':>5s} | {'/ peer':>6s}")
    for r in rows:
        peer = next(x for x in rows if x["ranks"] == r["ranks"] and (x["p"], x["U"]) == PEER)
        r["ratio"] = r["cpu"] / peer["cpu"]
        print(f"{r['ranks']:5d} | {r['p']:32s} | {r['U']:28s} | {r['cpu']:7.3f} | {r['p_its']:6.1f} | "
              f"{r['U_its']:5.1f} | {r['ratio']:6.2f}")
    print(f"# {cells} cells, dt = {a.dt:g} s, {a.steps} steps per variant from the same field at t = {t_warm:g} s "
          f"(5 L/min); s/step: pimpleFoam's CPU time per step (rank 0), median over the steps after the first; "
          f"p its: pressure iterations per step (2 correctors x 2 non-orthogonal solves); peer: PCG DIC + smoothSolver."
          f"\n# wall time of this benchmark: {time.time() - t_start:.0f} s")
    if a.json:
        json.dump(rows, open(a.json, "w"), indent=1)


if __name__ == "__main__":
    main()
