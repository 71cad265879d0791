r"""The per-step coupling kernel (paper Sec. II.D): body states in, body loads out.

Pure numpy, no Exudyn objects: ``coupling.py`` is the thin Exudyn shell around it (one bulk
state read, one write per load). One call of :func:`coupling_step` does, for the state at the
start of a step (frames in AXES.md, global z up):

1. the strip nodes of both main wings in their floating frames W, X__W = x__W + Psi q, and
   the strip kinematics of Eqs. 5-8 (``aero/strips.py`` states them) from these LOCAL
   vectors: the chord d__G = A_W d__W, so Eq. 5's A_B A_W^T d__G is A_B d__W, and its rate's
   elastic part A_W^T (d_dot__G - omega_W x d__G) is Psi_d q_dot (exact, no global node
   velocities needed);
2. the running mean pitch over the last flapping period and the strip accelerations by a
   backward difference (order 1) or BDF2 (order 2) of the rigid (floating-frame) rates;
3. the MST strip loads (``aero/mst.py``) and the tail loads (``aero/tail.py``);
4. the strip force F at the elastic-axis node and the strip couple about it as a force pair
   +f_p on the PAIR node and -f_p on the EA node (``aero/strips.py``);
5. per body the resultant force, its torque about the frame origin and the modal loads
   Q = Psi^T A^T f, summed directly over the strips (the nodal forces are never formed unless
   asked for), and the fuselage parasite drag.

The loads are returned as one flat vector (:class:`LoadLayout`), so that the load predictor of
the loose coupling (``coupling.extrapolate_to_step_end``) is one vector operation. The first
release's hook (global node reconstruction, one body at a time) is kept in
``tests/test_coupling_kernel.py`` as the independent reference: both give the same loads to
1e-9 on recorded states.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from orni_exudyn.aero.mst import MSTParams, strip_loads
from orni_exudyn.aero.strips import CAMBER_FACTOR, StripSet, cross_rows
from orni_exudyn.aero.tail import TailParams, tail_loads

#: first-release defects put back on purpose, for the ablation study only
#: (``studies/wing_regime.py defects``): "eq5_xz" (pitch = atan2 of the flapped chord in the
#: x-z plane), "camber_sign" (alpha0 with the wrong sign), "eq8_twice" (the plunge rate
#: multiplied by cos(phi) before the MST kernel does it again). Empty in every real run.
DEFECTS: set = set()

#: strip node roles, in the order of ``StripSet.nodes()``
ROLES = ("p2", "p3", "p4", "ea", "pair")
P2, P3, P4, EA, PAIR = range(5)


class KernelDivergence(ValueError):
    """The coupled solution left the range the strip theory can describe (a divergence)."""


@dataclass
class LoadLayout:
    """Slices of the flat load vector: per body (left, right, tail) force F__G (3), torque
    T__G about the body's floating-frame origin (3), modal loads Q (m); then the fuselage
    parasite drag force at the CG (3)."""
    m_wing: int
    m_tail: int

    def slices(self, body: str) -> tuple[slice, slice, slice]:
        m = self.m_wing
        o = {"left": 0, "right": 6 + m, "tail": 12 + 2 * m}[body]
        mb = self.m_tail if body == "tail" else m
        return slice(o, o + 3), slice(o + 3, o + 6), slice(o + 6, o + 6 + mb)

    @property
    def drag(self) -> slice:
        o = 18 + 2 * self.m_wing + self.m_tail
        return slice(o, o + 3)

    @property
    def size(self) -> int:
        return 21 + 2 * self.m_wing + self.m_tail


@dataclass
class KernelGeometry:
    """Constants of the coupled model, built once (:func:`build_geometry`)."""
    n: int                   # strips per wing
    x__W: np.ndarray         # (2, 5, n, 3) undeformed strip nodes (roles ROLES), wing frames
    psi: np.ndarray          # (2, 15 n, m) their mode rows, rows (role, strip, xyz)
    psi_rate: np.ndarray     # (2, 6 n, m) mode rows of p2 and of the chord p2 - p3
    chord: np.ndarray        # (2n,) strip chords (left then right)
    width: np.ndarray        # (2n,) strip widths
    d0__W: np.ndarray        # (2n, 3) undeformed chord p2 - p3 in the wing frames
    has_pair: np.ndarray     # (2n,) bool: the strip's couple has a second node (PAIR != EA)
    tail_x_cp__T: np.ndarray  # (3,) tail load point (quarter chord of the MAC), tail frame
    tail_psi_cp: np.ndarray  # (3, m_tail) mode rows of that point (area-weighted)
    tail_lx: float           # tail arm for the pitch-rate induced angle (tail.py)
    fuselage_drag_area: float  # m^2
    max_elastic: float       # elastic displacement beyond which the solution diverged (m)
    layout: LoadLayout
    #: the right wing's state is the left's mirror image (a half vehicle): the compiled kernel
    #: evaluates the left wing only and mirrors it (the numpy reference evaluates both)
    mirrored: bool = False


def build_geometry(strips: tuple[StripSet, StripSet], x_nodes: tuple, psi_nodes: tuple,
                   tail_x_cp__T, tail_psi_cp, tail_lx: float, fuselage_drag_area: float,
                   max_elastic: float) -> KernelGeometry:
    """Kernel constants from the two wings' strips (left, right), their mesh node positions
    x_nodes (N, 3) and translational mode rows psi_nodes (N, 3, m) in the wing frames, and
    the tail's load point."""
    n = strips[0].n
    x_w, psi_w, psi_r = [], [], []
    for s, X, P in zip(strips, x_nodes, psi_nodes):
        idx = s.nodes()                                    # (5, n)
        x_w.append(np.asarray(X, float)[idx])              # (5, n, 3)
        ps = np.asarray(P, float)[idx]                     # (5, n, 3, m)
        psi_w.append(ps.reshape(15 * n, -1))
        psi_r.append(np.concatenate([ps[P2], ps[P2] - ps[P3]]).reshape(6 * n, -1))
    x__W = np.stack(x_w)
    tail_psi_cp = np.asarray(tail_psi_cp, float)
    return KernelGeometry(
        n=n, x__W=x__W, psi=np.stack(psi_w), psi_rate=np.stack(psi_r),
        chord=np.concatenate([s.chord for s in strips]).astype(float),
        width=np.concatenate([s.width for s in strips]).astype(float),
        d0__W=(x__W[:, P2] - x__W[:, P3]).reshape(2 * n, 3),
        has_pair=np.concatenate([s.pair != s.ea for s in strips]),
        tail_x_cp__T=np.asarray(tail_x_cp__T, float), tail_psi_cp=tail_psi_cp,
        tail_lx=float(tail_lx), fuselage_drag_area=float(fuselage_drag_area),
        max_elastic=float(max_elastic),
        layout=LoadLayout(m_wing=psi_w[0].shape[1], m_tail=tail_psi_cp.shape[1]))


