#!/usr/bin/python3
"""GetFEM as an outside oracle for fulcrum's finite elements and XFEM cuts.

Each case is written as JSON, solved by fulcrum (the `fulcrum_fem_case` tool, XfemBody) and by
GetFEM 5.4 (Debian python3-getfem: its own mesh construction and Gmsh importer, P1 elasticity and
mass assembly, level-set enrichment `MeshFem('levelset')` with its own cut integration
`MeshIm('levelset')`), and the two are compared:

- uncut static and dynamic solutions (Newmark average acceleration and backward Euler with Rayleigh
  damping, integrated here from the textbook formulas) on structured boxes and on an unstructured
  mesh that `gmsh` generates during the run (read by fulcrum as format 4.1 and 2.2, by GetFEM with
  its importer);
- full cuts at random positions and angles, in the first and last element layers next to the clamp
  and the tool, and slivers down to 1e-6 of an element: the nodal displacements, the contact
  reactions and the opening across the cut (displacement just either side of it) against GetFEM's
  enrichment of the same mesh, and the reaction of a pure pull after a full cut (it must vanish);
- partial cuts, both enriching the same nodes (a cut whose front lies on element faces, front rule
  off in fulcrum: GetFEM's level-set space is then the same).

Constraints are nodal in both codes: GetFEM's are rows of its interpolation matrix at the node, which
pick the dof of the node's own side of the cut, as fulcrum's shifted Heaviside does.

Usage: getfem_oracle.py --case-tool PATH [--work DIR] [--gmsh PATH] [--summary FILE]
Exit status 0 when every check holds, 1 otherwise, 77 (skipped, with the reason printed) when GetFEM,
SciPy or gmsh is not installed.
"""

import argparse
import json
import math
import os
import shutil
import subprocess
import sys

SKIP = 77
try:
    import numpy as np
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla
    import getfem as gf
except ImportError as error:  # pragma: no cover - depends on the machine
    print(f"SKIP: the GetFEM oracle needs Debian's python3-getfem and python3-scipy ({error}); "
          "scripts/setup.sh installs them")
    sys.exit(SKIP)

gf.util_warning_level(0)
gf.util_trace_level(0)

TOL = 1e-10  # relative agreement asked of every comparison (issue 20)
BAR = (0.08, 0.02, 0.02)
MATERIAL = {"E": 1e4, "nu": 0.3, "rho": 1000.0}
EPS = 1e-9


def box(lo, hi):
    return {"min": list(lo), "max": list(hi)}


FIXED = box((-1, -1, -1), (EPS, 1, 1))                  # the clamp: face x = 0
CONTACT = box((BAR[0] - EPS, -1, -1), (1, 1, 1))        # the tool: face x = L
LOADS = [{"min": [-1, -1, BAR[2] - EPS], "max": [1, 1, 1], "force": [0.0, 1e-3, -2e-3]},
         {"min": [-1, -1, -1], "max": [1, EPS, 1], "force": [5e-4, 0.0, 0.0]}]


def to_scipy(m):
    """A GetFEM Spmat as a SciPy CSC matrix."""
    m.to_csc()
    jc, ir = m.csc_ind()
    return sp.csc_matrix((m.csc_val(), ir, jc), shape=m.size())


def levelset_im(mls, where, integ):
    """GetFEM's level-set integration with `integ` on the cut elements' sub-simplices *and* on the
    uncut elements (which otherwise get IM_TETRAHEDRON(1): exact for the P1 stiffness, 5/8 of the
    diagonal of the consistent mass)."""
    mim = gf.MeshIm("levelset", mls, where, integ)
    mim.set_integ(integ)
    mim.adapt()
    return mim


def held_both_sides(tets, held, positive):
    """Nodes of boundary faces whose three nodes are all in `held` and lie on both sides of the cut
    (`positive`: the side of every node)."""
    held = set(held)
    count = {}
    for t in tets:
        for skip in range(4):
            face = tuple(sorted(t[a] for a in range(4) if a != skip))
            count[face] = count.get(face, 0) + 1
    out = set()
    for face, k in count.items():
        if k == 1 and all(i in held for i in face) and len({bool(positive[i]) for i in face}) > 1:
            out.update(face)
    return out


def nodes_in(nodes, b):
    lo, hi = np.array(b["min"]), np.array(b["max"])
    return [i for i, x in enumerate(nodes) if np.all(x >= lo) and np.all(x <= hi)]


