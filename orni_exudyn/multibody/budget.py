r"""Trim budget: the cycle means of the x force, the z force and the pitching moment of one
flapping period of a flight, split by source, closed by the change of the momenta.

Conventions (AXES.md): x forward and z up in the global frame G; the moment is about the
fuselage reference point r_B (the fuselage node, which the code calls the CG; the vehicle's
mass centre moves about it with the flapping), nose up positive, m = -M_y (as
``moment_cg_Nm`` of ``aero/coupling_kernel.py``). Sources:

- ``<side>_wing.<term>`` (side left / right) for the terms of DeLaurier's strip theory
  (``aero/mst.py``) of the ATTACHED strips (regime 0): ``circulatory`` (N_c at c/4 and M_ac),
  ``apparent_mass`` (N_a at c/2 and its couple M_a), ``suction`` (T_s), ``friction`` (-D_f),
  ``camber_drag`` (-D_cam; only with the strip camber on); and all the loads of the
  dynamic-stall strips (``dynamic_stall``, regime 1) and of the post-stall strips
  (``separated``, regime 2). A term is a strip load (N, F_x, M_le) put through the same
  geometry as the flight's: the force F at the EA node, the couple (r_P2 - r_EA) x F - M_le e_y
  as the force pair on the EA and PAIR nodes (``coupling_step``; dropped on the tip strips
  without a PAIR node), so the terms add up to the loads the flight applies;
- ``tail.lift``, ``tail.drag`` (``aero/tail.py``: lift normal to, drag along the tail's
  resultant flow, at the quarter chord of the MAC); ``fuselage_drag`` (at r_B);
- ``external`` (hand launch, disturbances: only when nonzero);
- ``gravity``: every body's weight at its mass centre (the flexible bodies' mass centres
  p + A (chi + S q / m) move with the flapping and the elastic modes);
- ``inertial``: minus the mean rate of change of the whole vehicle's linear momentum P and of
  its angular momentum H_B about the moving point r_B, dH_B/dt = M_B - v_B x P, from the
  states at the period's start and end and the mean of v_B x P: so the closure ``sum``
  (every source, inertial included) is a check, not a remainder. The momenta are those of the
  mass representation Exudyn integrates: the rigid fuselage's mass, centre of mass and
  inertia, and for each ``ObjectFFRFreducedOrder`` the generalized momentum of its mass
  matrix (the exact 6-DOF mass, centre of mass, inertia and first-order couplings of
  ``bridge.ffrf_interface_data``, the second-order terms from M_tt), M(q) q_dot.

The loads are those applied during each step (the loose coupling's prediction,
``coupling.extrapolate_to_step_end``), held over the step: their mean over the steps of the
period. The moments of forces whose points move (the wing and tail frame origins, the mass
centres) and the term v_B x P are the trapezoid means of a step's start and end states
(``RULES``; the end states alone, where the generalized-alpha integrator evaluates its
equations, close the moment less well: measured 5.6e-5 against 1.0e-5 N m on an accelerating
flight). The recorded flight is one step longer than the period (the first step's predicted
load depends on the state before the start, whose split is not known), so the window is steps
2 ... N+1.

Closure: the generalized-alpha velocity update integrates the algorithmic accelerations, so
over a window the momentum changes by about h sum(F) + h (F_before - F_last)/2 (F_before the
load of the step before the window, F_last that of its last step): the closure ``sum`` is then
near the ``boundary_term`` (F_last - F_before)/(2N) of ``checks``, which vanishes on an exactly
periodic orbit (measured: x and z to 5 % of it on an accelerating flight, 8e-4 N).

Pure part (arrays in, no Exudyn model): :func:`strip_terms`, :func:`strip_resultants`,
:func:`tail_terms`, :func:`step_sources`, :func:`body_momenta`, :func:`period_means`. Thin part:
:class:`MomentumSampler`, :class:`BudgetRecorder`, :func:`fly_budget` (one period of an
``orbit.PeriodMap`` from an ``OrbitState``, with the numpy coupling kernel).
"""
from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from orni_exudyn.aero.coupling_kernel import coupling_step
from orni_exudyn.aero.mst import ATTACHED, DYNAMIC_STALL, SEPARATED, MSTParams, strip_loads
from orni_exudyn.aero.strips import cross_rows
from orni_exudyn.multibody.coupling import extrapolate_to_step_end
from orni_exudyn.dynamics.rotations import ep_angular_velocities, ep_rotation_matrices, rotvec_rotation_matrices

