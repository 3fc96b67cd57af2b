#!/usr/bin/python3
"""The launcher (bin/tfsi) as a user and a scheduler drive it, on the skeleton case (issue 18).

  force      --force never deletes what tfsi did not create: a source case inside the run folder, another
             run's results and a folder not made by tfsi run are refused (exit 2, nothing touched) unless
             --discard-results; a failing preparation leaves the earlier run as it was
  arguments  a missing or bad option value, -o naming a file or a path under one: exit 2 with a message that
             names the option, nothing written
  signals    SIGINT and SIGTERM to the launcher, and SIGINT to its process group (a terminal's Ctrl-C), end the
             whole job within 5 s, exit 130 / 143 with the restart hint (only when a checkpoint exists), and
             leave no process of the job
  restart    --restart refuses at endTime with a hint; --end-time runs on; a truncated newest checkpoint and a
             checkpoint without its fluid time are named as skipped before anything is removed; log.tfsi is
             kept; all checkpoints unreadable: exit 2 naming them
  naming     tfsi check names the run and the output folder as tfsi run then uses them (unnamed config: its stem)
  memory     run.max_memory_gb below the estimate: check and run refuse before anything is written, naming the
             estimate and a spacing that fits; a spacing of 1e-5 m is estimated in seconds, not built
  case       a case without the fvOption, or with adjustTimeStep on, is refused by check and run; OpenFOAM's
             icoFoam cavity is listed by tfsi prepare and, converted by --convert-icofoam, runs coupled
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

import h5py
import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
CASE = os.path.join(REPO, "configs", "skeleton", "case")
CONFIG = os.path.join(REPO, "configs", "skeleton", "run.yaml")
CAVITY = "/usr/share/doc/openfoam-examples/examples/incompressible/icoFoam/cavity/cavity"

failures = []


def check(cond, what):
    print(("  ok    " if cond else "  FAIL  ") + what, flush=True)
    if not cond:
        failures.append(what)


def tfsi(args, cwd=None, timeout=120):
    return subprocess.run([TFSI, *args], capture_output=True, text=True, cwd=cwd, timeout=timeout)


def first_line(p):
    return (p.stderr.strip() or p.stdout.strip()).splitlines()[0] if (p.stderr.strip() or p.stdout.strip()) else ""


def case_copy(dst, **control):
    """A copy of the skeleton case with controlDict entries replaced."""
    shutil.rmtree(dst, ignore_errors=True)
    shutil.copytree(CASE, dst)
    cd = os.path.join(dst, "system", "controlDict")
    text = open(cd).read()
    for key, value in control.items():
        text, n = re.subn(r"\n" + key + r"\s+[^;]+;", f"\n{key} {value};", text)
        if n == 0:
            text = text.replace("\nlibs", f"\n{key} {value};\nlibs", 1)
    open(cd, "w").write(text)
    return dst


def config_copy(dst, **run):
    cfg = yaml.safe_load(open(CONFIG))
    cfg["run"] = {k: v for k, v in dict(cfg.get("run") or {}, **run).items() if v is not None}
    yaml.safe_dump(cfg, open(dst, "w"))
    return dst


def snapshot(folder):
    """Every file under folder with its size and modification time."""
    out = {}
    for d, _, files in os.walk(folder):
        for f in files:
            p = os.path.join(d, f)
            st = os.stat(p)
            out[os.path.relpath(p, folder)] = (st.st_size, st.st_mtime_ns)
    return out


def clean_message(p, option):
    text = p.stderr
    return (p.returncode == 2 and option in text and "unbound variable" not in text and
            not re.search(r"line \d+:", text) and "status 125" not in text)


# ---- force -------------------------------------------------------------------------------------------------
def scenario_force(work):
    case = case_copy(os.path.join(work, "case"), endTime=0.05, writeInterval=0.025)
    run = os.path.join(work, "R")
    shutil.rmtree(run, ignore_errors=True)
    p = tfsi(["run", "-o", run, case, CONFIG])
    check(p.returncode == 0, f"a first run into R exits 0 ({p.stderr.strip()[-300:]})")
    check(os.path.isfile(os.path.join(run, "tfsi-run.txt")), "the run folder records that tfsi run made it")
    before = snapshot(run)

    p = tfsi(["run", "--force", "-o", run, os.path.join(run, "case"), CONFIG])
    print(f"   run --force -o R R/case: {p.returncode}: {first_line(p)}")
    check(p.returncode == 2 and "--discard-results" in p.stderr, "--force with the source case in R/case is refused")
    check(snapshot(run) == before, "... and R is untouched (its case and results are all there)")

    other = config_copy(os.path.join(work, "other.yaml"), name="other")
    p = tfsi(["run", "--force", "-o", run, case, other])
    print(f"   run --force (another run's folder): {p.returncode}: {first_line(p)}")
    check(p.returncode == 2 and "'skeleton'" in p.stderr, "--force into the results of another run is refused")
    check(snapshot(run) == before, "... and R is untouched")

    foreign = os.path.join(work, "foreign")
    shutil.rmtree(foreign, ignore_errors=True)
    os.makedirs(os.path.join(foreign, "output"))
    open(os.path.join(foreign, "output", "precious.dat"), "w").write("not made by tfsi\n")
    p = tfsi(["run", "--force", "-o", foreign, case, CONFIG])
    print(f"   run --force (a folder tfsi did not make): {p.returncode}: {first_line(p)}")
    check(p.returncode == 2 and os.path.isfile(os.path.join(foreign, "output", "precious.dat")),
          "--force into a folder with an output/ that tfsi did not make is refused, the file kept")

    bad = case_copy(os.path.join(work, "bad_case"))
    open(os.path.join(bad, "system", "blockMeshDict"), "w").write("FoamFile { version 2.0; format ascii; class "
                                                                    "dictionary; object blockMeshDict; }\nbroken (\n")
    p = tfsi(["run", "--force", "-o", run, bad, CONFIG])
    check(p.returncode == 2 and "blockMesh failed" in p.stderr, "a failing blockMesh ends --force with exit 2")
    check(snapshot(run) == before, "... and leaves the earlier run exactly as it was (prepared in a new folder)")
    check(not [f for f in os.listdir(run) if f.startswith(".tfsi-")], "... with no staging folder left in R")

    p = tfsi(["run", "--force", "-o", run, case, CONFIG])
    check(p.returncode == 0, f"--force of the same run from a case outside R replaces its results ({p.stderr[-200:]})")

    p = tfsi(["run", "--discard-results", "-o", run, os.path.join(run, "case"), CONFIG])
    check(p.returncode == 0 and os.path.isfile(os.path.join(run, "case", "system", "controlDict")),
          f"--discard-results reruns from R/case, which is copied before anything is replaced ({p.stderr[-200:]})")


# ---- arguments -----------------------------------------------------------------------------------------------
def scenario_arguments(work):
    os.makedirs(work, exist_ok=True)
    afile = os.path.join(work, "a_file")
    open(afile, "w").write("x\n")
    out = os.path.join(work, "never")
    shutil.rmtree(out, ignore_errors=True)
    cases = [
        (["run", "-n"], "-n"),
        (["run", "-n", "-m", "1", CASE, CONFIG], "-n"),
        (["run", "-m"], "-m"),
        (["run", "-o"], "-o"),
        (["run", "-n", "two", CASE, CONFIG], "-n"),
        (["run", "--timeout", "abc", "-o", out, CASE, CONFIG], "--timeout"),
        (["run", "-o", out, CASE, CONFIG, "--timeout"], "usage"),
        (["run", "--timeout"], "--timeout"),
        (["run", "--end-time", "soon", "-o", out, CASE, CONFIG], "--end-time"),
        (["run", "-o", afile, CASE, CONFIG], "a_file"),
        (["run", "-o", os.path.join(afile, "sub"), CASE, CONFIG], "a_file"),
        (["check", "-o", afile, CONFIG], "a_file"),
        (["check", "-m"], "-m"),
    ]
    for args, option in cases:
        p = tfsi(args, cwd=work)
        print(f"   tfsi {' '.join(os.path.basename(a) for a in args)}: {p.returncode}: {first_line(p)}")
        check(clean_message(p, option), f"'{' '.join(os.path.basename(a) for a in args)}': exit 2 naming {option}")
    check(not os.path.exists(out) and open(afile).read() == "x\n", "nothing was written")


# ---- signals -------------------------------------------------------------------------------------------------
def job_session(launcher):
    ids = subprocess.run(["pgrep", "-P", str(launcher), "-x", "mpirun"], capture_output=True, text=True).stdout.split()
    return ids[0] if ids else None


def live_processes(sessions):
    """Processes of the sessions that have not exited (zombies awaiting their reaper are dead)."""
    left = []
    for s in sessions:
        out = subprocess.run(["ps", "-o", "pid=,stat=,comm=", "--sid", s], capture_output=True, text=True).stdout
        left += [line.split()[2] for line in out.splitlines() if not line.split()[1].startswith("Z")]
    return left


def interrupt(work, name, how, checkpoint=True, config=CONFIG):
    """Starts a long job, waits for its first checkpoint (or for 20 steps), interrupts it; returns
    (status, seconds from the signal to the launcher's exit, stderr, processes left)."""
    case = case_copy(os.path.join(work, f"case_{name}"), endTime=1000,
                     writeInterval=0.1 if checkpoint else 10000)
    out = os.path.join(work, name)
    shutil.rmtree(out, ignore_errors=True)
    proc = subprocess.Popen([TFSI, "run", "-o", out, case, config], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    t0 = time.time()
    ckdir = os.path.join(out, "output", "checkpoints")
    csv = os.path.join(out, "output", "skeleton_coupling.csv")
    while time.time() - t0 < 60 and proc.poll() is None:
        if checkpoint and glob.glob(os.path.join(ckdir, "*.h5")):
            break
        if not checkpoint and os.path.exists(csv) and sum(1 for _ in open(csv)) > 20:
            break
        time.sleep(0.1)
    sid = job_session(proc.pid)
    sessions = [str(proc.pid)] + ([sid] if sid else [])
    check(sid is not None and live_processes(sessions).count("tfsi-engine") == 1,
          f"{name}: the job is running ({live_processes(sessions)})")
    t1 = time.time()
    if how == "group":
        os.killpg(proc.pid, signal.SIGINT)  # what a terminal's Ctrl-C does: the whole foreground group
    else:
        proc.send_signal(how)
    try:
        _, err = proc.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        err = ""
    wall = time.time() - t1
    left = live_processes(sessions)
    for s in sessions:  # whatever happens, nothing of this test survives it
        subprocess.run(["pkill", "-9", "-s", s])
    return proc.returncode, wall, err, left, out


def scenario_signals(work):
    for name, how, code, text in (("sigterm", signal.SIGTERM, 143, "SIGTERM"), ("sigint", signal.SIGINT, 130, "SIGINT"),
                                  ("ctrl_c", "group", 130, "SIGINT")):
        rc, wall, err, left, out = interrupt(work, name, how)
        last = err.strip().splitlines()[-1] if err.strip() else ""
        print(f"   {name}: status {rc} after {wall:.1f} s: {last}")
        check(rc == code, f"{name}: the launcher exits {code} ({rc})")
        check(wall < 5.0, f"{name}: the whole job ends within 5 s ({wall:.1f} s)")
        check(not left, f"{name}: no process of the job is left ({left})")
        check(f"interrupted by {text}; restart with: tfsi run --restart {out}" in err,
              f"{name}: the message names the signal and the restart command")
        check("status 141" not in err, f"{name}: not reported as a broken pipe (status 141)")
    # No checkpoint to restart from: checkpoints switched off (otherwise the engine writes a final one when
    # interrupted, below).
    import yaml
    cfg = yaml.safe_load(open(CONFIG))
    cfg["run"] = dict(cfg.get("run") or {}, checkpoint_interval=0)
    no_ck = os.path.join(work, "no_checkpoint.yaml")
    os.makedirs(work, exist_ok=True)
    yaml.safe_dump(cfg, open(no_ck, "w"))
    rc, wall, err, left, out = interrupt(work, "no_checkpoint", signal.SIGTERM, checkpoint=False, config=no_ck)
    check(rc == 143 and "restart with" not in err and "no checkpoint" in err and not left,
          f"interrupted before any checkpoint: exit 143, no restart hint, nothing left ({err.strip()[-200:]})")
    # A deformable body: the engine asks the fluid to write and stop, and checkpoints that instant; the run continues
    # from there (the static scene above cannot be asked: the engine does not answer its steps).
    deformable = os.path.join(REPO, "configs", "skeleton", "deformable.yaml")
    rc, wall, err, left, out = interrupt(work, "deformable", signal.SIGTERM, config=deformable)
    log = open(os.path.join(out, "log.tfsi")).read()
    m = re.search(r"interrupted by SIGTERM at t = ([0-9.e-]+) s", log)
    t_stop = float(m.group(1)) if m else -1.0
    print(f"   deformable: status {rc} after {wall:.1f} s, final checkpoint at t = {t_stop}")
    check(rc == 143 and wall < 5.0 and not left, f"deformable: exit 143 within 5 s, nothing left ({rc}, {wall:.1f} s)")
    check(t_stop > 0 and f"checkpoint at t = {t_stop:.9g} s" in log and os.path.isdir(os.path.join(out, "case", f"{t_stop:g}")),
          "deformable: a final checkpoint at the time the fluid wrote when asked to stop")
    check(f"restart with: tfsi run --restart {out}" in err, "deformable: the restart hint")
    p = tfsi(["run", "--restart", "--end-time", f"{t_stop + 0.01:g}", out])
    check(p.returncode == 0 and f"t = {t_stop:g}" in p.stdout + p.stderr,
          f"deformable: --restart continues from the final checkpoint ({p.returncode}: {p.stderr.strip()[-300:]})")


# ---- restart -------------------------------------------------------------------------------------------------
def scenario_restart(work):
    case = case_copy(os.path.join(work, "case"), endTime=0.2, writeInterval=0.05)
    run = os.path.join(work, "R")
    shutil.rmtree(run, ignore_errors=True)
    p = tfsi(["run", "-o", run, case, CONFIG])
    check(p.returncode == 0, f"the first run exits 0 ({p.stderr[-300:]})")
    first_log = open(os.path.join(run, "log.tfsi")).read()
    before = snapshot(run)

    p = tfsi(["run", "--restart", run])
    print(f"   restart at endTime: {p.returncode}: {p.stderr.strip().splitlines()[-1] if p.stderr.strip() else ''}")
    check(p.returncode == 2 and "endTime" in p.stderr and "--end-time" in p.stderr,
          "restarting a run that reached endTime is refused with the hint to give --end-time")
    check(snapshot(run) == before, "... and nothing is removed or rotated")

    ck = sorted(glob.glob(os.path.join(run, "output", "checkpoints", "*.h5")))
    check(len(ck) == 2, f"two checkpoints (0.15, 0.2 s): {[os.path.basename(c) for c in ck]}")
    with open(ck[-1], "r+b") as f:  # what a crash during a copy or a full disk leaves: a truncated file
        f.truncate(os.path.getsize(ck[-1]) // 3)
    p = tfsi(["run", "--restart", "--end-time", "0.3", run])
    err = p.stderr
    print("   restart with a truncated newest checkpoint:\n      " + "\n      ".join(err.strip().splitlines()[:4]))
    check(p.returncode == 0, f"--restart --end-time 0.3 exits 0 ({err[-300:]})")
    skip = err.find(f"skipping checkpoint {ck[-1]}: unreadable")
    took = err.find(f"restarting from checkpoint {ck[0]}")
    removed = err.find("removing the OpenFOAM time(s) after the checkpoint: 0.2")
    check(skip >= 0, "the truncated checkpoint is named as skipped, with the reason")
    check(0 <= skip < took < removed, "... before the checkpoint taken is named, and both before fluid times are removed")
    check(os.path.isfile(os.path.join(run, "log.tfsi.1")) and open(os.path.join(run, "log.tfsi.1")).read() == first_log,
          "the first run's log is kept whole as log.tfsi.1")
    with h5py.File(os.path.join(run, "output", "skeleton.h5"), "r") as f:
        t_last = max(float(f["steps"][k].attrs["time"]) for k in f["steps"])
    check(abs(t_last - 0.3) < 1e-9, f"--end-time 0.3 ran the finished run on to 0.3 s ({t_last})")

    # A checkpoint whose fluid time is gone, and then no readable checkpoint at all.
    ck = sorted(glob.glob(os.path.join(run, "output", "checkpoints", "*.h5")))
    with h5py.File(ck[-1], "r") as f:
        t = float(f.attrs["time"])
    shutil.rmtree(os.path.join(run, "case", f"{t:g}"))
    for c in ck[:-1]:
        with open(c, "r+b") as f:
            f.truncate(100)
    p = tfsi(["run", "--restart", "--end-time", "0.4", run])
    print(f"   restart with nothing usable: {p.returncode}: {p.stderr.strip().splitlines()[-1] if p.stderr else ''}")
    check(p.returncode == 2 and "no OpenFOAM time directory" in p.stderr and "unreadable" in p.stderr
          and "checkpoints at []" not in p.stderr and "each skipped above" in p.stderr,
          "no usable checkpoint: exit 2, each file named with why it was skipped")


# ---- naming --------------------------------------------------------------------------------------------------
def scenario_naming(work):
    os.makedirs(work, exist_ok=True)
    cfg = config_copy(os.path.join(work, "mycase.yaml"), name=None)
    shutil.rmtree(os.path.join(work, "tfsi-mycase"), ignore_errors=True)
    case = case_copy(os.path.join(work, "case"), endTime=0.02, writeInterval=0.01)
    p = tfsi(["check", cfg], cwd=work)
    expect_out = os.path.join(work, "tfsi-mycase", "output")
    print(f"   check: {first_line(p)}")
    check(p.returncode == 0 and "run 'mycase'" in p.stdout and f"output in {expect_out})" in p.stdout,
          "check names an unnamed run after its file's stem and its output in the default run folder")
    p = tfsi(["check", "-o", "elsewhere", cfg], cwd=work)
    check(f"output in {os.path.join(work, 'elsewhere', 'output')})" in p.stdout, "check -o DIR names DIR/output")
    p = tfsi(["run", case, cfg], cwd=work)
    check(p.returncode == 0, f"the run exits 0 ({p.stderr[-300:]})")
    check(os.path.isfile(os.path.join(expect_out, "mycase.h5")), "run writes what check said: tfsi-mycase/output/mycase.h5")


# ---- memory --------------------------------------------------------------------------------------------------
def scenario_memory(work):
    os.makedirs(work, exist_ok=True)
    small = config_copy(os.path.join(work, "small_limit.yaml"), max_memory_gb=0.001)
    out = os.path.join(work, "never")
    shutil.rmtree(out, ignore_errors=True)
    for cmd in (["check", small], ["run", "-o", out, CASE, small]):
        p = tfsi(cmd)
        print(f"   tfsi {cmd[0]} (limit 1 MB): {p.returncode}: {p.stderr.strip()[:200]}")
        check(p.returncode == 2 and "would need about" in p.stderr and "run.max_memory_gb" in p.stderr,
              f"{cmd[0]}: an estimate above run.max_memory_gb is refused, naming the estimate and the limit")
    check(not os.path.exists(out), "nothing was written")
    cfg = yaml.safe_load(open(os.path.join(REPO, "configs", "skeleton", "deformable.yaml")))
    cfg["particles"]["spacing"] = 1e-5
    fine = os.path.join(work, "fine.yaml")
    yaml.safe_dump(cfg, open(fine, "w"))
    t0 = time.time()
    p = tfsi(["info", fine], timeout=60)
    wall = time.time() - t0
    m = re.search(r"\n\s+particles\s+~?([\d.e+]+)", p.stdout)
    print(f"   info at d_p = 1e-5 m: {p.returncode} in {wall:.1f} s; particles {m.group(1) if m else '?'}")
    check(p.returncode == 0 and m and float(m.group(1)) > 1e9 and wall < 30,
          "tfsi info estimates 5e11 particles in seconds instead of building them")
    p = tfsi(["run", "-o", out, CASE, fine])
    fit = re.search(r"a spacing of ([\d.e+-]+) m or more would fit", p.stderr)
    check(p.returncode == 2 and fit and "bad_alloc" not in p.stderr and not os.path.exists(out),
          f"tfsi run refuses it before any MPI job, naming a spacing that fits ({p.stderr.strip()[:200]})")
    if fit:
        cfg["particles"]["spacing"] = float(fit.group(1))
        yaml.safe_dump(cfg, open(fine, "w"))
        p = tfsi(["check", CASE, fine])
        check(p.returncode == 0, f"... and that spacing passes the check with the case ({p.stderr.strip()[:200]})")


# ---- case ----------------------------------------------------------------------------------------------------
def scenario_case(work):
    out = os.path.join(work, "never")
    shutil.rmtree(out, ignore_errors=True)
    nofv = case_copy(os.path.join(work, "no_fvoptions"))
    os.remove(os.path.join(nofv, "constant", "fvOptions"))
    adjust = case_copy(os.path.join(work, "adjust"), adjustTimeStep="yes", maxCo=0.5)
    for name, case, what in (("no fvOptions", nofv, "constant/fvOptions"), ("adjustTimeStep yes", adjust,
                                                                             "adjustTimeStep")):
        p = tfsi(["check", case, CONFIG])
        print(f"   check ({name}): {p.returncode}: {first_line(p)}")
        check(p.returncode == 2 and what in p.stderr, f"check CASE CONFIG refuses a case with {name}")
        p = tfsi(["run", "-o", out, case, CONFIG])
        check(p.returncode == 2 and what in p.stderr and not os.path.exists(out),
              f"run refuses a case with {name} before anything is written")
    if not os.path.isdir(CAVITY):
        check(False, f"OpenFOAM's icoFoam cavity tutorial is at {CAVITY} (package openfoam-examples)")
        return
    cav = os.path.join(work, "cavity")
    shutil.rmtree(cav, ignore_errors=True)
    shutil.copytree(CAVITY, cav)
    p = tfsi(["prepare", cav])
    listed = p.stderr
    print(f"   prepare (icoFoam cavity): {p.returncode}: {len(re.findall(': error: ', listed))} findings")
    for what in ("libs", "tfsiCoupling", "tfsiDirectForcing", "PISO", "UFinal", "transportModel",
                 "turbulenceProperties", "div((nuEff*dev2(T(grad(U)))))"):
        check(what in listed, f"prepare lists what the icoFoam cavity lacks: {what}")
    check(p.returncode == 2, "prepare exits 2 while changes are needed")
    p = tfsi(["prepare", "--convert-icofoam", cav])
    check(p.returncode == 0, f"--convert-icofoam makes the changes ({p.stderr[-300:]})")
    check(tfsi(["prepare", cav]).returncode == 0, "... after which prepare finds nothing to change")
    cfg = os.path.join(work, "cavity.yaml")
    yaml.safe_dump({"version": 1, "run": {"name": "cavity"}, "fluid": {"rho": 1000}, "particles": {"spacing": 0.005},
                    "bodies": [{"name": "obstacle", "kind": "static",
                                "shape": {"type": "box", "min": [0.04, 0.04, 0.0], "max": [0.06, 0.06, 0.01]}}]},
                   open(cfg, "w"))
    run = os.path.join(work, "cavity_run")
    shutil.rmtree(run, ignore_errors=True)
    p = tfsi(["run", "-o", run, "--end-time", "0.1", cav, cfg])
    check(p.returncode == 0, f"the converted cavity runs coupled ({p.stderr[-300:]})")
    if p.returncode == 0:
        import json
        s = json.load(open(os.path.join(run, "output", "cavity_summary.json")))
        check(s["solid_cells"] > 0 and s["solid_slip_final"] < 1e-6,
              f"... and the static body holds the fluid (slip {s['solid_slip_final']:.3g} m/s in "
              f"{s['solid_cells']} solid cells)")


def scenario_wall_patches(work):
    """A wall made of the mesh's wall patch: tfsi info lists the case's patches; a name the mesh does not have is
    refused by tfsi check and tfsi run (exit 2, nothing written) naming the mesh's wall patches."""
    tobin_py = os.path.join(REPO, "benchmarks", "tobin", "tobin.py")
    p = subprocess.run(["/usr/bin/python3", tobin_py, "--demo", "--wall-from-mesh", "--write-only", "--out", work],
                       capture_output=True, text=True)
    check(p.returncode == 0, f"the demo case with a mesh wall is written ({p.stderr[-200:]})")
    case, config = os.path.join(work, "src", "case"), os.path.join(work, "src", "run.yaml")
    p = tfsi(["info", case, config])
    check(p.returncode == 0 and re.search(r"\n\s+wall wall \d+", p.stdout) and "outlet patch" in p.stdout,
          f"tfsi info lists the boundary patches ({p.stdout.strip().splitlines()[-3:]})")
    bad = os.path.join(work, "bad.yaml")
    open(bad, "w").write(open(config).read().replace("patches: [wall]", "patches: [vessel_wall]"))
    for cmd in (["check", case, bad], ["run", "-o", os.path.join(work, "R"), case, bad]):
        p = tfsi(cmd)
        check(p.returncode == 2 and "walls[0].patches: 'vessel_wall' is not a patch of the mesh (the mesh's wall patches: wall)"
              in p.stderr, f"tfsi {cmd[0]} refuses an unknown wall patch, naming the mesh's wall patches ({p.returncode})")
    check(not os.path.exists(os.path.join(work, "R")), "nothing is written")


def scenario_surface_paths(work):
    """A body from a surface file named relative to the config's folder: tfsi check (which reads the config as it
    will be copied into the run folder) and tfsi run (which copies it there) read the same file."""
    import yaml
    inputs = os.path.join(work, "inputs")
    os.makedirs(os.path.join(inputs, "shapes"))
    lo, hi = (0.4, 0.6, 0.0), (0.6, 0.7, 0.025)  # the skeleton's deformable block, as a closed box surface
    corner = lambda i: [hi[k] if (i >> k) & 1 else lo[k] for k in range(3)]  # noqa: E731
    faces = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    with open(os.path.join(inputs, "shapes", "block.stl"), "w") as f:
        f.write("solid block\n")
        for q in faces:
            for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3])):
                f.write("facet normal 0 0 0\nouter loop\n" + "".join(
                    "vertex %r %r %r\n" % tuple(corner(i)) for i in t) + "endloop\nendfacet\n")
        f.write("endsolid block\n")
    cfg = yaml.safe_load(open(os.path.join(REPO, "configs", "skeleton", "deformable.yaml")))
    cfg["bodies"][0]["shape"] = {"type": "surface", "file": "shapes/block.stl"}
    config = os.path.join(inputs, "surface.yaml")
    yaml.safe_dump(cfg, open(config, "w"))
    case = case_copy(os.path.join(work, "case"), endTime=0.02, writeInterval=0.02)
    out = os.path.join(work, "R")
    p = tfsi(["check", "-o", out, case, config], cwd=work)
    check(p.returncode == 0, f"tfsi check reads the surface relative to the config ({p.stderr.strip()[-300:]})")
    p = tfsi(["run", "-o", out, case, config], cwd=work)
    check(p.returncode == 0, f"tfsi run reads it too ({p.stderr.strip()[-300:]})")
    copied = open(os.path.join(out, "surface.yaml")).read() if os.path.exists(os.path.join(out, "surface.yaml")) else ""
    check(os.path.join(inputs, "shapes", "block.stl") in copied, "the run folder's copy names the file by its absolute path")


def main():
    global TFSI
    ap = argparse.ArgumentParser()
    ap.add_argument("--tfsi", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("scenario", choices=["force", "arguments", "signals", "restart", "naming", "memory", "case",
                                         "wall_patches", "surface_paths"])
    a = ap.parse_args()
    TFSI = os.path.abspath(a.tfsi)
    work = os.path.join(a.work, a.scenario)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    globals()["scenario_" + a.scenario](work)
    print(f"{a.scenario}: {len(failures)} failure(s)")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
