#!/usr/bin/python3
"""Writes the surface files of the bad-config corpus (and the good one's cube): run it from anywhere."""
import math
import os
import struct

here = os.path.dirname(os.path.abspath(__file__))
good = os.path.join(here, "..", "..", "good", "surfaces")


def cube(lo, hi):
    c = lambda m: [hi[k] if m >> k & 1 else lo[k] for k in range(3)]
    faces = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    return [t for q in faces for t in ((c(q[0]), c(q[1]), c(q[2])), (c(q[0]), c(q[2]), c(q[3])))]


def ascii_stl(path, tris):
    with open(path, "w") as f:
        f.write("solid t\n")
        for t in tris:
            f.write(" facet normal 0 0 0\n  outer loop\n")
            for v in t:
                f.write("   vertex %.9g %.9g %.9g\n" % tuple(v))
            f.write("  endloop\n endfacet\n")
        f.write("endsolid t\n")


def binary_stl(path, tris):
    with open(path, "wb") as f:
        f.write(b"binary corpus file".ljust(80, b" ") + struct.pack("<I", len(tris)))
        for t in tris:
            f.write(struct.pack("<12fH", 0, 0, 0, *[x for v in t for x in v], 0))


cube_mm = cube((0, 0, 0), (10, 10, 10))
ascii_stl(os.path.join(here, "cube_mm.stl"), cube_mm)
ascii_stl(os.path.join(good, "cube_mm.stl"), cube_mm)
binary_stl(os.path.join(here, "truncated.stl"), cube_mm)
with open(os.path.join(here, "truncated.stl"), "r+b") as f:
    f.truncate(84 + 50 * 12 - 30)
open(os.path.join(here, "empty.stl"), "w").close()
with open(os.path.join(here, "garbage.stl"), "w") as f:
    f.write("This file was saved from a spreadsheet by mistake; it holds no facets, only text.\n" * 3)
with open(os.path.join(here, "cube.vtk"), "w") as f:
    f.write("# vtk DataFile Version 3.0\n")
n, r, h = 24, 5.0, 5.0  # an open tube: the side of a cylinder without its end caps
ring = [(r * math.cos(2 * math.pi * i / n), r * math.sin(2 * math.pi * i / n)) for i in range(n)]
tube = []
for i in range(n):
    (x0, y0), (x1, y1) = ring[i], ring[(i + 1) % n]
    tube += [((x0, y0, 0), (x1, y1, 0), (x1, y1, h)), ((x0, y0, 0), (x1, y1, h), (x0, y0, h))]
ascii_stl(os.path.join(here, "open_tube.stl"), tube)