#: the strip-theory terms of a main wing, in output order
WING_TERMS = ("circulatory", "apparent_mass", "suction", "friction", "camber_drag",
              "dynamic_stall", "separated")
BODIES = ("left", "right", "tail", "fuselage")
#: where the moments of moving points are evaluated within a step: the mean of the step's start
#: and end states (default), the end state (the integrator's t_n+1), or the start state
RULES = ("trapezoid", "end", "start")

NOTE = ("cycle means over one flapping period (steps 2..N+1 of a flight from the orbit's state "
        "at flap phase 0); x forward, z up (global frame), m nose-up positive about the "
        "fuselage reference point r_B (the node the code calls the CG); wing terms of the "
        "attached strips (regime 0), dynamic_stall / separated = all loads of the regime-1 / "
        "regime-2 strips; the loads applied in each step (the coupling's prediction); "
        "inertial = -(P_end - P_start)/T and -(H_B,end - H_B,start)/T - mean(v_B x P), from "
        "the states (Exudyn's mass representation); sum = all sources, inertial included "
        "(a closure check; checks.boundary_term: the part expected from the integrator)")


# ---------------------------------------------------------------------------- pure: strips
def strip_terms(args: dict, params: MSTParams, alpha0=None, full: dict | None = None):
    """The strip loads (N, F_x, M_le) of ``strip_loads(**args, params, alpha0=alpha0)`` split
    into :data:`WING_TERMS`: returns ({term: (N, Fx, M)}, full output). ``full`` is that
    output if already computed. The chordwise terms come from calls with the suction
    (``eta_s = 0``) and the friction (``friction = "none"``) switched off; the regime does not
    depend on either, and M_ac from ``cmac = 0``; the apparent-mass couple M_a is DeLaurier's
    -(rho pi c^3/16)(theta_dot U + c theta_ddot/8) dy (``mst._loads``)."""
    if full is None:
        full = strip_loads(**args, params=params, alpha0=alpha0)
    kw = {"alpha0": alpha0}
    no_s = strip_loads(**args, params=replace(params, eta_s=0.0), **kw)
    no_f = strip_loads(**args, params=replace(params, friction="none"), **kw)
    cam = strip_loads(**args, params=replace(params, eta_s=0.0, friction="none"), **kw)
    no_m = (strip_loads(**args, params=replace(params, cmac=0.0), **kw) if params.cmac != 0.0
            else full)
    reg = full["regime"]
    att = reg == ATTACHED
    z = np.zeros(np.shape(full["N"]))
    c = np.broadcast_to(np.asarray(args["c"], float), z.shape)
    dy = np.broadcast_to(np.asarray(args["dy"], float), z.shape)
    Ma = -(math.pi * params.rho / 16.0) * dy * c ** 3 * (
        np.asarray(args["theta_dot"]) * args["U"] + c * np.asarray(args["theta_ddot"]) / 8.0)
    Mac = full["M_le"] - no_m["M_le"]
    Nc, Na = full["N_c"], full["N_a"]

    def a(x):
        return np.where(att, x, 0.0)

    terms = {
        "circulatory": (a(Nc), z, a(-0.25 * c * Nc + Mac)),
        "apparent_mass": (a(Na), z, a(-0.5 * c * Na + Ma)),
        "suction": (z, a(full["Fx"] - no_s["Fx"]), z),
        "friction": (z, a(full["Fx"] - no_f["Fx"]), z),
        "camber_drag": (z, a(cam["Fx"]), z),
    }
    for name, r in (("dynamic_stall", DYNAMIC_STALL), ("separated", SEPARATED)):
        s = reg == r
        terms[name] = tuple(np.where(s, full[k], 0.0) for k in ("N", "Fx", "M_le"))
    return terms, full


