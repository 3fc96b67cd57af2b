#!/usr/bin/python3
"""tfsi sweep: grids of independent runs over any parameters, their summary, and a detachment-flow finder.

Usage: tfsi sweep SPEC.yaml [--jobs N] [--dry-run] [--slurm] [--only I] [--collect] [--find]

A sweep spec (YAML; paths relative to the spec file):

  out: sweep-tobin              # folder of the runs and the summary
  jobs: 2                       # runs at a time on this machine (--jobs overrides)
  runner:                       # (a) a tfsi run of a config with keys set:
    config: run.yaml            #     base config; grid keys are dotted config paths, e.g.
    case: case                  #     bodies[0].material.adhesion, particles.spacing, pd.influence
    np_fluid: 1
    np_engine: 1
    flow: ramp                  #     the inflow schedule, to turn a detachment time into a flow rate:
                                #     ramp (51), a constant in L/min, or [[t, L/min], ...]
  # runner:                     # (b) or any command that writes a JSON result (a dict, or a list whose first
  #   command: "/usr/bin/python3 {repo}/benchmarks/tobin/tobin.py --ka {ka} --flow {flow} --dp {dp}
  #             --out {run_dir} --json {result}"
  #                             #     entry is used) with t_detach [s], q_detach [L/min], dg_final; grid keys
  #                             #     are the placeholders; {run_dir}, {result}, {repo}, {spec_dir} are given
  grid:                         # the Cartesian product of these lists; a key "a,b" varies a and b together
    bodies[0].material.adhesion: [4.0e3, 6.0e3, 8.0e3]
    # "dp,n": [[0.8e-3, 8], [0.5e-3, 14]]
  adhesion_key: bodies[0].material.adhesion   # x axis of the plot (default: the first grid key)
  find:                         # detachment-flow finder (--find): bisects `key` until the run detaches at
    key: bodies[0].material.adhesion  #     `target` L/min within `tol`, the other grid keys at their first value
    lo: 2.0e3
    hi: 2.0e4
    target: 5.0
    tol: 0.2
    max_runs: 10
    log: true                   # bisect in log(key)

Every run has a folder out/runs/<slug> named by its parameters; it is finished once result.json is there, so an
interrupted sweep resumes where it stopped (finished runs are kept, unfinished ones are run again). Results:
out/summary.csv, out/summary.md and out/qdet.png (Fig. 13(a): detachment flow against adhesion; attached runs
drawn at the top). --slurm writes out/sweep.sbatch, a job array of one run per task (`--only I`), and the
collection step (`--collect`) to run after it. --dry-run lists the runs.
"""
import argparse
import concurrent.futures as cf
import copy
import csv
import hashlib
import itertools
import json
import math
import os
import re
import shlex
import subprocess
import sys
import time

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
# Installed as <build>/bin/tfsi_sweep.py: the repository is where CMake configured the build from (CMakeCache).
LPM = 1e-3 / 60.0


def repo_root():
    cache = os.path.join(os.path.dirname(HERE), "CMakeCache.txt")
    if os.path.exists(cache):
        for line in open(cache):
            if line.startswith("CMAKE_HOME_DIRECTORY:"):
                return line.split("=", 1)[1].strip()
    return os.path.dirname(os.path.dirname(HERE))  # run from the source tree (engine/launcher)


# ---- parameters -------------------------------------------------------------------------------------------
def set_key(doc, path, value):
    """Sets a dotted path with [i] list indices (bodies[0].material.adhesion) in a YAML document."""
    parts = re.findall(r"[^.\[\]]+|\[\d+\]", path)
    node = doc
    for i, p in enumerate(parts):
        last = i == len(parts) - 1
        if p.startswith("["):
            k = int(p[1:-1])
            if last:
                node[k] = value
            else:
                node = node[k]
        else:
            if last:
                node[p] = value
            else:
                if node.get(p) is None:
                    node[p] = {}
                node = node[p]