class GetfemCase:
    """GetFEM's solution of one case on the mesh fulcrum reports (or GetFEM's own Gmsh import).

    mode "enriched": GetFEM's level-set enrichment, `MeshFem('levelset')` (the same space as
    fulcrum's where GetFEM enriches the same nodes; GetFEM leaves out the enriched dofs of small
    pieces, about 1e-3 of an element and below, and so bonds across slivers).
    mode "phantom" (full cuts): two copies of the standard P1 field, one integrated over each side
    of the cut by GetFEM's level-set integration `MeshIm('levelset', 'inside' | 'outside')`, dofs
    with no support on their side left out. For a full cut this is the Heaviside-enriched space
    itself (each side's field is P1 with its own nodal values), with no sliver rule at all."""

    def __init__(self, case, out, gmsh_file=None, mode="enriched"):
        self.case = case
        nodes = np.array(out["nodes"], dtype=float)
        self.nodes = nodes
        if gmsh_file is not None:
            m = gf.Mesh("import", "gmsh", gmsh_file)
            if m.nbcvs() != len(out["tets"]):
                raise RuntimeError(f"GetFEM read {m.nbcvs()} tetrahedra from {gmsh_file}, fulcrum {len(out['tets'])}")
        else:
            m = gf.Mesh("empty", 3)
            tets = np.array(out["tets"], dtype=int)
            pts = np.transpose(nodes[tets], (2, 1, 0))  # 3 × 4 × elements
            m.add_convex(gf.GeoTrans("GT_PK(3,1)"), pts)
        self.mesh = m
        mf1 = gf.MeshFem(m, 1)
        mf1.set_fem(gf.Fem("FEM_PK(3,1)"))
        mf3 = gf.MeshFem(m, 3)
        mf3.set_fem(gf.Fem("FEM_PK(3,1)"))
        mfd = gf.MeshFem(m, 1)
        mfd.set_fem(gf.Fem("FEM_PK(3,0)"))
        self.mf1, self.mf3, self.mfd = mf1, mf3, mfd
        integ = gf.Integ("IM_TETRAHEDRON(2)")  # exact for P1 stiffness and mass
        mat = case["material"]
        E, nu, rho = mat["E"], mat["nu"], mat.get("rho", 1000.0)
        lam = E * nu / ((1 + nu) * (1 - 2 * nu))
        mu = E / (2 * (1 + nu))
        nd = mfd.nbdof()

        def assemble(mim, mfu):
            K = to_scipy(gf.asm_linear_elasticity(mim, mfu, mfd, np.full(nd, lam), np.full(nd, mu)))
            M = rho * to_scipy(gf.asm_mass_matrix(mim, mfu))
            return K, M

        cut = case.get("cut")
        self.side = None
        if cut is not None:
            n = np.array(cut["normal"], dtype=float)
            n /= np.linalg.norm(n)
            c = np.array(cut["point"], dtype=float)
            below = cut.get("below")
            ls = gf.LevelSet(m, 1, "ws") if below is not None else gf.LevelSet(m, 1)  # "ws": the crack where the secondary is ≤ 0
            x = ls.mf().basic_dof_nodes()
            primary = n @ (x - c[:, None])
            if below is None:
                ls.set_values(primary)
            else:
                ls.set_values(primary, x[below["axis"]] - below["value"])
            mls = gf.MeshLevelSet(m)
            mls.add(ls)
            mls.adapt()
            self.mls, self.ls = mls, ls  # keep alive
            self.plane = (c, n)
        if cut is not None and mode == "enriched":
            mfu = gf.MeshFem("levelset", mls, mf1)
            mfu.set_qdim(3)
            self.mfu = mfu
            self.K, self.M = assemble(levelset_im(mls, "all", integ), mfu)
            self.N = mfu.nbdof()
        elif cut is not None:  # phantom: side 0 = φ < 0 ('inside'), side 1 = φ > 0 ('outside')
            if cut.get("below") is not None:
                raise ValueError("the phantom reference is for full cuts")
            blocks, self.select, self.volumes = [], [], []
            for where in ("inside", "outside"):
                mim = levelset_im(mls, where, integ)
                K, M = assemble(mim, mf3)
                self.volumes.append(gf.asm_generic(mim, 1, "Test_p", -1, "p", 1, mfd, np.zeros(mfd.nbdof())))
                active = np.flatnonzero(K.diagonal() > 0.0)
                P = sp.csc_matrix((np.ones(active.size), (active, np.arange(active.size))), shape=(K.shape[0], active.size))
                blocks.append((P.T @ K @ P, P.T @ M @ P))
                self.select.append(P)
            self.K = sp.block_diag([b[0] for b in blocks]).tocsc()
            self.M = sp.block_diag([b[1] for b in blocks]).tocsc()
            self.N = self.K.shape[0]
            self.side = (nodes - c) @ n > 0.0
        else:
            self.mfu = mf3
            self.K, self.M = assemble(gf.MeshIm(m, integ), mf3)
            self.N = mf3.nbdof()
        self.mode = mode if cut is not None else "uncut"
        self.fixed = out["fixed"]
        self.contact = out["contact"]
        self.Cf = self.interpolation(nodes[self.fixed])
        self.Cc = self.interpolation(nodes[self.contact])
        # Where the cut crosses a held boundary face (all three nodes clamped, or all three held by the
        # one tool), the holder grips both lips: the far side's copy at those nodes is held too.
        self.Cf_far = self.Cc_far = None
        self.both_sides = 0
        if cut is not None and self.side is None and cut.get("below") is None:  # enriched: only counted
            side = (nodes - self.plane[0]) @ self.plane[1] > 0.0
            for held in [self.fixed] + ([self.contact] if case.get("contact_group") == "one" else []):
                self.both_sides += len(held_both_sides(out["tets"], held, side))
        if self.side is not None:
            holders = [("fixed", self.fixed)] + ([("contact", self.contact)] if case.get("contact_group") == "one" else [])
            for kind, held in holders:
                both = held_both_sides(out["tets"], held, self.side)
                self.both_sides += len(both)
                rows = self.far_rows(held, both)
                if kind == "fixed":
                    self.Cf_far = rows
                else:
                    self.Cc_far = rows

        self.Cn = self.interpolation(nodes)
        f = np.zeros(3 * len(nodes))
        for load in case.get("loads", []):
            for i in nodes_in(nodes, load):
                f[3 * i:3 * i + 3] += load["force"]
        self.b = self.Cn.T @ f  # point forces: virtual work f·u(x_i)

    def far_rows(self, held, both):
        """Rows holding the far side's copy at the nodes `both` of the list `held` (phantom only):
        one block of 3 rows per node of `held`, zero where the node is held on its own side only."""
        rows = sp.lil_matrix((3 * len(held), self.N))
        for k, i in enumerate(held):
            if i not in both:
                continue
            far = 0 if self.side[i] else 1
            I = to_scipy(gf.asm_interpolation_matrix(self.mf3, self.nodes[i].reshape(3, 1))).tocsr() @ self.select[far]
            offset = 0 if far == 0 else self.select[0].shape[1]
            for r in range(3):
                row = I[r]
                for col, v in zip(row.indices, row.data):
                    rows[3 * k + r, offset + col] = v
        return rows.tocsr()

    def interpolation(self, points):
        """Rows u(x_k) of GetFEM's field at points x_k (3 per point), each on its own side of the cut."""
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        if len(points) == 0:
            return sp.csr_matrix((0, self.N))
        if self.side is None:
            return to_scipy(gf.asm_interpolation_matrix(self.mfu, points.T)).tocsr()
        c, n = self.plane
        positive = (points - c) @ n > 0.0
        I = to_scipy(gf.asm_interpolation_matrix(self.mf3, points.T)).tocsr()
        rows = np.repeat(positive, 3)
        left = sp.diags((~rows).astype(float)) @ I @ self.select[0]
        right = sp.diags(rows.astype(float)) @ I @ self.select[1]
        return sp.hstack([left, right]).tocsr()

    def solve(self):
        """The case's steps: per step the GetFEM field (all dofs) and the contact reaction."""
        case = self.case
        scheme = case.get("scheme", "static")
        dt = case.get("dt", 1.0 / 60.0)
        alpha, beta = case.get("rayleigh", [0.0, 0.0])
        steps, ramp = case.get("steps", 1), max(1, case.get("ramp_steps", 1))
        g = np.array(case["contact_displacement"], dtype=float)
        K, M = self.K, self.M
        C = alpha * M + beta * K
        if scheme == "static":
            A = K
        elif scheme == "newmark":  # average acceleration, γ = 1/2, β_N = 1/4 (Bathe, Table 9.3)
            a0, a1 = 4.0 / dt ** 2, 2.0 / dt
            A = K + a0 * M + a1 * C
        else:  # backward Euler: v⁺ = (u⁺ − u)/Δt, a⁺ = (v⁺ − v)/Δt
            A = K + M / dt ** 2 + C / dt
        blocks = [self.Cf, self.Cc]
        far_keep = []
        for far in (self.Cf_far, self.Cc_far):
            keep = np.flatnonzero(abs(far).sum(axis=1).A1 > 0) if far is not None else np.array([], dtype=int)
            far_keep.append(keep)
            if keep.size:
                blocks.append(far[keep])
        Cons = sp.vstack(blocks).tocsr()
        kkt = sp.bmat([[A, Cons.T], [Cons, None]]).tocsc()
        reaction_rows = self.Cc if self.Cc_far is None else self.Cc + self.Cc_far  # both copies of a node held on both sides
        lu = spla.splu(kkt)
        u = np.zeros(self.N)
        v = np.zeros(self.N)
        a = np.zeros(self.N)
        history = []
        for k in range(steps):
            gk = min(1.0, (k + 1.0) / ramp) * g
            gc = np.tile(gk, len(self.contact))
            target = np.concatenate([np.zeros(self.Cf.shape[0]), gc, np.zeros(far_keep[0].size), gc[far_keep[1]]])
            if scheme == "static":
                rhs = self.b.copy()
            elif scheme == "newmark":
                rhs = self.b + M @ (a0 * u + 4.0 / dt * v + a) + C @ (a1 * u + v)
            else:
                rhs = self.b + M @ (u / dt ** 2 + v / dt) + C @ (u / dt)
            x = lu.solve(np.concatenate([rhs, target]))
            un = x[:self.N]
            if scheme == "newmark":
                an = a0 * (un - u) - 4.0 / dt * v - a
                v = v + 0.5 * dt * (a + an)
                a = an
            elif scheme == "backward_euler":
                vn = (un - u) / dt
                a = (vn - v) / dt
                v = vn
            u = un
            residual = K @ u - self.b  # the tool's force: what the body needs beyond the applied load
            if scheme != "static":
                residual += M @ a + C @ v
            history.append((u.copy(), reaction_rows @ residual))
        return history


