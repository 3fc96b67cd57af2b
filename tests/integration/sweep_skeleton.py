#!/usr/bin/python3
"""integration.sweep.skeleton: tfsi sweep with the config runner on real coupled runs of the skeleton's deformable
block (0.05 s, two at a time): each run folder holds its config with the swept keys set, the runs finish, the
summary lists them, and a second sweep runs nothing.

Usage: sweep_skeleton.py TFSI WORK_DIR
"""
import csv
import os
import shutil
import subprocess
import sys

import yaml

tfsi, work = sys.argv[1], sys.argv[2]
repo = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
shutil.copytree(os.path.join(repo, "configs", "skeleton", "case"), os.path.join(work, "case"))
cd = os.path.join(work, "case", "system", "controlDict")
text = open(cd).read()
open(cd, "w").write(text.replace("endTime         0.5;", "endTime         0.05;"))
shutil.copy(os.path.join(repo, "configs", "skeleton", "deformable.yaml"), os.path.join(work, "run.yaml"))
with open(os.path.join(work, "sweep.yaml"), "w") as f:
    f.write("out: out\njobs: 2\nrunner: {config: run.yaml, case: case, np_fluid: 1, np_engine: 1, flow: 5}\n"
            "grid:\n  bodies[0].material.mu: [300, 600]\n  pd.stabilisation_scale: [0.5]\n")
ok = True


def check(cond, msg):
    global ok
    print(("ok   " if cond else "FAIL ") + msg)
    ok = ok and cond


p = subprocess.run([tfsi, "sweep", os.path.join(work, "sweep.yaml")], capture_output=True, text=True)
print(p.stdout[-2000:], p.stderr[-2000:])
check(p.returncode == 0, f"the sweep of 2 coupled runs finishes (rc {p.returncode})")
rows = list(csv.DictReader(open(os.path.join(work, "out", "summary.csv"))))
check(len(rows) == 2 and all(r["status"] == "ok" for r in rows), "both runs in the summary, status ok")
runs = os.path.join(work, "out", "runs")
mus = sorted(yaml.safe_load(open(os.path.join(runs, d, "run.yaml")))["bodies"][0]["material"]["mu"] for d in os.listdir(runs))
check(mus == [300, 600], f"each run's config has its mu ({mus})")
scales = {yaml.safe_load(open(os.path.join(runs, d, "run.yaml")))["pd"]["stabilisation_scale"] for d in os.listdir(runs)}
check(scales == {0.5}, f"and the other swept key ({scales})")
check(all(os.path.exists(os.path.join(runs, d, "job", "output", "run_summary.json")) for d in os.listdir(runs)),
      "each run's engine output is in its folder")
p = subprocess.run([tfsi, "sweep", os.path.join(work, "sweep.yaml")], capture_output=True, text=True)
check(p.returncode == 0 and "2 finished before, 0 to run" in p.stdout, "a second sweep runs nothing")
sys.exit(0 if ok else 1)
