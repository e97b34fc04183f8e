#!/usr/bin/python3
"""Figures of fulcrum-demo's output (whichever parts ran):
demo_a_incision.png — the force displayed on the master during the teleoperated incision over the
150 ms round trip, without and with force prediction, against the undelayed run (the tissue's force
at the slave faint), the commanded depth, the motion along the cut and the cut length, and the
deformed section of the XFEM tissue through the cut's middle, where the cut has opened;
demo_b_knot_tying.png — the three arms' planned and executed (through MXT) tip paths;
demo_b_real_knot_tying.png — the same for the knot learned from a real JIGSAWS recording (two arms);
demo_c_visual_guidance.png — the servo's 3-D error to the laser dot over time (log scale, coloured
by PBVS / IBVS), the tool's path in the left image, and the needle point's path while piercing.
Uses Debian's matplotlib (/usr/bin/python3).

usage: /usr/bin/python3 scripts/plot_demo.py OUT_DIR
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def col(rs, key):
    return np.array([float(r[key]) for r in rs])


def incision(out):
    rs = rows(out + "/a_incision.csv")
    section = os.path.exists(out + "/a_incision.vtu") and os.path.exists(out + "/a_incision_section.txt")
    fig = plt.figure(figsize=(13, 7))
    grid = fig.add_gridspec(2, 2, width_ratios=(2.2, 1))
    ax = [fig.add_subplot(grid[0, 0])]
    ax.append(fig.add_subplot(grid[1, 0], sharex=ax[0]))
    styles = {"undelayed": ("k", "-"), "prediction off": ("tab:red", "-"), "prediction on": ("tab:blue", "-")}
    for name, (c, ls) in styles.items():
        r = [x for x in rs if x["run"] == name]
        if not r:
            continue
        t = col(r, "t")
        ax[0].plot(t, col(r, "displayed"), color=c, ls=ls, lw=1.2, label=f"displayed, {name}")
        if name != "undelayed":
            ax[0].plot(t, col(r, "tissue"), color=c, lw=0.6, alpha=0.35)
        ax[1].plot(t, 1e3 * col(r, "depth"), color=c, lw=1.0, label=f"depth, {name}")
        if name == "prediction on" and "cut" in r[0]:
            ax[1].plot(t, 1e3 * col(r, "lateral"), color=c, lw=1.0, ls="--", label="along the cut, prediction on")
            ax[1].plot(t, 1e3 * col(r, "cut"), color="tab:green", lw=1.4, label="cut length (slave)")
    ax[0].set_ylabel("|force| on the tool [N]")
    ax[0].set_title("(a) teleoperated incision, 150 ms round trip (faint: the tissue's force at the slave)")
    ax[0].legend(fontsize=8)
    ax[1].set_ylabel("[mm]")
    ax[1].set_xlabel("time [s]")
    ax[1].legend(fontsize=8)
    if section:
        sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
        import xml.etree.ElementTree as ET

        from matplotlib.collections import PolyCollection
        from plot_incision import arrays, section_polygons

        x0 = float(open(out + "/a_incision_section.txt").read().split()[0])
        piece = ET.parse(out + "/a_incision.vtu").getroot().find("UnstructuredGrid/Piece")
        n = int(piece.get("NumberOfPoints"))
        pts, disp = arrays(piece, "Points", None), arrays(piece, "PointData", "displacement")
        conn = [int(v) for v in arrays(piece, "Cells", "connectivity")]
        side = [int(v) for v in arrays(piece, "CellData", "side")]
        cut = [int(v) for v in arrays(piece, "CellData", "cut")]
        P = [tuple(pts[3 * i:3 * i + 3]) for i in range(n)]
        U = [tuple(disp[3 * i:3 * i + 3]) for i in range(n)]
        polys = section_polygons(P, U, list(zip(*[iter(conn)] * 4)), x0)
        axs = fig.add_subplot(grid[:, 1])
        colours = {0: "#9ecae1", 1: "#fdae6b"}
        axs.add_collection(PolyCollection([[(y * 1e3, z * 1e3) for y, z in poly] for poly, _ in polys],
                                          facecolors=[colours[side[c]] if cut[c] == 1 else "#d9d9d9" for _, c in polys],
                                          edgecolors=(0, 0, 0, 0.3), linewidths=0.3))
        axs.autoscale()
        axs.set_aspect("equal")
        axs.set_xlabel("across the cut [mm]")
        axs.set_ylabel("height [mm]")
        axs.set_title(f"the XFEM tissue after the cut (sides retracted\n0.8 mm): section at x = {1e3 * x0:.1f} mm, "
                      "true scale", fontsize=9)
    fig.tight_layout()
    fig.savefig(out + "/demo_a_incision.png", dpi=110)
    plt.close(fig)


def knot(out, name="b_knot_tying", title="(b) knot tying learned from a demonstration, executed on three arms"):
    rs = rows(out + "/" + name + ".csv")
    fig = plt.figure(figsize=(9, 6.5))
    ax = fig.add_subplot(projection="3d")
    colors = {"left": "tab:blue", "right": "tab:green", "assist": "tab:orange"}
    for arm in sorted({r["arm"] for r in rs}):
        r = [x for x in rs if x["arm"] == arm]
        c = colors.get(arm, "k")
        ax.plot(1e3 * col(r, "plan_x"), 1e3 * col(r, "plan_y"), 1e3 * col(r, "plan_z"), color=c, lw=2.5, alpha=0.3,
                label=f"{arm}: plan")
        ax.plot(1e3 * col(r, "x"), 1e3 * col(r, "y"), 1e3 * col(r, "z"), color=c, lw=0.9, label=f"{arm}: executed (MXT)")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_zlabel("z [mm]")
    ax.set_title(title)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out + "/demo_" + name + ".png", dpi=110)
    plt.close(fig)


def knot_real(out):
    knot(out, "b_real_knot_tying", "(b) knot tying learned from a real da Vinci recording (JIGSAWS), executed on two arms")


def vision(out):
    rs = rows(out + "/c_servo.csv")
    fig, ax = plt.subplots(1, 3, figsize=(13, 4.2))
    t, e = col(rs, "t"), 1e3 * col(rs, "error")
    modes = np.array([r["mode"] for r in rs])
    for m, c in (("PBVS", "tab:orange"), ("IBVS", "tab:blue"), ("idle", "0.6")):
        k = modes == m
        if k.any():
            ax[0].semilogy(t[k], np.maximum(e[k], 1e-3), ".", ms=3, color=c, label=m)
    ax[0].set_xlabel("time [s]")
    ax[0].set_ylabel("tool tip to laser dot [mm]")
    ax[0].set_title("(c) servo error decay")
    ax[0].legend(fontsize=8)
    ax[1].plot(col(rs, "tool_u"), col(rs, "tool_v"), "-", color="tab:blue", lw=1, label="tool tip")
    ax[1].plot(col(rs, "target_u")[-1:], col(rs, "target_v")[-1:], "r*", ms=12, label="laser dot")
    ax[1].set_xlim(0, 640)
    ax[1].set_ylim(480, 0)
    ax[1].set_xlabel("u [px]")
    ax[1].set_ylabel("v [px]")
    ax[1].set_title("left image")
    ax[1].legend(fontsize=8)
    if os.path.exists(out + "/c_piercing.csv"):
        p = rows(out + "/c_piercing.csv")
        pts = 1e3 * np.array([[float(r["x"]), float(r["y"]), float(r["z"])] for r in p])
        arc = np.array([r["phase"] == "arc" for r in p])
        # The needle's plane: the arc's best-fit plane (its two principal directions).
        c = pts[arc].mean(axis=0)
        _, _, vt = np.linalg.svd(pts[arc] - c)
        uv = (pts - c) @ vt[:2].T
        ax[2].plot(uv[~arc, 0], uv[~arc, 1], color="0.5", label="approach")
        ax[2].plot(uv[arc, 0], uv[arc, 1], color="tab:red", label="arc (needle point)")
        ax[2].set_aspect("equal")
        ax[2].set_xlabel("in the needle's plane [mm]")
        ax[2].set_ylabel("[mm]")
        ax[2].set_title("needle point while piercing")
        ax[2].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out + "/demo_c_visual_guidance.png", dpi=110)
    plt.close(fig)


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "out/demo"
    drawn = []
    for name, f in (("a_incision.csv", incision), ("b_knot_tying.csv", knot), ("b_real_knot_tying.csv", knot_real),
                    ("c_servo.csv", vision)):
        if os.path.exists(os.path.join(out, name)):
            f(out)
            drawn.append(name)
    print("figures written to", out, "(" + ", ".join(d.split(".")[0] for d in drawn) + ")")


if __name__ == "__main__":
    main()
