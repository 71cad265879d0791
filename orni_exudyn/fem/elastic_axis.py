r"""The elastic axis of a main-wing FE model, computed per aerodynamic strip (numpy/scipy).

Paper (Sec. II.C.1): the elastic axis is "the spanwise line along which the transverse load
must be applied in order to allow only bending deformation, with negligible torsion of the
wing at any section"; EA1-EA2 were placed on it "iteratively ... through a finite element
analysis (without a bending spanwise line under the application of wingtip torque)". This
module measures where that line is in a design's linear FE model, three ways, per strip.

Frames and model
----------------
Wing frame W (AXES.md): x_W forward, y_W spanwise, z_W normal; the wing is flat (z_W = 0).
K is the (6N, 6N) stiffness of ``build_fe_model`` (DOF ``6 n + k``, k = ux uy uz rx ry rz).
The root is clamped as the CB reduction and the flight model hold it: all 6 DOF of the nodes
of the sets in ``design.reduction["interfaces"]``. With f the free DOFs, G = K_ff^{-1} is the
static flexibility (symmetric); K_ff is factorised once (``splu``) and every load case below is
one right-hand side of a single multi-RHS solve.

Strips and rows (``strip_rows``)
--------------------------------
Exactly the rule of ``aero/strips.py::build_strips``: n equal strips over the half span
[0, b], strip k centred at y_k; strip k uses the mesh row (station) nearest |y| = y_k (a
collapsed tip row with < 3 nodes is replaced by the outermost full row inboard of y_k). On
that row (nodes ordered LE -> TE) P2 = first node (LE), P4 = last node (TE), P3 = node nearest
the mid-chord. Chordwise position on the row: s = (x_P2 - x) / (x_P2 - x_P4), s = 0 at the LE,
1 at the TE (``row_chord`` = x_P2 - x_P4). ``chord`` is build_strips' planform chord at y_k.

1. ``x_over_c`` - the aerodynamic-twist elastic axis (the definition above, measured as the
   aerodynamics sees the section). Section twist of strip k (Eq. 5 pitch of P2 - P3, small
   displacements, nose up +):

       theta_k(u) = (u_z(P2_k) - u_z(P3_k)) / (x_P2_k - x_P3_k) = t_k^T u.

   A unit z load at row node j gives theta_k(j) = t_k^T G e_j. Since G is symmetric
   (Maxwell-Betti), theta_k(j) = e_j^T (G t_k): ONE solve with the "twist-meter" load t_k
   (+1/dx at P2, -1/dx at P3, along z) gives the twist at strip k for a load at every node of
   the wing at once (27 solves instead of one per row node). Along the row, theta_k(s_j) is
   positive near the LE (a load at the LE pitches it up) and negative near the TE. The axis is
   the zero of theta_k(s), by linear interpolation between the two adjacent row nodes of the
   sign change NEAREST THE LEADING EDGE (the first + -> - or - -> + change walking LE -> TE;
   a node with theta exactly 0 is the zero). Several sign changes are counted in
   ``n_sign_changes``. No sign change over the row means the load point of zero twist lies
   outside the chord (the row's end nodes are at s = 0 and s = 1): x_over_c = NaN. Clamped
   (interface) nodes carry no load response and are skipped; if P2 or P3 is clamped the twist
   is undefined and the strip gets NaN.

   Caveat (a fact of this measure, not of the code): P3 is a skin node of a flexible section,
   so theta_k includes chordwise bending (camber) between P2 and P3 and the local skin dent
   under a load near P3, not only the rigid rotation of the section.

2. ``chord_line_x_over_c`` - the same with the twist of the chord line P2 - P4,
   theta_k = (u_z(P2) - u_z(P4)) / (x_P2 - x_P4): insensitive to symmetric (camber) section
   deformation, so on a chordwise-symmetric section it is exactly at the symmetry line.

3. ``tip_torque_x_over_c`` - the paper's construction: a pure torque about the spanwise axis
   at the tip, as a z force pair +F at the LE node and -F at the TE node of the outermost full
   row (F = 1 / (x_LE - x_TE): unit torque, LE up). Per strip, u_z over the row nodes is fitted
   by least squares, u_z = a + b x, and the line of no bending is x* = -a / b (NaN when
   |b| (x_P2 - x_P4) <= 1e-9 max|u_z| over the row). Not clipped: a value outside [0, 1] says
   that the line of no deflection lies outside the chord at that strip.
   ``tip_torque_zero_x_over_c``: the same load case, but the zero of u_z(s) along the row by
   the sign-change rule of 1. With a soft skin the row is far from straight under the torque
   (the skin behind / ahead of a single spar bends chordwise as a cantilever plate), so the
   linear fit misplaces the zero line by up to ~0.1 c while u_z itself vanishes on the spar.

Also returned: ``stiffener_x_over_c``, where the polylines of ``design.aero["elastic_axis"]``
cross the strip's row station |y| (the crossing nearest the LE if several; NaN where none
crosses; segments lying along the station are ignored), ``twist_per_newton_at_mid_chord``
theta_k (deg/N) for a unit z load at P3_k, ``x_w`` / ``y_w`` (W coordinates of x_over_c on
the row; y_w signed like the mesh), ``x_le_w`` and the timings.
"""
from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from orni_exudyn.fem.planform import Planform

