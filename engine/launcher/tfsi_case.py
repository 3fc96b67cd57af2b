#!/usr/bin/python3
"""What an OpenFOAM case needs for a tfsi run, checked in its dictionaries (with OpenFOAM's foamDictionary).

  tfsi_case.py check CASE                 list what to change; exit 0 when nothing, 2 otherwise
  tfsi_case.py check --run CASE           the same, but only the findings that make a coupled run meaningless
                                          or wrong are errors (exit 2); the others are printed as warnings
  tfsi_case.py convert CASE               make the changes (an icoFoam case becomes a pimpleFoam case with the
                                          coupling); every changed file is edited on a copy and moved into place
                                          only when all edits succeeded; exit 0 when the case then passes check
  tfsi_case.py bounds CASE                the mesh's bounding box (constant/polyMesh/points) as X0,Y0,Z0,X1,Y1,Z1
                                          and its mean cell size (box volume / cells); exit 1 without a mesh
  tfsi_case.py cells CASE                 the mesh's cell count (constant/polyMesh/owner); exit 1 without a mesh
  tfsi_case.py refinement CASE CONFIG    can the mesh refine as CONFIG's `refinement:` asks (tfsi_refine.py check)?
  tfsi_case.py copy-config SRC DST        copy a run config, with every relative surface `file:` made absolute
                                          (relative to SRC's folder), so that the copy reads the same files
  tfsi_case.py patches CASE [CONFIG]      the mesh's boundary patches (name, type, faces) from constant/polyMesh/
                                          boundary; with CONFIG, every walls[].patches name must be one of its wall
                                          patches (exit 2 naming the wall, the patch and the mesh's wall patches)

What the coupling needs (docs/coupling-your-case.md): the adapter library in controlDict's libs, the tfsiCoupling
function object, the tfsiDirectForcing fvOption applied to the velocity in constant/fvOptions, a fixed time step
(no adjustTimeStep); and what pimpleFoam reads that icoFoam does not: the PIMPLE dictionary, UFinal and pFinal
solvers, transportModel, constant/turbulenceProperties and the div((nuEff*dev2(T(grad(U))))) scheme.
"""
import gzip
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile

ADAPTER = "libtfsiFoamAdapter.so"
FORCING_BLOCK = """tfsiForcing
{
    type    tfsiDirectForcing;
    libs    ("%s");
    fields  (%s);
}
"""
HEADER = """FoamFile { version 2.0; format ascii; class dictionary; location "%s"; object %s; }
"""


def foam(args):
    env = dict(os.environ)
    env.setdefault("WM_PROJECT_DIR", "/usr/share/openfoam")
    return subprocess.run(["foamDictionary", *args], capture_output=True, text=True, env=env)


def value(path, entry):
    """The entry's value as text, or None when the file or the entry is missing."""
    if not os.path.isfile(path):
        return None
    p = foam(["-entry", entry, "-value", path])
    return p.stdout.strip() if p.returncode == 0 else None


def keywords(path, entry=None):
    """The keywords of a dictionary (regular-expression keys keep their quotes), or None when it is missing."""
    if not os.path.isfile(path):
        return None
    p = foam((["-entry", entry] if entry else []) + ["-keywords", path])
    return p.stdout.split() if p.returncode == 0 else None


def key_matches(keys, name):
    for k in keys or []:
        if k.startswith('"') and k.endswith('"'):
            try:
                if re.fullmatch(k[1:-1], name):
                    return k
            except re.error:
                continue
        elif k == name:
            return k
    return None


def switch_on(text):
    return text is not None and text.strip().strip('"').lower() in ("yes", "on", "true", "y", "1")


class Finding:
    """One thing to change: where, what is wrong, what to do, and (for convert) the edit that does it.
    critical: a coupled run with it would be wrong or meaningless (tfsi run refuses it)."""

    def __init__(self, file, problem, fix, edit=None, critical=False):
        self.file, self.problem, self.fix, self.edit, self.critical = file, problem, fix, edit, critical


