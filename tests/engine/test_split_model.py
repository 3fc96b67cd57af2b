#!/usr/bin/python3
"""The step model behind `tfsi info --cores` (engine/launcher/tfsi_split.py): its limits and its reading of a run.

  - one rank each: the step is T_f1 + T_x + T_p1 exactly;
  - without latency and with unlimited bandwidth the fluid scales ideally, the best split of a sequential step
    with a core per rank puts the ranks in the ratio sqrt(T_f1 / T_p1), and sharing the cores gives
    (T_f1 + T_p1) / C;
  - the PD ghosts of a slab decomposition: none on one rank, one side on two, never more than P - P / M;
  - halo and latency terms only add time, and more latency never makes a split faster;
  - `suggest --run RUN_DIR` takes T_f1 and T_p1 from the engine's cost line scaled by the run's rank counts and the
    sub-steps from the coupling CSV (a synthetic run folder).
usage: test_split_model.py LAUNCHER_DIR
"""
import io
import math
import os
import sys
import tempfile
from contextlib import redirect_stdout

sys.path.insert(0, sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "..",
                                                                        "engine", "launcher"))
import tfsi_split as model  # noqa: E402

failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def args(**kw):
    base = ["--cores", "1", "--fluid-step", "1.0", "--pd-step", "0.25", "--cells", "1e6", "--particles", "2e4",
            "--substeps", "10", "--length-layers", "70"]
    a = model.parser().parse_args(base)
    for k, v in kw.items():
        setattr(a, k, v)
    return a


a = args()
check(abs(model.step(1, 1, a) - (1.0 + 0.25)) < 1e-12, "1 + 1 ranks: the step is T_f1 + T_p1")
check(model.ghosts(2e4, 1, 70) == 0 and model.ghosts(2e4, 2, 70) > 0, "no ghosts on one rank, some on two")
check(all(model.ghosts(2e4, m, 70) <= 2e4 - 2e4 / m + 1e-9 for m in range(2, 200)), "ghosts at most P - P / M")
ideal = args(alpha=0.0, bandwidth=math.inf)
check(abs(model.fluid_step(1.0, 1e6, 8, alpha=0.0, bandwidth=math.inf) - 1.0 / 8) < 1e-12,
      "no latency, unlimited bandwidth: the fluid scales ideally")
ideal.pd_step, ideal.particles = 0.25, 1e9  # so many layers that the ghosts vanish: the PD scales ideally too
ideal.length_layers = 1e9
ideal.cores = 30
n, m, t = model.best_split(ideal, shared=False)
check(n + m == 30 and abs(n / m - math.sqrt(1.0 / 0.25)) <= 0.5,
      f"ideal sequential step, a core each: best split {n} + {m} near ratio 2")
check(abs(t - (1.0 / n + 0.25 / m)) < 1e-6 * t, "... and its step is T_f1 / N + T_p1 / M")
ns, ms, ts = model.best_split(ideal, shared=True)
check(ns == 30 and ms >= 29 and abs(ts - (1.0 / 30 + 0.25 / ms)) < 1e-6 * ts and ts < t,
      f"sharing the cores, both sides use (nearly) all 30 in turn: {ns} + {ms}, faster than a core each")
nb, mb, tb = model.best_split(ideal)
check(tb <= 1.01 * min(t, ts), "best: within 1 % of the faster layout (the fewest engine ranks that are)")
slow = args(alpha=1e-3)
slow.cores = 24
check(model.best_split(slow)[2] >= model.best_split(args(cores=24))[2], "more latency never makes a split faster")
check(model.fluid_step(1.0, 1e6, 4) > 1.0 / 4, "halo and latency only add to the ideal fluid step")

with tempfile.TemporaryDirectory() as d:
    os.makedirs(os.path.join(d, "output"))
    open(os.path.join(d, "log.tfsi"), "w").write(
        "[tfsi engine] run 'x': 2 engine rank(s), 4 fluid rank(s), case c, t = [0, 1] s, dt = 0.0001 s, output every 0.02 s\n"
        "[tfsi engine] cost per step (engine rank 0): fluid 250 ms, exchange + interpolation 2 ms, PD 30 ms, other 1 ms\n")
    open(os.path.join(d, "output", "x_coupling.csv"), "w").write(
        "step,time,dt,pd_substeps\n0,0,0,0\n1,0,0.0001,10\n2,0.0001,0.0001,12\n")
    got = model.measured(d)
    check(got is not None and abs(got[0] - 1.0) < 1e-12 and abs(got[1] - 0.06) < 1e-12 and abs(got[3] - 11) < 1e-12,
          f"a run's cost line: T_f1 = 4 x 250 ms, T_p1 = 2 x 30 ms, 11 sub-steps (got {got})")
    info = os.path.join(d, "info.txt")
    open(info, "w").write("    particles        ~20000 (~0 static/prescribed, ~20000 deformable)\n"
                          "    bonds            ~1600000 (complete family: 92)\n")
    out = io.StringIO()
    with redirect_stdout(out):
        rc = model.main(["suggest", "--cores", "12", "--cells", "1e6", "--dt", "1e-4", "--info", info, "--run", d])
    text = out.getvalue()
    check(rc == 0 and "12 cores: -n" in text and "measured in" in text, f"suggest prints the split from the run:\n{text}")
    out = io.StringIO()
    with redirect_stdout(out):
        model.main(["suggest", "--cores", "12", "--cells", "1e6", "--info", info])
    check("estimated" in out.getvalue(), "without a run it says the costs are estimated")
    open(info, "a").write("  d_p = 0.0002 m, horizon 0.0006 m (3 d_p), fluid rho = 1000 kg/m^3\n")
    out = io.StringIO()
    with redirect_stdout(out):
        model.main(["suggest", "--cores", "12", "--cells", "1e6", "--dt", "1e-4", "--info", info])
    want = math.ceil(1e-4 / (model.SUBSTEP_S_PER_M * 2e-4))
    check(f"({want} sub-steps)" in out.getvalue(),
          f"without a run the sub-steps follow dt / (sub-step per metre x d_p): {want} at dt 1e-4, d_p 0.2 mm")

print(f"{len(failures)} failure(s)")
sys.exit(1 if failures else 0)