#: per-strip float arrays returned by compute_elastic_axis (the npz cache stores these)
ARRAY_KEYS = ("x_over_c", "chord_line_x_over_c", "tip_torque_x_over_c",
              "tip_torque_zero_x_over_c", "stiffener_x_over_c",
              "twist_per_newton_at_mid_chord", "n_sign_changes", "x_w", "y_w", "x_le_w",
              "chord", "row_chord", "y_center")


def mid_chord_node(row, X) -> int:
    """P3 of a mesh row (node indices LE -> TE, nodes X): the node nearest the mid-chord."""
    x = np.asarray(X, float)[np.asarray(row, int), 0]
    return int(row[int(np.argmin(np.abs(x - 0.5 * (x[0] + x[-1]))))])


def strip_rows(mesh, design, n_strips: int | None = None) -> dict:
    """Per strip: the mesh row used by ``build_strips`` and its P2 / P3 / P4 nodes.

    Returns a dict with ``row_index`` (station index), ``rows`` (list of node-index arrays,
    LE -> TE), ``y_station`` (signed like the mesh), ``y_center`` (signed), ``p2``, ``p3``,
    ``p4`` (node indices), ``chord`` (planform chord at the strip centre, as build_strips),
    ``row_chord`` (x_P2 - x_P4) and ``width``."""
    n = int(n_strips or design.aero["n_strips"])
    pf = Planform.from_design(design)
    X = mesh.nodes
    sign = 1.0 if X[:, 1].sum() >= 0 else -1.0  # mirrored right wing has y <= 0
    b = pf.y_max - max(pf.y_min, 0.0)
    edges = np.linspace(0.0, b, n + 1)
    yc = 0.5 * (edges[:-1] + edges[1:])
    stations = np.abs(np.asarray(mesh.stations))
    ks, rows, p2, p3, p4 = [], [], [], [], []
    for y in yc:
        k = int(np.argmin(np.abs(stations - y)))
        if len(mesh.rows[k]) < 3:  # collapsed tip row: use the previous full row
            k = max(i for i in range(len(stations)) if len(mesh.rows[i]) >= 3
                    and stations[i] <= y + 1e-12)
        row = np.asarray(mesh.rows[k])
        x = X[row, 0]
        ks.append(k)
        rows.append(row)
        p2.append(row[0])
        p4.append(row[-1])
        p3.append(mid_chord_node(row, X))
    p2, p3, p4 = np.asarray(p2), np.asarray(p3), np.asarray(p4)
    return {"row_index": np.asarray(ks), "rows": rows,
            "y_station": np.asarray(mesh.stations, float)[ks], "y_center": sign * yc,
            "p2": p2, "p3": p3, "p4": p4, "chord": np.asarray(pf.chord(yc), float),
            "row_chord": X[p2, 0] - X[p4, 0], "width": np.full(n, b / n)}


def first_zero(s: np.ndarray, f: np.ndarray) -> tuple[float, int]:
    """Zero of f(s) (s increasing) at the sign change nearest s[0], linear interpolation.

    Returns (s*, number of sign changes); s* = NaN when f has no sign change (nor a 0)."""
    s = np.asarray(s, float)
    f = np.asarray(f, float)
    sg = np.sign(f)
    nz = np.flatnonzero(sg != 0)
    changes = int(np.count_nonzero(np.diff(sg[nz]) != 0)) if len(nz) else 0
    for j in range(len(f)):
        if f[j] == 0.0:
            return float(s[j]), changes
        if j + 1 < len(f) and f[j] * f[j + 1] < 0:
            t = f[j] / (f[j] - f[j + 1])
            return float(s[j] + t * (s[j + 1] - s[j])), changes
    return float("nan"), changes