def velocity_name(control):
    for name in keywords(control, "functions") or []:
        if (value(control, f"functions/{name}/type") or "") == "tfsiCoupling":
            return value(control, f"functions/{name}/U") or "U"
    return "U"


def find_forcing(case):
    """(file, entry name) of the tfsiDirectForcing fvOption, or (None, None)."""
    for rel in ("constant/fvOptions", "system/fvOptions"):
        path = os.path.join(case, rel)
        for name in keywords(path) or []:
            if name != "FoamFile" and (value(path, f"{name}/type") or "") == "tfsiDirectForcing":
                return rel, name
    return None, None


def check(case):
    out = []
    control = os.path.join(case, "system", "controlDict")
    if not os.path.isfile(control):
        return [Finding("system/controlDict", "missing: not an OpenFOAM case", "give the case folder", critical=True)]

    libs = value(control, "libs") or ""
    if ADAPTER not in libs:
        out.append(Finding("system/controlDict", f"libs does not load {ADAPTER}", f'add: libs ("{ADAPTER}");',
                           lambda d: foam_set(d, "system/controlDict", "libs", f'("{ADAPTER}")'), critical=True))
    has_fo = any((value(control, f"functions/{n}/type") or "") == "tfsiCoupling"
                 for n in keywords(control, "functions") or [])
    if not has_fo:
        out.append(Finding("system/controlDict", "no tfsiCoupling function object in functions",
                           f'add to functions: tfsi {{ type tfsiCoupling; libs ("{ADAPTER}"); }}',
                           lambda d: add_function_object(d), critical=True))
    if switch_on(value(control, "adjustTimeStep")):
        out.append(Finding("system/controlDict", "adjustTimeStep is on: a variable time step, which the coupling "
                           "does not support (the engine takes deltaT as fixed)",
                           "set: adjustTimeStep no; (and choose deltaT for a Courant number below 1)",
                           lambda d: foam_set(d, "system/controlDict", "adjustTimeStep", "no"), critical=True))
    app = value(control, "application")
    if app and app != "pimpleFoam":
        out.append(Finding("system/controlDict", f"application is {app}; tfsi run starts pimpleFoam",
                           "set: application pimpleFoam;",
                           lambda d: foam_set(d, "system/controlDict", "application", "pimpleFoam")))

    u = velocity_name(control)
    rel, name = find_forcing(case)
    if rel is None:
        out.append(Finding("constant/fvOptions", "no tfsiDirectForcing fvOption: the fluid would never feel the "
                           "bodies", "add to constant/fvOptions:\n" + FORCING_BLOCK % (ADAPTER, u),
                           lambda d: add_forcing(d, u), critical=True))
    else:
        fields = value(os.path.join(case, rel), f"{name}/fields") or ""
        if u not in re.findall(r"[\w.:]+", fields):
            out.append(Finding(rel, f"the tfsiDirectForcing fvOption '{name}' is not applied to {u} "
                               f"(fields {fields or 'missing'})", f"set: fields ({u});",
                               lambda d, rel=rel, name=name: foam_set(d, rel, f"{name}/fields", f"({u})"),
                               critical=True))

    sol = os.path.join(case, "system", "fvSolution")
    top = keywords(sol) or []
    if "PIMPLE" not in top:
        if "PISO" in top:
            out.append(Finding("system/fvSolution", "a PISO dictionary (icoFoam, pisoFoam) but no PIMPLE: pimpleFoam "
                               "reads PIMPLE", "rename PISO to PIMPLE (its entries carry over)",
                               lambda d: rename_entry(d, "system/fvSolution", "PISO", "PIMPLE")))
        else:
            out.append(Finding("system/fvSolution", "no PIMPLE dictionary", "add: PIMPLE { nCorrectors 2; "
                               "nNonOrthogonalCorrectors 0; }",
                               lambda d: foam_add(d, "system/fvSolution", "PIMPLE",
                                                  "{ nCorrectors 2; nNonOrthogonalCorrectors 0; }")))
    solvers = keywords(sol, "solvers") or []
    for field in (u, "p"):
        final = field + "Final"
        if key_matches(solvers, field) and not key_matches(solvers, final):
            out.append(Finding("system/fvSolution", f"no solver for {final} (pimpleFoam solves the last outer "
                               f"corrector with it)", f"add to solvers: {final} {{ <as {field}>; relTol 0; }}",
                               lambda d, f=field: add_final_solver(d, f)))

    tp = os.path.join(case, "constant", "transportProperties")
    if value(tp, "transportModel") is None:
        out.append(Finding("constant/transportProperties", "no transportModel (pimpleFoam's singlePhaseTransportModel "
                           "reads it)", "add: transportModel Newtonian;",
                           lambda d: foam_add(d, "constant/transportProperties", "transportModel", "Newtonian")))
    turb = os.path.join(case, "constant", "turbulenceProperties")
    if value(turb, "simulationType") is None:
        out.append(Finding("constant/turbulenceProperties", "missing, or without simulationType",
                           "write constant/turbulenceProperties with: simulationType laminar;",
                           lambda d: write_file(d, "constant/turbulenceProperties",
                                                HEADER % ("constant", "turbulenceProperties") +
                                                "simulationType laminar;\n")))

    sch = os.path.join(case, "system", "fvSchemes")
    div = keywords(sch, "divSchemes") or []
    default = value(sch, "divSchemes/default")
    has_default = default is not None and default != "none"
    term = f"div((nuEff*dev2(T(grad({u})))))"
    if not key_matches(div, term) and not has_default:
        out.append(Finding("system/fvSchemes", f"no divSchemes entry for {term} (pimpleFoam's laminar stress term)",
                           f"add to divSchemes: {term} Gauss linear;",
                           lambda d: foam_add(d, "system/fvSchemes", f"divSchemes/{term}", "Gauss linear")))
    return out