@dataclass
class KernelState:
    """The state at the start of a step, global frame G. Wings stacked (left, right)."""
    r_B__G: np.ndarray          # (3,) CG position
    A_GB: np.ndarray         # (3, 3) body rotation
    v_B__G: np.ndarray          # (3,) CG velocity
    om_B__G: np.ndarray         # (3,) body angular velocity
    r_W__G: np.ndarray          # (2, 3) wing frame origins
    A_GW: np.ndarray         # (2, 3, 3) wing frame rotations
    v_W__G: np.ndarray          # (2, 3) wing frame origin velocities
    om_W__G: np.ndarray         # (2, 3) wing frame angular velocities
    q_W: np.ndarray          # (2, m) wing modal coordinates
    qd_W: np.ndarray         # (2, m) their rates
    r_T__G: np.ndarray          # (3,) tail frame origin
    A_GT: np.ndarray         # (3, 3) tail frame rotation
    q_T: np.ndarray          # (m_tail,) tail modal coordinates
    tail_angle: float        # delta_e (rad), trailing edge up +
    tail_angle_rate: float   # its rate (rad/s)


@dataclass
class KernelMemory:
    """What the kernel remembers between steps (updated in place by :func:`coupling_step`):
    one flapping period of strip pitch angles (a ring buffer for the running mean) and the
    strip rates of the last two states (the backward-difference accelerations)."""
    theta_hist: np.ndarray | None = None   # (n_hist, 2n)
    hist_sum: np.ndarray | None = None
    hist_i: int = 0
    prev: np.ndarray | None = None         # rates of the previous state (4n,)
    prev2: np.ndarray | None = None        # ... and of the one before
    diffs: tuple | None = None             # (r_n - r_n-1, r_n-1 - r_n-2) of the last step
    restart_diffs: tuple | None = None     # after a restart: rebuild prev, prev2 from these


