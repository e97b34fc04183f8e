#!/usr/bin/python3
"""Plots fulcrum-trajectory-tour's CSV: the four primitives' paths (3D) and their speed profiles, and
the force-restricted motion's contact force. Uses Debian's matplotlib (/usr/bin/python3).

usage: /usr/bin/python3 scripts/plot_trajectory.py OUT_DIR [PNG]
"""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "out/trajectory"
    png = sys.argv[2] if len(sys.argv) > 2 else out + "/trajectory.png"
    rows = defaultdict(list)
    with open(out + "/trajectory.csv", newline="") as f:
        for r in csv.DictReader(f):
            rows[r["primitive"]].append({k: (v if k == "primitive" else float(v)) for k, v in r.items()})
    fig = plt.figure(figsize=(14, 9))
    ax = fig.add_subplot(2, 2, 1, projection="3d")
    for name, rs in rows.items():
        ax.plot([1e3 * r["x"] for r in rs], [1e3 * r["y"] for r in rs], [1e3 * r["z"] for r in rs], label=name)
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_zlabel("z [mm]")
    ax.set_title("paths: line, planar spline, its synchronized follower, force-restricted approach")
    ax.legend(fontsize=8)
    ax2 = fig.add_subplot(2, 2, 2)
    for name, rs in rows.items():
        ax2.plot([r["t"] for r in rs], [1e3 * r["speed"] for r in rs], label=name)
    ax2.set_xlabel("t [s]")
    ax2.set_ylabel("speed [mm/s]")
    ax2.set_title("speed profiles (jerk-limited, rest to rest)")
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=8)
    ax3 = fig.add_subplot(2, 2, 3)
    for name, rs in rows.items():
        ax3.plot([r["t"] for r in rs], [r["angular_speed"] for r in rs], label=name)
    ax3.set_xlabel("t [s]")
    ax3.set_ylabel("angular speed [rad/s]")
    ax3.set_title("rotation (slerp on the shared path parameter; in place after the stop)")
    ax3.grid(alpha=0.3)
    ax4 = fig.add_subplot(2, 2, 4)
    fr = rows.get("force_restricted", [])
    ax4.plot([r["t"] for r in fr], [r["force"] for r in fr], color="tab:red", label="contact force [N]")
    ax4.axhline(0.6, color="k", ls="--", lw=0.8, label="threshold 0.6 N")
    ax4b = ax4.twinx()
    ax4b.plot([r["t"] for r in fr], [-1e3 * r["z"] for r in fr], color="tab:blue", label="depth [mm]")
    ax4.set_xlabel("t [s]")
    ax4.set_ylabel("force [N]")
    ax4b.set_ylabel("tool depth below start [mm]")
    ax4.set_title("force-restricted: stop at the first sample above the threshold")
    ax4.legend(loc="upper left", fontsize=8)
    ax4b.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=100)
    print("wrote", png)


if __name__ == "__main__":
    main()
