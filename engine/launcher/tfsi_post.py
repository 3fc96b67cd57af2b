#!/usr/bin/python3
"""tfsi post RUN_DIR: what a finished (or failed) coupled run did, in a few lines and plots next to its output.

  RUN_DIR/output/<name>_side.png      side view (the axial against the wall-normal coordinate) at four instants,
                                      particles coloured by damage (bond damage (16) or adhesive damage d_G(x_P)
                                      (52), whichever is larger), the walls drawn when given
  RUN_DIR/output/<name>_side.gif      the same view as an animation over every output
  RUN_DIR/output/<name>_coupling.png  max |u - u_s| inside the solid and the exchanged cells against time

and prints the run's outcome from its summary: how it ended, detachment, the particles that left the fluid
domain (when, through which patch, as which fragments), and where the outputs are.

usage: tfsi_post.py RUN_DIR [--axial x] [--normal z] [--wall Z ...] [--span X0 X1] [--times T ...] [--no-animation]
"""
import argparse
import glob
import json
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

AXES = {"x": 0, "y": 1, "z": 2}


def read_outputs(h5):
    """[(time, position, damage)] of every output; damage = max(bond damage, adhesive damage)."""
    out = []
    with h5py.File(h5, "r") as f:
        for k in sorted(f["steps"].keys()):
            s = f["steps"][k]
            d = s["damage"][:].ravel()
            if "surface_damage" in s:
                d = np.maximum(d, s["surface_damage"][:].ravel())
            out.append((float(s.attrs["time"]), s["position"][:], d))
    return out


def limits(shown, a, n, walls, span):
    lo = min(o[1][:, a].min() for o in shown)
    hi = max(o[1][:, a].max() for o in shown)
    if span:
        lo, hi = min(lo, span[0]), max(hi, span[1])
    zlo = min([o[1][:, n].min() for o in shown] + walls)
    zhi = max([o[1][:, n].max() for o in shown] + walls)
    pad = 0.06 * (zhi - zlo)
    return (lo, hi), (zlo - pad, zhi + pad)