def slug(params):
    text = "_".join(f"{re.sub(r'[^A-Za-z0-9]+', '-', k).strip('-').split('-')[-1]}{v}" for k, v in params.items())
    text = re.sub(r"[^A-Za-z0-9._+-]", "", text)[:60]
    h = hashlib.sha1(json.dumps(params, sort_keys=True).encode()).hexdigest()[:8]
    return f"{text}_{h}"


def flow_rate(flow, t):
    """L/min at time t of a schedule: 'ramp' (51), a constant, or [[t, q], ...] (linear)."""
    if flow in (None, ""):
        return float("nan")
    if flow == "ramp":
        pts = [(0.0, 4.0), (0.2, 4.0), (0.8, 5.5)]
    elif isinstance(flow, (int, float)) or re.fullmatch(r"[0-9.eE+-]+", str(flow)):
        return float(flow)
    else:
        pts = [tuple(p) for p in flow]
    if t <= pts[0][0]:
        return pts[0][1]
    for (t0, q0), (t1, q1) in zip(pts, pts[1:]):
        if t <= t1:
            return q0 + (q1 - q0) * (t - t0) / (t1 - t0)
    return pts[-1][1]


class Sweep:
    def __init__(self, spec_path, jobs=None):
        self.spec_path = os.path.abspath(spec_path)
        self.dir = os.path.dirname(self.spec_path)
        self.spec = yaml.safe_load(open(self.spec_path)) or {}
        self.out = os.path.join(self.dir, self.spec.get("out", "sweep"))
        self.jobs = int(jobs or self.spec.get("jobs", 1))
        self.runner = self.spec.get("runner") or {}
        if not ("config" in self.runner or "command" in self.runner):
            sys.exit("tfsi sweep: runner needs `config` (and `case`) or `command`")
        # YAML 1.1 (PyYAML) reads 4.0e3 as a string: numbers written so are numbers here
        num = self.num = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")
        self.grid = {k: [float(v) if isinstance(v, str) and num.fullmatch(v) else v for v in vals]
                     for k, vals in (self.spec.get("grid") or {}).items()}
        keys = list(self.grid) or [((self.spec.get("find") or {}).get("key"))]
        self.xkey = self.spec.get("adhesion_key", keys[0])
        self.repo = repo_root()

    # ---- one run ----------------------------------------------------------------------------------------
    def run_dir(self, params):
        # A run is found by the hash of its parameters (independent of their order), so the finder reuses a grid
        # run of the same values and a folder keeps its name.
        runs = os.path.join(self.out, "runs")
        name = slug(params)
        tail = name[name.rindex("_"):]
        if os.path.isdir(runs):
            for d in os.listdir(runs):
                if d.endswith(tail):
                    return os.path.join(runs, d)
        return os.path.join(runs, name)

    def result(self, params):
        p = os.path.join(self.run_dir(params), "result.json")
        return json.load(open(p)) if os.path.exists(p) else None

    def run(self, params):
        """Runs one parameter set unless it is finished; returns its result (status 'failed' on failure)."""
        done = self.result(params)
        if done is not None:
            return done
        rd = self.run_dir(params)
        os.makedirs(rd, exist_ok=True)
        t0 = time.time()
        log = open(os.path.join(rd, "log.sweep"), "w")
        res = dict(status="failed")
        try:
            if "command" in self.runner:
                res = self.run_command(params, rd, log)
            else:
                res = self.run_config(params, rd, log)
        except Exception as e:  # noqa: BLE001 - a failed run is recorded, the sweep goes on
            log.write(f"tfsi sweep: {e}\n")
        res["wall_s"] = time.time() - t0
        res["params"] = params
        log.close()
        # result.json marks a finished run (written last, atomically); a failed one leaves failed.json and is
        # run again by the next sweep
        name = "result.json" if res.get("status") == "ok" else "failed.json"
        with open(os.path.join(rd, name + ".tmp"), "w") as f:
            json.dump(res, f, indent=1)
        os.replace(os.path.join(rd, name + ".tmp"), os.path.join(rd, name))
        if name == "result.json" and os.path.exists(os.path.join(rd, "failed.json")):
            os.remove(os.path.join(rd, "failed.json"))
        return res

    def run_command(self, params, rd, log):
        result = os.path.join(rd, "job_result.json")
        fields = dict(params, run_dir=rd, result=result, repo=self.repo, spec_dir=self.dir)
        cmd = self.runner["command"].format(**fields)
        log.write(f"$ {cmd}\n")
        log.flush()
        p = subprocess.run(cmd, shell=True, stdout=log, stderr=subprocess.STDOUT, cwd=self.dir)
        if p.returncode != 0 or not os.path.exists(result):
            return dict(status="failed", returncode=p.returncode)
        r = json.load(open(result))
        r = r[0] if isinstance(r, list) else r
        t = float(r.get("t_detach", -1.0))
        q = r.get("q_detach")
        if q is None or (isinstance(q, float) and math.isnan(q)):
            q = flow_rate(self.runner.get("flow"), t) if t > 0 else float("nan")
        return dict(status="ok", detached=t > 0, t_detach=t, q_detach=float(q), dg_final=float(r.get("dg_final", float("nan"))))

    def run_config(self, params, rd, log):
        cfg = yaml.safe_load(open(os.path.join(self.dir, self.runner["config"])))
        for k, v in params.items():
            set_key(cfg, k, v)
        name = "run"
        set_key(cfg, "run.name", name)
        set_key(cfg, "run.output_dir", "output")
        path = os.path.join(rd, "run.yaml")
        yaml.safe_dump(cfg, open(path, "w"), sort_keys=False)
        tfsi = os.environ.get("TFSI", os.path.join(HERE, "tfsi"))
        cmd = [tfsi, "run", "-n", str(self.runner.get("np_fluid", 1)), "-m", str(self.runner.get("np_engine", 1)),
               "-o", os.path.join(rd, "job"), "--force", os.path.join(self.dir, self.runner["case"]), path]
        log.write("$ " + " ".join(shlex.quote(c) for c in cmd) + "\n")
        log.flush()
        p = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT, env=dict(os.environ, TFSI_QUIET="1"))
        summary = os.path.join(rd, "job", "output", f"{name}_summary.json")
        joblog = os.path.join(rd, "job", "log.tfsi")
        left = os.path.exists(joblog) and "has left the fluid domain" in open(joblog).read()
        if p.returncode != 0 and not left:
            return dict(status="failed", returncode=p.returncode)
        if os.path.exists(summary):
            s = json.load(open(summary))
            t, dg = float(s.get("detach_time", -1.0)), float(s.get("surface_damage_final", float("nan")))
        else:  # ended by the leaving-the-domain guard: from the per-step log
            rows = list(csv.DictReader(open(os.path.join(rd, "job", "output", f"{name}_coupling.csv"))))
            hit = [float(r["time"]) for r in rows if float(r["surface_damage"]) >= 0.9]
            t, dg = (hit[0] if hit else -1.0), float(rows[-1]["surface_damage"])
        q = flow_rate(self.runner.get("flow"), t) if t > 0 else float("nan")
        return dict(status="ok", detached=t > 0, t_detach=t, q_detach=q, dg_final=dg)

    # ---- grid -------------------------------------------------------------------------------------------
    def points(self):
        # A key "a,b,c" varies its parameters together: its values are [a, b, c] lists (e.g. matched resolutions)
        keys = list(self.grid)
        out = []
        for vals in itertools.product(*(self.grid[k] for k in keys)):
            p = {}
            for k, v in zip(keys, vals):
                if "," in k:
                    names = [n.strip() for n in k.split(",")]
                    if not isinstance(v, (list, tuple)) or len(v) != len(names):
                        sys.exit(f"tfsi sweep: grid key '{k}' needs lists of {len(names)} values, got {v!r}")
                    p.update(zip(names, (float(x) if isinstance(x, str) and self.num.fullmatch(x) else x for x in v)))
                else:
                    p[k] = v
            out.append(p)
        return out

    def run_many(self, pts):
        todo = [p for p in pts if self.result(p) is None]
        print(f"tfsi sweep: {len(pts)} runs, {len(pts) - len(todo)} finished before, {len(todo)} to run, "
              f"{self.jobs} at a time; folder {self.out}", flush=True)
        with cf.ThreadPoolExecutor(max_workers=max(1, self.jobs)) as ex:
            futs = {ex.submit(self.run, p): p for p in todo}
            for f in cf.as_completed(futs):
                r = f.result()
                print(f"  {slug(futs[f])}: {r.get('status')}"
                      + (f", Q_det {r['q_detach']:.3g} L/min" if r.get("detached") else
                         (", attached" if r.get("status") == "ok" else "")) + f" ({r['wall_s']:.1f} s)", flush=True)

    # ---- summary ----------------------------------------------------------------------------------------
    def collect(self, pts=None):
        pts = pts if pts is not None else self.points()
        seen = {os.path.basename(self.run_dir(p)) for p in pts}
        def row(p):
            r = self.result(p)
            if r is None:
                f = os.path.join(self.run_dir(p), "failed.json")
                r = json.load(open(f)) if os.path.exists(f) else dict(status="not run", params=p)
            return r
        rows = [row(p) for p in pts]
        runs = os.path.join(self.out, "runs")
        if os.path.isdir(runs):  # finder runs and any other finished run of this folder
            for d in sorted(os.listdir(runs)):
                f = os.path.join(runs, d, "result.json")
                if d not in seen and os.path.exists(f):
                    rows.append(json.load(open(f)))
        keys = []
        for r in rows:
            keys += [k for k in r["params"] if k not in keys]
        cols = keys + ["status", "detached", "t_detach", "q_detach", "dg_final", "wall_s"]
        os.makedirs(self.out, exist_ok=True)
        with open(os.path.join(self.out, "summary.csv"), "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(cols)
            for r in rows:
                w.writerow([r["params"].get(k, "") for k in keys] + [r.get(c, "") for c in cols[len(keys):]])

        def fmt(v):
            return f"{v:.4g}" if isinstance(v, float) else str(v)
        with open(os.path.join(self.out, "summary.md"), "w") as f:
            f.write("| " + " | ".join(cols) + " |\n|" + "---|" * len(cols) + "\n")
            for r in rows:
                f.write("| " + " | ".join(fmt(r["params"].get(k, "")) for k in keys) + " | " +
                        " | ".join(fmt(r.get(c, "")) for c in cols[len(keys):]) + " |\n")
        self.plot(rows)
        print(f"tfsi sweep: {os.path.join(self.out, 'summary.csv')}, summary.md, qdet.png "
              f"({sum(r.get('status') == 'ok' for r in rows)} of {len(rows)} runs finished)")
        return rows

    def plot(self, rows):
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        ok = [r for r in rows if r.get("status") == "ok" and self.xkey in r["params"]]
        if not ok:
            return
        top = max([r["q_detach"] for r in ok if r.get("detached")] + [1.0]) * 1.1
        groups = {}
        for r in ok:
            other = tuple((k, v) for k, v in r["params"].items() if k != self.xkey)
            groups.setdefault(other, []).append(r)
        fig, ax = plt.subplots(figsize=(5.5, 4))
        for i, (other, rs) in enumerate(sorted(groups.items(), key=lambda g: str(g[0]))):
            rs.sort(key=lambda r: float(r["params"][self.xkey]))
            x = [float(r["params"][self.xkey]) for r in rs]
            y = [r["q_detach"] if r.get("detached") else float("nan") for r in rs]
            lab = ", ".join(f"{k.split('.')[-1]} {v}" for k, v in other) or "runs"
            ax.plot(x, y, f"C{i}o-", label=lab)
            xa = [xx for xx, r in zip(x, rs) if not r.get("detached")]
            if xa:
                ax.plot(xa, [top] * len(xa), f"C{i}^", label="attached at the end" if i == 0 else None)
        ax.set_xlabel(self.xkey.split(".")[-1])
        ax.set_ylabel("flow rate at detachment, Q_det (L/min)")
        ax.set_title("detachment flow against adhesion (cf. Fig. 13(a))", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(self.out, "qdet.png"), dpi=110)
        plt.close(fig)

    # ---- finder -----------------------------------------------------------------------------------------
    def find(self):
        fd = self.spec.get("find") or {}
        for k in ("key", "lo", "hi", "target"):
            if k not in fd:
                sys.exit(f"tfsi sweep: find needs {k}")
        key, lo, hi, target = fd["key"], float(fd["lo"]), float(fd["hi"]), float(fd["target"])
        tol, max_runs, logb = float(fd.get("tol", 0.2)), int(fd.get("max_runs", 10)), bool(fd.get("log", True))
        first = self.points()[0] if self.grid else {}
        base = {k: v for k, v in first.items() if k != key}
        used, t0 = [], time.time()

        def q_of(x):
            p = {k: (float(f"{x:.6g}") if k == key else base[k]) for k in first}  # the grid's key order
            p.setdefault(key, float(f"{x:.6g}"))
            before = self.result(p) is not None
            r = self.run(p)
            used.append((p[key], r, before))
            if r.get("status") != "ok":
                sys.exit(f"tfsi sweep: run {slug(p)} failed (log: {self.run_dir(p)}/log.sweep)")
            q = r["q_detach"] if r.get("detached") else math.inf  # attached: detaches above any flow reached
            print(f"  {key} = {p[key]:.6g}: " + (f"Q_det {q:.4g} L/min" if r.get("detached") else "attached") +
                  (" (finished before)" if before else f" ({r['wall_s']:.1f} s)"), flush=True)
            return p[key], q

        # Finished runs of this folder with the same other parameters (grid rows, an earlier search) narrow the
        # bracket before anything runs: the tightest known lo with Q_det < target and hi with Q_det >= target.
        known = []
        runs = os.path.join(self.out, "runs")
        for d in sorted(os.listdir(runs)) if os.path.isdir(runs) else []:
            f = os.path.join(runs, d, "result.json")
            if not os.path.exists(f):
                continue
            r = json.load(open(f))
            pr = r.get("params", {})
            if key in pr and all(pr.get(k) == v for k, v in base.items()) and set(pr) == set(base) | {key}:
                known.append((float(pr[key]), r["q_detach"] if r.get("detached") else math.inf))
        below = [c for c in known if c[1] < target and lo <= c[0] <= hi]
        above = [c for c in known if c[1] >= target and lo <= c[0] <= hi]
        # Q_det rises with the adhesion: bracket target between lo and hi, then bisect.
        (xl, ql) = max(below) if below else q_of(lo)
        (xh, qh) = min(above) if above else q_of(hi)
        for x, q in known:  # reported as runs the search used
            if (x, q) in ((xl, ql), (xh, qh)) and all(u[0] != x for u in used):
                used.append((x, dict(q_detach=q, detached=math.isfinite(q), wall_s=0.0), True))
        if not (ql <= target <= qh):
            print(f"tfsi sweep: target {target} L/min not bracketed: Q_det({lo:g}) = {ql:.4g}, Q_det({hi:g}) = {qh:.4g}")
            return None
        best = min([(xl, ql), (xh, qh)] + known, key=lambda c: abs(c[1] - target))
        while abs(best[1] - target) > tol and len(used) < max_runs:
            xm = math.sqrt(xl * xh) if logb else 0.5 * (xl + xh)
            xm, qm = q_of(xm)
            if qm < target:
                xl, ql = xm, qm
            else:
                xh, qh = xm, qm
            if abs(qm - target) < abs(best[1] - target):
                best = (xm, qm)
        # the calibrated value: linear interpolation of Q_det in the final bracket (where both detached)
        if math.isfinite(ql) and math.isfinite(qh) and qh > ql:
            cal = xl + (target - ql) * (xh - xl) / (qh - ql)
        else:
            cal = best[0]
        fresh = sum(1 for _, _, before in used if not before)
        wall = sum(r.get("wall_s", 0.0) for _, r, before in used if not before)
        print(f"tfsi sweep: calibrated {key} = {cal:.5g} (closest run {best[0]:.5g}: Q_det {best[1]:.4g} L/min, "
              f"target {target} +- {tol}); {len(used)} runs ({fresh} new, {wall:.0f} s of run time; "
              f"{time.time() - t0:.0f} s in all)")
        with open(os.path.join(self.out, "find.json"), "w") as f:
            json.dump(dict(key=key, calibrated=cal, closest=best[0], closest_q=best[1], target=target, tol=tol,
                           runs=[dict(value=x, q_detach=r.get("q_detach"), detached=r.get("detached"),
                                      wall_s=r.get("wall_s"), reused=b) for x, r, b in used]), f, indent=1)
        return cal

    # ---- Slurm ------------------------------------------------------------------------------------------
    def slurm(self):
        n = len(self.points())
        os.makedirs(self.out, exist_ok=True)
        path = os.path.join(self.out, "sweep.sbatch")
        cores = int(self.runner.get("np_fluid", 1)) + int(self.runner.get("np_engine", 1))
        cores = int(self.spec.get("cores_per_run", cores))
        me = os.path.abspath(__file__)
        with open(path, "w") as f:
            f.write(f"""#!/bin/bash
# Job array of `tfsi sweep {self.spec_path}`: one run per task; written by tfsi_sweep.py --slurm.
# Submit: sbatch {path}
# Then: /usr/bin/python3 {me} {self.spec_path} --collect   (summary, plot; finished runs are kept)
#SBATCH --job-name=tfsi-sweep
#SBATCH --array=0-{n - 1}
#SBATCH --ntasks={cores}
#SBATCH --output={self.out}/slurm-%A_%a.out
/usr/bin/python3 {me} {self.spec_path} --only "$SLURM_ARRAY_TASK_ID"
""")
        print(f"tfsi sweep: wrote {path} ({n} tasks of {cores} cores)")
        return path


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("spec")
    ap.add_argument("--jobs", type=int, default=None, help="runs at a time (default: the spec's jobs, else 1)")
    ap.add_argument("--dry-run", action="store_true", help="list the runs and whether they are finished")
    ap.add_argument("--slurm", action="store_true", help="write a Slurm job-array script instead of running")
    ap.add_argument("--only", type=int, default=None, help="run grid point I only (a job-array task)")
    ap.add_argument("--collect", action="store_true", help="only collect the summary of finished runs")
    ap.add_argument("--find", action="store_true", help="run the detachment-flow finder of the spec's `find`")
    a = ap.parse_args()
    s = Sweep(a.spec, a.jobs)
    pts = s.points()
    if a.dry_run:
        for i, p in enumerate(pts):
            print(f"{i:4d} {'finished' if s.result(p) else 'to run  '} {slug(p)} {p}")
        return
    if a.slurm:
        s.slurm()
        return
    if a.only is not None:
        r = s.run(pts[a.only])
        sys.exit(0 if r.get("status") == "ok" else 1)
    if a.find:
        s.find()
        s.collect([])
        return
    if not a.collect:
        s.run_many(pts)
    rows = s.collect(pts)
    sys.exit(0 if all(r.get("status") == "ok" for r in rows) else 1)


if __name__ == "__main__":
    main()