def exact_piece_volumes(x, phi):
    """Exact volumes (Fractions) of the parts of the tetrahedron x (4 points, Fractions) where the
    linear interpolant of phi (Fractions) is > 0 and <= 0: the corner tetrahedron cut off at the edge
    crossings, or the wedge between two triangles split into three tetrahedra."""
    from fractions import Fraction

    def vol(a, b, c, d):
        u = [b[k] - a[k] for k in range(3)]
        v = [c[k] - a[k] for k in range(3)]
        w = [d[k] - a[k] for k in range(3)]
        det = (u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) + u[2] * (v[0] * w[1] - v[1] * w[0]))
        return abs(det) / 6

    def cross(i, j):
        t = phi[i] / (phi[i] - phi[j])
        return [x[i][k] + t * (x[j][k] - x[i][k]) for k in range(3)]

    total = vol(*x)
    pos = [i for i in range(4) if phi[i] > 0]
    neg = [i for i in range(4) if phi[i] <= 0]

    def part(inside, outside):
        if len(inside) == 0:
            return Fraction(0)
        if len(inside) == 4:
            return total
        if len(inside) == 1:
            p = inside[0]
            return vol(x[p], *[cross(p, q) for q in outside])
        if len(inside) == 3:
            return total - part(outside, inside)
        p, q = inside
        r, s_ = outside
        a = [x[p], cross(p, r), cross(p, s_)]
        b = [x[q], cross(q, r), cross(q, s_)]
        return vol(a[0], a[1], a[2], b[2]) + vol(a[0], a[1], b[1], b[2]) + vol(a[0], b[0], b[1], b[2])

    vp = part(pos, neg)
    return vp, total - vp


