#!/usr/bin/python3
"""Probe of the defects of issue 18: runs each case once against a launcher and prints a table of the case, the
exit status, the first line of the message and whether the behaviour is the one the issue asks for.

  probe_issue18.py --tfsi BUILD/bin/tfsi --work DIR [--only CASE ...]

Point --tfsi at an older build's launcher to see the defects themselves. Every command runs under an address-space
limit of 6 GB (prlimit), so that an engine that builds every particle fails fast instead of taking the machine.
"""
import argparse
import glob
import os
import re
import shutil
import signal
import subprocess
import sys
import time

import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import launcher_test as lt  # noqa: E402

CASE, CONFIG, REPO = lt.CASE, lt.CONFIG, lt.REPO
rows = []


def run(args, cwd=None, timeout=180):
    try:
        return subprocess.run([lt.TFSI, *args], capture_output=True, text=True, cwd=cwd, timeout=timeout)
    except subprocess.TimeoutExpired as e:
        return subprocess.CompletedProcess(args, "timeout", e.stdout or "", f"(still running after {timeout} s)")


def first_line(p):
    lines = [ln for ln in (p.stderr or "").splitlines() + (p.stdout or "").splitlines()
             if ln.strip() and not ln.startswith("[tfsi engine]") and "running pimpleFoam on" not in ln]
    err = [ln for ln in lines if not ln.startswith("tfsi: running")]
    return (err or lines or [""])[0].strip()


def row(case, status, message, ok, note=""):
    rows.append((case, str(status), message, ("ok" if ok else "DEFECT") + (f" ({note})" if note else "")))
    print(f"{case}: {status}: {message[:160]} -> {rows[-1][3]}", flush=True)


def probe_force(w):
    case = lt.case_copy(os.path.join(w, "case"), endTime=0.05, writeInterval=0.025)
    r = os.path.join(w, "R")
    shutil.rmtree(r, ignore_errors=True)
    run(["run", "-o", r, case, CONFIG])
    n0 = len(glob.glob(os.path.join(r, "output", "*")))
    p = run(["run", "--force", "-o", r, os.path.join(r, "case"), CONFIG])
    kept = os.path.isfile(os.path.join(r, "case", "system", "controlDict")) and \
        len(glob.glob(os.path.join(r, "output", "*"))) == n0 and n0 > 0
    row("run --force -o R R/case cfg", p.returncode, first_line(p), p.returncode == 2 and kept,
        "R/case and R/output kept" if kept else "R/case or R/output lost")


def fine_config(w, spacing=1e-5):
    cfg = yaml.safe_load(open(os.path.join(REPO, "configs", "skeleton", "deformable.yaml")))
    cfg["particles"]["spacing"] = spacing
    path = os.path.join(w, "fine.yaml")
    yaml.safe_dump(cfg, open(path, "w"))
    return path


def probe_memory(w):
    fine = fine_config(w)
    for cmd in (["check", fine], ["info", fine]):
        t0 = time.time()
        p = run(cmd)
        ok = p.returncode == (2 if cmd[0] == "check" else 0) and time.time() - t0 < 30 and "bad_alloc" not in p.stderr
        row(f"tfsi {cmd[0]} (d_p = 1e-5 m)", p.returncode, first_line(p), ok, f"{time.time() - t0:.1f} s")
    out = os.path.join(w, "fine_run")
    shutil.rmtree(out, ignore_errors=True)
    p = run(["run", "-o", out, "--timeout", "120", CASE, fine])
    row("tfsi run (d_p = 1e-5 m)", p.returncode, first_line(p),
        p.returncode == 2 and "would fit" in p.stderr and not os.path.exists(out))


def probe_config(w):
    bad = os.path.join(REPO, "tests", "engine", "configs", "bad")
    for name in ("shape_intersection_disjoint", "pd_max_substeps_overflow"):
        p = run(["check", os.path.join(bad, name + ".yaml")])
        row(f"tfsi check {name}.yaml", p.returncode, first_line(p), p.returncode == 2)