def _stiffener_crossing(design, y: float) -> float:
    """x_W of the aero.elastic_axis polylines at station y (nearest the LE); NaN if none."""
    names = set(design.aero["elastic_axis"])
    xs = []
    for st in design.stiffeners:
        if st["name"] not in names:
            continue
        pts = np.asarray(st["points"], float)
        for (x0, y0), (x1, y1) in zip(pts[:-1], pts[1:]):
            if abs(y1 - y0) < 1e-12:
                continue
            t = (y - y0) / (y1 - y0)
            if -1e-9 <= t <= 1 + 1e-9:
                xs.append(x0 + t * (x1 - x0))
    return max(xs) if xs else float("nan")


def compute_elastic_axis(K, mesh, design, n_strips: int | None = None) -> dict:
    """Elastic axis per aerodynamic strip of a (half) main wing; see the module docstring."""
    t0 = time.perf_counter()
    X = mesh.nodes
    N = len(X)
    sr = strip_rows(mesh, design, n_strips)
    n = len(sr["rows"])
    clamped_nodes = np.unique(np.concatenate(
        [np.asarray(mesh.node_sets[s]) for s in design.reduction["interfaces"]]))
    clamped = np.zeros(N, bool)
    clamped[clamped_nodes] = True
    fixed = np.zeros(6 * N, bool)
    for k in range(6):
        fixed[6 * clamped_nodes + k] = True
    free = np.flatnonzero(~fixed)
    Kc = sp.csc_matrix(K)
    Kff = Kc[free][:, free].tocsc()
    t1 = time.perf_counter()
    lu = splu(Kff)
    t2 = time.perf_counter()

    p2, p3, p4 = sr["p2"], sr["p3"], sr["p4"]
    # right-hand sides: n twist-meters P2-P3, n chord-line meters P2-P4, 1 tip torque
    F = np.zeros((6 * N, 2 * n + 1))
    for k in range(n):
        for col, pb in ((k, p3[k]), (n + k, p4[k])):
            dx = X[p2[k], 0] - X[pb, 0]
            if dx > 0 and not clamped[p2[k]] and not clamped[pb]:
                F[6 * p2[k] + 2, col] += 1.0 / dx
                F[6 * pb + 2, col] -= 1.0 / dx
    full = [i for i, r in enumerate(mesh.rows) if len(r) >= 3]
    tip = max(full, key=lambda i: abs(mesh.stations[i]))
    le, te = mesh.rows[tip][0], mesh.rows[tip][-1]
    Ft = 1.0 / (X[le, 0] - X[te, 0])
    F[6 * le + 2, -1] += Ft
    F[6 * te + 2, -1] -= Ft
    U = np.zeros_like(F)
    U[free] = lu.solve(np.ascontiguousarray(F[free]))
    t3 = time.perf_counter()
    uz = U[2::6]  # (N, 2n+1)

    out = {k: np.full(n, np.nan) for k in ARRAY_KEYS}
    out["n_sign_changes"] = np.zeros(n)
    for k in range(n):
        row = sr["rows"][k]
        xr = X[row, 0]
        c = xr[0] - xr[-1]
        s = (xr[0] - xr) / c
        live = ~clamped[row]
        if np.any(F[:, k]):
            out["x_over_c"][k], out["n_sign_changes"][k] = first_zero(s[live], uz[row, k][live])
            out["twist_per_newton_at_mid_chord"][k] = np.degrees(uz[p3[k], k])
        if np.any(F[:, n + k]):
            out["chord_line_x_over_c"][k], _ = first_zero(s[live], uz[row, n + k][live])
        w = uz[row, -1]
        A = np.column_stack([np.ones_like(xr), xr])
        (a, bb), *_ = np.linalg.lstsq(A, w, rcond=None)
        if abs(bb) * c > 1e-9 * max(np.abs(w).max(), 1e-300):
            out["tip_torque_x_over_c"][k] = (xr[0] - (-a / bb)) / c
        out["tip_torque_zero_x_over_c"][k], _ = first_zero(s[live], w[live])
        ys = abs(float(sr["y_station"][k]))
        xe = _stiffener_crossing(design, ys)
        out["stiffener_x_over_c"][k] = (xr[0] - xe) / c
        out["x_le_w"][k] = xr[0]
        out["row_chord"][k] = c
    out["x_w"] = out["x_le_w"] - out["x_over_c"] * out["row_chord"]
    out["y_w"] = np.asarray(sr["y_station"], float)
    out["chord"] = sr["chord"]
    out["y_center"] = sr["y_center"]
    out["timing_s"] = {"slice": t1 - t0, "factorize": t2 - t1, "solve": t3 - t2,
                       "total": time.perf_counter() - t0}
    return out
