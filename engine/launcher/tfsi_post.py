#!/usr/bin/python3
"""tfsi post RUN_DIR: plots of a finished (or killed) coupled run, written next to its output.

  RUN_DIR/output/<name>_particles.png   particle positions (x, y) at every output time, coloured by time
  RUN_DIR/output/<name>_coupling.png    max |u - u_s| inside the solid and exchanged cells against time
"""
import glob
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: tfsi_post.py RUN_DIR")
    out = os.path.join(sys.argv[1], "output")
    h5s = sorted(glob.glob(os.path.join(out, "*.h5")))
    if not h5s:
        sys.exit(f"tfsi post: no HDF5 output in {out}")
    h5 = h5s[0]
    name = os.path.splitext(os.path.basename(h5))[0]

    fig, ax = plt.subplots(figsize=(6, 6))
    with h5py.File(h5, "r") as f:
        keys = sorted(f["steps"].keys())
        times = [float(f["steps"][k].attrs["time"]) for k in keys]
        cmap = plt.get_cmap("viridis")
        for k, t in zip(keys, times):
            x = f["steps"][k]["position"][:]
            ax.scatter(x[:, 0], x[:, 1], s=2, color=cmap(t / max(times[-1], 1e-30)))
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{name}: particles at {len(keys)} output times (colour: time 0 to {times[-1]:g} s)")
    fig.tight_layout()
    p1 = os.path.join(out, f"{name}_particles.png")
    fig.savefig(p1, dpi=110)
    plt.close(fig)

    csv = os.path.join(out, f"{name}_coupling.csv")
    d = np.genfromtxt(csv, delimiter=",", names=True)
    d = d[(d["dt"] > 0) & (d["solid_slip"] > 0)]
    fig, ax1 = plt.subplots(figsize=(7, 4))
    ax1.semilogy(d["time"], d["solid_slip"], label="max |u - u_s| in cells with alpha >= 0.999")
    ax1.set_xlabel("t [s]")
    ax1.set_ylabel("slip [m/s]")
    ax2 = ax1.twinx()
    ax2.plot(d["time"], d["exchanged_cells"], "C1--", label="exchanged cells")
    ax2.set_ylabel("exchanged cells")
    h1, l1 = ax1.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax1.legend(h1 + h2, l1 + l2, loc="center right", fontsize=8)
    ax1.set_title(f"{name}: direct forcing inside the solid")
    fig.tight_layout()
    p2 = os.path.join(out, f"{name}_coupling.png")
    fig.savefig(p2, dpi=110)
    plt.close(fig)
    print(f"tfsi post: wrote {p1} and {p2}")


if __name__ == "__main__":
    main()
