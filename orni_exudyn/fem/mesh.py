"""Wing mesh generation: skin triangles and stiffener beams sharing nodes.

Algorithm (all in the wing reference frame, z_W = 0, flat wing):

1. Spanwise *stations* y_i: the planform ends, every stiffener vertex, every crossing of two
   stiffeners, every interface point (and the ends of interface segments along a station),
   y = 0 of a symmetric planform, and uniform fill-in stations of spacing <= h (``_stations``).
2. Each station is a chordwise *row* of nodes from the leading edge (index 0) to the trailing
   edge (last). The row contains, as forced nodes, the points where stiffeners cross the station;
   the gaps between forced nodes are filled with nodes of spacing <= h. A row whose chord is
   zero (elliptic or triangular tip) collapses to one node (``_rows``).
3. The band between two rows is split at the stiffener edges that cross it (so every stiffener
   segment is a mesh edge) and each sub-band is triangulated by marching along both rows,
   always closing the shorter diagonal (``_bands``).
4. Stiffeners become chains of 2-node beams along those edges; they share the skin nodes
   (``_stiffener_beams``).

Node sets (``_node_sets``): the interface sets of the design, ``leading_edge`` /
``trailing_edge`` (one node per station, root to tip), ``elastic_axis`` (nodes of the stiffeners
named in ``aero.elastic_axis``, sorted by y) and one set per stiffener (``stiffener:NAME``).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from orni_exudyn.errors import DesignError
from orni_exudyn.fem.planform import Planform

_EPS = 1e-9


@dataclass
class Mesh:
    nodes: np.ndarray                    # (N, 3) wing-reference coordinates, m
    triangles: np.ndarray                # (T, 3) node indices, counter-clockwise about +z_W
    beams: np.ndarray                    # (B, 2) node indices
    beam_stiffener: np.ndarray           # (B,) index into design.stiffeners
    node_sets: dict[str, np.ndarray]     # name -> node indices
    stations: np.ndarray                 # (S,) spanwise station y
    rows: list[np.ndarray] = field(default_factory=list)  # per station: node indices LE->TE

    @property
    def n_nodes(self) -> int:
        return len(self.nodes)

    @property
    def n_elements(self) -> int:
        return len(self.triangles) + len(self.beams)


def nodal_areas_normals(X, T) -> tuple[np.ndarray, np.ndarray]:
    """Per node of the triangles T (k, 3) on the nodes X (N, 3): the lumped area a_n (a third of
    each adjacent triangle) and the unit normal n_n (the area-weighted triangle normals; zero
    for a node on no triangle)."""
    X = np.asarray(X, float)
    T = np.asarray(T, int)
    cr = np.cross(X[T[:, 1]] - X[T[:, 0]], X[T[:, 2]] - X[T[:, 0]])   # 2 A n per triangle
    a3 = np.linalg.norm(cr, axis=1) / 6.0
    a, nrm = np.zeros(len(X)), np.zeros((len(X), 3))
    for k in range(3):
        np.add.at(a, T[:, k], a3)
        np.add.at(nrm, T[:, k], cr)
    ln = np.linalg.norm(nrm, axis=1)
    nrm[ln > 0] /= ln[ln > 0, None]
    return a, nrm


def _segments(stiffeners):
    segs = []  # (stiffener index, p0, p1)
    for si, s in enumerate(stiffeners):
        pts = np.asarray(s["points"], float)
        for a, b in zip(pts[:-1], pts[1:]):
            if np.hypot(*(b - a)) > _EPS:
                segs.append((si, a, b))
    return segs


def _seg_intersection(a0, a1, b0, b1):
    d1, d2 = a1 - a0, b1 - b0
    den = d1[0] * d2[1] - d1[1] * d2[0]
    if abs(den) < 1e-14:
        return None
    r = b0 - a0
    t = (r[0] * d2[1] - r[1] * d2[0]) / den
    u = (r[0] * d1[1] - r[1] * d1[0]) / den
    if -1e-9 <= t <= 1 + 1e-9 and -1e-9 <= u <= 1 + 1e-9:
        return a0 + t * d1
    return None


def _fill(a: float, b: float, h: float) -> np.ndarray:
    """Points strictly between a and b with spacing <= h."""
    n = max(int(np.ceil((b - a) / h - 1e-9)), 1)
    return np.linspace(a, b, n + 1)[1:-1]


def _interface_points(interfaces) -> list[tuple]:
    """Interface geometry that must coincide with nodes: points, and the ends of segments
    that lie along a station (so a clamp length does not depend on the mesh size)."""
    if_pts = []
    for it in interfaces:
        if it["point"] is not None:
            if_pts.append(tuple(it["point"]))
        else:
            a, b = it["segment"]
            if abs(a[1] - b[1]) < _EPS:
                if_pts += [tuple(a), tuple(b)]
    return if_pts


def _stations(pf, segs, if_pts, h) -> np.ndarray:
    """Step 1: the spanwise stations y_i (forced ones, filled to spacing <= h)."""
    forced = [pf.y_min, pf.y_max]
    if pf.symmetric:
        forced.append(0.0)
    for _, a, b in segs:
        forced += [a[1], b[1]]
    forced += [p[1] for p in if_pts]
    for i in range(len(segs)):
        for j in range(i + 1, len(segs)):
            p = _seg_intersection(segs[i][1], segs[i][2], segs[j][1], segs[j][2])
            if p is not None:
                forced.append(p[1])
    forced = np.unique(np.round(np.clip(forced, pf.y_min, pf.y_max), 12))
    st = [forced[0]]
    for a, b in zip(forced[:-1], forced[1:]):
        st += list(_fill(a, b, h)) + [b]
    return np.asarray(st)


def _row_forced(y, xl, xt, segs, if_pts):
    """The forced chordwise positions x on station y and their owners (segment index, kind):
    ``"x"`` a segment crossing the station, ``"row"`` a segment along it, ``"interface"``."""
    xs_forced = []
    owners = []
    for g, (_, a, b) in enumerate(segs):
        ylo, yhi = min(a[1], b[1]), max(a[1], b[1])
        if y < ylo - _EPS or y > yhi + _EPS:
            continue
        if abs(b[1] - a[1]) < _EPS:  # segment along this row
            xs_forced += [a[0], b[0]]
            owners += [(g, "row")] * 2
        else:
            t = (y - a[1]) / (b[1] - a[1])
            xs_forced.append(a[0] + t * (b[0] - a[0]))
            owners.append((g, "x"))
    for px, py in if_pts:
        if abs(py - y) < _EPS and xt - _EPS <= px <= xl + _EPS:
            xs_forced.append(px)
            owners.append((-1, "interface"))
    return xs_forced, owners


def _row_positions(xs_forced, xl, xt, h) -> list:
    """The node x of one row, LE (largest x) first: the forced points and the LE/TE, merged
    when closer than 1e-6 m, with the gaps filled to spacing <= h."""
    xf = np.clip(np.asarray(xs_forced + [xl, xt]), xt, xl)
    xf = np.unique(np.round(xf, 12))[::-1]  # LE (largest x) first
    # drop forced points closer than 1e-6 m to another (merge)
    keep = [xf[0]]
    for x in xf[1:]:
        if keep[-1] - x > 1e-6:
            keep.append(x)
    xf = np.asarray(keep)
    xs = [xf[0]]
    for a, b in zip(xf[:-1], xf[1:]):
        xs += list(_fill(b, a, h)[::-1]) + [b]
    return xs


def _rows(pf, stations, segs, if_pts, h):
    """Step 2: one chordwise row of nodes per station (LE -> TE; one node at a collapsed
    tip). Returns the node xy (N, 2), the rows and ``crossing``: (segment index, station
    index) -> the node where that segment crosses the station."""
    nodes: list[tuple[float, float]] = []
    rows: list[np.ndarray] = []
    crossing: dict[tuple[int, int], int] = {}
    for k, y in enumerate(stations):
        xl, xt = float(pf.x_le(y)), float(pf.x_te(y))
        xs_forced, owners = _row_forced(y, xl, xt, segs, if_pts)
        if xl - xt < 1e-7:  # collapsed tip
            idx = len(nodes)
            nodes.append((xl, y))
            rows.append(np.array([idx]))
            for g, kind in owners:
                if kind == "x":
                    crossing[(g, k)] = idx
            continue
        xs = _row_positions(xs_forced, xl, xt, h)
        base = len(nodes)
        nodes += [(x, y) for x in xs]
        row = np.arange(base, base + len(xs))
        rows.append(row)
        xs_arr = np.asarray(xs)
        for (g, kind), x in zip(owners, xs_forced):
            if kind == "x":
                crossing[(g, k)] = int(row[np.argmin(np.abs(xs_arr - x))])
    return np.asarray(nodes), rows, crossing


def _band_constraints(A, B, k, n_segs, crossing) -> list[tuple[int, int]]:
    """The (index in row A, index in row B) pairs band k must have as edges: its LE and TE
    ends and every stiffener segment crossing it; sorted."""
    cons = {(0, 0), (len(A) - 1, len(B) - 1)}
    for g in range(n_segs):
        if (g, k) in crossing and (g, k + 1) in crossing:
            ia = int(np.where(A == crossing[(g, k)])[0][0])
            ib = int(np.where(B == crossing[(g, k + 1)])[0][0])
            cons.add((ia, ib))
    return sorted(cons)


def _march(A, B, i, j, ia1, ib1, xy, tris: list) -> None:
    """Triangulate the sub-band from edge (A[i], B[j]) to edge (A[ia1], B[ib1]) by marching
    along both rows, always closing the shorter diagonal; appends to ``tris``."""
    while i < ia1 or j < ib1:
        if i == ia1:
            t = (A[i], B[j + 1], B[j]); j += 1
        elif j == ib1:
            t = (A[i], A[i + 1], B[j]); i += 1
        else:
            dA = np.hypot(*(xy[A[i + 1]] - xy[B[j]]))
            dB = np.hypot(*(xy[A[i]] - xy[B[j + 1]]))
            if dA <= dB:
                t = (A[i], A[i + 1], B[j]); i += 1
            else:
                t = (A[i], B[j + 1], B[j]); j += 1
        tris.append(t)


def _orient(tris: np.ndarray, xy) -> np.ndarray:
    """The triangles without the degenerate ones, all counter-clockwise about +z_W."""
    p0, p1, p2 = xy[tris[:, 0]], xy[tris[:, 1]], xy[tris[:, 2]]
    area2 = (p1[:, 0] - p0[:, 0]) * (p2[:, 1] - p0[:, 1]) - (p1[:, 1] - p0[:, 1]) * (p2[:, 0] - p0[:, 0])
    tris = tris[np.abs(area2) > 1e-14]
    area2 = area2[np.abs(area2) > 1e-14]
    flip = area2 < 0
    tris[flip] = tris[flip][:, [0, 2, 1]]
    return tris


def _bands(stations, rows, crossing, n_segs, xy, source) -> np.ndarray:
    """Step 3: the skin triangles of every band between two rows, split at the stiffener
    edges that cross it."""
    tris = []
    for k in range(len(stations) - 1):
        A, B = rows[k], rows[k + 1]
        cons = _band_constraints(A, B, k, n_segs, crossing)
        for (ia0, ib0), (ia1, ib1) in zip(cons[:-1], cons[1:]):
            if ib1 < ib0:
                raise DesignError(
                    f"stiffeners cross between stations y = {stations[k]:.4g} and "
                    f"{stations[k + 1]:.4g} m in a way the mesher cannot follow", "stiffeners",
                    source)
            _march(A, B, ia0, ib0, ia1, ib1, xy, tris)
    return _orient(np.asarray(tris, dtype=np.int64), xy)


def _stiffener_chain(g, a, b, stations, rows, crossing, xy) -> list:
    """The nodes of segment g (from a to b), in order: along its row, or its crossings."""
    if abs(b[1] - a[1]) < _EPS:
        k = int(np.argmin(np.abs(stations - a[1])))
        row = rows[k]
        xr = xy[row, 0]
        lo, hi = sorted((a[0], b[0]))
        return list(row[(xr >= lo - 1e-6) & (xr <= hi + 1e-6)])
    ks = [k for k in range(len(stations)) if (g, k) in crossing]
    return [crossing[(g, k)] for k in ks]


def _stiffener_beams(segs, stations, rows, crossing, xy):
    """Step 4: 2-node beams along the stiffener edges. Returns the beams (B, 2), their
    stiffener index (B,) and stiffener index -> its nodes (with repeats)."""
    beams, owner = [], []
    stiff_nodes: dict[int, list[int]] = {}
    for g, (si, a, b) in enumerate(segs):
        chain = _stiffener_chain(g, a, b, stations, rows, crossing, xy)
        for n0, n1 in zip(chain[:-1], chain[1:]):
            if n0 != n1:
                beams.append((n0, n1)); owner.append(si)
        stiff_nodes.setdefault(si, []).extend(chain)
    beams_arr = np.asarray(beams, dtype=np.int64).reshape(-1, 2)
    owner_arr = np.asarray(owner, dtype=np.int64)
    return beams_arr, owner_arr, stiff_nodes


def _interface_set(it, xy, source) -> np.ndarray:
    """The nodes an interface selects (within its radius / tolerance); DesignError if none."""
    if it["point"] is not None:
        d = np.hypot(*(xy - np.asarray(it["point"])).T)
        sel = np.where(d <= it["radius"] + 1e-12)[0]
    else:
        a, b = (np.asarray(q) for q in it["segment"])
        ab = b - a
        t = np.clip(((xy - a) @ ab) / max(ab @ ab, 1e-30), 0, 1)
        d = np.hypot(*(a + t[:, None] * ab - xy).T)
        sel = np.where(d <= it["tolerance"] + 1e-12)[0]
    if len(sel) == 0:
        raise DesignError("selects no mesh node (enlarge radius/tolerance or refine mesh)",
                          f"interfaces.{it['name']}", source)
    return sel


def _sorted_by_y(ns, xy) -> np.ndarray:
    """The distinct nodes of ``ns`` sorted by y (stable)."""
    ns = np.unique(ns)
    return ns[np.argsort(xy[ns, 1], kind="stable")]


def _node_sets(design, xy, rows, stiff_nodes) -> dict[str, np.ndarray]:
    """The node sets (module docstring): interfaces, edges, stiffeners, elastic axis."""
    sets: dict[str, np.ndarray] = {}
    for it in design.interfaces:
        sets[it["name"]] = _interface_set(it, xy, design.source)
    sets["leading_edge"] = np.array([r[0] for r in rows])
    sets["trailing_edge"] = np.array([r[-1] for r in rows])
    names = [s["name"] for s in design.stiffeners]
    for si, ns in stiff_nodes.items():
        sets[f"stiffener:{names[si]}"] = _sorted_by_y(ns, xy)
    ea = [n for s in design.aero["elastic_axis"] for n in sets.get(f"stiffener:{s}", [])]
    if ea:
        sets["elastic_axis"] = _sorted_by_y(ea, xy)
    return sets


def generate_mesh(design) -> Mesh:
    """The skin-and-stiffener mesh of a design (algorithm: module docstring)."""
    pf = Planform.from_design(design)
    h = design.mesh["size"]
    if h > 0.5 * (pf.y_max - pf.y_min) or h > pf.root_chord:
        raise DesignError(f"mesh size {h:g} m is larger than the wing itself", "mesh.size",
                          design.source)
    segs = _segments(design.stiffeners)
    if_pts = _interface_points(design.interfaces)
    stations = _stations(pf, segs, if_pts, h)                              # 1. stations
    xy, rows, crossing = _rows(pf, stations, segs, if_pts, h)              # 2. rows
    tris = _bands(stations, rows, crossing, len(segs), xy, design.source)  # 3. bands
    beams, owner, stiff = _stiffener_beams(segs, stations, rows, crossing, xy)  # 4. beams
    sets = _node_sets(design, xy, rows, stiff)
    nodes3 = np.column_stack([xy, np.zeros(len(xy))])
    return Mesh(nodes=nodes3, triangles=tris, beams=beams, beam_stiffener=owner,
                node_sets=sets, stations=stations, rows=rows)
