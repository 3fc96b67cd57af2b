#!/usr/bin/python3
"""The checkpoint a run folder restarts from (tfsi run --restart), chosen and reported before anything is removed.

  tfsi_restart.py prepare OUTPUT_DIR CASE NF END_TIME [--end-time T]
      Lists every engine checkpoint in OUTPUT_DIR/checkpoints and says why each one it skips is skipped
      (unreadable; no OpenFOAM time directory of its time in CASE, or CASE/processor0 for NF > 1). Takes the
      newest usable one, refuses (exit 2) when the run already reached END_TIME there and no --end-time T > t
      was given, then removes the OpenFOAM times after it (naming them). The report goes to stderr; stdout
      gets one line, "PICK <time directory>".
  tfsi_restart.py probe OUTPUT_DIR CASE NF
      Exit 0 when some checkpoint can be restarted from, 1 otherwise (quiet).
"""
import glob
import os
import shutil
import sys


def say(text):
    print(text, file=sys.stderr, flush=True)


def fluid_times(root):
    out = {}
    for n in os.listdir(root) if os.path.isdir(root) else []:
        try:
            out[float(n)] = n
        except ValueError:
            pass
    return out


def same_time(a, b):
    return abs(a - b) <= 1e-9 * max(1.0, abs(a))


def survey(outdir, root):
    """(usable [(t, file, time dir)], skipped [(file, why)]) in time order."""
    import h5py
    files = sorted(glob.glob(os.path.join(outdir, "checkpoints", "*_checkpoint_*.h5")))
    fluid = fluid_times(root)
    usable, skipped = [], []
    for f in files:
        try:
            with h5py.File(f, "r") as h:
                t = float(h.attrs["time"])
                h["integer"]["layout"][()]
        except Exception as e:  # a truncated or foreign file: h5py raises OSError, KeyError, ...
            skipped.append((f, f"unreadable ({str(e).splitlines()[0][:120] or type(e).__name__})"))
            continue
        match = [name for ft, name in fluid.items() if same_time(ft, t)]
        if match:
            usable.append((t, f, match[0]))
        else:
            skipped.append((f, f"t = {t:.9g} s has no OpenFOAM time directory in {root}"))
    usable.sort()
    return usable, skipped


def prepare(outdir, case, nf, end_time, new_end):
    root = os.path.join(case, "processor0") if nf > 1 else case
    usable, skipped = survey(outdir, root)
    for f in glob.glob(os.path.join(outdir, "checkpoints", "*.h5.tmp")):
        say(f"tfsi: ignoring {f}: an interrupted checkpoint write (the engine removes it)")
    for f, why in skipped:
        say(f"tfsi: skipping checkpoint {f}: {why}")
    if not usable:
        found = len(skipped)
        print(f"tfsi: no engine checkpoint in {outdir}/checkpoints can be restarted from ({found} found, "
              f"{'each skipped above' if found else 'none written yet'}; OpenFOAM times in {root}: "
              f"{sorted(fluid_times(root)) or 'none'})", file=sys.stderr)
        return 2
    t, f, name = usable[-1]
    later_ck = [g for g, _ in skipped if g > f]
    say(f"tfsi: restarting from checkpoint {f} (t = {t:.9g} s, OpenFOAM time {name})"
          + (f"; {len(later_ck)} later checkpoint(s) skipped" if later_ck else ""))
    end = new_end if new_end is not None else end_time
    if end is not None and t >= end - 1e-9 * max(1.0, abs(end)):
        hint = f"give --end-time T with T > {t:.9g}" if new_end is None else f"--end-time {new_end:g} is not after it"
        print(f"tfsi: the run already reached endTime = {end:g} s at this checkpoint (t = {t:.9g} s): nothing to "
              f"continue; {hint} to run it longer", file=sys.stderr)
        return 2
    roots = [case] + [os.path.join(case, f"processor{p}") for p in range(nf)] if nf > 1 else [case]
    doomed = []
    for r in roots:
        for ft, n in fluid_times(r).items():
            if ft > t and not same_time(ft, t):
                doomed.append(os.path.join(r, n))
    if doomed:
        names = sorted({os.path.basename(d) for d in doomed}, key=float)
        say(f"tfsi: removing the OpenFOAM time(s) after the checkpoint: {' '.join(names)}")
        for d in doomed:
            shutil.rmtree(d)
    print(f"PICK {name}")
    return 0


def main():
    a = sys.argv[1:]
    if len(a) in (5, 7) and a[0] == "prepare":
        new_end = None
        if len(a) == 7:
            if a[5] != "--end-time":
                sys.exit(__doc__)
            new_end = float(a[6])
        end = None if a[4] == "-" else float(a[4])
        return prepare(a[1], a[2], int(a[3]), end, new_end)
    if len(a) == 4 and a[0] == "probe":
        nf = int(a[3])
        usable, _ = survey(a[1], os.path.join(a[2], "processor0") if nf > 1 else a[2])
        return 0 if usable else 1
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
