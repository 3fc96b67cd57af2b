#!/usr/bin/python3
"""Coupling overhead with static particles: the immersed-wall cavity (benchmarks/cavity) coupled, against the
same pimpleFoam case without the adapter (no tfsiCoupling function object, no tfsiDirectForcing fvOption),
in the same run, at several mesh sizes (issue 5: the coupling should add under 10 % to the fluid solve).

For each N (cells across the cavity) the script meshes the case once, then runs, alternating, R times each:
  plain:    pimpleFoam -case CASE               (one process)
  coupled:  build/bin/tfsi run CASE run.yaml    (pimpleFoam + tfsi-engine, 1 + 1 ranks, MPMD)
for a fixed number of time steps, with OpenFOAM's profiling on in both. It prints
  - wall time of each run (the coupled one includes the launcher, MPI start-up and the engine's set-up),
  - the wall time of the time loop alone (profiling: application::main minus functionObjects.start()),
  - per step: the solve (Time::run), the tfsiCoupling function object (measure the forcing, send u, wait
    for the engine, receive alpha_s and U_s) and the fvOption (tfsiDirectForcing::constrain),
  - CPU times: pimpleFoam's ExecutionTime in both runs and the rest of the coupled job (engine, mpirun),
  - the pressure iterations of both (the forcing changes the matrices, so the linear solvers do not do
    identical work in the two runs) and the loop ratio divided by their ratio.
The machine is shared with other jobs: each figure is the minimum over the repeats and the spread of the
loop times is printed; wall-time ratios on an oversubscribed machine (load average above the core count)
mostly measure the scheduler, the CPU times and the per-step profile less so.

usage: overhead.py [--n 40 80 160] [--steps 400 300 150] [--repeats 2] [--out DIR] [--json FILE]
"""
import argparse
import json
import os
import re
import resource
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "common"))
sys.path.insert(0, os.path.join(HERE, "..", "cavity"))
import cavity  # noqa: E402  (make_case, make_config of the validation case)
import foamcase as fc  # noqa: E402
from foamcase import HEADER, REPO, write  # noqa: E402

RE = 100
ENV = dict(os.environ, WM_PROJECT_DIR=os.environ.get("WM_PROJECT_DIR", "/usr/share/openfoam"), TFSI_QUIET="1")


def control_dict(case, t_end, dt, coupled):
    """The validation case's controlDict, written only at the end, with OpenFOAM's profiling on. The plain
    case has neither the adapter library nor the function object."""
    cpl = ('libs ("libtfsiFoamAdapter.so");\n'
           'functions { tfsi { type tfsiCoupling; libs ("libtfsiFoamAdapter.so"); } }\n') if coupled else ""
    write(f"{case}/system/controlDict", HEADER % ("dictionary", "controlDict") + f"""
application pimpleFoam; startFrom startTime; startTime 0; stopAt endTime; endTime {t_end};
deltaT {dt}; writeControl runTime; writeInterval {t_end}; purgeWrite 0; writeFormat ascii;
writePrecision 12; timeFormat general; timePrecision 10; runTimeModifiable false;
profiling {{ active true; cpuInfo false; memInfo false; sysInfo false; }}
{cpl}""")


def make_cases(out, n, steps):
    """Meshes the cavity once and returns (plain case, coupled case, config, info)."""
    base = os.path.join(out, f"n{n}")
    shutil.rmtree(base, ignore_errors=True)
    coupled = os.path.join(base, "coupled_src")
    info = cavity.make_case(coupled, RE, n)
    t_end = steps * info["dt"]
    control_dict(coupled, f"{t_end:.10g}", info["dt"], True)
    p = subprocess.run(["blockMesh", "-case", coupled], capture_output=True, text=True, env=ENV)
    if p.returncode:
        raise SystemExit(f"blockMesh failed:\n{p.stdout[-2000:]}")
    plain = os.path.join(base, "plain")
    shutil.copytree(coupled, plain)
    os.remove(os.path.join(plain, "constant", "fvOptions"))
    control_dict(plain, f"{t_end:.10g}", info["dt"], False)
    config = os.path.join(base, "run.yaml")
    cavity.make_config(config, f"overhead_n{n}")
    info.update(t_end=t_end, steps=steps, base=base)
    return plain, coupled, config, info


