#!/usr/bin/python3
"""Figures of fulcrum-knot-tying's output, in the style of the paper's Fig. 4 and 5:
fig4_demonstration.png — each arm's demonstrated tip path (raw, light) and its breakpoint-preserving
smoothing coloured by the gripper state, with dwell starts / ends and gripper events marked;
fig5_primitives.png — the segments coloured by tasklet kind, and the instantiated 1 kHz trajectories
in the patient (the obstacle the flow field avoided drawn as a sphere).
Uses Debian's matplotlib (/usr/bin/python3).

usage: /usr/bin/python3 scripts/plot_skill.py OUT_DIR
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

KIND_COLORS = {"linear": "tab:blue", "2d": "tab:green", "force": "tab:orange", "sync": "tab:purple"}
MARKERS = {"dwell_start": ("^", "k"), "dwell_end": ("v", "k"), "gripper_close": ("x", "tab:red"),
           "gripper_open": ("+", "tab:blue"), "force_on": ("s", "tab:orange"), "force_off": ("D", "tab:orange")}


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def column(rs, key):
    return np.array([float(r[key]) for r in rs])


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "out/knot_tying"
    smoothed, events = rows(out + "/smoothed.csv"), rows(out + "/events.csv")
    segments, traj = rows(out + "/segments.csv"), rows(out + "/trajectories.csv")
    obstacles = rows(out + "/obstacles.csv")
    tracks = sorted({r["track"] for r in smoothed})

    fig = plt.figure(figsize=(6 * len(tracks), 5.5))
    for i, track in enumerate(tracks):
        ax = fig.add_subplot(1, len(tracks), i + 1, projection="3d")
        rs = [r for r in smoothed if r["track"] == track]
        mm = {k: 1e3 * column(rs, k) for k in ("x", "y", "z", "raw_x", "raw_y", "raw_z")}
        jaw = column(rs, "jaw")
        ax.plot(mm["raw_x"], mm["raw_y"], mm["raw_z"], color="0.8", lw=0.6, label="recorded")
        closed = jaw < 0.35
        for flag, color, name in ((False, "tab:blue", "gripper open"), (True, "tab:red", "gripper closed")):
            pts = np.where(closed == flag, 1.0, np.nan)
            ax.plot(mm["x"] * pts, mm["y"] * pts, mm["z"] * pts, color=color, lw=1.6, label=name)
        for kind, (marker, color) in MARKERS.items():
            es = [e for e in events if e["track"] == track and e["kind"] == kind]
            if es:
                ax.scatter(1e3 * column(es, "x"), 1e3 * column(es, "y"), 1e3 * column(es, "z"), marker=marker,
                           color=color, s=28, label=kind.replace("_", " "))
        ax.set_title(f"{track} arm: demonstration and events")
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("y [mm]")
        ax.set_zlabel("z [mm]")
        if i == 0:
            ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(out + "/fig4_demonstration.png", dpi=120)

    fig = plt.figure(figsize=(12, 5.5))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    for track in tracks:
        rs = [r for r in smoothed if r["track"] == track]
        t = column(rs, "time")
        xyz = [1e3 * column(rs, k) for k in ("x", "y", "z")]
        ax.plot(*xyz, color="0.85", lw=0.8)
        for s in (s for s in segments if s["track"] == track):
            m = (t >= float(s["start"])) & (t <= float(s["end"]))
            ax.plot(xyz[0][m], xyz[1][m], xyz[2][m], color=KIND_COLORS[s["kind"]], lw=2)
            k = np.argmax(m) + int(m.sum() // 2)
            ax.text(xyz[0][k], xyz[1][k], xyz[2][k], s["tasklet"], fontsize=6)
    for kind, color in KIND_COLORS.items():
        ax.plot([], [], color=color, lw=2, label=kind)
    ax.legend(fontsize=7)
    ax.set_title("extracted primitives (demonstration frame)")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_zlabel("z [mm]")
    ax = fig.add_subplot(1, 2, 2, projection="3d")
    for track, color in zip(tracks, ("tab:red", "tab:blue", "tab:green")):
        rs = [r for r in traj if r["track"] == track]
        ax.plot(*[1e3 * column(rs, k) for k in ("x", "y", "z")], color=color, lw=1.2, label=f"{track} (1 kHz)")
    u, v = np.mgrid[0:2 * np.pi:20j, 0:np.pi:10j]
    for o in obstacles:
        r = 1e3 * float(o["radius"])
        ax.plot_surface(1e3 * float(o["x"]) + r * np.cos(u) * np.sin(v), 1e3 * float(o["y"]) + r * np.sin(u) * np.sin(v),
                        1e3 * float(o["z"]) + r * np.cos(v), color="0.4", alpha=0.5)
    ax.set_title("instantiated in the patient (obstacle avoided by the flow field)")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_zlabel("z [mm]")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out + "/fig5_primitives.png", dpi=120)
    print(f"wrote {out}/fig4_demonstration.png and {out}/fig5_primitives.png")


if __name__ == "__main__":
    main()
