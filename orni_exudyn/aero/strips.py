r"""Aerodynamic strips of a main wing and their kinematics from nodal positions (pure numpy).

Strips (paper Sec. II.C.1, Fig. 4a): ``n_strips`` equal strips along the span (27 by default),
strip k = 1 at the root. Each strip is tied to the mesh row (spanwise station) nearest its
centre (``elastic_axis.strip_rows``, the one rule) and to these nodes of that row:

- P2: the leading-edge node, P3: the node nearest the mid-chord, P4: the trailing-edge node;
- EA: the stiffener node nearest the design's COMPUTED elastic axis on that strip
  (``x_over_c`` of ``orni_exudyn/fem/elastic_axis.py``: where a transverse load gives no Eq.-5
  section twist), for every strip, the outer ones beyond the EA stiffeners included (paper
  Sec. II.C.1: "applied to the structural nodal point nearest to the elastic axis on the
  AST"). Stiffener nodes only: a point force or a force pair on a bare 0.04 mm skin node dents
  the membrane locally (measured: pairs on skin nodes diverge, coupling.py). Where the
  computed axis is undefined: the EA-stiffener node, else the node nearest 25 % chord;
- PAIR: the second node of the force pair that carries the strip couple about EA: P2, unless
  EA is P2 itself (an axis on the leading-edge rod), then the row's other stiffener node
  nearest the axis; a row with no second stiffener node (the tip strips 26-27 of the default
  wing, beyond EA2) has PAIR = EA and its couple is not applied rather than put on a skin
  node (whose force pairs diverge, coupling.py).

The aerodynamic chord is the planform chord at the strip centre and the width is span/n.

Kinematics at time step j from global positions r and velocities v of those nodes (frames as in
AXES.md, global z up; DeLaurier's plunge h is positive DOWN), the rotation A_W and angular
velocity omega_W of the wing's floating frame, and those of the body, A_B and omega_B:

- local pitch (Eq. 5, signed): the paper's aerodynamic-surface transformation (Sec. II.C.1:
  rotated back by the flapping angle kappa, "the aerodynamic surface is parallel to the global
  X_G-Y_G plane") applied to the chord d = r_P2 - r_P3: express d in the wing's floating
  frame W (which carries the body attitude and the flapping rotation) and map it with the
  body rotation alone, e' = A_B A_W^T d, i.e. the chord with the flapping rotation undone;
  then theta_k = atan2(e'_z, e'_x) in the global x-z plane.
  For the longitudinal vehicle this is theta_k = theta_body + tau_k, tau_k the twist of the
  chord about the wing's own span axis: a twist tau on a flapped wing and a level body gives
  theta_k = tau, a pitched rigid plate gives theta_k = theta_body, at any kappa -- both
  equal to the magnitude of the paper's arccos(d . e_X / |d|), with its sign, and smooth.
  Rejected: the arccos itself (it loses the sign, and once the chord has a spanwise
  component it jumps where d_z changes sign) and atan2(d_z, d_x) of the
  flapped chord in the x-z plane (a twist tau about a span axis flapped by kappa has
  tan(theta) = tan(tau) cos(kappa) there: the twist times cos(kappa)).
- camber angle (Eq. 6): theta_c_k, the same angle for the rear half r_P3 - r_P4.
- camber -> zero-lift angle: alpha0_k = 0.818 (theta_c_k - theta_k), positive for a
  trailing-edge-down (positive) camber, as DeLaurier's C_n = 2 pi (alpha' + alpha0 + theta_bar)
  needs it (thin-airfoil theory for a plain flap of 50 % chord, deflection
  delta = theta_c - theta: alpha_L0 = -(pi - th_f + sin th_f)/pi delta, th_f = pi/2, and
  DeLaurier's alpha0 = -alpha_L0).
- plunge velocity (Eq. 7): hdot_k = -(v_P2)_z (the exact nodal velocity instead of the
  paper's backward difference of positions, which it approximates to O(dt)).
- Eq. 8, hdot*_k = hdot_k cos(theta_k - theta_body), is DeLaurier's hdot cos(phi) with
  phi = theta - theta_a, theta_a = theta_body: the MST kernel applies it, so the kernel takes
  the untransformed hdot_k (``hdot``); ``hdot_star`` is returned for diagnostics only.
- pitch rate: theta_dot_k, the exact time derivative of theta_k from the nodal velocities
  and the frames' angular velocities.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from orni_exudyn.fem.elastic_axis import strip_rows
from orni_exudyn.aero.mst import strip_loads


CAMBER_FACTOR = 0.818  # (pi/2 + 1)/pi: zero-lift-angle shift per unit rear-half deflection


@dataclass
class StripSet:
    y_center: np.ndarray     # (n,) spanwise centre in the wing frame (signed like the mesh), m
    chord: np.ndarray        # (n,) m
    width: np.ndarray        # (n,) m
    p2: np.ndarray           # (n,) node index (leading edge)
    p3: np.ndarray           # (n,) node index (mid-chord)
    p4: np.ndarray           # (n,) node index (trailing edge)
    ea: np.ndarray           # (n,) node index (nearest the computed elastic axis)
    pair: np.ndarray         # (n,) node index: second node of the couple's force pair (with ea)
    ea_x_over_c: np.ndarray  # (n,) chordwise position of the ea node (0 = LE, 1 = TE)

    @property
    def n(self) -> int:
        return len(self.chord)

    def nodes(self) -> np.ndarray:
        """All node indices used, (5, n) rows p2, p3, p4, ea, pair."""
        return np.vstack([self.p2, self.p3, self.p4, self.ea, self.pair])


def build_strips(rw, n_strips: int | None = None) -> StripSet:
    """Strips of a (half) main wing; works for a mirrored wing as well (|y| is used)."""
    d = rw.design
    sr = strip_rows(rw.mesh, d, n_strips)
    X = rw.mesh.nodes
    ea_set = set(int(i) for i in rw.mesh.node_sets.get("elastic_axis", []))
    ea_info = getattr(rw, "elastic_axis", None) or {}
    x_axis = np.asarray(ea_info.get("x_w", np.full(len(sr["rows"]), np.nan)), float)
    if len(x_axis) != len(sr["rows"]):
        x_axis = np.full(len(sr["rows"]), np.nan)
    beam_nodes = set(int(i) for i in np.asarray(rw.mesh.beams).ravel())
    ea, pair, xoc = [], [], []
    for k, row in enumerate(sr["rows"]):
        x = X[row, 0]
        xle, xte = x[0], x[-1]
        on_ea = [int(i) for i in row if int(i) in ea_set]
        quarter = int(row[int(np.argmin(np.abs(x - (xle - 0.25 * (xle - xte)))))])
        fallback = on_ea[0] if on_ea else quarter
        on_beam = [j for j, i in enumerate(row) if int(i) in beam_nodes]
        if np.isfinite(x_axis[k]) and on_beam:
            e = int(row[on_beam[int(np.argmin(np.abs(x[on_beam] - x_axis[k])))]])
        else:
            e = fallback
        ea.append(e)
        others = [j for j in on_beam if int(row[j]) != e]
        if e != int(row[0]):
            pair.append(int(row[0]))
        elif others:   # axis on the leading edge: the stiffener node nearest the axis
            xa = x_axis[k] if np.isfinite(x_axis[k]) else x[0]
            pair.append(int(row[others[int(np.argmin(np.abs(x[others] - xa)))]]))
        else:          # no second stiffener node on the row: no pair, the couple is dropped
            pair.append(e)
        xoc.append((xle - X[e, 0]) / (xle - xte))
    return StripSet(y_center=sr["y_center"], chord=sr["chord"], width=sr["width"], p2=sr["p2"],
                    p3=sr["p3"], p4=sr["p4"], ea=np.asarray(ea), pair=np.asarray(pair),
                    ea_x_over_c=np.asarray(xoc))


def cross_rows(a, b) -> np.ndarray:
    """Row-wise cross product of (n,3) arrays (or (3,) with (n,3)): np.cross's result, without
    its axis handling (~5x faster for these small arrays; it runs several times per step)."""
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    ax, ay, az = a[..., 0], a[..., 1], a[..., 2]
    bx, by, bz = b[..., 0], b[..., 1], b[..., 2]
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = ay * bz - az * by
    out[..., 1] = az * bx - ax * bz
    out[..., 2] = ax * by - ay * bx
    return out


def section_angle(d, ddot, A_w, om_w, A_b, om_b):
    """Signed pitch (rad) of the vectors d (n,3) after undoing the flapping rotation (Eq. 5,
    see the module docstring), and its time derivative from ddot (n,3) (None: no rate).

    A_w, om_w: the wing frame's rotation matrices (n,3,3) or (3,3) and angular velocities
    (n,3) or (3,); A_b (3,3), om_b (3,): the body's. All global."""
    d = np.asarray(d, float)
    n = len(d)
    A_w = np.broadcast_to(np.asarray(A_w, float), (n, 3, 3))
    A_b = np.asarray(A_b, float)
    e = np.einsum("nji,nj->ni", A_w, d) @ A_b.T                # A_b A_w^T d
    th = np.arctan2(e[:, 2], e[:, 0])
    if ddot is None:
        return th, None
    om_w = np.broadcast_to(np.asarray(om_w, float), (n, 3))
    dWd = np.einsum("nji,nj->ni", A_w, np.asarray(ddot, float) - cross_rows(om_w, d))
    ed = cross_rows(om_b, e) + dWd @ A_b.T
    return th, (e[:, 0] * ed[:, 2] - e[:, 2] * ed[:, 0]) / (e[:, 0] ** 2 + e[:, 2] ** 2)