def children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run_plain(case):
    for d in os.listdir(case):  # start from 0 every time
        if re.fullmatch(r"[0-9.e+-]+", d) and d != "0":
            shutil.rmtree(os.path.join(case, d))
    c0, t0 = children_cpu(), time.monotonic()
    p = subprocess.run(["pimpleFoam", "-case", case], capture_output=True, text=True, env=ENV)
    wall, cpu = time.monotonic() - t0, children_cpu() - c0
    if p.returncode:
        raise SystemExit(f"pimpleFoam failed:\n{p.stdout[-2000:]}{p.stderr[-2000:]}")
    return dict(wall=wall, cpu=cpu, log=p.stdout, case=case)


def run_coupled(case, config, run_dir):
    c0, t0 = children_cpu(), time.monotonic()
    p = subprocess.run([fc.TFSI, "run", "-n", "1", "-m", "1", "-o", run_dir, "--force", case, config],
                       capture_output=True, text=True, env=ENV)
    wall, cpu = time.monotonic() - t0, children_cpu() - c0
    if p.returncode:
        raise SystemExit(f"the coupled job failed:\n{p.stderr[-3000:]}")
    log = open(os.path.join(run_dir, "log.tfsi")).read()
    name = os.path.basename(config).replace(".yaml", "")
    out = os.path.join(run_dir, "output")
    summary = {}
    for f in os.listdir(out):
        if f.endswith("_summary.json"):
            summary = json.load(open(os.path.join(out, f)))
    return dict(wall=wall, cpu=cpu, log=log, case=os.path.join(run_dir, "case"), summary=summary, name=name)


def fluid_cpu(log):
    """pimpleFoam's last 'ExecutionTime = X s' (its own CPU time)."""
    m = re.findall(r"^ExecutionTime = ([0-9.eE+-]+) s", log, re.M)
    return float(m[-1]) if m else float("nan")


def solver_iterations(log):
    """Total linear-solver iterations over the run, per field (p, Ux, Uy)."""
    its = {}
    for field, n in re.findall(r"Solving for (\w+), Initial residual = \S+, Final residual = \S+, No Iterations (\d+)", log):
        its[field] = its.get(field, 0) + int(n)
    return its


def read_profiling(case, t_end):
    """The profiling tree OpenFOAM writes with the last time directory: {description: (calls, totalTime,
    childTime)} and the parent of each entry."""
    tdir = None
    for d in os.listdir(case):
        try:
            if abs(float(d) - t_end) < 1e-6 * max(1.0, t_end):
                tdir = d
        except ValueError:
            pass
    path = os.path.join(case, tdir or "", "uniform", "profiling")
    if not tdir or not os.path.exists(path):
        return {}
    text = open(path).read()
    entries = {}
    for block in re.finditer(r"trigger\d+\s*\{([^{}]*)\}", text):
        b = block.group(1)
        def val(key):
            m = re.search(rf"\b{key}\s+([^;]+);", b)
            return m.group(1).strip() if m else None
        desc = (val("description") or "").strip('"')
        entries[desc] = dict(id=int(val("id")), parent=int(val("parentId") or -1), calls=int(val("calls")),
                             total=float(val("totalTime")), child=float(val("childTime")))
    return entries


def prof_sum(entries, pattern):
    return sum(e["total"] for d, e in entries.items() if re.search(pattern, d))


