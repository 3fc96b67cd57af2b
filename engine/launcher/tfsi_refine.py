#!/usr/bin/python3
"""Adaptive mesh refinement around the bodies: what a run config's `refinement:` section asks of the fluid case.

  tfsi_refine.py check CASE CONFIG     can the case's mesh refine as the config asks? exit 2 naming what cannot work:
                                       cells that are not hexahedra (hexRef8 splits hexahedra only), particles finer
                                       than the finest cells refinement can make, a case that already moves its mesh
  tfsi_refine.py write CASE CONFIG     the same checks, then write constant/dynamicMeshDict (dynamicRefineFvMesh on
                                       the adapter's field tfsi_refine) and give system/fvSolution what pimpleFoam
                                       needs on a changing mesh (a pcorr solver, PIMPLE correctPhi)

A config without `refinement:` needs nothing: both exit 0 and change nothing. docs/refinement.md explains the method.
"""
import gzip
import os
import re
import sys

import numpy as np
import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tfsi_case  # noqa: E402  (foamDictionary edits, the points reader)

HEADER = 'FoamFile { version 2.0; format ascii; class dictionary; location "%s"; object %s; }\n'

DEFAULTS = {"levels": 2, "interval": 2, "buffer_layers": 2, "max_cells": 20000000}

# Particles this much finer than the finest cells are refused (the paper's rule (55) is d_p = the cell size; d_p =
# dx / 2 makes the partly covered cells a porous layer, docs/coupling-your-case.md); refinement this much finer than
# the particles is reported (cells finer than the pMesh voxels add cost but no resolution of the body).
COARSEST_RATIO = 1.5
FINEST_RATIO = 0.5


def fail(msg):
    print(msg, file=sys.stderr)
    return 2


# ---- reading an OpenFOAM polyMesh (ASCII or binary, optionally gzipped) -----------------------------------------
# The points are read by tfsi_case.read_points (the mesh bounds' reader); the label lists here.
def _mesh_file(mesh, name):
    for p in (os.path.join(mesh, name), os.path.join(mesh, name + ".gz")):
        if os.path.isfile(p):
            return p
    return os.path.join(mesh, name)


def _list_at(data, pos):
    """(n, body): the length and first byte of the OpenFOAM list that starts at or after byte pos."""
    m = re.compile(rb"(\d+)\s*\(").search(data, pos)
    return int(m.group(1)), m.end()


def _open_list(path):
    """(data, header, label dtype, n, body): the file's bytes and FoamFile header, and the length and first byte of
    the list after the header."""
    with (gzip.open if path.endswith(".gz") else open)(path, "rb") as f:
        data = f.read()
    header = ""
    pos = 0
    if b"FoamFile" in data:
        pos = data.find(b"}", data.find(b"FoamFile")) + 1
        header = data[:pos].decode("latin-1")
    dtype = "<i8" if re.search(r"label=64", header) else "<i4"
    return (data, header, dtype) + _list_at(data, pos)


def _binary(header):
    return re.search(r"format\s+binary", header) is not None


def read_labels(path):
    """A labelList (owner, neighbour) as an int array."""
    data, header, dtype, n, body = _open_list(path)
    if _binary(header):
        size = np.dtype(dtype).itemsize
        return np.frombuffer(data[body:body + n * size], dtype=dtype).astype(np.int64)
    end = data.index(b")", body)
    return np.array(data[body:end].split(), dtype=np.int64)


def read_faces(path):
    """The faces as (offsets, point labels): face f has the points labels[offsets[f]:offsets[f + 1]]."""
    data, header, dtype, n, body = _open_list(path)
    if _binary(header) or "faceCompactList" in header:
        size = np.dtype(dtype).itemsize
        offsets = np.frombuffer(data[body:body + n * size], dtype=dtype).astype(np.int64)
        k, body2 = _list_at(data, body + n * size + 1)
        labels = np.frombuffer(data[body2:body2 + k * size], dtype=dtype).astype(np.int64)
        return offsets, labels
    faces = re.findall(rb"(\d+)\(([^)]*)\)", data[body:])[:n]
    counts = np.array([int(c) for c, _ in faces], dtype=np.int64)
    labels = np.array(b" ".join(p for _, p in faces).split(), dtype=np.int64)
    return np.concatenate([[0], np.cumsum(counts)]), labels