def strip_resultants(N, Fx, M, theta, r2, rea, rpr, has_pair, use_moment: bool = True):
    """Resultant force F__G (3,) and its torque T__G (3,) about the wing frame origin of strip
    loads (N, F_x, M_le), as ``coupling_step`` applies them: F = F_x (cos th, 0, sin th)
    + N (-sin th, 0, cos th) at EA; the couple C = (r2 - rea) x F - M e_y as the pair
    fp = C x d / |d|^2, d = rpr - rea, +fp on PAIR, -fp on EA (fp = 0 without a PAIR node or
    without the strip couple). r2, rea, rpr (n, 3): P2, EA, PAIR from the wing origin, in G.
    One step of :func:`strip_resultants_batch`."""
    F, T = strip_resultants_batch(*(np.asarray(x, float)[None] for x in
                                    (N, Fx, M, theta, r2, rea, rpr)),
                                  np.asarray(has_pair, bool), use_moment)
    return F[0], T[0]


def tail_terms(tl: dict, theta_b: float, delta_e: float, x_cp) -> dict:
    """The tail force of ``tail_loads`` (output ``tl``) as lift (normal to the resultant flow
    at the quarter chord) and drag (along it), each (F__G (3,), T__G (3,) about the tail
    frame origin, the force at ``x_cp``, G)."""
    a = tl["alpha_hat"]
    g = theta_b - delta_e
    cg, sg = math.cos(g), math.sin(g)
    out = {}
    for name, (fx, fz) in (("lift", (tl["L"] * math.sin(a), tl["L"] * math.cos(a))),
                           ("drag", (-tl["D"] * math.cos(a), tl["D"] * math.sin(a)))):
        F = np.array([fx * cg - fz * sg, 0.0, fx * sg + fz * cg])
        out[name] = (F, np.cross(np.asarray(x_cp, float), F))
    return out


def step_sources(res: dict, geom, params: MSTParams, delta_e: float,
                 use_moment: bool = True) -> tuple[dict, float]:
    """The loads of one kernel call (``coupling_step(..., details=True)`` output ``res``) by
    source: {name: (body, F__G (3,), T__G (3,) about the body's frame origin)}, and the
    largest difference (N, N m) of their sums from the kernel's load vector (forces and
    torques of the three bodies, the drag). ``delta_e``: the tail's angle when the kernel's
    details do not carry it (with ``tail_aero.elastic_flow`` they carry delta_e plus the
    elastic incidence). One call of :func:`step_sources_batch`."""
    return step_sources_batch([res], geom, params, [delta_e], use_moment)[0]


def strip_resultants_batch(N, Fx, M, theta, r2, rea, rpr, has_pair, use_moment: bool = True):
    """:func:`strip_resultants` of many steps at once: N, Fx, M, theta (steps, n); r2, rea, rpr
    (steps, n, 3); has_pair (n,). Returns F__G and T__G, each (steps, 3)."""
    ct, st = np.cos(theta), np.sin(theta)
    F = np.zeros(np.shape(theta) + (3,))
    F[..., 0] = Fx * ct - N * st
    F[..., 2] = Fx * st + N * ct
    if use_moment:
        C = cross_rows(r2 - rea, F)
        C[..., 1] -= M
        d = np.where(has_pair[None, :, None], rpr - rea, 1.0)
        fp = cross_rows(C, d) / (d * d).sum(-1)[..., None]
        fp[:, ~has_pair] = 0.0
    else:
        fp = np.zeros_like(F)
    T = (cross_rows(rea, F - fp) + cross_rows(rpr, fp)).sum(1)
    return F.sum(1), T


def _stack_steps(values, as_float: bool = True) -> np.ndarray:
    """Per-step values (scalars or (n,) arrays) -> (steps, n) or (steps, 1)."""
    a = [np.asarray(v, float) if as_float else np.asarray(v) for v in values]
    return np.array(a)[:, None] if a[0].ndim == 0 else np.stack(a)