def prepare_memory(mem: KernelMemory, th: np.ndarray, rates: np.ndarray, frequency_hz: float,
                   dt: float) -> int:
    """Before the memory update of a step (both kernels): a first step (or another period
    length) fills one period of pitch history with the current angles and takes the current
    rates as the previous ones; after a restart from a stored state (orbit.py) the previous
    rates are rebuilt from the stored differences. Returns the samples per period."""
    f = frequency_hz
    n_hist = max(int(round(1.0 / (f * dt))), 1) if f > 0 else 1
    if mem.theta_hist is None or mem.theta_hist.shape[0] != n_hist:
        mem.theta_hist = np.repeat(th[None, :], n_hist, axis=0)
        mem.hist_sum = mem.theta_hist.sum(0)
        mem.hist_i = 0
        mem.prev = rates.copy()
    if mem.restart_diffs is not None:
        # the stored differences are those of the last step before the stored state,
        # d1 = r_n-1 - r_n-2 and d2 = r_n-2 - r_n-3; the state's own r_n - r_n-1 is their
        # linear extrapolation 2 d1 - d2 (error O(dt^3) in the rates, O(dt^2) in the BDF2
        # acceleration; d1 alone, O(dt) -- a kick of ~1e-4 m/s per restart at 12 Hz)
        d1, d2 = mem.restart_diffs
        d0 = d1 if d2 is None else 2.0 * d1 - d2
        mem.prev = rates - d0
        mem.prev2 = None if d2 is None else mem.prev - d1
        mem.restart_diffs = None
    return n_hist


def backward_acceleration(rates, prev, prev2, dt: float, order: int) -> np.ndarray:
    """Strip accelerations from the rates of the current and previous states: order 1 the
    first-order backward difference, order 2 the second-order one (BDF2) once two previous
    rates exist."""
    if order == 2 and prev2 is not None:
        return (3.0 * rates - 4.0 * prev + prev2) / (2.0 * dt)
    return (rates - prev) / dt


def _angle_rate(e: np.ndarray, ed: np.ndarray) -> np.ndarray:
    """d/dt atan2(e_z, e_x) of rows e with rates ed."""
    return (e[:, 0] * ed[:, 2] - e[:, 2] * ed[:, 0]) / (e[:, 0] ** 2 + e[:, 2] ** 2)


def _with_defects(g, s, d__W, dd__W, c__W, th, th_dot, alpha0):
    """The ablation study's defects of pitch and camber (DEFECTS; never in a real run)."""
    n = g.n
    if "eq5_xz" in DEFECTS:   # the flapped chord in global x-z, rate from the global velocity
        d_G = np.einsum("wij,wnj->wni", s.A_GW, d__W.reshape(2, n, 3)).reshape(2 * n, 3)
        om = np.repeat(s.om_W__G, n, axis=0)
        dd_G = cross_rows(om, d_G) + np.einsum("wij,wnj->wni", s.A_GW,
                                                dd__W.reshape(2, n, 3)).reshape(2 * n, 3)
        th = np.arctan2(d_G[:, 2], d_G[:, 0])
        th_dot = _angle_rate(d_G, dd_G)
        c_G = np.einsum("wij,wnj->wni", s.A_GW, c__W.reshape(2, n, 3)).reshape(2 * n, 3)
        alpha0 = CAMBER_FACTOR * (np.arctan2(c_G[:, 2], c_G[:, 0]) - th)
    if "camber_sign" in DEFECTS:
        alpha0 = -alpha0
    return th, th_dot, alpha0


