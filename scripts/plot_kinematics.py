#!/usr/bin/python3
"""Plots the output of fulcrum-gantry: the four arms at their start pose with the trocars and tip
paths (3D), and one arm's joint trajectories. Uses Debian's matplotlib (/usr/bin/python3).

usage: /usr/bin/python3 scripts/plot_kinematics.py OUT_DIR [PNG]
"""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "out/gantry"
    png = sys.argv[2] if len(sys.argv) > 2 else out + "/gantry.png"
    skel = defaultdict(dict)
    for r in read(out + "/skeleton.csv"):
        skel[r["arm"]][r["point"]] = (float(r["x"]), float(r["y"]), float(r["z"]))
    paths = defaultdict(list)
    for r in read(out + "/tip_paths.csv"):
        paths[r["arm"]].append((float(r["x"]), float(r["y"]), float(r["z"])))
    joints = defaultdict(list)
    for r in read(out + "/joints.csv"):
        joints[r["arm"]].append(r)

    fig = plt.figure(figsize=(13, 6))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    colors = ["tab:blue", "tab:orange", "tab:green", "tab:red"]
    for (name, pts), c in zip(skel.items(), colors):
        chain = [pts[k] for k in ("base", "shoulder", "elbow", "wrist", "flange")]
        ax.plot(*zip(*chain), "-o", color=c, lw=3, ms=4, label=name)
        shaft = [pts["flange"], pts["pitch"], pts["tip"]]
        ax.plot(*zip(*shaft), "-", color="k", lw=1.5)
        ax.scatter(*pts["fulcrum"], color=c, marker="x", s=60)
        if paths[name]:
            ax.plot(*zip(*paths[name]), "-", color=c, lw=0.8, alpha=0.8)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title("Four RV-6SL on the gantry: links (colour), shafts (black),\ntrocars (x), tip paths at 1 kHz")
    ax.legend(loc="upper left", fontsize=8)
    ax.view_init(elev=18, azim=-60)

    ax2 = fig.add_subplot(1, 2, 2)
    name = next(iter(joints))
    t = [float(r["t"]) for r in joints[name]]
    for key in ("q1", "q2", "q3", "q4", "q5", "q6", "roll", "pitch", "yaw"):
        ax2.plot(t, [float(r[key]) for r in joints[name]], label=key, lw=1.2 if key.startswith("q") else 0.8,
                 ls="-" if key.startswith("q") else "--")
    ax2.set_xlabel("t [s]")
    ax2.set_ylabel("joint angle [rad]")
    ax2.set_title(f"arm '{name}': robot joints (solid) and wrist (dashed)")
    ax2.legend(ncol=3, fontsize=8)
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    print("wrote", png)


if __name__ == "__main__":
    main()