def step_sources_batch(results: list, geom, params: MSTParams, delta_es,
                       use_moment: bool = True) -> list:
    """:func:`step_sources` of many kernel calls at once (the strip terms evaluated on
    (steps, strips) arrays, the resultants vectorised over the steps): a list of (sources,
    largest difference from the kernel's load vector), one per call; ``delta_es`` the tail
    angles of the calls."""
    dets = [r["details"] for r in results]
    args = {k: _stack_steps([d["strip_args"][k] for d in dets]) for k in dets[0]["strip_args"]}
    full = {k: _stack_steps([d["strip_out"][k] for d in dets], k != "regime")
            for k in dets[0]["strip_out"]}
    a0 = (None if dets[0]["alpha0"] is None
          else _stack_steps([d["alpha0"] for d in dets]))
    terms, _ = strip_terms(args, params, a0, full)
    th = args["theta"]
    r2, rea, rpr = (np.stack([d[k] for d in dets]) for k in ("r2", "rea", "rpr"))
    n = geom.n
    wing = {}
    for w, side in enumerate(("left", "right")):
        sl = slice(w * n, (w + 1) * n)
        for name in WING_TERMS:
            if name == "camber_drag" and a0 is None:
                continue
            N, Fx, M = (np.broadcast_to(np.asarray(x), th.shape)[:, sl] for x in terms[name])
            wing[f"{side}_wing.{name}"] = (side, *strip_resultants_batch(
                N, Fx, M, th[:, sl], r2[:, sl], rea[:, sl], rpr[:, sl], geom.has_pair[sl],
                use_moment))
    lay = geom.layout
    out = []
    for k, (res, det) in enumerate(zip(results, dets)):
        src = {key: (side, F[k], T[k]) for key, (side, F, T) in wing.items()}
        de = det.get("delta_e", delta_es[k])
        for name, (F, T) in tail_terms(det["tail"], det["theta_b"], de, det["x_cp"]).items():
            src[f"tail.{name}"] = ("tail", F, T)
        L = res["loads"]
        src["fuselage_drag"] = ("fuselage", np.asarray(L[lay.drag], float).copy(), np.zeros(3))
        out.append((src, load_vector_error(src, L, lay)))
    return out


def load_vector_error(src: dict, L, lay) -> float:
    """Largest difference of the sources' sums per body from the flat load vector L."""
    err = 0.0
    for body in ("left", "right", "tail"):
        sF, sT, _ = lay.slices(body)
        F = sum((f for b, f, _ in src.values() if b == body), np.zeros(3))
        T = sum((t for b, _, t in src.values() if b == body), np.zeros(3))
        err = max(err, float(np.abs(F - L[sF]).max()), float(np.abs(T - L[sT]).max()))
    Fd = src["fuselage_drag"][1]
    return max(err, float(np.abs(Fd - L[lay.drag]).max()))


def extrapolate_sources(raw: dict, prev: dict | None, order: int) -> dict:
    """The applied (predicted) loads of every source, as ``coupling.extrapolate_to_step_end``
    predicts the whole load vector (it is linear)."""
    out = {}
    for k, (b, F, T) in raw.items():
        if prev is None or k not in prev:
            p = None
        else:
            p = [prev[k][1], prev[k][2]]
        F2, T2 = extrapolate_to_step_end([F, T], p, order)
        out[k] = (b, F2, T2)
    return out


