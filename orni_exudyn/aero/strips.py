r"""Aerodynamic strips of a main wing and their kinematics from nodal positions (pure numpy).

Strips (paper Sec. II.C.1, Fig. 4a): ``n_strips`` equal strips along the span (27 by default),
strip k = 1 at the root. Each strip is tied to the mesh row (spanwise station) nearest its
centre and to four nodes of that row:

- P2: the leading-edge node, P3: the node nearest the mid-chord, P4: the trailing-edge node;
- EA: the elastic-axis node (the row node on the EA stiffeners nearest the strip centre; the
  node nearest 25 % chord when the design has no elastic-axis stiffeners).

The aerodynamic chord is the planform chord at the strip centre and the width is span/n.

Kinematics at time step j from global positions r and velocities v of those nodes (frames as in
AXES.md, global z up; DeLaurier's plunge h is positive DOWN):

- local pitch (Eq. 5, signed):  theta_k = atan2((r_P2 - r_P3)_z, (r_P2 - r_P3)_x)
- rear-half angle (Eq. 6):      theta_c_k = atan2((r_P3 - r_P4)_z, (r_P3 - r_P4)_x)
- camber -> zero-lift angle:    alpha0_k = 0.818 (theta_k - theta_c_k)   (thin-airfoil theory
  for a plain flap of 50 % chord: d alpha_L0 / d delta = -(pi - th_f + sin th_f)/pi, th_f = pi/2)
- plunge velocity (Eq. 7):      hdot_k = -(v_P2)_z  (the exact nodal velocity instead of the
  paper's backward difference of positions, which it approximates to O(dt))
- transformed plunge (Eq. 8):   hdot*_k = hdot_k cos(theta_k - theta_body)
- pitch rate:                   theta_dot_k = d/dt atan2(...) from the nodal velocities
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..fem.planform import Planform

CAMBER_FACTOR = 0.818  # (pi/2 + 1)/pi: zero-lift-angle shift per unit rear-half deflection


@dataclass
class StripSet:
    y_center: np.ndarray     # (n,) spanwise centre in the wing frame (signed like the mesh), m
    chord: np.ndarray        # (n,) m
    width: np.ndarray        # (n,) m
    p2: np.ndarray           # (n,) node index (leading edge)
    p3: np.ndarray           # (n,) node index (mid-chord)
    p4: np.ndarray           # (n,) node index (trailing edge)
    ea: np.ndarray           # (n,) node index (elastic axis)

    @property
    def n(self) -> int:
        return len(self.chord)

    def nodes(self) -> np.ndarray:
        """All node indices used, (4, n) rows p2, p3, p4, ea."""
        return np.vstack([self.p2, self.p3, self.p4, self.ea])


def build_strips(rw, n_strips: int | None = None) -> StripSet:
    """Strips of a (half) main wing; works for a mirrored wing as well (|y| is used)."""
    d = rw.design
    n = int(n_strips or d.aero["n_strips"])
    pf = Planform.from_design(d)
    X = rw.mesh.nodes
    sign = 1.0 if X[:, 1].sum() >= 0 else -1.0  # mirrored right wing has y <= 0
    b = pf.y_max - max(pf.y_min, 0.0)
    edges = np.linspace(0.0, b, n + 1)
    yc = 0.5 * (edges[:-1] + edges[1:])
    stations = np.abs(np.asarray(rw.mesh.stations))
    ea_set = set(int(i) for i in rw.mesh.node_sets.get("elastic_axis", []))
    p2, p3, p4, ea = [], [], [], []
    for y in yc:
        k = int(np.argmin(np.abs(stations - y)))
        row = np.asarray(rw.mesh.rows[k])
        if len(row) < 3:  # collapsed tip row: use the previous full row
            k = max(i for i in range(len(stations)) if len(rw.mesh.rows[i]) >= 3
                    and stations[i] <= y + 1e-12)
            row = np.asarray(rw.mesh.rows[k])
        x = X[row, 0]
        xle, xte = x[0], x[-1]
        p2.append(row[0])
        p4.append(row[-1])
        p3.append(row[int(np.argmin(np.abs(x - 0.5 * (xle + xte))))])
        on_ea = [i for i in row if int(i) in ea_set]
        if on_ea:
            ea.append(on_ea[0])
        else:
            ea.append(row[int(np.argmin(np.abs(x - (xle - 0.25 * (xle - xte)))))])
    return StripSet(y_center=sign * yc, chord=np.asarray(pf.chord(yc), float),
                    width=np.full(n, b / n), p2=np.asarray(p2), p3=np.asarray(p3),
                    p4=np.asarray(p4), ea=np.asarray(ea))


def strip_kinematics(r2, r3, r4, v2, v3, theta_body: float) -> dict:
    """Eqs. 5-8 from global node positions r (n,3) and velocities v (n,3)."""
    d = r2 - r3
    e = r3 - r4
    theta = np.arctan2(d[:, 2], d[:, 0])
    theta_c = np.arctan2(e[:, 2], e[:, 0])
    dv = v2 - v3
    den = d[:, 0] ** 2 + d[:, 2] ** 2
    theta_dot = (d[:, 0] * dv[:, 2] - d[:, 2] * dv[:, 0]) / den
    hdot = -v2[:, 2]
    return {"theta": theta, "theta_camber": theta_c,
            "alpha0": CAMBER_FACTOR * (theta - theta_c),
            "theta_dot": theta_dot, "hdot": hdot,
            "hdot_star": hdot * np.cos(theta - theta_body)}
