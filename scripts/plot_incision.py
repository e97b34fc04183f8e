#!/usr/bin/python3
"""Figure of fulcrum-incision's output: the deformed, cut block (incision.vtu) and the contact force
over time (incision.csv). Debian's matplotlib: run with /usr/bin/python3.

    /usr/bin/python3 scripts/plot_incision.py OUT_DIR [FIGURE.png] [--section X]

--section X: instead of the 3-D view, the deformed cross-section of the block at x = X [m] (true
scale; the pieces of cut elements drawn apart), where an incision's opening shows. The figure
docs/figures/incision_retractor.png is `fulcrum-incision --beside-retractor` drawn with --section 0.035.
"""
import csv
import math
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


def section_polygons(P, U, cells, x0):
    """The deformed intersection of each cell (4 point ids) with the plane x = x0: (polygon in
    (y, z), cell index). The displacement is linear in each cell (piece), so it is interpolated
    along the crossed edges."""
    out = []
    for c, ids in enumerate(cells):
        pts = []
        for a in range(4):
            for b in range(a + 1, 4):
                pa, pb = P[ids[a]], P[ids[b]]
                da, db = pa[0] - x0, pb[0] - x0
                if (da > 0) == (db > 0) or da == db:
                    continue
                t = da / (da - db)
                q = [pa[k] + t * (pb[k] - pa[k]) + U[ids[a]][k] + t * (U[ids[b]][k] - U[ids[a]][k]) for k in range(3)]
                pts.append((q[1], q[2]))
        if len(pts) >= 3:
            cy = sum(p[0] for p in pts) / len(pts)
            cz = sum(p[1] for p in pts) / len(pts)
            pts.sort(key=lambda p: math.atan2(p[1] - cz, p[0] - cy))
            out.append((pts, c))
    return out


def main():
    args = [a for a in sys.argv[1:]]
    section = None
    if "--section" in args:
        k = args.index("--section")
        section = float(args[k + 1])
        del args[k:k + 2]
    out = args[0] if len(args) > 0 else "incision-out"
    fig_path = args[1] if len(args) > 1 else "docs/figures/incision.png"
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
    if section is not None:
        from matplotlib.collections import PolyCollection

        cells = list(zip(*[iter(conn)] * 4))
        polys = section_polygons(P, U, cells, section)
        ax = fig.add_subplot(1, 2, 1)
        colours = {0: "#9ecae1", 1: "#fdae6b"}
        ax.add_collection(PolyCollection([[(y * 1e3, z * 1e3) for y, z in poly] for poly, _ in polys],
                                         facecolors=[colours[side[c]] if cut[c] == 1 else "#d9d9d9" for _, c in polys],
                                         edgecolors=(0, 0, 0, 0.3), linewidths=0.3))
        ys = [y * 1e3 for poly, _ in polys for y, _ in poly]
        zs = [z * 1e3 for poly, _ in polys for _, z in poly]
        ax.set_xlim(min(ys) - 0.5, min(ys) + 10.0)
        ax.set_ylim(min(zs) - 0.5, max(zs) + 0.5)
        ax.set_aspect("equal")
        ax.set_xlabel("y [mm] (the left retracted face at the left)")
        ax.set_ylabel("z [mm]")
        ax.set_title(f"deformed section x = {section * 1e3:g} mm, true scale\n(cut pieces coloured by side)")
    else:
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