# ---------------------------------------------------------------------------- pure: momenta
def body_momenta(kind: str, props: dict, p, A, v, om__G, q=None, qd=None):
    """Linear momentum P__G and angular momentum H__G about the body's reference point p of
    one body of the Exudyn model, from its generalized mass matrix times its velocities.

    ``kind`` "rigid": ``props`` mass, com (local, about the node), inertia (3, 3) about the
    node. "ffrf" (``ObjectFFRFreducedOrder``, Exudyn's parameters): mass, centerOfMass (chi),
    inertia (about the frame origin), mPhitTPsi, mPhitTPsiTilde, mXRefTildePsi,
    mXRefTildePsiTilde, mPsiTildePsi, mPsiTildePsiTilde; q, qd the modal coordinates and rates.
    With w = A^T omega, zeta = q (x) I3 (Exudyn's mass matrix, ``FEM.UFmassFFRFreducedOrder``):
    c = m chi + mPhitTPsiTilde zeta (the first moment), P = m v + A (w x c) + A mPhitTPsi qd,
    H = A [c x A^T v + J(q) w - (mXRefTildePsi + zeta^T mPsiTildePsi) qd],
    J = I + X zeta + zeta^T X^T + zeta^T mPsiTildePsiTilde zeta, X = mXRefTildePsiTilde."""
    A = np.asarray(A, float)
    v = np.asarray(v, float)
    w = A.T @ np.asarray(om__G, float)
    m = float(props["mass"])
    if kind == "rigid":
        c = m * np.asarray(props["com"], float)
        J = np.asarray(props["inertia"], float)
        P = m * v + A @ np.cross(w, c)
        H = A @ (np.cross(c, A.T @ v) + J @ w)
        return P, H
    q = np.asarray(q, float)
    qd = np.asarray(qd, float)
    zeta = np.kron(q, np.eye(3)).T                       # (3m, 3)
    c = m * np.asarray(props["centerOfMass"], float) + _first_moment(props, zeta)
    X = props["mXRefTildePsiTilde"] @ zeta
    J = (np.asarray(props["inertia"], float) + X + X.T
         + zeta.T @ props["mPsiTildePsiTilde"] @ zeta)
    P = m * v + A @ np.cross(w, c) + A @ (props["mPhitTPsi"] @ qd)
    H_l = (np.cross(c, A.T @ v) + J @ w
           - (props["mXRefTildePsi"] + zeta.T @ props["mPsiTildePsi"]) @ qd)
    return P, A @ H_l


def _first_moment(props: dict, zeta) -> np.ndarray:
    """The elastic first moment S q as Exudyn's mass matrix has it: mPhitTPsiTilde zeta is
    skew(S q) (bridge.py makes it so), read back as a vector."""
    K = props["mPhitTPsiTilde"] @ zeta
    return np.array([K[2, 1], K[0, 2], K[1, 0]])


def _at(x, rule: str):
    """Per-step values of samples x (N+1, ...) at the step boundaries by ``rule``."""
    x = np.asarray(x, float)
    if rule == "end":
        return x[1:]
    if rule == "start":
        return x[:-1]
    if rule == "trapezoid":
        return 0.5 * (x[1:] + x[:-1])
    raise ValueError(f"rule must be one of {RULES}, got {rule!r}")


def period_means(T: float, loads: dict, arms: dict, gravity_F, gravity_M, P0, P1, H0, H1,
                 v_B, P, rule: str = "trapezoid") -> dict:
    """Cycle means by source over one period of N steps (pure: arrays in).

    loads: {name: (body, F (N, 3), T (N, 3))} the loads applied in each step (T about the
    body's frame origin); arms: {body: (N+1, 3)} the body origins minus r_B at the N+1 step
    boundaries (the fuselage: zeros); gravity_F (3,) the total weight; gravity_M (N+1, 3) its
    moment about r_B at the boundaries; P0, P1, H0, H1 the linear momentum and the angular
    momentum about r_B at the period's start and end; v_B, P (N+1, 3) at the boundaries.
    Moments of moving points at the step boundaries by ``rule`` (:data:`RULES`).
    Returns {"sources": {name: {x_N, z_N, m_Nm}}, "sum": {...}}."""
    M3 = {}
    F3 = {}
    for name, (body, F, Tq) in loads.items():
        F = np.asarray(F, float)
        arm = _at(arms[body], rule)
        F3[name] = F.mean(0)
        M3[name] = (np.asarray(Tq, float) + np.cross(arm, F)).mean(0)
    F3["gravity"] = np.asarray(gravity_F, float)
    M3["gravity"] = _at(gravity_M, rule).mean(0)
    F3["inertial"] = -(np.asarray(P1, float) - np.asarray(P0, float)) / T
    vxP = np.cross(np.asarray(v_B, float), np.asarray(P, float))
    M3["inertial"] = -((np.asarray(H1, float) - np.asarray(H0, float)) / T
                       + _at(vxP, rule).mean(0))
    sources = {k: _xzm(F3[k], M3[k]) for k in F3}
    tot_F = sum(F3.values(), np.zeros(3))
    tot_M = sum(M3.values(), np.zeros(3))
    return {"sources": sources, "sum": _xzm(tot_F, tot_M)}