def rel(a, b):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    scale = np.max(np.abs(b)) if b.size else 0.0
    return float(np.max(np.abs(a - b)) / scale) if scale > 0 else float(np.max(np.abs(a - b), initial=0.0))


class Runner:
    def __init__(self, tool, work):
        self.tool, self.work = tool, work
        self.rows, self.failures, self.count = [], [], 0

    def fulcrum(self, name, case):
        path = os.path.join(self.work, name + ".case.json")
        with open(path, "w") as f:
            json.dump(case, f)
        out_path = os.path.join(self.work, name + ".out.json")
        subprocess.run([self.tool, path, out_path], check=True)
        with open(out_path) as f:
            return json.load(f)

    def check(self, name, value, limit, what):
        ok = value <= limit and math.isfinite(value)
        if not ok:
            self.failures.append(f"{name}: {what} = {value:.3e} > {limit:.1e}")
        return ok

    @staticmethod
    def cut_geometry(out, ref):
        """The smaller piece of every cut element, fulcrum's (closed form) and GetFEM's (level-set
        integration) against the exact volume in rational arithmetic: the largest relative errors,
        and the elements whose piece GetFEM does not resolve to 1e-10 (it drops pieces below about
        1e-18 of an element and loses accuracy just above)."""
        from fractions import Fraction
        centroids = np.array(out["nodes"])[np.array(out["tets"])].mean(axis=1)
        p0 = ref.mfd.basic_dof_nodes().T
        order = {tuple(np.round(x / 1e-12).astype(np.int64)): k for k, x in enumerate(p0)}
        c = [Fraction(v) for v in ref.case["cut"]["point"]]
        n = [Fraction(v) for v in ref.case["cut"]["normal"]]
        worst_f = worst_g = 0.0
        unresolved = set()
        for fr in out["fractions"]:
            xs = [[Fraction(v) for v in out["nodes"][i]] for i in out["tets"][fr["element"]]]
            phi = [sum(n[k] * (xi[k] - c[k]) for k in range(3)) for xi in xs]
            vp, vn = exact_piece_volumes(xs, phi)
            if min(vp, vn) == 0:
                continue
            positive_small = vp < vn
            small = float(min(vp, vn) / (vp + vn))
            small_f = fr["positive"] if positive_small else fr["negative"]
            k = order[tuple(np.round(centroids[fr["element"]] / 1e-12).astype(np.int64))]
            vin, vout = ref.volumes[0][k], ref.volumes[1][k]
            small_g = (vout if positive_small else vin) / (vin + vout)
            worst_f = max(worst_f, abs(small_f - small) / small)
            eg = abs(small_g - small) / small
            worst_g = max(worst_g, eg)
            if eg > TOL:
                unresolved.add(fr["element"])
        return worst_f, worst_g, unresolved

    @staticmethod
    def differences(out, ref):
        """Largest relative differences between fulcrum's output and the reference's solution, over
        all steps: nodal u, contact reaction, the field either side of the cut, the opening (the
        jump between the two sides' points of one element); with the phantom reference also the cut
        geometry. Points in pieces the reference does not resolve are left out and counted."""
        hist = ref.solve()
        d = {"u": 0.0, "reaction": 0.0, "points": 0.0, "opening": 0.0}
        for (ug, rg), step in zip(hist, out["steps"]):
            d["u"] = max(d["u"], rel(step["u"], ref.Cn @ ug))
            d["reaction"] = max(d["reaction"], rel(step["reaction"], rg))
        pts = out["points"]
        unresolved = 0
        if ref.mode == "phantom" and out["fractions"]:
            d["sliver_volume"], d["getfem_sliver_volume"], skip = Runner.cut_geometry(out, ref)
            keep = [p for p in pts if p["element"] not in skip]
            unresolved = len(pts) - len(keep)
            pts = keep
        if pts:
            uf = np.array([p["u"] for p in pts])
            ugp = (ref.interpolation([p["x"] for p in pts]) @ hist[-1][0]).reshape(-1, 3)
            d["points"] = rel(uf, ugp)
            by_elem = {}
            for k, p in enumerate(pts):
                by_elem.setdefault(p["element"], {})[p["side"]] = k
            jf, jg = [], []
            for sides in by_elem.values():
                if 1.0 in sides and -1.0 in sides:
                    jf.append(uf[sides[1.0]] - uf[sides[-1.0]])
                    jg.append(ugp[sides[1.0]] - ugp[sides[-1.0]])
            d["opening"] = rel(jf, jg) if jf else 0.0
        return d, unresolved

    def compare(self, name, case, gmsh_file=None, pull_ratio=None, tol=TOL):
        """Solves `case` with fulcrum and GetFEM and checks the differences to `tol`: an uncut case
        against GetFEM's P1 solution; a full cut against the phantom (two-copy) reference always and
        against GetFEM's enrichment where it enriches the same nodes; a partial cut against GetFEM's
        enrichment, which must then enrich the same nodes."""
        self.count += 1
        out = self.fulcrum(name, case)
        n3 = 3 * len(out["nodes"])
        row = {"case": name, "dofs": n3 + 3 * len(out["enriched"]), "enriched": len(out["enriched"]),
               "cut_elements": out["cut_elements"]}
        cut = case.get("cut")
        modes = ["enriched"] if cut is None or "below" in cut else ["phantom", "enriched"]
        for mode in modes:
            ref = GetfemCase(case, out, gmsh_file, mode)
            key = "" if mode == modes[0] else "getfem_enriched_"
            if mode == "enriched" and ref.both_sides:
                row[key + "note"] = "the cut crosses a held face: GetFEM's nodal constraints hold one lip only"
                continue
            if mode == "enriched" and cut is not None and ref.N != row["dofs"]:
                missing = (row["dofs"] - ref.N) // 3
                row[key + "note"] = f"GetFEM's enrichment leaves out {missing} enriched nodes"
                continue
            d, unresolved = self.differences(out, ref)
            if unresolved:
                row[key + "unresolved_points"] = unresolved
            for k, v in d.items():
                row[key + k] = v
                if k == "getfem_sliver_volume":
                    continue  # GetFEM's own accuracy: reported, not checked
                # fulcrum's pieces carry the rounding of φ (~1e-16·|x|/|φ| relative): 1e-8 for the
                # cubic corners of 1e-6 slivers, whose volume is ~1e-18 of the element.
                self.check(name, v, 1e-8 if k == "sliver_volume" else tol, f"{k} vs GetFEM {ref.mode} (relative)")
        for k in ("u", "reaction", "points", "opening"):
            row.setdefault(k, float("nan"))  # not compared: GetFEM enriches other nodes
        if pull_ratio is not None:
            row["R_cut/R_uncut"] = pull_ratio
        self.rows.append(row)
        return out

    def pull_ratio(self, name, case, uncut_reaction):
        """fulcrum's |R_cut| / R_uncut for a pure pull along x after a full cut."""
        out = self.fulcrum(name + "_pull", case)
        r = np.array(out["steps"][-1]["reaction"]).reshape(-1, 3)[:, 0].sum()
        ratio = abs(r) / uncut_reaction
        self.check(name, ratio, 1e-10, "R_cut / R_uncut of a pure pull (fulcrum)")
        return ratio