def probe_signals(w):
    for name, how, code in (("SIGTERM to tfsi", signal.SIGTERM, 143), ("SIGINT to tfsi", signal.SIGINT, 130),
                            ("Ctrl-C (SIGINT to the group)", "group", 130)):
        rc, wall, err, left, out = lt.interrupt(w, re.sub(r"\W+", "_", name), how)
        msg = [ln for ln in err.strip().splitlines() if "interrupted" in ln or "status" in ln]
        ok = rc == code and wall < 5 and not left and "restart with: tfsi run --restart" in err
        row(name, rc, (msg[-1] if msg else first_line(subprocess.CompletedProcess([], rc, "", err))), ok,
            f"ended in {wall:.1f} s, left: {left or 'nothing'}")


def set_end_time(control, t):
    text = open(control).read()
    open(control, "w").write(re.sub(r"\bendTime\s+[^;]+;", f"endTime {t};", text))


def probe_restart(w):
    case = lt.case_copy(os.path.join(w, "rcase"), endTime=0.2, writeInterval=0.05)
    r = os.path.join(w, "RR")
    shutil.rmtree(r, ignore_errors=True)
    run(["run", "-o", r, case, CONFIG])
    log0 = open(os.path.join(r, "log.tfsi")).read()
    p = run(["run", "--restart", r])
    last = (p.stderr.strip().splitlines() or [""])[-1]  # its first line names the checkpoint, the last the refusal
    row("--restart at endTime (last line)", p.returncode, last, p.returncode == 2 and "--end-time" in p.stderr)
    ck = sorted(glob.glob(os.path.join(r, "output", "checkpoints", "*.h5")))
    with open(ck[-1], "r+b") as f:
        f.truncate(os.path.getsize(ck[-1]) // 3)
    cd = os.path.join(r, "case", "system", "controlDict")  # what the old docs say to do instead of --end-time
    set_end_time(cd, 0.3)
    p = run(["run", "--restart", r])
    kept = any(open(f).read() == log0 for f in glob.glob(os.path.join(r, "log.tfsi*")))
    row("--restart, newest checkpoint truncated", p.returncode, first_line(p),
        p.returncode == 0 and "skipping checkpoint" in p.stderr, "reason given" if "unreadable" in p.stderr else
        "skipped silently")
    row("--restart keeps the first run's log", p.returncode, "log.tfsi of the first run " +
        ("kept" if kept else "truncated"), kept)
    for c in glob.glob(os.path.join(r, "output", "checkpoints", "*.h5")):
        with open(c, "r+b") as f:
            f.truncate(100)
    set_end_time(cd, 0.5)
    p = run(["run", "--restart", r])
    row("--restart, every checkpoint truncated", p.returncode, first_line(p),
        p.returncode == 2 and "checkpoints at []" not in p.stderr and "unreadable" in p.stderr)


def probe_arguments(w):
    afile = os.path.join(w, "a_file")
    open(afile, "w").write("x\n")
    for args in (["run", "-n"], ["run", "--timeout", "abc", "-o", os.path.join(w, "t"), CASE, CONFIG],
                 ["run", "-o", afile, CASE, CONFIG], ["run", "-o", os.path.join(afile, "sub"), CASE, CONFIG]):
        p = run(args)
        label = "tfsi " + " ".join(os.path.basename(a) if a.startswith("/") else a for a in args)
        row(label, p.returncode, first_line(p), lt.clean_message(p, args[1] if args[1] != "-o" else "a_file"))


def probe_naming(w):
    cfg = lt.config_copy(os.path.join(w, "mycase.yaml"), name=None)
    case = lt.case_copy(os.path.join(w, "ncase"), endTime=0.02, writeInterval=0.01)
    shutil.rmtree(os.path.join(w, "tfsi-mycase"), ignore_errors=True)
    p = run(["check", cfg], cwd=w)
    said = re.search(r"output in (\S+)\)", p.stdout)
    q = run(["run", case, cfg], cwd=w)
    h5 = glob.glob(os.path.join(w, "tfsi-*", "output", "*.h5"))
    wrote = os.path.dirname(h5[0]) if h5 else "nothing"
    ok = said is not None and said.group(1) == wrote and wrote.endswith("tfsi-mycase/output") and \
        os.path.basename(h5[0]) == "mycase.h5"
    row("check vs run: unnamed mycase.yaml", q.returncode, f"check: {said.group(1) if said else '?'}; run wrote "
        f"{', '.join(os.path.relpath(x, w) for x in h5) or 'nothing'}", ok)


def probe_case(w):
    nofv = lt.case_copy(os.path.join(w, "nofv"), endTime=0.05)
    os.remove(os.path.join(nofv, "constant", "fvOptions"))
    adjust = lt.case_copy(os.path.join(w, "adjust"), endTime=0.05, adjustTimeStep="yes", maxCo=0.5)
    for name, case in (("run, no constant/fvOptions", nofv), ("run, adjustTimeStep yes", adjust)):
        out = os.path.join(w, re.sub(r"\W+", "_", name))
        shutil.rmtree(out, ignore_errors=True)
        p = run(["run", "-o", out, case, CONFIG])
        row(name, p.returncode, first_line(p), p.returncode == 2)
    cav = os.path.join(w, "cavity")
    shutil.rmtree(cav, ignore_errors=True)
    shutil.copytree(lt.CAVITY, cav)
    p = run(["prepare", cav])
    n = len(re.findall(r": error: ", p.stderr))
    row("tfsi prepare <icoFoam cavity>", p.returncode, first_line(p), p.returncode == 2 and n >= 8, f"{n} findings")
    p = run(["prepare", "--convert-icofoam", cav])
    row("tfsi prepare --convert-icofoam <cavity>", p.returncode, first_line(p), p.returncode == 0)
    cfg = os.path.join(w, "cavity.yaml")
    yaml.safe_dump({"version": 1, "fluid": {"rho": 1000}, "particles": {"spacing": 0.005},
                    "bodies": [{"name": "obstacle", "kind": "static",
                                "shape": {"type": "box", "min": [0.04, 0.04, 0.0], "max": [0.06, 0.06, 0.01]}}]},
                   open(cfg, "w"))
    out = os.path.join(w, "cavity_run")
    shutil.rmtree(out, ignore_errors=True)
    p = run(["run", "-o", out, cav, cfg])
    row("tfsi run <converted cavity>", p.returncode, first_line(p), p.returncode == 0)


PROBES = {"force": probe_force, "memory": probe_memory, "config": probe_config, "signals": probe_signals,
          "restart": probe_restart, "arguments": probe_arguments, "naming": probe_naming, "case": probe_case}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tfsi", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--only", nargs="*", default=list(PROBES))
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    wrapper = os.path.join(os.path.abspath(a.work), "tfsi-limited")
    with open(wrapper, "w") as f:
        f.write(f'#!/bin/sh\nexec prlimit --as=6000000000 "{os.path.abspath(a.tfsi)}" "$@"\n')
    os.chmod(wrapper, 0o755)
    lt.TFSI = wrapper
    for name in a.only:
        w = os.path.join(os.path.abspath(a.work), name)
        shutil.rmtree(w, ignore_errors=True)
        os.makedirs(w)
        PROBES[name](w)
    width = [max(len(r[i]) for r in rows + [("case", "exit", "first line of the message", "result")]) for i in range(4)]
    width[2] = min(width[2], 110)
    print("\n| case | exit | first line of the message | result |\n|---|---|---|---|")
    for r in rows:
        print(f"| {r[0]} | {r[1]} | {r[2][:140].replace('|', '/')} | {r[3]} |")
    defects = sum(1 for r in rows if r[3].startswith("DEFECT"))
    print(f"\n{len(rows)} cases, {defects} showing a defect")
    return 0


if __name__ == "__main__":
    sys.exit(main())
