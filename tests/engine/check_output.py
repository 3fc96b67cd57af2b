#!/usr/bin/python3
"""Checks a particle output file written with the fixture data of particle_fixture.hpp.

usage: check_output.py --h5 OUT.h5 --ranks R --outputs K [--expect-killed] [--] [COMMAND ...]

If COMMAND is given it is run first (after removing OUT.h5 and its .xdmf); with --expect-killed it
must die from SIGKILL (directly, or reported as such by mpiexec). Then the file is opened with h5py
and every output, attribute and value is compared with the fixture, and the XDMF sidecar is parsed
with xml.etree: it must list K grids whose times match and whose every DataItem names an existing
dataset of the stated dimensions.
"""
import argparse
import os
import signal
import subprocess
import sys
import xml.etree.ElementTree as ET

import h5py
import numpy as np


def fixture_count(rank, k):
    return 0 if (rank == 1 and k == 1) else 4 + 3 * rank + 2 * k


def fixture(ranks, k):
    """Global arrays of output k: rank 0's particles first, then rank 1's, ..."""
    ids = np.concatenate([rank * 100000 + k * 1000 + np.arange(fixture_count(rank, k), dtype=np.int64)
                          for rank in range(ranks)])
    x = ids.astype(np.float64)
    c3 = np.arange(3.0)
    c9 = np.arange(9.0)
    return {
        "id": ids,
        "position": x[:, None] + 0.25 * c3,
        "velocity": -x[:, None] - 0.5 * c3,
        "displacement": 1e-3 * x[:, None] * (c3 + 1),
        "damage": (ids % 7) / 7.0,
        "volume": np.concatenate([1e-6 * (1 + np.arange(fixture_count(rank, k))) for rank in range(ranks)]),
        "force": 7.0 * x[:, None] + c3,
        "stress": 9.0 * x[:, None] + c9,
    }


def fail(msg):
    print("FAIL:", msg)
    sys.exit(1)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--h5", required=True)
    ap.add_argument("--ranks", type=int, required=True)
    ap.add_argument("--outputs", type=int, required=True)
    ap.add_argument("--expect-killed", action="store_true")
    ap.add_argument("command", nargs=argparse.REMAINDER)
    a = ap.parse_args()
    cmd = [c for c in a.command if c != "--"]
    xdmf = os.path.splitext(a.h5)[0] + ".xdmf"

    if cmd:
        for p in (a.h5, xdmf):
            if os.path.exists(p):
                os.remove(p)
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=120)
        print(r.stdout)
        if a.expect_killed:
            # Killed directly: -9; under mpiexec: 128 + 9.
            if r.returncode not in (-signal.SIGKILL, 128 + signal.SIGKILL):
                fail("expected the writer to die from SIGKILL, got return code %d" % r.returncode)
            print("writer died from SIGKILL as planned (return code %d)" % r.returncode)
        elif r.returncode != 0:
            fail("command failed with return code %d" % r.returncode)

    # --- HDF5 contents --------------------------------------------------------------------------
    with h5py.File(a.h5, "r") as f:
        if f.attrs.get("tfsi_particle_format_version") != 1:
            fail("format version attribute %r" % f.attrs.get("tfsi_particle_format_version"))
        names = sorted(f["steps"].keys())
        if names != ["%06d" % k for k in range(a.outputs)]:
            fail("outputs in file: %s" % names)
        for k, name in enumerate(names):
            g = f["steps"][name]
            if abs(g.attrs["time"] - 0.1 * (k + 1)) != 0.0:
                fail("%s: time %r" % (name, g.attrs["time"]))
            if g.attrs["step"] != 10 * (k + 1):
                fail("%s: step %r" % (name, g.attrs["step"]))
            want = fixture(a.ranks, k)
            if sorted(g.keys()) != sorted(want.keys()):
                fail("%s: datasets %s" % (name, sorted(g.keys())))
            for key, w in want.items():
                got = g[key][()]
                if got.shape != w.shape or not np.array_equal(got, w):
                    fail("%s/%s: shape %s (want %s) or values differ" % (name, key, got.shape, w.shape))
            if g["id"].dtype != np.int64:
                fail("id dtype %s" % g["id"].dtype)
            print("output %d: time %.3g, %d particles, %d datasets match" % (k, g.attrs["time"], len(want["id"]), len(want)))

        # --- XDMF sidecar -----------------------------------------------------------------------
        root = ET.parse(xdmf).getroot()
        coll = root.find("Domain/Grid")
        if coll is None or coll.get("GridType") != "Collection" or coll.get("CollectionType") != "Temporal":
            fail("no temporal collection in %s" % xdmf)
        grids = coll.findall("Grid")
        if len(grids) != a.outputs:
            fail("%d grids in xdmf, want %d" % (len(grids), a.outputs))
        items = 0
        for k, grid in enumerate(grids):
            t = float(grid.find("Time").get("Value"))
            if t != f["steps"]["%06d" % k].attrs["time"]:
                fail("xdmf time %r" % t)
            topo = grid.find("Topology")
            n = len(fixture(a.ranks, k)["id"])
            if topo.get("TopologyType") != "Polyvertex" or int(topo.get("NumberOfElements")) != n:
                fail("topology %s" % topo.attrib)
            for item in grid.iter("DataItem"):
                fname, dpath = item.text.strip().split(":", 1)
                if fname != os.path.basename(a.h5):
                    fail("xdmf references file %s" % fname)
                if dpath.lstrip("/") not in f:
                    fail("xdmf references missing dataset %s" % dpath)
                dims = tuple(int(d) for d in item.get("Dimensions").split())
                if f[dpath].shape != dims:
                    fail("%s: xdmf dims %s, dataset %s" % (dpath, dims, f[dpath].shape))
                items += 1
        print("xdmf: %d grids, %d data items, all resolve to datasets of matching shape" % (len(grids), items))
    print("OK")


if __name__ == "__main__":
    main()