def base_case(mesh, **extra):
    case = {"mesh": mesh, "material": MATERIAL, "fixed": FIXED, "contact": CONTACT, "contact_group": "one",
            "contact_displacement": [1e-3, 2e-4, -1e-4], "loads": LOADS}
    case.update(extra)
    return case


def gmsh_meshes(gmsh, work):
    """An unstructured tetrahedral bar with a hole, generated by gmsh, as format 4.1 and 2.2."""
    geo = os.path.join(work, "bar.geo")
    with open(geo, "w") as f:
        f.write(f"""SetFactory("OpenCASCADE");
Box(1) = {{0, 0, 0, {BAR[0]}, {BAR[1]}, {BAR[2]}}};
Cylinder(2) = {{0.03, 0.01, -0.001, 0, 0, 0.022, 0.004}};
BooleanDifference(3) = {{ Volume{{1}}; Delete; }}{{ Volume{{2}}; Delete; }};
Mesh.MeshSizeMax = 0.0045;
Mesh.MeshSizeMin = 0.002;
Mesh.Algorithm3D = 1;
Mesh.RandomSeed = 1;
""")
    files = {}
    for version in ("4.1", "2.2"):
        path = os.path.join(work, f"bar_{version}.msh")
        subprocess.run([gmsh, geo, "-3", "-format", "msh" + version.replace(".", ""), "-o", path, "-v", "1"],
                       check=True, stdout=subprocess.DEVNULL)
        files[version] = path
    return files