def measure(out, n, steps, repeats):
    plain_case, coupled_case, config, info = make_cases(out, n, steps)
    runs = {"plain": [], "coupled": []}
    for r in range(repeats):
        runs["plain"].append(run_plain(plain_case))
        runs["coupled"].append(run_coupled(coupled_case, config, os.path.join(info["base"], f"coupled_run{r}")))
        for kind in ("plain", "coupled"):
            x = runs[kind][-1]
            x["prof"] = read_profiling(x["case"], info["t_end"])
            # The time loop: application::main minus functionObjects.start() (the adapter's connection,
            # regroup and first exchange, which include waiting for the engine's set-up).
            x["start"] = prof_sum(x["prof"], r"^functionObjects\.start\(\)$")
            x["loop"] = (prof_sum(x["prof"], r"^application::main$") or float("nan")) - x["start"]
            x["solve"] = prof_sum(x["prof"], r"^time\.run\(\) ")
            x["fo"] = prof_sum(x["prof"], r"^functionObject::tfsi::execute$")
            x["fvopt"] = prof_sum(x["prof"], r"fvOption::constrain")
            x["fluid_cpu"] = fluid_cpu(x["log"])
            x["its"] = solver_iterations(x["log"])
        c = runs["coupled"][-1]
        print(f"  N={n} repeat {r}: plain {runs['plain'][-1]['wall']:.2f} s, coupled {c['wall']:.2f} s", flush=True)
    return info, runs


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, nargs="+", default=[40, 80, 160])
    ap.add_argument("--steps", type=int, nargs="+", default=None,
                    help="time steps per N (default 400, 300, 150 for the first three N, then 100)")
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--out", default=os.path.join(REPO, "build", "benchmarks", "overhead"))
    ap.add_argument("--json", default="")
    a = ap.parse_args()
    steps = a.steps or [400, 300, 150][:len(a.n)] + [100] * max(0, len(a.n) - 3)
    os.makedirs(a.out, exist_ok=True)
    t_all = time.monotonic()
    rows = []
    for n, s in zip(a.n, steps):
        info, runs = measure(a.out, n, s, a.repeats)
        rows.append((n, info, runs))

    def best(rs, key):
        return min(x[key] for x in rs)

    def spread(rs, key):
        v = [x[key] for x in rs]
        return (max(v) - min(v)) / min(v) * 100 if min(v) > 0 else float("nan")

    print("\n# Coupling overhead, static particles: immersed-wall cavity Re 100 (benchmarks/cavity), 1 fluid + 1 engine"
          "\n# rank vs pimpleFoam alone on the same mesh (no function object, no fvOption). Each figure: the minimum"
          f"\n# over {a.repeats} repeats. 2 cores shared with other jobs (load average at the end: {os.getloadavg()[0]:.1f}).")
    print(f"{'N':>4} {'cells':>6} {'parts':>5} {'steps':>5} | {'wall p':>7} {'wall c':>7} {'ratio':>6} | "
          f"{'loop p':>7} {'loop c':>7} {'ratio':>6} {'sprd%':>6} | {'solve p':>7} {'solve c':>7} {'exch c':>7} {'fvOpt':>6} | "
          f"{'cpu p':>6} {'cpu c':>6} {'eng':>6} {'ratio':>6} | {'p its p/c':>12} {'/it':>6} | {'cpl%':>5}")
    print(f"{'':>4} {'':>6} {'':>5} {'':>5} | {'(s)':>7} {'(s)':>7} {'':>6} | {'(s)':>7} {'(s)':>7} {'':>6} {'':>6} | "
          f"{'ms/step':>7} {'ms/step':>7} {'ms/step':>7} {'ms/st':>6} | {'(s)':>6} {'(s)':>6} {'(s)':>6} {'':>6} | {'':>12} {'ratio':>6} | {'':>5}")
    out = []
    for n, info, runs in rows:
        p, c = runs["plain"], runs["coupled"]
        steps_n = info["steps"]
        cells = c[0]["summary"].get("fluid_cells", float("nan"))
        parts = c[0]["summary"].get("particles", 0)
        wall_p, wall_c = best(p, "wall"), best(c, "wall")
        loop_p, loop_c = best(p, "loop"), best(c, "loop")
        cb = min(c, key=lambda x: x["loop"])
        pb = min(p, key=lambda x: x["loop"])
        sprd = max(spread(p, "loop"), spread(c, "loop"))
        cpu_p = best(p, "fluid_cpu")
        cpu_c = best(c, "fluid_cpu")
        eng_cpu = min(x["cpu"] - x["fluid_cpu"] for x in c)
        pi = f"{p[0]['its'].get('p', 0)}/{c[0]['its'].get('p', 0)}"
        # The loop ratio per pressure iteration: the coupled case solves a different linear system (the
        # forcing's diagonal), so its solvers iterate a different number of times.
        per_it = (loop_c / max(c[0]["its"].get("p", 1), 1)) / (loop_p / max(p[0]["its"].get("p", 1), 1))
        ms = 1e3 / steps_n
        # What the coupling adds to the fluid's critical path (exchange + interpolation + waiting for the
        # engine, and the forcing): the function object and the fvOption against the plain solve.
        cpl = 100.0 * (cb["fo"] + cb["fvopt"]) / pb["solve"]
        print(f"{n:4d} {cells:6.0f} {parts:5d} {steps_n:5d} | {wall_p:7.2f} {wall_c:7.2f} {wall_c / wall_p:6.2f} | "
              f"{loop_p:7.2f} {loop_c:7.2f} {loop_c / loop_p:6.2f} {sprd:6.0f} | {pb['solve'] * ms:7.2f} {cb['solve'] * ms:7.2f} "
              f"{cb['fo'] * ms:7.2f} {cb['fvopt'] * ms:6.3f} | {cpu_p:6.2f} {cpu_c:6.2f} {eng_cpu:6.2f} "
              f"{(cpu_c + eng_cpu) / cpu_p:6.2f} | {pi:>12} {per_it:6.2f} | {cpl:5.1f}")
        out.append(dict(n=n, cells=cells, particles=parts, steps=steps_n, wall_plain=wall_p, wall_coupled=wall_c,
                        loop_plain=loop_p, loop_coupled=loop_c, solve_plain=pb["solve"], solve_coupled=cb["solve"],
                        exchange=cb["fo"], fvoption=cb["fvopt"], cpu_plain=cpu_p, cpu_fluid_coupled=cpu_c,
                        cpu_engine=eng_cpu, its_plain=p[0]["its"], its_coupled=c[0]["its"],
                        walls_plain=[x["wall"] for x in p], walls_coupled=[x["wall"] for x in c],
                        loops_plain=[x["loop"] for x in p], loops_coupled=[x["loop"] for x in c],
                        loop_ratio_per_p_iteration=per_it, coupling_percent=cpl, load_end=os.getloadavg()[0]))
    print("# wall: whole runs (coupled: launcher, MPI start, engine set-up included). loop: the time loop alone"
          "\n# (OpenFOAM profiling: application::main minus functionObjects.start()); ratio = coupled / plain, goal < 1.10."
          "\n# sprd = (max - min) / min of loop over the repeats, the larger of the two. solve: Time::run's share"
          "\n# (momentum and pressure solves); exch: the tfsiCoupling function object (forcing diagnostics, send u,"
          "\n# wait for the engine, receive); fvOpt: tfsiDirectForcing::constrain. cpu p / cpu c: pimpleFoam's"
          "\n# ExecutionTime; eng: CPU of the coupled job minus the fluid's (engine, mpirun); ratio = (cpu c + eng) / cpu p."
          "\n# p its: pressure iterations, plain / coupled (the forcing changes the matrices); /it ratio: the loop"
          "\n# ratio divided by the ratio of pressure iterations. cpl%: what the coupling puts on the fluid's path,"
          "\n# (exch c + fvOpt) / solve p; goal < 10 % (the extra pressure iterations are the immersed walls' physics)."
          f"\n# wall time of this benchmark: {time.monotonic() - t_all:.0f} s")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(out, f, indent=1)


if __name__ == "__main__":
    main()
