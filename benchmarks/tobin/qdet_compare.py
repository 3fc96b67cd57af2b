#!/usr/bin/python3
"""The detachment flow rate against k_a under the ramp (51) and under the pulsatile waveform, from the --json tables
of tobin.py runs (issue 20): left, Q_det against k_a (attached runs at the largest flow rate they saw); right, the
waveform's first systole with each run's detachment (t_det, Q_det).

usage: qdet_compare.py --json RAMP.json WAVEFORM.json [...] --out FILE.png
"""
import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tobin  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--json", nargs="+", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    rows = [r for f in a.json for r in json.load(open(f))]
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.2))
    styles = {"ramp": ("o-", "C0", "ramp (51)"), "waveform": ("D-", "C3", "pulsatile waveform, 5 L/min mean")}
    for flow, (mk, col, lab) in styles.items():
        mine = sorted([r for r in rows if r["flow"] == flow], key=lambda r: r["ka"])
        det = [r for r in mine if r["t_detach"] > 0]
        held = [r for r in mine if not r["t_detach"] > 0]
        ax.plot([r["ka"] / 1e3 for r in det], [r["q_detach"] for r in det], mk, color=col, label=f"{lab}: detached")
        if held:
            ax.plot([r["ka"] / 1e3 for r in held], [r.get("q_max", np.nan) for r in held], "^", color=col, mfc="none",
                    ms=8, label=f"{lab}: attached to the end (largest flow rate seen)")
    ax.plot([60], [5.0], "s", color="k", label="paper: 60 kPa at about 5 L/min (Fig. 13(a))")
    ax.set_xscale("log")
    ticks = sorted({r["ka"] / 1e3 for r in rows} | {60.0})
    ax.set_xticks(ticks)
    ax.set_xticklabels([f"{t:g}" for t in ticks])
    ax.minorticks_off()
    ax.set_xlabel("adhesive constant k_a [kPa]")
    ax.set_ylabel("flow rate at detachment [L/min]")
    ax.set_title("Q_det against k_a, d_p 0.8 mm (coarse demo resolution)", fontsize=9)
    ax.legend(fontsize=7)
    wave = sorted([r for r in rows if r["flow"] == "waveform"], key=lambda r: r["ka"])
    t_end = max([r["t_detach"] for r in wave if r["t_detach"] > 0] + [0.15]) + 0.03
    table = tobin.flow_table("waveform", 1.0, 0.02)
    tt = np.linspace(0, t_end, 500)
    bx.plot(tt, [tobin.flow_at(table, t) / tobin.LPM for t in tt], "k-", lw=1, label="inlet flow rate (table)")
    ramp = tobin.flow_table("ramp", 1.0, 0.02)
    bx.plot(tt, [tobin.flow_at(ramp, t) / tobin.LPM for t in tt], "k:", lw=1, label="ramp (51), for comparison")
    for k, r in enumerate([r for r in wave if r["t_detach"] > 0]):
        bx.plot([r["t_detach"]], [r["q_detach"]], "D", color=f"C{k}", label=f"k_a {r['ka'] / 1e3:g} kPa detaches")
    bx.set_xlabel("t [s]")
    bx.set_ylabel("flow rate [L/min]")
    bx.set_title("the first systole of the waveform (period 0.92 s)", fontsize=9)
    bx.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(a.out, dpi=90)
    print(f"plot: {a.out}")


if __name__ == "__main__":
    main()