def side_view(outputs, name, path, a, n, walls, span, times=None):
    """Four instants (or those nearest `times`), stacked, sharing the axes."""
    shown = [o for o in outputs if len(o[1])]
    if not shown:
        return None
    if times:
        pick = sorted({int(np.argmin([abs(o[0] - t) for o in shown])) for t in times})
    else:
        pick = sorted({int(round(q * (len(shown) - 1))) for q in np.linspace(0, 1, 4)})
    (lo, hi), (zlo, zhi) = limits(shown, a, n, walls, span)
    height = 6.8 * (zhi - zlo) / (hi - lo)  # inches per panel at the plot width, equal aspect
    fig, axes = plt.subplots(len(pick), 1, figsize=(9, 0.9 + (height + 0.3) * len(pick)), sharex=True,
                             squeeze=False, constrained_layout=True)
    for ax, i in zip(axes[:, 0], pick):
        t, x, d = shown[i]
        sc = ax.scatter(x[:, a], x[:, n], c=d, s=4, cmap="viridis", vmin=0, vmax=1)
        for w in walls:
            ax.axhline(w, color="0.3", lw=1.5)
        if span:
            for s in span:
                ax.axvline(s, color="0.6", lw=0.8, ls="--")
        ax.set_xlim(lo, hi)
        ax.set_ylim(zlo, zhi)
        ax.set_aspect("equal", adjustable="box")
        ax.set_ylabel(f"{'xyz'[n]} [m]")
        ax.set_title(f"t = {t:.4g} s, {len(x)} particles", fontsize=8, loc="left")
    axes[-1, 0].set_xlabel(f"{'xyz'[a]} [m] (axial)")
    fig.colorbar(sc, ax=axes[:, 0].tolist(), shrink=0.8, label="damage (bond or adhesive)")
    fig.suptitle(f"{name}: side view", fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def animation(outputs, name, path, a, n, walls, span):
    """Every output as a frame (Pillow writes the GIF); None when it cannot."""
    try:
        from matplotlib.animation import FuncAnimation, PillowWriter
    except ImportError:
        return None
    shown = [o for o in outputs if len(o[1])]
    if len(shown) < 2:
        return None
    (lo, hi), (zlo, zhi) = limits(shown, a, n, walls, span)
    fig, ax = plt.subplots(figsize=(8, 1.4 + 8.0 * (zhi - zlo) / (hi - lo)))
    for w in walls:
        ax.axhline(w, color="0.3", lw=1.5)
    for s in span or []:
        ax.axvline(s, color="0.6", lw=0.8, ls="--")
    sc = ax.scatter([], [], c=[], s=4, cmap="viridis", vmin=0, vmax=1)
    ax.set_xlim(lo, hi)
    ax.set_ylim(zlo, zhi)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(f"{'xyz'[a]} [m]")
    ax.set_ylabel(f"{'xyz'[n]} [m]")
    title = ax.set_title("", fontsize=8, loc="left")
    fig.tight_layout()

    def frame(k):
        t, x, d = outputs[k]
        sc.set_offsets(x[:, [a, n]] if len(x) else np.zeros((0, 2)))
        sc.set_array(d)
        title.set_text(f"{name}: t = {t:.4g} s, {len(x)} particles in the domain")
        return sc, title

    anim = FuncAnimation(fig, frame, frames=len(outputs), blit=False)
    try:
        anim.save(path, writer=PillowWriter(fps=8), dpi=80)
    except Exception:  # noqa: BLE001 - an animation is a bonus, not a result
        plt.close(fig)
        return None
    plt.close(fig)
    return path


def coupling_plot(csv, name, path):
    d = np.genfromtxt(csv, delimiter=",", names=True)
    d = np.atleast_1d(d)
    d = d[(d["dt"] > 0) & (d["solid_slip"] > 0)]
    if not len(d):
        return None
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
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def outcome(summary):
    """The run's outcome in plain sentences, from <name>_summary.json."""
    s = summary
    lines = [f"run '{s['run']}': {s['steps']} steps to t = {s['end_time']:.6g} s on {s['fluid_ranks']} fluid + "
             f"{s['engine_ranks']} engine rank(s), {s['particles']} particles, {s['wall_s']:.0f} s wall time; ended by "
             + ("every deformable body leaving the domain (run.stop_when: bodies_left)"
                if s.get("stopped_by") == "bodies_left" else "the case's end time")]
    if s.get("detach_time", -1) > 0:
        lines.append(f"detached (surface damage d_G >= 0.9) at t = {s['detach_time']:.6g} s")
    exits = s.get("exits") or {}
    for b in exits.get("bodies", []):
        if not b["left"]:
            lines.append(f"body '{b['name']}': all {b['free_particles']} free particles still in the domain")
            continue
        patches = ", ".join(f"'{p}' ({n})" for p, n in b["patches"].items())
        frags = [f for f in s.get("fragments", []) if f["body"] == b["name"] and f["left"]]
        sizes = ", ".join(str(f["particles"]) for f in frags)
        gone = (f"gone at t = {b['left_at']:.6g} s" if b["left_at"] is not None
                else f"{b['left']} of {b['free_particles']} particles gone by the end")
        lines.append(f"body '{b['name']}': began to leave through {patches} at t = {b['first_exit_time']:.6g} s, "
                     f"{gone}, as {len(frags)} fragment{'s' if len(frags) != 1 else ''} of {sizes} particle(s)")
    return lines


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run_dir")
    ap.add_argument("--axial", choices="xyz", default="x", help="axis along the flow (default x)")
    ap.add_argument("--normal", choices="xyz", default="z", help="wall-normal axis of the side view (default z)")
    ap.add_argument("--wall", type=float, action="append", default=[],
                    help="a wall at this wall-normal coordinate, drawn as a line (repeat for several)")
    ap.add_argument("--span", type=float, nargs=2, default=None, help="inlet and outlet along the axial axis")
    ap.add_argument("--times", type=float, nargs="+", default=None,
                    help="instants of the side view (the nearest outputs; default: four evenly spaced)")
    ap.add_argument("--no-animation", action="store_true")
    a = ap.parse_args()
    out = os.path.join(a.run_dir, "output")
    h5s = sorted(glob.glob(os.path.join(out, "*.h5")))
    if not h5s:
        sys.exit(f"tfsi post: no HDF5 output in {out}")
    h5 = h5s[0]
    name = os.path.splitext(os.path.basename(h5))[0]
    outputs = read_outputs(h5)
    ax, nx = AXES[a.axial], AXES[a.normal]
    written = [side_view(outputs, name, os.path.join(out, f"{name}_side.png"), ax, nx, a.wall, a.span, a.times)]
    if not a.no_animation:
        written.append(animation(outputs, name, os.path.join(out, f"{name}_side.gif"), ax, nx, a.wall, a.span))
    csv = os.path.join(out, f"{name}_coupling.csv")
    if os.path.exists(csv):
        written.append(coupling_plot(csv, name, os.path.join(out, f"{name}_coupling.png")))
    summary = os.path.join(out, f"{name}_summary.json")
    if os.path.exists(summary):
        for line in outcome(json.load(open(summary))):
            print("tfsi post: " + line)
    else:
        print(f"tfsi post: no {os.path.basename(summary)}: the run did not end cleanly (see {a.run_dir}/log.tfsi)")
    print("tfsi post: wrote " + ", ".join(p for p in written if p))


if __name__ == "__main__":
    main()