def _strip_kinematics(g: KernelGeometry, s: KernelState) -> tuple:
    """Step 1: the strip nodes in the wing frames (elastic part first), the strip kinematics
    of Eqs. 5-7 from the local vectors and the global offsets of P2, EA and PAIR from the wing
    origins. Returns (th, th_dot, alpha0, hdot, xa, x0_p2)."""
    n = g.n
    A_GB, om_B__G = s.A_GB, s.om_B__G
    u__W = np.matmul(g.psi, s.q_W[:, :, None]).reshape(2, 5, n, 3)
    el = float(np.sqrt((u__W * u__W).sum(-1)).max())
    if el > g.max_elastic:
        raise KernelDivergence(
            f"elastic displacement {el:.3g} m of a main wing exceeds half its span: "
            "the coupled solution diverged")
    X__W = g.x__W + u__W                                       # (2, 5, n, 3)
    ud__W = np.matmul(g.psi_rate, s.qd_W[:, :, None]).reshape(2, 2, n, 3)
    d__W = (X__W[:, P2] - X__W[:, P3]).reshape(2 * n, 3)
    dd__W = ud__W[:, 1].reshape(2 * n, 3)
    c__W = (X__W[:, P3] - X__W[:, P4]).reshape(2 * n, 3)
    # Eq. 5: e = A_B A_W^T d__G = A_B d__W
    e = d__W @ A_GB.T
    ed = cross_rows(om_B__G, e) + dd__W @ A_GB.T
    th = np.arctan2(e[:, 2], e[:, 0])
    th_dot = _angle_rate(e, ed)
    ec = c__W @ A_GB.T
    alpha0 = CAMBER_FACTOR * (np.arctan2(ec[:, 2], ec[:, 0]) - th)
    if DEFECTS:
        th, th_dot, alpha0 = _with_defects(g, s, d__W, dd__W, c__W, th, th_dot, alpha0)
    # global offsets of p2, ea, pair from the wing origins, and the p2 velocity (Eq. 7)
    xa = np.matmul(X__W[:, (P2, EA, PAIR)].reshape(2, 3 * n, 3),
                   s.A_GW.transpose(0, 2, 1)).reshape(2, 3, n, 3)
    x0_p2 = np.matmul(g.x__W[:, P2], s.A_GW.transpose(0, 2, 1))          # (2, n, 3) rigid
    om_W__G = s.om_W__G[:, None, :]
    v2z = (s.v_W__G[:, None, 2] + (om_W__G[..., 0] * xa[:, 0, :, 1] - om_W__G[..., 1] * xa[:, 0, :, 0])
           + np.matmul(ud__W[:, 0], s.A_GW.transpose(0, 2, 1))[..., 2])
    hdot = -v2z.reshape(2 * n)
    return th, th_dot, alpha0, hdot, xa, x0_p2


def _rigid_rates_memory(g: KernelGeometry, s: KernelState, mem: KernelMemory, th, x0_p2,
                        dt: float, frequency_hz: float, order: int) -> tuple:
    """Step 2: the rigid (floating-frame) strip rates, the running mean pitch over the last
    period and the backward-difference accelerations (``mem`` updated in place). The
    apparent-mass accelerations use the rigid rates only (a lagged apparent-mass load on the
    elastic modes, as large as the membrane's own mass, is unstable: coupling.py). Returns
    (theta_bar, acc)."""
    n = g.n
    A_GB, om_B__G = s.A_GB, s.om_B__G
    om_W__G = s.om_W__G[:, None, :]
    e0 = g.d0__W @ A_GB.T
    thd0 = _angle_rate(e0, cross_rows(om_B__G, e0))
    w2z = s.v_W__G[:, None, 2] + (om_W__G[..., 0] * x0_p2[..., 1] - om_W__G[..., 1] * x0_p2[..., 0])
    rates = np.concatenate([-w2z.reshape(2 * n), thd0])
    n_hist = prepare_memory(mem, th, rates, frequency_hz, dt)
    j = mem.hist_i % n_hist
    mem.hist_sum += th - mem.theta_hist[j]
    mem.theta_hist[j] = th
    mem.hist_i += 1
    theta_bar = mem.hist_sum / n_hist
    acc = backward_acceleration(rates, mem.prev, mem.prev2, dt, order)
    mem.diffs = (rates - mem.prev, None if mem.prev2 is None else mem.prev - mem.prev2)
    mem.prev2, mem.prev = mem.prev, rates
    return theta_bar, acc


