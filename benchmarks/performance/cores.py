#!/usr/bin/python3
"""Where the cores go (issue 19): one coupled case run under several rank layouts, with the time of a step
split by the engine (fluid, transfer, PD, other) and the machine's CPU time split into user, system and idle
over the time loop, and per program (fluid ranks, engine ranks, mpirun).

Cases (a window of `--steps` steps each, written by the validation scripts):
  tobin     the Tobin clot at d_p = 0.5 mm (benchmarks/tobin/tobin.py defaults, 5 L/min): PD-heavy;
  cylinder  the static cylinder at D/40, Re 200 (benchmarks/cylinder_drag): fluid-only work on the engine side.
Layouts (fluid ranks + engine ranks, and what mpirun is told):
  1+1          the default on two cores;
  1+1 spin     the same with the coupling's waits spinning instead of sleeping (TFSI_WAIT_SLEEP_CAP_US=0): the
               cost of the sleeps' wake-up latency;
  1+1 sleep    the waits sleeping, at most 1 ms at a time (TFSI_WAIT_SLEEP_CAP_US=1000), whatever the launcher chooses;
  1+1 cap 50us the same with sleeps of at most 50 us;
  2+1          oversubscribed, as tfsi run launches it (it adds yield-when-idle and no binding);
  2+1 ompi     oversubscribed, Open MPI's own defaults (it turns on yield-when-idle when it sees more ranks than
               slots);
  2+1 busy     oversubscribed with --mca mpi_yield_when_idle 0 (every waiting rank spins);
  2+1 yield    oversubscribed with --mca mpi_yield_when_idle 1 --bind-to none;
  2+2 yield    both sides on every core, taking turns (the coupling is sequential: the fluid waits while the PD
               runs and the other way round).
The window is the time loop: from the first coupled step (the coupling CSV's second row) to the last one.

usage: cores.py [--case tobin cylinder] [--layouts 1+1 2+1 ...] [--steps 100] [--out DIR] [--json FILE]
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "common"))
sys.path.insert(0, os.path.join(HERE, "..", "cylinder_drag"))
import foamcase as fc  # noqa: E402

YIELD = "--mca mpi_yield_when_idle 1 --bind-to none"
LAYOUTS = {  # fluid ranks, engine ranks, extra mpirun arguments, environment
    "1+1": (1, 1, "", {}),
    "1+1 spin": (1, 1, "", {"TFSI_WAIT_SLEEP_CAP_US": "0"}),
    "1+1 cap 50us": (1, 1, "", {"TFSI_WAIT_SLEEP_CAP_US": "50"}),
    "1+1 sleep": (1, 1, "", {"TFSI_WAIT_SLEEP_CAP_US": "1000"}),
    "2+1": (2, 1, "", {}),
    "2+1 ompi": (2, 1, "--oversubscribe", {}),  # Open MPI's own defaults (the launcher's choice replaced)
    "2+1 busy": (2, 1, "--mca mpi_yield_when_idle 0", {}),
    "2+1 yield": (2, 1, YIELD, {}),
    "2+2 yield": (2, 2, YIELD, {}),
    "1+2 yield": (1, 2, YIELD, {}),
}
PROGRAMS = ("pimpleFoam", "tfsi-engine", "mpirun")


def write_tobin(out, steps):
    src = os.path.join(out, "tobin_src")
    # d_p 0.5 mm, n 16 (42,048 cells) and tobin.py's default time step at 5 L/min (Courant number 0.6): 2.3e-4 s
    dt = 2.3e-4
    subprocess.run([sys.executable, os.path.join(HERE, "..", "tobin", "tobin.py"), "--write-only", "--flow", "5",
                    "--ka", "4e3", "--dt", str(dt), "--t-end", f"{steps * dt:.6g}", "--output-interval", "1",
                    "--out", src], check=True, capture_output=True)
    s = os.path.join(src, "tobin_ka4k_5_src")
    return os.path.join(s, "case"), os.path.join(s, "run.yaml"), "tobin_ka4k_5"


def write_paper(out, steps, dt=1e-4):
    """The paper's resolution (tobin.py --paper: d_p 0.2 mm, n 40, 677,120 cells) at 5 L/min after a 0.002 s rise,
    with the time step dt (the paper's 5e-5 s, or the Courant-number step 1e-4 s: Co 0.66)."""
    src = os.path.join(out, "paper_src")
    subprocess.run([sys.executable, os.path.join(HERE, "..", "tobin", "tobin.py"), "--paper", "--write-only",
                    "--dt", str(dt), "--flow", "5", "--startup", "0.002", "--ka", "4e3", "--t-end", f"{steps * dt:.6g}",
                    "--output-interval", "1", "--out", src], check=True, capture_output=True)
    s = os.path.join(src, "tobin_ka4k_5_src")
    return os.path.join(s, "case"), os.path.join(s, "run.yaml"), "tobin_ka4k_5"


def write_cylinder(out, steps):
    import cylinder_drag as cyl
    src = os.path.join(out, "cyl_src")
    shutil.rmtree(src, ignore_errors=True)
    n = 40
    dt = 0.4 / n
    cyl.make_case(os.path.join(src, "case"), n, 200, steps * dt)
    cyl.make_config(os.path.join(src, "run.yaml"), "cyl_re200_n40", 1.0 / n)
    return os.path.join(src, "case"), os.path.join(src, "run.yaml"), "cyl_re200_n40"


def cpu_times():
    """Machine-wide jiffies: (user + nice, system + irq + softirq, idle + iowait)."""
    f = open("/proc/stat").readline().split()[1:]
    v = [int(x) for x in f]
    return v[0] + v[1], v[2] + v[5] + v[6], v[3] + v[4]


def program_cpu(peak_rss=None):
    """{pid: (program, CPU seconds so far)} of every running process of the programs; updates
    peak_rss[program] with the largest resident set of one process (bytes)."""
    hz = os.sysconf("SC_CLK_TCK")
    page = os.sysconf("SC_PAGE_SIZE")
    out = {}
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            stat = open(f"/proc/{pid}/stat").read()
        except OSError:
            continue
        name = stat[stat.index("(") + 1:stat.rindex(")")]
        if name in PROGRAMS:
            f = stat[stat.rindex(")") + 2:].split()
            out[int(pid)] = (name, (int(f[11]) + int(f[12])) / hz)
            if peak_rss is not None:
                peak_rss[name] = max(peak_rss.get(name, 0), int(f[21]) * page)
    return out


def cpu_between(first, seen):
    """CPU seconds per program between the window's start (first) and the last sample of each process (seen)."""
    out = {p: 0.0 for p in PROGRAMS}
    for pid, (name, c0) in first.items():
        out[name] += seen.get(pid, (name, c0))[1] - c0
    return out


def csv_rows(path):
    try:
        with open(path, "rb") as f:
            return f.read().count(b"\n")
    except OSError:
        return 0


def run_layout(case, config, name, layout, out, cores, skip=0):
    nf, ne, mca, extra_env = LAYOUTS[layout]
    run_dir = os.path.join(out, f"{name}_{layout.replace(' ', '_').replace('+', 'p')}")
    env = dict(os.environ, TFSI_QUIET="1", **extra_env)
    if mca:
        env["TFSI_MPIRUN_ARGS"] = mca
    cmd = [fc.TFSI, "run", "-o", run_dir, "--force", "-n", str(nf), "-m", str(ne)]
    p = subprocess.Popen(cmd + [case, config], env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    csv = os.path.join(run_dir, "output", f"{name}_coupling.csv")
    start = last = None
    rows_seen = 0
    peak, seen = {}, {}
    while p.poll() is None:
        time.sleep(0.1)
        n = csv_rows(csv)
        if n != rows_seen:
            rows_seen = n
            sample = (time.monotonic(), cpu_times(), program_cpu(peak))
            seen.update(sample[2])
            if n >= 3 + skip and start is None:
                start = sample
            last = sample
    log = p.stdout.read()
    if p.returncode:
        raise SystemExit(f"{layout}: the coupled job failed ({p.returncode}):\n{log[-2000:]}")
    if start is None or last is start:
        raise SystemExit(f"{layout}: no time loop seen in {csv}")
    wall = last[0] - start[0]
    steps = rows_seen - 3 - skip
    jiff = [b - a for a, b in zip(start[1], last[1])]
    tot = sum(jiff)
    prog = cpu_between(start[2], seen)
    text = open(os.path.join(run_dir, "log.tfsi")).read()
    split = fc.engine_cost(text) or [float("nan")] * 4
    placement = re.search(r"^tfsi: (mpirun .*)$", text, re.M)
    substeps = fc.mean_substeps(csv)
    dt = float(re.search(r"\[tfsi engine\] run '.*?': .*?dt = ([\d.eE+-]+) s", text).group(1))  # fixed for the run
    ranks = fc.engine_ranks(text)
    return dict(layout=layout, ranks=f"{ranks[0]}+{ranks[1]}" if ranks else f"{nf}+{ne}",
                steps=steps, ms_per_step=1e3 * wall / max(steps, 1),
                fluid=split[0], transfer=split[1], pd=split[2], other=split[3],
                user=100 * jiff[0] / tot, sys=100 * jiff[1] / tot, idle=100 * jiff[2] / tot,
                cpu_fluid=prog["pimpleFoam"], cpu_engine=prog["tfsi-engine"], cpu_mpirun=prog["mpirun"],
                window_s=wall, cores=cores, mpirun=placement.group(1) if placement else "", substeps=substeps, dt=dt,
                rss_fluid_gb=peak.get("pimpleFoam", 0) / 1e9, rss_engine_gb=peak.get("tfsi-engine", 0) / 1e9)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--case", nargs="+", choices=["tobin", "cylinder", "paper"], default=["tobin", "cylinder"])
    ap.add_argument("--paper-dt", type=float, default=1e-4, help="time step of the paper-resolution case")
    ap.add_argument("--skip", type=int, default=0, help="steps left out at the start of the window (paper: 20)")
    ap.add_argument("--layouts", nargs="+", choices=list(LAYOUTS),
                    default=["1+1", "2+1", "2+1 busy", "2+1 yield", "2+2 yield"])
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--repeats", type=int, default=1, help="runs per layout, alternating; the table gives the median")
    ap.add_argument("--out", default=os.path.join(fc.REPO, "build", "benchmarks", "cores"))
    ap.add_argument("--json", default="")
    a = ap.parse_args()
    t0 = time.time()
    os.makedirs(a.out, exist_ok=True)
    cores = os.cpu_count()
    rows = []
    for c in a.case:
        if c == "paper":
            case, config, name = write_paper(a.out, a.steps, a.paper_dt)
        else:
            case, config, name = (write_tobin if c == "tobin" else write_cylinder)(a.out, a.steps)
        runs = {layout: [] for layout in a.layouts}
        for rep in range(a.repeats):
            for layout in a.layouts:
                r = run_layout(case, config, name, layout, a.out, cores, a.skip if c == "paper" else 0)
                runs[layout].append(r)
                print(f"  {c} {layout} (run {rep + 1}): {r['ms_per_step']:.1f} ms/step", flush=True)
        for layout in a.layouts:
            rs = sorted(runs[layout], key=lambda r: r["ms_per_step"])
            r = dict(rs[len(rs) // 2], case=c, runs=[x["ms_per_step"] for x in runs[layout]])
            r["spread"] = 100 * (rs[-1]["ms_per_step"] - rs[0]["ms_per_step"]) / rs[0]["ms_per_step"]
            rows.append(r)
    print(f"\n{'case':8s} {'layout':10s} {'ranks':>5s} | {'ms/step':>8s} {'sprd%':>5s} | {'fluid':>7s} {'transf':>6s} {'PD':>6s} "
          f"{'other':>6s} | {'user%':>5s} {'sys%':>5s} {'idle%':>5s} | {'cpu fl':>6s} {'cpu en':>6s} {'mpirun':>6s} | "
          f"{'RSS fl':>6s} {'RSS en':>6s}")
    for r in rows:
        print(f"{r['case']:8s} {r['layout']:10s} {r['ranks']:>5s} | {r['ms_per_step']:8.1f} {r['spread']:5.1f} | {r['fluid']:7.1f} "
              f"{r['transfer']:6.2f} {r['pd']:6.1f} {r['other']:6.2f} | {r['user']:5.1f} {r['sys']:5.1f} "
              f"{r['idle']:5.1f} | {r['cpu_fluid']:6.1f} {r['cpu_engine']:6.1f} {r['cpu_mpirun']:6.2f} | "
              f"{r['rss_fluid_gb']:6.2f} {r['rss_engine_gb']:6.2f}")
    print(f"# {cores} cores. ms/step: wall time of the time loop per step (the coupling CSV's rows), the median run of"
          f"\n# {a.repeats} (sprd: (max - min) / min over them; the other columns are of the median run); fluid / transf / PD /"
          "\n# other: the engine's split of a step (rank 0; fluid = waiting for the fluid's step); user / sys / idle: the"
          "\n# machine's CPU time over the loop; cpu fl / en / mpirun: CPU seconds of the programs over the loop;"
          "\n# RSS fl / en: the largest resident memory of one fluid / engine rank (GB)."
          f"\n# wall time of this benchmark: {time.time() - t0:.0f} s")
    if a.json:
        json.dump(rows, open(a.json, "w"), indent=1)


if __name__ == "__main__":
    main()
