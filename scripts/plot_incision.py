#!/usr/bin/python3
"""Figure of fulcrum-incision's output: the deformed, cut block (incision.vtu) and the contact force
over time (incision.csv). Debian's matplotlib: run with /usr/bin/python3.

    /usr/bin/python3 scripts/plot_incision.py OUT_DIR [FIGURE.png]
"""
import csv
import sys
import xml.etree.ElementTree as ET

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402


def arrays(piece, parent, name):
    for a in piece.find(parent).findall("DataArray"):
        if a.get("Name") == name or name is None:
            return [float(v) for v in a.text.split()]
    raise KeyError(name)


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "incision-out"
    fig_path = sys.argv[2] if len(sys.argv) > 2 else "docs/figures/incision.png"
    piece = ET.parse(f"{out}/incision.vtu").getroot().find("UnstructuredGrid/Piece")
    n_points = int(piece.get("NumberOfPoints"))
    pts = arrays(piece, "Points", None)
    disp = arrays(piece, "PointData", "displacement")
    conn = [int(v) for v in arrays(piece, "Cells", "connectivity")]
    side = [int(v) for v in arrays(piece, "CellData", "side")]
    cut = [int(v) for v in arrays(piece, "CellData", "cut")]
    P = [tuple(pts[3 * i:3 * i + 3]) for i in range(n_points)]
    U = [tuple(disp[3 * i:3 * i + 3]) for i in range(n_points)]
    key = lambda i: tuple(round(c, 9) for c in P[i])  # noqa: E731
    originals = set()
    for c, ids in enumerate(zip(*[iter(conn)] * 4)):
        if cut[c] != 1:
            originals.update(key(i) for i in ids)
    faces = {}
    for c, ids in enumerate(zip(*[iter(conn)] * 4)):
        for drop in range(4):
            f = [ids[k] for k in range(4) if k != drop]
            k = tuple(sorted(key(i) for i in f))
            if cut[c] == 1 and not any(key(i) in originals for i in f):
                k = k + (side[c],)  # a face on the crack: the two sides stay apart
            faces.setdefault(k, []).append(f)
    boundary = [fs[0] for fs in faces.values() if len(fs) == 1]
    scale = 3.0
    polys, colors = [], []
    for f in boundary:
        polys.append([tuple(P[i][d] + scale * U[i][d] for d in range(3)) for i in f])
        colors.append(sum(sum(u * u for u in U[i]) ** 0.5 for i in f) / 3.0)
    cmax = max(colors) or 1.0
    fig = plt.figure(figsize=(12, 5))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    coll = Poly3DCollection(polys, facecolors=plt.cm.viridis([c / cmax for c in colors]), edgecolors=(0, 0, 0, 0.15),
                            linewidths=0.2)
    ax.add_collection3d(coll)
    xs = [p[0] for poly in polys for p in poly]
    ys = [p[1] for poly in polys for p in poly]
    zs = [p[2] for poly in polys for p in poly]
    ax.set_xlim(min(xs), max(xs))
    ax.set_ylim(min(ys), max(ys))
    ax.set_zlim(min(zs), max(zs))
    ax.set_box_aspect((max(xs) - min(xs), max(ys) - min(ys), max(zs) - min(zs)))
    ax.view_init(elev=35, azim=-60)
    ax.set_title(f"deformed, cut block (u x{scale:g}; |u| up to {cmax * 1e3:.2f} mm)")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    rows = list(csv.DictReader(open(f"{out}/incision.csv")))
    t = [float(r["t"]) for r in rows]
    ax2 = fig.add_subplot(1, 2, 2)
    ax2.plot(t, [-float(r["fz"]) for r in rows], label="pressing force −f_z [N]")
    ax2.set_xlabel("t [s]")
    ax2.set_ylabel("force [N]")
    ax3 = ax2.twinx()
    ax3.plot(t, [int(r["enriched_dofs"]) for r in rows], color="tab:orange", label="enriched dofs")
    ax3.set_ylabel("enriched dofs")
    ax2.set_title("contact force (eq. 20) while the blade advances")
    ax2.legend(loc="upper left")
    ax3.legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(fig_path, dpi=110)
    print(f"wrote {fig_path} ({len(boundary)} faces)")


if __name__ == "__main__":
    main()