def _xzm(F, M) -> dict:
    return {"x_N": float(F[0]), "z_N": float(F[2]), "m_Nm": float(-M[1])}


# ---------------------------------------------------------------------------- thin: Exudyn
class MomentumSampler:
    """Reads the model's current state (one bulk read of Exudyn's coordinates) and returns
    r_B, v_B, the momenta P and H_B of the whole vehicle, the body origins' arms from r_B and
    the weight's moment about r_B."""

    FFRF_KEYS = ("mass", "centerOfMass", "inertia", "mPhitTPsi", "mPhitTPsiTilde",
                 "mXRefTildePsi", "mXRefTildePsiTilde", "mPsiTildePsi", "mPsiTildePsiTilde")

    def __init__(self, model):
        mbs = model.mbs
        self.sd = sd = mbs.systemData
        self.g = np.array([0.0, 0.0, -float(model.cfg.vehicle["gravity"])])
        o = mbs.GetObject(model.oFus)
        J = np.asarray(o["inertia"], float)      # Exudyn: xx, yy, zz, yz, xz, xy (node)
        self.bodies = [("fuselage", "rigid", model.nFus, None, {
            "mass": float(o["mass"]), "com": np.asarray(o["centerOfMass"], float),
            "inertia": np.array([[J[0], J[5], J[4]], [J[5], J[1], J[3]],
                                 [J[4], J[3], J[2]]])})]
        for key in model.wings:   # a half vehicle's left body carries the pair (flight.py)
            b = model.wings[key].body
            ob = mbs.GetObject(b["oFFRFreducedOrder"])
            props = {k: np.asarray(ob[k], float) for k in self.FFRF_KEYS}
            props["mass"] = float(ob["mass"])
            self.bodies.append((key, "ffrf", b["nRigidBody"], b["nGenericODE2"], props))
        self.ltg = {}
        self.ref = {}
        for _, _, nr, nm, _ in self.bodies:
            for n in (nr, nm):
                if n is not None:
                    self.ltg[n] = np.asarray(sd.GetNodeLTGODE2(n), int)
                    self.ref[n] = np.asarray(mbs.GetNodeParameter(n, "referenceCoordinates"),
                                             float)
        self.mass = sum(p["mass"] for *_, p in self.bodies)

    def _pose(self, n, u, ut):
        i, ref = self.ltg[n], self.ref[n]
        c = ref + u[i]
        ct = ut[i]
        if len(i) == 7:    # Euler parameters
            A = ep_rotation_matrices(c[None, 3:])[0]
            om = ep_angular_velocities(c[None, 3:], ct[None, 3:])[0]
        else:              # rotation vector (Lie group): body-frame angular velocity
            A = rotvec_rotation_matrices(c[None, 3:])[0]
            om = A @ ct[3:]
        return c[:3], A, ct[:3], om

    def sample(self) -> dict:
        u = np.asarray(self.sd.GetODE2Coordinates(), float)
        ut = np.asarray(self.sd.GetODE2Coordinates_t(), float)
        out = {"arms": {}}
        P = np.zeros(3)
        H = np.zeros(3)
        Mg = np.zeros(3)
        r_B = None
        for key, kind, nr, nm, props in self.bodies:
            p, A, v, om = self._pose(nr, u, ut)
            if key == "fuselage":
                r_B, v_B = p, v
                q = qd = None
                c = props["mass"] * props["com"]
            else:
                q = self.ref[nm] + u[self.ltg[nm]]
                qd = ut[self.ltg[nm]]
                zeta = np.kron(q, np.eye(3)).T
                c = props["mass"] * props["centerOfMass"] + _first_moment(props, zeta)
            Pb, Hb = body_momenta(kind, props, p, A, v, om, q, qd)
            arm = p - r_B
            out["arms"][key] = arm
            P += Pb
            H += Hb + np.cross(arm, Pb)
            Mg += np.cross(arm + A @ c / props["mass"], props["mass"] * self.g)
        if "right" not in out["arms"]:   # a half vehicle: the right wing mirrors the left
            out["arms"]["right"] = out["arms"]["left"] * [1.0, -1.0, 1.0]
        out.update(r_B=r_B, v_B=v_B, P=P, H=H, gravity_M=Mg)
        return out