def strip_kinematics(r2, r3, r4, v2, v3, theta_body: float, A_w, om_w, A_b, om_b) -> dict:
    """Eqs. 5-8 from global node positions r (n,3), velocities v (n,3) and the rotations and
    angular velocities of the wing frame (per strip or one) and of the body."""
    theta, theta_dot = section_angle(r2 - r3, v2 - v3, A_w, om_w, A_b, om_b)
    theta_c, _ = section_angle(r3 - r4, None, A_w, om_w, A_b, om_b)   # no camber rate needed
    hdot = -np.asarray(v2, float)[:, 2]
    return {"theta": theta, "theta_camber": theta_c,
            "alpha0": CAMBER_FACTOR * (theta_c - theta),
            "theta_dot": theta_dot, "hdot": hdot,
            "hdot_star": hdot * np.cos(theta - theta_body)}


def section_loads(kin: dict, chord, width, U: float, hddot, theta_ddot, theta_bar,
                  theta_body: float, omega: float, params, use_camber: bool = True) -> dict:
    """MST loads of the strips from their kinematics (``strip_kinematics``): the one place
    where the strip kinematics meet the kernel's arguments. The kernel takes the plain plunge
    rate hdot and applies Eq. 8 itself (hdot cos(phi), phi = theta - theta_a with the
    flapping-axis incidence theta_a = theta_body), so Eq. 8 is applied exactly once."""
    return strip_loads(chord, width, U, kin["hdot"], hddot, kin["theta"], kin["theta_dot"],
                       theta_ddot, theta_bar, theta_body, omega, params,
                       alpha0=kin["alpha0"] if use_camber else None)