# ---- edits (on the staged copy d of the case's dictionaries) ------------------------------------------
def foam_set(d, rel, entry, val):
    path = os.path.join(d, rel)
    p = foam(["-entry", entry, "-set", val, path]) if value(path, entry) is not None else \
        foam(["-entry", entry, "-add", val, path])
    if p.returncode != 0:
        raise RuntimeError(f"{rel}: setting {entry}: {p.stderr.strip()[-300:]}")


def foam_add(d, rel, entry, val):
    p = foam(["-entry", entry, "-add", val, os.path.join(d, rel)])
    if p.returncode != 0:
        raise RuntimeError(f"{rel}: adding {entry}: {p.stderr.strip()[-300:]}")


def add_function_object(d):
    path = os.path.join(d, "system", "controlDict")
    if keywords(path, "functions") is None:
        foam_add(d, "system/controlDict", "functions", "{}")
    foam_add(d, "system/controlDict", "functions/tfsi", f'{{ type tfsiCoupling; libs ("{ADAPTER}"); }}')


def add_forcing(d, u):
    path = os.path.join(d, "constant", "fvOptions")
    if not os.path.isfile(path):
        write_file(d, "constant/fvOptions", HEADER % ("constant", "fvOptions"))
    foam_add(d, "constant/fvOptions", "tfsiForcing",
             f'{{ type tfsiDirectForcing; libs ("{ADAPTER}"); fields ({u}); }}')


def rename_entry(d, rel, old, new):
    path = os.path.join(d, rel)
    body = value(path, old)
    foam_add(d, rel, new, body)
    p = foam(["-entry", old, "-remove", path])
    if p.returncode != 0:
        raise RuntimeError(f"{rel}: removing {old}: {p.stderr.strip()[-300:]}")


def add_final_solver(d, field):
    path = os.path.join(d, "system", "fvSolution")
    key = key_matches(keywords(path, "solvers"), field)
    body = value(path, f"solvers/{key.strip(chr(34))}" if not key.startswith('"') else f"solvers/{key}") or "{}"
    inner = re.sub(r"\brelTol\s+[^;]*;", "", body.strip()[1:-1])
    foam_add(d, "system/fvSolution", f"solvers/{field}Final", "{" + inner + " relTol 0; }")


def write_file(d, rel, text):
    path = os.path.join(d, rel)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(text)