def _strip_forces(g: KernelGeometry, th, out: dict, xa, use_moment: bool) -> tuple:
    """Step 4: the strip force F at EA (global) and the strip couple about EA as a force pair
    +fp on PAIR and -fp on EA. Returns (F, fp, r2, rea, rpr)."""
    n = g.n
    N, Fx = out["N"], out["Fx"]
    ct, st_ = np.cos(th), np.sin(th)
    F = np.zeros((2 * n, 3))
    F[:, 0] = Fx * ct - N * st_
    F[:, 2] = Fx * st_ + N * ct
    r2 = xa[:, 0].reshape(2 * n, 3)
    rea = xa[:, 1].reshape(2 * n, 3)
    rpr = xa[:, 2].reshape(2 * n, 3)
    if use_moment:
        C = cross_rows(r2 - rea, F)
        C[:, 1] -= out["M_le"]           # nose-up about -y_G
        # no second node (PAIR = EA, the tip strips beyond the EA stiffeners): fp = 0, decided
        # by the topology, not by |dpair| > 0 (the rows of one node may differ by rounding in
        # a blocked matrix product, and 1/|dpair|^2 would blow that up)
        dpair = np.where(g.has_pair[:, None], rpr - rea, 1.0)
        d2 = (dpair * dpair).sum(1)
        fp = cross_rows(C, dpair) / d2[:, None]
        fp[~g.has_pair] = 0.0
    else:
        fp = np.zeros_like(F)
    return F, fp, r2, rea, rpr


def _body_loads(g: KernelGeometry, s: KernelState, F, fp, rea, rpr, U: float, theta_b: float,
                mst: MSTParams, tail: TailParams) -> tuple:
    """Step 5: per body the resultant force, its torque about the frame origin and the modal
    loads (summed over the strips), the tail loads and the fuselage parasite drag. Returns
    (L, mom, Ft, Fd, tl, x_cp): the flat load vector, the air loads' moment about the CG (G),
    the tail force, the drag force, the tail's ``tail_loads`` output and its load point."""
    n = g.n
    A_GB, om_B__G = s.A_GB, s.om_B__G
    lay = g.layout
    L = np.zeros(lay.size)
    f_ea = (F - fp).reshape(2, n, 3)
    f_pr = fp.reshape(2, n, 3)
    F2 = F.reshape(2, n, 3)
    T_W = (cross_rows(rea.reshape(2, n, 3), f_ea) + cross_rows(rpr.reshape(2, n, 3), f_pr)).sum(1)
    mom = np.zeros(3)
    for w, key in enumerate(("left", "right")):
        sF, sT, sQ = lay.slices(key)
        A = s.A_GW[w]
        # Q = sum_k Psi_k^T A^T f_k over the EA and PAIR nodes
        fl = np.concatenate([f_ea[w] @ A, f_pr[w] @ A]).reshape(-1)        # (2n*3,)
        psi_w = g.psi[w].reshape(5, 3 * n, -1)
        Q = fl[:3 * n] @ psi_w[EA] + fl[3 * n:] @ psi_w[PAIR]
        Fw = F2[w].sum(0)
        L[sF], L[sT], L[sQ] = Fw, T_W[w], Q
        mom += T_W[w] + cross_rows(s.r_W__G[w] - s.r_B__G, Fw)
    # tail (aero/tail.py): resultant at the quarter chord of the tail's MAC
    w_down__G = -float(s.v_B__G[2])
    q_rate = -(A_GB.T @ om_B__G)[1]
    tl = tail_loads(U, w_down__G, q_rate, theta_b, s.tail_angle, s.tail_angle_rate, g.tail_lx, tail)
    x_cp = s.A_GT @ (g.tail_x_cp__T + g.tail_psi_cp @ s.q_T)           # from the tail origin
    Ft = np.zeros(3)
    Ft[0], Ft[2] = tl["F_xz"]
    sF, sT, sQ = lay.slices("tail")
    L[sF], L[sT], L[sQ] = Ft, cross_rows(x_cp, Ft), g.tail_psi_cp.T @ (s.A_GT.T @ Ft)
    mom += cross_rows(s.r_T__G + x_cp - s.r_B__G, Ft)
    # fuselage parasite drag at the CG, against the CG velocity (no moment about the CG)
    # (the vehicle's air density: the strip theory's, which the vehicle file sets for both)
    Fd = -0.5 * mst.rho * g.fuselage_drag_area * float(np.linalg.norm(s.v_B__G)) * s.v_B__G
    L[lay.drag] = Fd
    return L, mom, Ft, Fd, tl, x_cp


