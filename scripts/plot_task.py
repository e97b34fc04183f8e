#!/usr/bin/python3
"""Draws fulcrum-plan's schedule as a timeline: one row per track, one bar per tasklet (coloured by
kind, slack hatched), synchronisation points as vertical red lines (the paper's Fig. 3b).
Uses Debian's matplotlib (/usr/bin/python3).

usage: /usr/bin/python3 scripts/plot_task.py OUT_DIR [PNG]
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLORS = {"linear": "tab:blue", "2d": "tab:green", "force": "tab:orange", "sync": "tab:purple"}


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "out/task"
    png = sys.argv[2] if len(sys.argv) > 2 else out + "/schedule.png"
    with open(out + "/schedule.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    with open(out + "/sync_points.csv", newline="") as f:
        syncs = [float(r["time"]) for r in csv.DictReader(f)]
    tracks = []
    for r in rows:
        if r["track"] not in tracks:
            tracks.append(r["track"])
    fig, ax = plt.subplots(figsize=(12, 3.8))
    for r in rows:
        y = tracks.index(r["track"])
        s, e, ls = float(r["start"]), float(r["end"]), float(r["latest_start"])
        ax.barh(y, e - s, left=s, height=0.6, color=COLORS.get(r["kind"], "grey"), edgecolor="k")
        if ls - s > 1e-6:
            ax.barh(y, ls - s, left=e, height=0.25, color="none", edgecolor="grey", hatch="///")
        ax.text(s + 0.05, y, r["tasklet"], va="center", fontsize=8, color="white")
    for t in syncs:
        ax.axvline(t, color="red", lw=1.2)
    ax.set_yticks(range(len(tracks)))
    ax.set_yticklabels(tracks)
    ax.invert_yaxis()
    ax.set_xlabel("t [s]")
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in COLORS.values()]
    ax.legend(handles, ["lin", "2D", "F", "Sync"], ncol=4, loc="lower right", fontsize=8)
    ax.set_title("minimum-makespan schedule (red: synchronisation points; hatched: slack)")
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    print("wrote", png)


if __name__ == "__main__":
    main()