DICTS = ["system/controlDict", "system/fvSolution", "system/fvSchemes", "constant/fvOptions", "system/fvOptions",
         "constant/transportProperties", "constant/turbulenceProperties"]


def convert(case):
    """Applies every finding's edit on a copy of the dictionaries, then moves the changed ones into place."""
    findings = check(case)
    if not findings:
        print(f"tfsi prepare: {case} needs no change")
        return 0
    stage = tempfile.mkdtemp(prefix=".tfsi-prepare.", dir=case)
    try:
        for rel in DICTS:
            if os.path.isfile(os.path.join(case, rel)):
                os.makedirs(os.path.join(stage, os.path.dirname(rel)), exist_ok=True)
                shutil.copy2(os.path.join(case, rel), os.path.join(stage, rel))
        for f in findings:
            if f.edit is None:
                raise RuntimeError(f"{f.file}: {f.problem}: no automatic change; {f.fix}")
            f.edit(stage)
        changed = []
        for rel in DICTS:
            src = os.path.join(stage, rel)
            dst = os.path.join(case, rel)
            if os.path.isfile(src) and (not os.path.isfile(dst) or open(src).read() != open(dst).read()):
                changed.append(rel)
        for rel in changed:
            os.makedirs(os.path.dirname(os.path.join(case, rel)), exist_ok=True)
            os.replace(os.path.join(stage, rel), os.path.join(case, rel))
    except RuntimeError as e:
        print(f"tfsi prepare: {e}; nothing was changed", file=sys.stderr)
        return 2
    finally:
        shutil.rmtree(stage, ignore_errors=True)
    for f in findings:
        print(f"tfsi prepare: {f.file}: {f.problem} -> {f.fix.splitlines()[0]}")
    print(f"tfsi prepare: changed {', '.join(changed)}")
    left = check(case)
    for f in left:
        print(f"tfsi prepare: still to change: {f.file}: {f.problem}", file=sys.stderr)
    return 2 if left else 0


def report(case, run_mode):
    findings = check(case)
    errors = [f for f in findings if f.critical or not run_mode]
    for f in findings:
        kind = "error" if f in errors else "warning"
        print(f"{case}/{f.file}: {kind}: {f.problem}\n    fix: " + f.fix.replace("\n", "\n         "),
              file=sys.stderr if f in errors else sys.stdout)
    if errors and not run_mode:
        print(f"{case}: {len(errors)} change(s) needed (tfsi prepare --convert-icofoam {case} makes them)",
              file=sys.stderr)
    elif not findings and not run_mode:
        print(f"{case}: the case has what the coupling needs")
    return 2 if errors else 0


# ---- mesh bounds ----------------------------------------------------------------------------------------
def read_points(path):
    """The points of an OpenFOAM pointField file, ASCII or binary (optionally gzipped)."""
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rb") as f:
        data = f.read()
    head_end = data.find(b"}", data.find(b"FoamFile")) + 1 if b"FoamFile" in data else 0
    header = data[:head_end].decode("latin-1")
    m = re.compile(rb"(\d+)\s*\(").search(data, head_end)
    if not m:
        return []
    n, body = int(m.group(1)), m.end()
    if re.search(r"format\s+binary", header):
        scalar = 4 if re.search(r"scalar=32", header) else 8
        vals = struct.unpack(f"<{3 * n}{'f' if scalar == 4 else 'd'}", data[body:body + 3 * n * scalar])
        return [vals[i:i + 3] for i in range(0, 3 * n, 3)]
    nums = re.findall(r"\(\s*(\S+)\s+(\S+)\s+([^\s)]+)\s*\)", data[body:].decode("latin-1"))[:n]
    return [(float(a), float(b), float(c)) for a, b, c in nums]


def mesh_cells(case):
    """nCells from the note of constant/polyMesh/owner (written by every OpenFOAM mesh tool), or 0."""
    for name in ("owner", "owner.gz"):
        path = os.path.join(case, "constant", "polyMesh", name)
        if os.path.isfile(path):
            with (gzip.open if name.endswith(".gz") else open)(path, "rb") as f:
                m = re.search(rb"nCells:\s*(\d+)", f.read(4096))
            return int(m.group(1)) if m else 0
    return 0