def cell_shapes_and_sizes(case):
    """Per cell: its number of faces, whether every face has 4 points, and its size: the middle one of its three
    bounding-box extents (the cell size of a hexahedron, in 2D and 3D alike, whatever the thickness of a 2D mesh)."""
    mesh = os.path.join(case, "constant", "polyMesh")
    pts = np.array(tfsi_case.read_points(_mesh_file(mesh, "points")), dtype=float)
    offsets, labels = read_faces(_mesh_file(mesh, "faces"))
    owner = read_labels(_mesh_file(mesh, "owner"))
    neigh = read_labels(_mesh_file(mesh, "neighbour"))
    n_cells = int(max(owner.max(), neigh.max() if len(neigh) else 0)) + 1
    n_faces = len(offsets) - 1
    face_points = np.diff(offsets)
    faces_per_cell = np.bincount(owner, minlength=n_cells) + np.bincount(neigh, minlength=n_cells)
    non_quad = np.zeros(n_cells, dtype=bool)
    bad = face_points != 4
    np.logical_or.at(non_quad, owner[bad], True)
    np.logical_or.at(non_quad, neigh[bad[:len(neigh)]], True)
    # Bounding boxes: every point of a face goes to the face's owner and neighbour.
    face_of = np.repeat(np.arange(n_faces), face_points)
    lo = np.full((n_cells, 3), np.inf)
    hi = np.full((n_cells, 3), -np.inf)
    p = pts[labels]
    np.minimum.at(lo, owner[face_of], p)
    np.maximum.at(hi, owner[face_of], p)
    internal = face_of < len(neigh)
    np.minimum.at(lo, neigh[face_of[internal]], p[internal])
    np.maximum.at(hi, neigh[face_of[internal]], p[internal])
    size = np.sort(hi - lo, axis=1)[:, 1]
    return faces_per_cell, non_quad, size


def dynamic_mesh_type(case):
    path = os.path.join(case, "constant", "dynamicMeshDict")
    if not os.path.isfile(path):
        return None
    text = re.sub(r"//.*", "", open(path, errors="replace").read())
    m = re.search(r"\bdynamicFvMesh\s+(\w+)\s*;", text)
    return m.group(1) if m else None


def refinement_of(config):
    cfg = yaml.safe_load(open(config)) or {}
    r = cfg.get("refinement") if isinstance(cfg, dict) else None
    if not isinstance(r, dict):
        return None, cfg  # none, or not a map: the engine's check of the config reports the latter
    return {**DEFAULTS, **r}, cfg


