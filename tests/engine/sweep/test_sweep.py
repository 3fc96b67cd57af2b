#!/usr/bin/python3
"""ctest engine.sweep: tfsi sweep on a fake runner (tests/engine/sweep/fake_run.py, no coupled runs): a grid run two
at a time with one failing run, the summary (CSV, Markdown, plot), resume (only the failed run is run again), the
detachment-flow finder against the closed form, and the Slurm job-array script.

Usage: test_sweep.py SWEEP_SCRIPT WORK_DIR
"""
import csv
import json
import math
import os
import shutil
import subprocess
import sys

sweep, work = sys.argv[1], sys.argv[2]
here = os.path.dirname(os.path.abspath(__file__))
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
shutil.copy(os.path.join(here, "fake_run.py"), work)
fail = os.path.join(work, "fail-8000")
spec = os.path.join(work, "sweep.yaml")
with open(spec, "w") as f:
    f.write(f"""out: out
jobs: 2
runner:
  command: "/usr/bin/python3 {{spec_dir}}/fake_run.py --ka {{ka}} --dp {{dp}} --result {{result}} --count {{spec_dir}}/count.txt --fail-if {{spec_dir}}/fail-{{ka:g}}"
grid:
  ka: [2000.0, 8000.0, 30000.0]
  dp: [0.0, 0.004]
find:
  key: ka
  lo: 1000.0
  hi: 100000.0
  target: 5.0
  tol: 0.02
  max_runs: 12
""")
ok = True


def check(cond, msg):
    global ok
    print(("ok   " if cond else "FAIL ") + msg)
    ok = ok and cond


def count():
    p = os.path.join(work, "count.txt")
    return len(open(p).read().splitlines()) if os.path.exists(p) else 0


def run(*args):
    return subprocess.run(["/usr/bin/python3", sweep, spec, *args], capture_output=True, text=True)


open(fail, "w").close()  # ka = 8000 fails in the first pass
p = run()
print(p.stdout[-1500:], p.stderr[-1500:])
check(p.returncode == 1, f"a failed run makes the sweep exit 1 (got {p.returncode})")
check(count() == 6, f"6 runs of the 3 x 2 grid (got {count()})")
rows = list(csv.DictReader(open(os.path.join(work, "out", "summary.csv"))))
check(len(rows) == 6, "summary.csv has one row per run")
check(sum(r["status"] == "failed" for r in rows) == 2, "the two ka = 8000 runs are marked failed")
r = [r for r in rows if float(r["ka"]) == 2000.0 and float(r["dp"]) == 0.0][0]
check(abs(float(r["q_detach"]) - (3.5 + 2 * math.log10(2))) < 1e-9, f"Q_det read from the run's result ({r['q_detach']})")
check(os.path.exists(os.path.join(work, "out", "summary.md")) and os.path.exists(os.path.join(work, "out", "qdet.png")),
      "summary.md and qdet.png written")
check(any(r["detached"] == "False" for r in rows if r["status"] == "ok"), "attached runs are reported")

os.remove(fail)
p = run()
check(p.returncode == 0, f"the resumed sweep finishes (rc {p.returncode})")
check(count() == 8, f"resume runs only the two failed runs again (calls {count()}, expected 8)")
check("4 finished before" in p.stdout, "and says how many were finished before")

p = run("--find")
print(p.stdout[-1500:])
fd = json.load(open(os.path.join(work, "out", "find.json")))
exact = 1e3 * 10 ** ((5.0 - 3.5) / 2.0)  # Q_det = 5 at dp = 0 (the first value of the other grid key)
check(abs(fd["closest_q"] - 5.0) <= 0.02, f"the finder's closest run detaches at {fd['closest_q']:.4f} L/min (5 +- 0.02)")
check(abs(fd["calibrated"] / exact - 1) < 0.01, f"calibrated ka {fd['calibrated']:.1f} vs the closed form {exact:.1f}")
check(len(fd["runs"]) <= 12, f"{len(fd['runs'])} runs")
check("calibrated ka" in p.stdout and "runs (" in p.stdout, "prints the calibrated value and the runs it took")
n_before = count()
run("--find")
check(count() == n_before, "a repeated finder reuses every finished run")
# a grid point the finder needs is not run again (the same values in another order are the same run)
spec2 = spec.replace(".yaml", "_2.yaml")
ran = [r["value"] for r in fd["runs"] if not r["reused"]]
check(len(ran) >= 1 and any(r["reused"] for r in fd["runs"]), f"the finder started from the grid's bracket, ran {ran}")
open(spec2, "w").write(open(spec).read().replace("ka: [2000.0, 8000.0, 30000.0]", f"ka: {ran + [77.0]}"))
p = subprocess.run(["/usr/bin/python3", sweep, spec2, "--dry-run"], capture_output=True, text=True)
check(p.stdout.count("finished") == len(ran) and p.stdout.count("to run") == 2 + len(ran),
      "finder runs count as grid runs of the same values")

# matched parameters: "ka,dp" varies both together (2 runs, not 4)
spec3 = spec.replace(".yaml", "_3.yaml")
open(spec3, "w").write(open(spec).read().replace("  ka: [2000.0, 8000.0, 30000.0]\n  dp: [0.0, 0.004]\n",
                                                 "  \"ka,dp\": [[2000.0, 0.0], [8000.0, 0.004]]\n"))
p = subprocess.run(["/usr/bin/python3", sweep, spec3, "--dry-run"], capture_output=True, text=True)
check(len(p.stdout.splitlines()) == 2 and p.stdout.count("finished") == 2, "a key 'ka,dp' varies both together")

p = run("--slurm")
sb = open(os.path.join(work, "out", "sweep.sbatch")).read()
check("--array=0-5" in sb and "--only" in sb, "the Slurm script is a job array over the 6 runs")
p = run("--only", "0")
check(p.returncode == 0 and count() == n_before, "a job-array task of a finished run does nothing")
sys.exit(0 if ok else 1)