def bounds(case):
    for name in ("points", "points.gz"):
        path = os.path.join(case, "constant", "polyMesh", name)
        if os.path.isfile(path):
            pts = read_points(path)
            if pts:
                lo = [min(p[k] for p in pts) for k in range(3)]
                hi = [max(p[k] for p in pts) for k in range(3)]
                n = mesh_cells(case)
                vol = (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2])
                print(",".join(repr(v) for v in lo + hi) + (f" {(vol / n) ** (1 / 3)!r}" if n and vol > 0 else ""))
                return 0
    return 1


def boundary_patches(case):
    """[(name, type, nFaces)] of constant/polyMesh/boundary, or None without a mesh."""
    path = os.path.join(case, "constant", "polyMesh", "boundary")
    if not os.path.isfile(path):
        return None
    text = re.sub(r"//.*", "", open(path, errors="replace").read())
    text = re.sub(r"FoamFile\s*\{[^}]*\}", "", text)
    out = []
    for m in re.finditer(r"([A-Za-z0-9_.:\-]+)\s*\{([^{}]*)\}", text):
        t = re.search(r"\btype\s+(\w+)\s*;", m.group(2))
        n = re.search(r"\bnFaces\s+(\d+)\s*;", m.group(2))
        out.append((m.group(1), t.group(1) if t else "?", int(n.group(1)) if n else 0))
    return out


def patches(case, config=None):
    found = boundary_patches(case)
    if found is None:
        print(f"{case}: no constant/polyMesh/boundary (no mesh yet)", file=sys.stderr)
        return 1
    walls = [n for n, t, _ in found if t == "wall"]
    if config is None:
        for name, kind, faces in found:
            print(f"{name} {kind} {faces}")
        return 0
    import yaml
    cfg = yaml.safe_load(open(config)) or {}
    bad = 0
    for i, w in enumerate(cfg.get("walls") or []):
        for p in w.get("patches") or []:
            if p not in walls:
                kind = next((t for n, t, _ in found if n == p), None)
                why = f"is a patch of type {kind}, not a wall" if kind else "is not a patch of the mesh"
                print(f"{config}: walls[{i}].patches: '{p}' {why} (the mesh's wall patches: "
                      f"{', '.join(walls) if walls else 'none'})", file=sys.stderr)
                bad += 1
    return 2 if bad else 0


def copy_config(src, dst):
    """The config with relative `file: PATH` values (surface shapes) made absolute against src's folder; the rest of
    the text unchanged."""
    base = os.path.dirname(os.path.abspath(src))

    def absolute(m):
        path = m.group(3)
        if os.path.isabs(path):
            return m.group(0)
        return m.group(1) + m.group(2) + os.path.normpath(os.path.join(base, path)) + m.group(2)
    text = open(src).read()
    text = re.sub(r"(\bfile:\s*)(['\"]?)([^'\"\s,}#]+)\2", absolute, text)
    with open(dst, "w") as f:
        f.write(text)
    return 0


def main():
    args = sys.argv[1:]
    if len(args) >= 2 and args[0] == "check":
        run_mode = "--run" in args
        rest = [a for a in args[1:] if a != "--run"]
        if len(rest) == 1:
            return report(rest[0], run_mode)
    if len(args) == 2 and args[0] == "convert":
        return convert(args[1])
    if len(args) == 2 and args[0] == "bounds":
        return bounds(args[1])
    if len(args) == 2 and args[0] == "cells":
        n = mesh_cells(args[1])
        if n:
            print(n)
        return 0 if n else 1
    if len(args) == 3 and args[0] == "copy-config":
        return copy_config(args[1], args[2])
    if len(args) == 3 and args[0] == "refinement":
        sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
        import tfsi_refine
        findings = tfsi_refine.check(args[1], args[2])
        for f in findings:
            print(f, file=sys.stderr)
        return 2 if findings else 0
    if len(args) in (2, 3) and args[0] == "patches":
        return patches(*args[1:])
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