def check(case, config):
    """Findings as a list of messages (empty: the case can refine as asked)."""
    r, cfg = refinement_of(config)
    if r is None:
        return []
    shown = os.environ.get("TFSI_CASE_LABEL") or case  # the user's case, when `case` is a scratch copy of it
    out = []
    kind = dynamic_mesh_type(case)
    if kind not in (None, "dynamicRefineFvMesh", "staticFvMesh"):
        out.append(f"{shown}/constant/dynamicMeshDict: dynamicFvMesh {kind}: the case already moves its mesh, and "
                   f"OpenFOAM v1912 cannot refine a moving mesh; remove the dictionary or the `refinement:` section "
                   f"of {config}")
    if not os.path.isfile(os.path.join(case, "constant", "polyMesh", "faces")) and \
            not os.path.isfile(os.path.join(case, "constant", "polyMesh", "faces.gz")):
        out.append(f"{shown}: no mesh in constant/polyMesh to check (tfsi run meshes a blockMeshDict first)")
        return out
    faces, non_quad, size = cell_shapes_and_sizes(case)
    refined_before = os.path.isfile(os.path.join(case, "constant", "polyMesh", "cellLevel"))
    not_hex = (faces != 6) | non_quad
    if not_hex.any() and not refined_before:
        out.append(f"{shown}: {int(not_hex.sum())} of {len(faces)} cells are not hexahedra (6 faces of 4 points): "
                   f"refinement (dynamicRefineFvMesh, hexRef8) splits hexahedra only; mesh the case with hexahedra "
                   f"(blockMesh, or snappyHexMesh with its cellLevel) or remove `refinement:` from {config}")
    try:
        levels = int(r["levels"])
        dp = float((cfg.get("particles") or {})["spacing"])
    except (KeyError, TypeError, ValueError):
        return out  # the engine's check names what is wrong with the config
    finest = size.min() / 2 ** levels
    coarsest = size.max() / 2 ** levels
    if dp * COARSEST_RATIO < finest:
        need = int(np.ceil(np.log2(size.min() / (COARSEST_RATIO * dp))))
        out.append(f"{config}: refinement.levels = {levels}: the finest cells refinement can make are "
                   f"{finest:.4g} m (the smallest cell, {size.min():.4g} m, halved {levels} times), coarser than "
                   f"{COARSEST_RATIO} particles.spacing = {COARSEST_RATIO * dp:.4g} m: the particles would be finer "
                   f"than every cell; set refinement.levels >= {need} or a coarser particles.spacing")
    elif coarsest < FINEST_RATIO * dp:
        print(f"{config}: note: refinement.levels = {levels} refines every cell the bodies reach to {coarsest:.4g} m "
              f"or less, finer than half of particles.spacing = {dp:.4g} m: the pMesh does not resolve such cells; "
              f"one level fewer costs less", file=sys.stderr)
    return out


def write(case, config):
    r, _ = refinement_of(config)
    if r is None:
        return 0
    findings = check(case, config)
    for f in findings:
        print(f, file=sys.stderr)
    if findings:
        return 2
    with open(os.path.join(case, "constant", "dynamicMeshDict"), "w") as f:
        f.write(HEADER % ("constant", "dynamicMeshDict") + f"""
// Written by tfsi run from the `refinement:` section of the run config (docs/refinement.md).
dynamicFvMesh   dynamicRefineFvMesh;

dynamicRefineFvMeshCoeffs
{{
    refineInterval  {int(r['interval'])};
    field           tfsi_refine;        // 1 on the cells the coupling exchanges, 0.5 on their neighbours (tfsiCoupling)
    lowerRefineLevel 0.75;              // refine the exchanged cells
    upperRefineLevel 1.5;
    unrefineLevel   0.25;               // unrefine only away from them
    nBufferLayers   {int(r['buffer_layers'])};
    maxRefinement   {int(r['levels'])};
    maxCells        {int(r['max_cells'])};
    correctFluxes   ((phi none));       // pimpleFoam recomputes the flux (PIMPLE correctPhi)
    dumpLevel       true;               // cellLevel in every written time
}}
""")
    sol = os.path.join(case, "system", "fvSolution")
    try:
        if tfsi_case.value(sol, "solvers/pcorr") is None and tfsi_case.value(sol, 'solvers/"pcorr.*"') is None:
            tfsi_case.foam_add(case, "system/fvSolution", 'solvers/"pcorr.*"',
                               "{ solver PCG; preconditioner DIC; tolerance 1e-8; relTol 0; }")
        tfsi_case.foam_set(case, "system/fvSolution", "PIMPLE/correctPhi", "yes")
    except RuntimeError as e:
        return fail(f"{sol}: {e}")
    print(f"refinement: the run's case/constant/dynamicMeshDict written ({int(r['levels'])} levels every "
          f"{int(r['interval'])} steps on tfsi_refine)")
    return 0


def main():
    a = sys.argv[1:]
    if len(a) == 3 and a[0] == "check":
        findings = check(a[1], a[2])
        for f in findings:
            print(f, file=sys.stderr)
        return 2 if findings else 0
    if len(a) == 3 and a[0] == "write":
        return write(a[1], a[2])
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