class BudgetRecorder:
    """Installed on a :class:`~orni_exudyn.multibody.flight.FlightModel` for one recorded flight: runs
    the numpy coupling kernel with its details in place of the model's kernel, and a load hook
    after the coupling's that records, per step, the state (:class:`MomentumSampler`) and the
    applied loads by source (their sum checked against the loads the coupling wrote)."""

    def __init__(self, model):
        self.model = model
        self.aero = model.aero
        self.sampler = MomentumSampler(model)
        self.samples: list[dict] = []
        self.applied: list[dict | None] = []
        self.totals: list[dict] = []
        self.split_error = 0.0
        self.applied_error = 0.0
        self._prev = None
        self._res = None
        self._saved = None
        self._steps: list[tuple] = []   # per step: kernel output, delta_e, external F, T, L

    def kernel(self, *args, **kw):
        kw["details"] = True
        self._res = coupling_step(*args, **kw)
        return self._res

    def install(self):
        self._saved = self.aero._kernel
        self.aero._kernel = self.kernel
        self.model.load_hooks.append(self.hook)

    def uninstall(self):
        if self._saved is not None:
            self.aero._kernel = self._saved
            self._saved = None
        if self.hook in self.model.load_hooks:
            self.model.load_hooks.remove(self.hook)

    def _external(self):
        m = self.model
        mbs = m.mbs
        F = sum(np.asarray(mbs.GetLoadParameter(l, "loadVector"), float)
                for l in (m.lLaunch, m.lDistF))
        T = np.asarray(mbs.GetLoadParameter(m.lDistM, "loadVector"), float)
        return F, T

    def hook(self, model, t):
        """Per step: the state sample and what the step's loads are made of (their split by
        source is computed for all steps at once by :meth:`finish`)."""
        a = self.aero
        self.samples.append(self.sampler.sample())
        F, T = self._external()
        L = None if a._last is None or not a.apply_loads else np.asarray(a._last, float).copy()
        self._steps.append((self._res, model.tail_angle(t - model.cfg.dt), F, T, L))

    def finish(self):
        """The recorded steps' loads by source (:func:`step_sources_batch`), the applied
        (extrapolated) loads and the whole applied load per step, with their checks."""
        a = self.aero
        lay = a.geom.layout
        if not self._steps:
            return
        raws = step_sources_batch([st[0] for st in self._steps], a.geom, a.mst,
                                  [st[1] for st in self._steps], a.use_moment)
        for (res, _de, F, T, L), (raw, err) in zip(self._steps, raws):
            self.split_error = max(self.split_error, err)
            if not a.apply_loads:
                raw = {k: (b, 0.0 * Fs, 0.0 * Ts) for k, (b, Fs, Ts) in raw.items()}
            app = None if self._prev is None else extrapolate_sources(raw, self._prev, a.order)
            if app is not None and L is not None and a.load_path == "fast":
                self.applied_error = max(self.applied_error, load_vector_error(app, L, lay))
            if app is not None and (np.any(F) or np.any(T)):
                app["external"] = ("fuselage", F, T)
            self.applied.append(app)
            # the whole applied load of the step (also of the first): the closure's boundary
            # term
            Lt = np.zeros(lay.size) if L is None else L
            self.totals.append({b: (Lt[lay.slices(b)[0]], Lt[lay.slices(b)[1]])
                                for b in ("left", "right", "tail")}
                               | {"fuselage": (Lt[lay.drag] + F, T)})
            self._prev = raw
        self._steps = []