def random_cuts(rng, count, node_x):
    """Planes crossing the bar at random positions and angles (within 35° of the bar's axis),
    none within 1e-9 m of a node (a node on the cut is a different case: both codes then choose a side)."""
    cuts = []
    while len(cuts) < count:
        x = rng.uniform(0.001, BAR[0] - 0.001)
        theta = math.radians(rng.uniform(0.0, 35.0))
        psi = rng.uniform(0.0, 2 * math.pi)
        n = [math.cos(theta), math.sin(theta) * math.cos(psi), math.sin(theta) * math.sin(psi)]
        c = [x, BAR[1] * rng.uniform(0.3, 0.7), BAR[2] * rng.uniform(0.3, 0.7)]
        d = node_x @ np.array(n) - np.dot(n, c)
        if np.min(np.abs(d)) < 1e-9:
            continue
        cuts.append((c, n))
    return cuts


def crosses_ends(c, n):
    """True when the plane meets a constrained end face (both pieces are then held)."""
    corners = [(x, y, z) for x in (0.0, BAR[0]) for y in (0.0, BAR[1]) for z in (0.0, BAR[2])]
    sides = [np.dot(n, np.subtract(p, c)) > 0 for p in corners]
    return len(set(sides[:4])) > 1 or len(set(sides[4:])) > 1


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case-tool", required=True)
    parser.add_argument("--work", default="getfem_oracle")
    parser.add_argument("--gmsh", default=shutil.which("gmsh") or "/usr/bin/gmsh")
    parser.add_argument("--summary", help="write the table as JSON here")
    parser.add_argument("--random-cuts", type=int, default=24)
    parser.add_argument("--partial-cuts", type=int, default=12)
    args = parser.parse_args()
    if not os.path.exists(args.gmsh):
        print(f"SKIP: gmsh not found at {args.gmsh} (Debian package gmsh; scripts/setup.sh installs it)")
        return SKIP
    os.makedirs(args.work, exist_ok=True)
    run = Runner(args.case_tool, args.work)
    rng = np.random.default_rng(20)

    # Uncut: structured boxes and the gmsh bar, static and dynamic.
    boxes = {p: {"box": {"n": [8, 2, 2], "size": list(BAR), "pattern": p}} for p in ("six", "five")}
    dynamic = {"steps": 12, "ramp_steps": 4, "dt": 1.0 / 60.0, "rayleigh": [0.5, 0.01],
               "material": {"E": 1e4, "nu": 0.3, "rho": 1e4}}
    for p, mesh in boxes.items():
        run.compare(f"uncut_static_{p}", base_case(mesh))
        for scheme in ("newmark", "backward_euler"):
            run.compare(f"uncut_{scheme}_{p}", base_case(mesh, scheme=scheme, **dynamic))
    gmsh_files = gmsh_meshes(args.gmsh, args.work)
    for version, path in gmsh_files.items():
        mesh = {"gmsh": path}
        run.compare(f"gmsh{version}_uncut_static", base_case(mesh), gmsh_file=path)
        run.compare(f"gmsh{version}_uncut_newmark", base_case(mesh, scheme="newmark", **dynamic), gmsh_file=path)

    # Full cuts.
    h = BAR[0] / 8
    pull = {"contact_displacement": [1e-3, 0.0, 0.0], "loads": []}
    uncut_pull = {}
    for p, mesh in boxes.items():
        out = run.fulcrum(f"uncut_pull_{p}", base_case(mesh, **pull))
        uncut_pull[p] = np.array(out["steps"][-1]["reaction"]).reshape(-1, 3)[:, 0].sum()
    node_x = np.array(run.fulcrum("nodes", base_case(boxes["six"]))["nodes"])
    named = [("first_layer", [0.005, 0.01, 0.01], [1, 0, 0]),
             ("first_layer_inclined", [0.006, 0.011, 0.009], [1, 0.25, -0.15]),
             ("last_layer", [0.075, 0.01, 0.01], [1, 0, 0]),
             ("last_layer_inclined", [0.0745, 0.009, 0.011], [1, -0.2, 0.2]),
             # Through the clamped face and through the tool's face: the holder grips both lips.
             ("through_clamp_face", [0.0031, 0.0103, 0.0098], [1, 0.6, 0.05]),
             ("through_tool_face", [0.0771, 0.0097, 0.0102], [1, 0.04, -0.6])]
    for s in (1e-2, 1e-4, 1e-6):
        named.append((f"sliver_{s:g}", [0.04 + s * h, 0.01, 0.01], [1, 0, 0]))
        named.append((f"sliver_{s:g}_first_layer", [s * h, 0.01, 0.01], [1, 0, 0]))
        named.append((f"sliver_{s:g}_inclined", [0.04 + s * h, 0.01, 0.01], [1, 1e-3, 0]))
    for k, (c, n) in enumerate(random_cuts(rng, args.random_cuts, node_x)):
        named.append((f"random_{k:02d}", c, n))
    for name, c, n in named:
        cut = {"cut": {"point": c, "normal": n, "extent": 0.1}}
        for p, mesh in boxes.items():
            ratio = None
            if not crosses_ends(c, n):
                ratio = run.pull_ratio(f"{name}_{p}", base_case(mesh, **pull, **cut), uncut_pull[p])
            run.compare(f"{name}_{p}", base_case(mesh, **cut), pull_ratio=ratio)
    # A full cut of the unstructured bar, and one at rest under Newmark.
    for k, (c, n) in enumerate(random_cuts(rng, 3, np.array(run.fulcrum("gmsh_nodes", base_case({"gmsh": gmsh_files["4.1"]}))["nodes"]))):
        cut = {"cut": {"point": c, "normal": n, "extent": 0.1}}
        run.compare(f"gmsh4.1_cut_{k}", base_case({"gmsh": gmsh_files["4.1"]}, **cut), gmsh_file=gmsh_files["4.1"])

    # Dynamics with a cut (at rest when it is made): the pieces' consistent mass integrated exactly.
    for p, mesh in boxes.items():
        for scheme in ("newmark", "backward_euler"):
            cut = {"point": [0.043, 0.0103, 0.0097], "normal": [1, 0.2, 0.1], "extent": 0.1}
            run.compare(f"cut_{scheme}_{p}", base_case(mesh, scheme=scheme, cut=cut, **dynamic))
        cut = {"point": [0.04 + 1e-4 * h, 0.01, 0.01], "normal": [1, 1e-3, 0], "extent": 0.1}
        run.compare(f"sliver_0.0001_newmark_{p}", base_case(mesh, scheme="newmark", cut=cut, **dynamic))

    # Partial cuts: the plane where x_2 < z_tip, the front inside an element layer (a front on element
    # faces is classified differently: GetFEM counts the tetrahedra below it as cut, fulcrum as front).
    # Compared with GetFEM's enrichment where both enrich the same nodes.
    partial_tol = 1e-8
    for k in range(args.partial_cuts):
        p = ("six", "five")[k % 2]
        mesh = {"box": {"n": [8, 2, 4], "size": list(BAR), "pattern": p}}
        layer = rng.integers(1, 4)
        z_tip = BAR[2] / 4 * (layer + rng.uniform(0.2, 0.8))
        theta, psi = math.radians(rng.uniform(0.0, 20.0)), rng.uniform(0.0, 2 * math.pi)
        n = [math.cos(theta), math.sin(theta) * math.cos(psi), math.sin(theta) * math.sin(psi)]
        c = [rng.uniform(0.012, 0.068), 0.01, 0.5 * z_tip]
        cut = {"cut": {"point": c, "normal": n, "extent": 0.1, "below": {"axis": 2, "value": z_tip}}}
        run.compare(f"partial_{k:02d}_{p}", base_case(mesh, **cut), tol=partial_tol)
    partial_rows = [r for r in run.rows if r["case"].startswith("partial_")]
    compared = [r for r in partial_rows if "getfem_enriched_note" not in r]
    print(f"partial cuts: {len(compared)} of {len(partial_rows)} enrich the same nodes as GetFEM")
    if partial_rows and len(compared) < len(partial_rows) / 2:
        run.failures.append(f"partial cuts: only {len(compared)} of {len(partial_rows)} enrich the same nodes as GetFEM")

    print(f"{'case':32s} {'dofs':>5s} {'enr':>4s} {'u':>8s} {'reaction':>8s} {'points':>8s} {'opening':>8s} "
          f"{'R_cut/R':>8s}  GetFEM enrichment (u, opening)")
    for r in run.rows:
        ratio = r.get("R_cut/R_uncut")
        enriched = r.get("getfem_enriched_note") or (
            f"{r['getfem_enriched_u']:.1e}, {r['getfem_enriched_opening']:.1e}" if "getfem_enriched_u" in r else "")
        print(f"{r['case']:32s} {r['dofs']:5d} {r['enriched']:4d} {r['u']:8.1e} {r['reaction']:8.1e} "
              f"{r['points']:8.1e} {r['opening']:8.1e} {'' if ratio is None else format(ratio, '8.1e'):>8s}  {enriched}"
              + (f"; {r['unresolved_points']} points left out in slivers GetFEM does not resolve" if "unresolved_points" in r else ""))
    keys = ("u", "reaction", "points", "opening")
    worst = {k: max(r[k] for r in run.rows if not math.isnan(r[k])) for k in keys}
    worst_enriched = {k: max((r["getfem_enriched_" + k] for r in run.rows if "getfem_enriched_" + k in r), default=0.0) for k in keys}
    ratios = [r["R_cut/R_uncut"] for r in run.rows if "R_cut/R_uncut" in r]
    left_out = sum(1 for r in run.rows if "getfem_enriched_note" in r)
    print(f"{run.count} cases; worst relative difference from the GetFEM reference: u {worst['u']:.1e}, "
          f"reaction {worst['reaction']:.1e}, field at the cut {worst['points']:.1e}, opening {worst['opening']:.1e}; "
          f"from GetFEM's own enrichment where it enriches the same nodes: u {worst_enriched['u']:.1e}, "
          f"opening {worst_enriched['opening']:.1e} ({left_out} cuts where it leaves nodes out); "
          f"pure pull after a full cut: R_cut/R_uncut <= {max(ratios):.1e} over {len(ratios)} cuts")
    if args.summary:
        with open(args.summary, "w") as f:
            json.dump({"rows": run.rows, "worst": worst, "worst_getfem_enriched": worst_enriched,
                       "max_pull_ratio": max(ratios)}, f, indent=1)
    for failure in run.failures:
        print("FAIL:", failure)
    return 1 if run.failures else 0


if __name__ == "__main__":
    sys.exit(main())