def coupling_step(g: KernelGeometry, s: KernelState, mem: KernelMemory, dt: float,
                  frequency_hz: float, mst: MSTParams, tail: TailParams, order: int = 2,
                  use_camber: bool = True, use_moment: bool = True,
                  strip_forces: bool = False, details: bool = False) -> dict:
    """Loads of the state ``s`` (see the module docstring). Returns a dict:

    - ``loads``: the flat load vector (``g.layout``), the loads of this state (before any
      predictor);
    - ``lift_N``, ``thrust_N`` (global z and x sums of all air loads), ``wing_lift_N``,
      ``wing_thrust_N`` (the same of the two main wings alone), ``moment_cg_Nm``
      (nose-up about the CG), ``tail_lift_N``, ``tail_drag_N``, ``fuselage_drag_N``,
      ``aero_power_W``, ``separated_strips``, ``twist_max_deg``; ``twist_left`` (n,) the left
      strips' elastic twist theta_k - theta_body (rad);
    - with ``strip_forces``: ``F`` (2n, 3) strip forces at EA, ``fp`` (2n, 3) the couple's
      force pair (+ on PAIR, - on EA);
    - with ``details`` (the trim budget, ``budget.py``): ``details``, the strip theory's
      inputs (``strip_args``, ``alpha0``) and output (``strip_out``), the strips' offsets of
      P2, EA and PAIR from their wing origins in G (``r2``, ``rea``, ``rpr``), the tail's
      ``tail_loads`` output, load point ``x_cp`` (from the tail origin, G) and ``theta_b``.

    Raises :class:`KernelDivergence` for a forward speed <= 0.05 m/s, an elastic displacement
    beyond ``g.max_elastic`` or non-finite strip loads.
    """
    n = g.n
    A_GB = s.A_GB
    U = float(s.v_B__G[0])
    if not (U > 0.05):
        raise KernelDivergence(f"forward speed {U:.3f} m/s is too low for the strip theory "
                               f"(U must stay > 0.05 m/s)")
    theta_b = math.atan2(A_GB[2, 0], A_GB[0, 0])
    # --- 1. strip kinematics; 2. running mean pitch and rigid-rate accelerations
    th, th_dot, alpha0, hdot, xa, x0_p2 = _strip_kinematics(g, s)
    f = frequency_hz
    theta_bar, acc = _rigid_rates_memory(g, s, mem, th, x0_p2, dt, f, order)
    # --- 3. MST strip loads (Eq. 8 is applied inside the kernel, once)
    if "eq8_twice" in DEFECTS:
        hdot = hdot * np.cos(th - theta_b)
    out = strip_loads(g.chord, g.width, U, hdot, acc[:2 * n], th, th_dot, acc[2 * n:],
                      theta_bar, theta_b, 2.0 * math.pi * f, mst,
                      alpha0=alpha0 if use_camber else None)
    if not (np.all(np.isfinite(out["N"])) and np.all(np.isfinite(out["Fx"]))):
        raise KernelDivergence("the strip aerodynamics produced NaN")
    # --- 4. strip forces and couples; 5. body loads
    F, fp, r2, rea, rpr = _strip_forces(g, th, out, xa, use_moment)
    L, mom, Ft, Fd, tl, x_cp = _body_loads(g, s, F, fp, rea, rpr, U, theta_b, mst, tail)
    res = {"loads": L,
           "lift_N": float(F[:, 2].sum()) + Ft[2] + float(Fd[2]),
           "thrust_N": float(F[:, 0].sum()) + Ft[0] + float(Fd[0]),
           "moment_cg_Nm": -float(mom[1]),
           "tail_lift_N": tl["L"], "tail_drag_N": tl["D"], "fuselage_drag_N": float(-Fd[0]),
           "wing_lift_N": float(F[:, 2].sum()), "wing_thrust_N": float(F[:, 0].sum()),
           "aero_power_W": float(out["P"].sum()),
           "separated_strips": int(np.count_nonzero(out["regime"] == 2)),
           "twist_max_deg": math.degrees(float(np.abs(th - theta_b).max())),
           "twist_left": th[:n] - theta_b}
    if strip_forces:
        res["F"], res["fp"] = F, fp
    if details:
        res["details"] = {
            "strip_args": {"c": g.chord, "dy": g.width, "U": U, "hdot": hdot,
                           "hddot": acc[:2 * n], "theta": th, "theta_dot": th_dot,
                           "theta_ddot": acc[2 * n:], "theta_bar": theta_bar,
                           "theta_a": theta_b, "omega": 2.0 * math.pi * f},
            "alpha0": alpha0 if use_camber else None, "strip_out": out,
            "r2": r2, "rea": rea, "rpr": rpr, "tail": tl, "x_cp": x_cp, "theta_b": theta_b,
            "delta_e": s.tail_angle}
    return res