def fly_budget(pm, orbit, u=None, rule: str = "trapezoid", skip: int = 1) -> dict:
    """The budget of one period of the orbit: fly the ``orbit.PeriodMap`` ``pm`` from the
    ``OrbitState`` ``orbit`` (slow states and tail angle from ``u = [vx, vz, q, theta,
    delta_e]`` if given) over N + ``skip`` steps with a :class:`BudgetRecorder` and return the
    ``budget`` dict (sources, sum, note, checks, wall_time_s) of the last N steps, or
    {"error": reason}. ``skip`` >= 1: the first step's predicted load depends on the state
    before the start, whose split is not known."""
    wall0 = time.perf_counter()
    m = pm.model
    if m.aero is None:
        return {"error": "no air loads in this model"}
    if m.aero.load_path != "fast":
        return {"error": "the budget reads the resultant loads of load_path 'fast'"}
    y = orbit.y if u is None else np.asarray(u[:4], float)
    de = orbit.tail_angle_deg if u is None else math.degrees(float(u[4]))
    N = pm.steps_per_period
    rec = BudgetRecorder(m)
    m.stop_reason = m.stop_time = m.finish_reason = None
    m.aero.clear_records()
    rec.install()
    try:
        pm.write_state(orbit, y, de)
        pm._solve(pm.t0, N + skip, False)
        end = rec.sampler.sample()
    finally:
        rec.uninstall()
    rec.finish()
    if m.stop_reason is not None:
        if m.stop_reason.startswith("interrupted by the user"):
            raise KeyboardInterrupt      # never a result (as the shooting flights)
        return {"error": f"the budget flight stopped: {m.stop_reason}"}
    if len(rec.samples) != N + skip:
        return {"error": f"the budget flight recorded {len(rec.samples)} of {N + skip} steps"}
    S = rec.samples[skip:] + [end]               # t_skip ... t_N+skip
    app = rec.applied[skip:]                     # steps skip+1 ... N+skip
    names = list(dict.fromkeys(k for a in app for k in a))
    loads = {}
    for k in names:
        body = next(a[k][0] for a in app if k in a)
        F = np.array([a[k][1] if k in a else np.zeros(3) for a in app])
        Tq = np.array([a[k][2] if k in a else np.zeros(3) for a in app])
        loads[k] = (body, F, Tq)
    arms = {b: np.array([s["arms"][b] for s in S]) for b in BODIES}
    out = period_means(pm.T, loads, arms, rec.sampler.mass * rec.sampler.g,
                       np.array([s["gravity_M"] for s in S]), S[0]["P"], S[-1]["P"],
                       S[0]["H"], S[-1]["H"], np.array([s["v_B"] for s in S]),
                       np.array([s["P"] for s in S]), rule)
    out["note"] = NOTE
    # the closure expected from the integrator (module docstring): (F_last - F_before) / (2N)
    S_all = rec.samples + [end]
    W = rec.sampler.mass * rec.sampler.g

    def total(k):     # force and moment about r_B of all loads of step k (0-based), end state
        st = S_all[k + 1]
        F = sum((f for f, _ in rec.totals[k].values()), W)
        M = sum((t + np.cross(st["arms"][b], f) for b, (f, t) in rec.totals[k].items()),
                st["gravity_M"])
        return F, M

    Fb, Mb = total(skip - 1)
    Fl, Ml = total(N + skip - 1)
    bt = _xzm((Fl - Fb) / (2 * N), (Ml - Mb) / (2 * N))
    out["checks"] = {"period_s": pm.T, "steps": N, "first_step": skip + 1, "rule": rule,
                     "split_error_N": rec.split_error,
                     "applied_error_N": rec.applied_error, "boundary_term": bt}
    out["wall_time_s"] = time.perf_counter() - wall0
    return out
