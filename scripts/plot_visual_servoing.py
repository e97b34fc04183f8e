#!/usr/bin/python3
"""Plots fulcrum-visual-servoing's CSV: the tool tip's path in the left image (as the paper's Fig. 6b),
the 3-D error decay for PBVS alone and PBVS -> IBVS switching, the distribution of final errors over the
Monte Carlo, and the needle point's path during piercing. Uses Debian's matplotlib (/usr/bin/python3).

usage: /usr/bin/python3 scripts/plot_visual_servoing.py OUT_DIR [PNG]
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
    out = sys.argv[1] if len(sys.argv) > 1 else "out/visual_servoing"
    png = sys.argv[2] if len(sys.argv) > 2 else out + "/visual_servoing.png"
    traces = defaultdict(list)
    for r in read(out + "/traces.csv"):
        traces[(r["config"], int(r["run"]))].append(r)
    mc = defaultdict(list)
    for r in read(out + "/montecarlo.csv"):
        mc[r["config"]].append(float(r["final_error"]) * 1e3)
    pierce = read(out + "/piercing.csv")

    fig = plt.figure(figsize=(14, 10))
    ax = fig.add_subplot(2, 2, 1)
    colors = {"pbvs": "tab:blue", "ibvs": "tab:red", "hold": "tab:gray", "idle": "tab:gray"}
    for (config, run), rs in traces.items():
        if config != "switching":
            continue
        for a, b in zip(rs, rs[1:]):
            ax.plot([float(a["tool_u"]), float(b["tool_u"])], [float(a["tool_v"]), float(b["tool_v"])],
                    color=colors[b["mode"]], lw=1.5)
        ax.plot(float(rs[0]["tool_u"]), float(rs[0]["tool_v"]), "ko", ms=4)
        ax.plot(float(rs[0]["target_u"]), float(rs[0]["target_v"]), "g+", ms=12, mew=2)
    ax.plot([], [], color="tab:blue", label="PBVS")
    ax.plot([], [], color="tab:red", label="IBVS")
    ax.plot([], [], "g+", label="target (laser dot)")
    ax.plot([], [], "ko", label="start")
    ax.set_xlim(0, 640)
    ax.set_ylim(480, 0)
    ax.set_aspect("equal")
    ax.set_xlabel("u [px]")
    ax.set_ylabel("v [px]")
    ax.set_title("tool tip in the left image (switching runs)")
    ax.legend(loc="lower right", fontsize=8)

    ax = fig.add_subplot(2, 2, 2)
    for (config, run), rs in traces.items():
        if config not in ("switching", "pbvs_only"):
            continue
        ax.semilogy([float(r["t"]) for r in rs], [max(float(r["error"]) * 1e3, 1e-3) for r in rs],
                    color="tab:red" if config == "switching" else "tab:blue", lw=1, alpha=0.8)
    ax.plot([], [], color="tab:red", label="PBVS -> IBVS")
    ax.plot([], [], color="tab:blue", label="PBVS only")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("true 3-D tip error [mm]")
    ax.set_title("error decay")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()

    ax = fig.add_subplot(2, 2, 3)
    for config, style in (("switching", "tab:red"), ("pbvs_only", "tab:blue"), ("switching_0.5px", "tab:orange"),
                          ("switching_stereo5deg", "tab:green"), ("stereo5deg_unrefined", "tab:olive"),
                          ("switching_30deg_10mm", "tab:purple"), ("30deg_10mm_unrecovered", "tab:pink"),
                          ("pbvs_only_30deg_10mm", "tab:cyan")):
        e = sorted(mc.get(config, []))
        if e:
            ax.semilogx(e, [(i + 1) / len(e) for i in range(len(e))], color=style, label=config)
    ax.axvline(1.0, color="k", ls="--", lw=0.8)
    ax.set_xlabel("final 3-D tip error [mm]")
    ax.set_ylabel("fraction of runs")
    ax.set_title("Monte Carlo: %d runs per configuration" % len(mc.get("switching", [])))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)

    ax = fig.add_subplot(2, 2, 4, projection="3d")
    for phase, color in (("approach", "tab:gray"), ("arc", "tab:red")):
        rs = [r for r in pierce if r["phase"] == phase]
        ax.plot([float(r["x"]) * 1e3 for r in rs], [float(r["y"]) * 1e3 for r in rs],
                [float(r["z"]) * 1e3 for r in rs], color=color, label="needle point, " + phase)
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_zlabel("z [mm]")
    ax.set_title("piercing along the needle's arc (trocar IK at 1 kHz)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=90)
    print("wrote", png)


if __name__ == "__main__":
    main()
