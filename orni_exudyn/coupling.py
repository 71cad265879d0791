r"""Loose fluid-structure coupling (paper Sec. II.D): the preStep hook.

At the start of step j+1 (Exudyn's preStep; its ``t`` is already the END of the step, the state
is that of the start) the hook

1. reads each wing's floating frame (p, A, v, omega) and modal coordinates (q, q_dot) and
   reconstructs only the strip nodes: r = p + A (x + Psi q), v = v_p + omega x A(x + Psi q)
   + A Psi q_dot (exact, ~50 us);
2. forms the strip kinematics (Eqs. 5-8, ``aero/strips.py``), the running mean pitch theta_bar
   (mean over the last flapping period), accelerations by a backward difference of the rates;
3. evaluates the MST strip loads (``aero/mst.py``) and the tail loads (``aero/tail.py``);
4. turns every strip's normal and chordwise force into a global force at its elastic-axis node
   (normal force along the aerodynamic-surface normal, which is the paper's split into N cos(kappa)
   on the structural surface and N sin(kappa) along the span) and its pitching moment, moved from
   the leading edge to the elastic axis, into a force pair on the strip's leading-edge node P2
   and its elastic-axis node (both on stiffeners);
5. applies the nodal forces through the fast path: per body one reference-node force
   sum f_i, one torque sum (r_i - p) x f_i, and m modal loads Q = Psi^T A^T f (exudyn-facts §4),
   held constant during the step.

With ``coupling_order`` 1 the loads of state j act during step j+1 (a lag of about dt/2 against
the step midpoint) and the strip accelerations are first-order backward differences (also
dt/2 behind): O(dt). With ``coupling_order`` 2 (the default) the loads are extrapolated to the
step midpoint, 1.5 L_j - 0.5 L_j-1, and the accelerations are second-order backward differences
(BDF2): at 0.5 ms the cycle means and tip amplitudes are within 0.15-0.72 % of the 0.25 ms
solution at 6.5, 12 and 16 Hz, tethered and free, where scheme 1 is within 0.69-2.73 %
(README "Time step", ``studies/timestep_convergence.py --coupled``). ``load_path='nodal'`` applies the same nodal forces as
one Exudyn load per node instead (slower; used by the test that the two paths agree).
"""
from __future__ import annotations

import math

import numpy as np

import exudyn as exu
import exudyn.itemInterface as eii

from .aero.mst import MSTParams
from .aero.strips import (build_strips, cross_rows, section_angle, section_loads,
                          strip_kinematics)
from .aero.tail import TailParams, tail_loads
from .errors import OrniError

OVT = exu.OutputVariableType


class AeroDivergence(OrniError):
    pass


_cross = cross_rows   # row-wise cross product (aero/strips.py)

#: loose-coupling schemes (FlightConfig.coupling_order)
COUPLING_ORDERS = {
    1: "loads of the state at the start of a step held during the step; strip accelerations "
       "by a backward difference of the rates (both lag by about dt/2)",
    2: "loads extrapolated to the step midpoint, 1.5 L_n - 0.5 L_n-1; strip accelerations by "
       "the second-order backward difference (3 r_n - 4 r_n-1 + r_n-2) / (2 dt)",
}


def extrapolate_midpoint(raw: list, prev: list | None, order: int) -> list:
    """Loads to apply during the step from the loads of the current state ``raw`` and of the
    previous one ``prev`` (lists of arrays): order 1 the current ones, order 2 the linear
    extrapolation to the step midpoint 1.5 raw - 0.5 prev (the first step: raw)."""
    if order == 1 or prev is None:
        return raw
    return [1.5 * a - 0.5 * b for a, b in zip(raw, prev)]


def backward_acceleration(rates, prev, prev2, dt: float, order: int) -> np.ndarray:
    """Strip accelerations from the rates of the current and previous states: order 1 the
    first-order backward difference, order 2 the second-order one (BDF2) once two previous
    rates exist."""
    if order == 2 and prev2 is not None:
        return (3.0 * rates - 4.0 * prev + prev2) / (2.0 * dt)
    return (rates - prev) / dt


class _BodyLoads:
    """Loads of one FFRF body: fast path (reference force/torque + modal) or per node."""

    def __init__(self, mbs, wb, nodes: np.ndarray, path: str, order: int = 1):
        self.wb, self.path, self.nodes = wb, path, np.asarray(nodes)
        self.order = int(order)
        self.prev_raw = None    # the loads of the previous state (order 2: extrapolation)
        rw = wb.rw
        N = rw.n_nodes
        self.x = rw.mesh.nodes[self.nodes]                                   # (k, 3)
        self.psi = rw.phi.reshape(N, 6, -1)[self.nodes, :3, :]                # (k, 3, m)
        nR, nG = wb.body["nRigidBody"], wb.body["nGenericODE2"]
        self.nR, self.nG = nR, nG
        if path == "fast":
            mR = mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=nR))
            self.lF = mbs.AddLoad(eii.LoadForceVector(markerNumber=mR, loadVector=[0, 0, 0]))
            self.lT = mbs.AddLoad(eii.LoadTorqueVector(markerNumber=mR, loadVector=[0, 0, 0]))
            self.lQ = [mbs.AddLoad(eii.LoadCoordinate(
                markerNumber=mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=nG, coordinate=j)),
                load=0.0)) for j in range(rw.n_modes)]
        else:
            o = wb.body["oFFRFreducedOrder"]
            self.lN = [mbs.AddLoad(eii.LoadForceVector(
                markerNumber=mbs.AddMarker(eii.MarkerSuperElementPosition(
                    bodyNumber=o, meshNodeNumbers=[int(i)], weightingFactors=[1.0])),
                loadVector=[0, 0, 0])) for i in self.nodes]

    def state(self, mbs, rigid_too: bool = False):
        p = np.asarray(mbs.GetNodeOutput(self.nR, OVT.Position))
        A = np.asarray(mbs.GetNodeOutput(self.nR, OVT.RotationMatrix)).reshape(3, 3)
        v = np.asarray(mbs.GetNodeOutput(self.nR, OVT.Velocity))
        om = np.asarray(mbs.GetNodeOutput(self.nR, OVT.AngularVelocity))
        q = np.asarray(mbs.GetNodeOutput(self.nG, OVT.Coordinates))
        qd = np.asarray(mbs.GetNodeOutput(self.nG, OVT.Coordinates_t))
        xa = (self.x + self.psi @ q) @ A.T
        r = p + xa
        vel = v + _cross(om, xa) + (self.psi @ qd) @ A.T
        if not rigid_too:
            return p, A, r, vel
        x0 = self.x @ A.T  # the undeformed wing carried by its floating frame
        return p, A, r, vel, p + x0, v + _cross(om, x0), om

    def resultant(self, f: np.ndarray, p: np.ndarray, r: np.ndarray):
        """Sum of the nodal forces f (k,3) and their torque about the frame origin p."""
        return f.sum(0), _cross(r - p, f).sum(0)

    def apply(self, mbs, f: np.ndarray, p: np.ndarray, A: np.ndarray, r: np.ndarray,
              Q: np.ndarray | None = None, FT=None) -> None:
        """f: (k, 3) global nodal forces on self.nodes (at positions r). ``Q`` (modal loads)
        and ``FT`` (force, torque about p) may be given when already known."""
        if self.path == "fast":
            F, T = FT if FT is not None else self.resultant(f, p, r)
            if Q is None:
                Q = np.einsum("kim,ki->m", self.psi, f @ A)   # Psi^T (A^T f)
            raw = [np.asarray(F, float), np.asarray(T, float), np.asarray(Q, float)]
        else:
            raw = [np.asarray(fi, float) for fi in f]
        self.last = [x.tolist() for x in extrapolate_midpoint(raw, self.prev_raw, self.order)]
        self.prev_raw = raw
        self.reapply(mbs)

    def reapply(self, mbs) -> None:
        """Set the loads of the last ``apply`` again (after a restart from a stored state)."""
        last = getattr(self, "last", None)
        if last is None:
            return
        if self.path == "fast":
            F, T, Q = last
            mbs.SetLoadParameter(self.lF, "loadVector", F)
            mbs.SetLoadParameter(self.lT, "loadVector", T)
            for l, qj in zip(self.lQ, Q):
                mbs.SetLoadParameter(l, "load", qj)
        else:
            for l, fi in zip(self.lN, last):
                mbs.SetLoadParameter(l, "loadVector", fi)

    def get_last(self):
        last = getattr(self, "last", None)
        return None if last is None else (last, self.prev_raw)

    def set_last(self, mbs, last) -> None:
        self.last, self.prev_raw = last
        self.reapply(mbs)


class AeroCoupling:
    def __init__(self, model, mst: MSTParams | None = None, tail: TailParams | None = None,
                 load_path: str = "fast", apply_loads: bool = True,
                 record_nodal_forces: bool = False):
        self.m = model
        self.mst = mst or MSTParams(aspect_ratio=self._aspect_ratio(model))
        self.tail_p = tail or TailParams()
        self.apply_loads = apply_loads
        self.record_nodal_forces = record_nodal_forces
        self.order = int(getattr(model.cfg, "coupling_order", 1))
        self.acceleration_source = "rigid"   # "rigid" | "elastic" (see step())
        self.max_elastic = 0.5 * float(np.abs(model.main.mesh.nodes[:, 1]).max())
        self.use_camber = True
        self.use_moment = model.cfg.strip_couple
        # the strip couple acts as a force pair on the EA node and the PAIR node (P2, or an EA
        # stiffener node when the axis is on the leading edge; aero/strips.py), both on
        # stiffeners. A pair on skin nodes makes the light membrane carry the aerodynamic
        # torsional stiffness and damping explicitly; measured (first release): it diverges
        # within 20 ms at 12 m/s (P2/P3) or even at 5 m/s (P2/P4).
        mbs = model.mbs
        # parasite drag of the fuselage at the CG (vehicle setting fuselage_drag_area_m2)
        self.fus_drag_area = float(model.cfg.vehicle["fuselage_drag_area_m2"])
        self.lFusDrag = mbs.AddLoad(eii.LoadForceVector(markerNumber=model.mFusNode,
                                                        loadVector=[0, 0, 0]))
        self.wings = {}
        for key in ("left", "right"):
            wb = model.wings[key]
            s = build_strips(wb.rw)
            nodes, inv = np.unique(s.nodes().ravel(), return_inverse=True)
            idx = inv.reshape(5, -1)   # rows p2, p3, p4, ea, pair -> positions in `nodes`
            self.wings[key] = {"strips": s, "idx": idx, "loads": _BodyLoads(mbs, wb, nodes,
                                                                            load_path,
                                                                            self.order)}
        # tail: lift/drag distributed over the tail nodes with area weights shifted so that the
        # resultant acts at the quarter-chord point of the mean aerodynamic chord
        wt = model.wings["tail"]
        Xt = wt.rw.mesh.nodes
        w = _nodal_areas(Xt, wt.rw.mesh.triangles)
        c0 = float(wt.rw.design.planform["root_chord"])
        x_cp = -0.5 * c0 if wt.rw.design.planform["family"] == "triangle" else -0.25 * c0
        xm = (w * Xt[:, 0]).sum() / w.sum()
        vx = ((w * (Xt[:, 0] - xm) ** 2).sum()) / w.sum()
        beta = (x_cp - xm) / vx
        self.tail_w = w * (1.0 + beta * (Xt[:, 0] - xm)) / w.sum()   # sum 1, first moment x_cp
        self.tail_nodes = np.arange(len(Xt))
        self.tail_loads = _BodyLoads(mbs, wt, self.tail_nodes, load_path, self.order)
        # nodal forces w_i F: resultant point and modal participation are fixed combinations
        self.tail_x_cp = self.tail_w @ Xt                                       # (3,)
        self.tail_psi_cp = np.einsum("k,kim->im", self.tail_w, self.tail_loads.psi)  # (3, m)
        self.tail_path = load_path
        J3 = np.asarray(model.cfg.vehicle["J3"])
        self.tail_lx = float(-J3[0] + (c0 / 3.0 if wt.rw.design.planform["family"] == "triangle"
                                       else 0.0))
        n = self.wings["left"]["strips"].n
        self._theta_hist = None
        self._prev = None
        self._prev2 = None
        self._diffs = None         # (r_n - r_n-1, r_n-1 - r_n-2) of the last step
        self._restart_diffs = None  # set by set_memory: rebuild _prev, _prev2 at the next step
        self._fd_prev = None
        self.records: dict[str, list] = {k: [] for k in (
            "t", "lift_N", "thrust_N", "moment_cg_Nm", "tail_lift_N", "tail_drag_N",
            "aero_power_W", "separated_strips", "twist_max_deg", "fuselage_drag_N")}
        self._n = n
        self.strip_twist_left: list[np.ndarray] = []   # elastic twist theta_k - theta_body (rad)
        self.strip_F_left: list[np.ndarray] = []       # nodal forces of the left wing (N)
        model.load_hooks.append(self.step)

    # ------------------------------------------------------------------ memory (restarts)
    def get_memory(self) -> dict | None:
        """The coupling's memory at the current state: the running-mean pitch history (one
        flapping period of strip angles, a ring buffer) and the last strip accelerations. With
        :meth:`set_memory` a run restarted from a stored state continues as if uninterrupted."""
        if self._theta_hist is None:
            return None
        loads = {k: W["loads"].get_last() for k, W in self.wings.items()}
        loads["tail"] = self.tail_loads.get_last()
        fd = getattr(self, "_fd_last", None)
        loads["fuselage_drag"] = None if fd is None else (fd, self._fd_prev)
        d1, d2 = self._diffs
        return {"theta_hist": self._theta_hist.copy(), "hist_i": int(self._hist_i),
                "rate_diffs": (d1.copy(), None if d2 is None else d2.copy()), "loads": loads}

    def set_memory(self, mem: dict, n_hist: int, theta_shift: float = 0.0) -> None:
        """Restore a memory from :meth:`get_memory` (resampled to ``n_hist`` samples per period
        if it comes from another step or frequency). ``theta_shift`` (rad) shifts the pitch
        history with a body-pitch perturbation of the restarted state. The backward-difference
        accelerations continue from the stored ones: the first step after the restart sets the
        previous rates to ``rates - acc dt`` (no spurious acceleration from a changed rate)."""
        mem = resample_memory(mem, n_hist)
        self._theta_hist = np.asarray(mem["theta_hist"], float) + theta_shift
        self._hist_sum = self._theta_hist.sum(0)
        self._hist_i = int(mem["hist_i"])
        d1, d2 = mem["rate_diffs"]
        self._restart_diffs = (np.asarray(d1, float).copy(),
                               None if d2 is None else np.asarray(d2, float).copy())
        self._diffs = self._restart_diffs
        # the loads acting during the last step before the stored state: Exudyn computes the
        # initial accelerations of the restarted solve with them, as in an uninterrupted run
        loads = mem.get("loads") or {}
        mbs = self.m.mbs
        for k, W in self.wings.items():
            if loads.get(k) is not None:
                W["loads"].set_last(mbs, loads[k])
        if loads.get("tail") is not None:
            self.tail_loads.set_last(mbs, loads["tail"])
        if loads.get("fuselage_drag") is not None:
            self._fd_last, self._fd_prev = loads["fuselage_drag"]
            mbs.SetLoadParameter(self.lFusDrag, "loadVector", self._fd_last)

    def clear_records(self) -> None:
        for v in self.records.values():
            v.clear()
        self.strip_twist_left.clear()
        self.strip_F_left.clear()

    @staticmethod
    def _aspect_ratio(model) -> float:
        from .fem.planform import Planform

        return Planform.from_design(model.main.design).aspect_ratio()

    # ------------------------------------------------------------------ the hook
    def _scatter(self):
        """Per wing: 0/1 matrices that scatter strip quantities onto the loaded nodes."""
        if getattr(self, "_S", None) is None:
            self._S = {}
            for key, W in self.wings.items():
                k = len(W["loads"].nodes)
                i2, i3, _, iea, ipr = W["idx"]
                S = {}
                for name, idx in (("pair", ipr), ("ea", iea)):
                    M = np.zeros((k, len(idx)))
                    M[idx, np.arange(len(idx))] = 1.0
                    S[name] = M
                self._S[key] = S
        return self._S

    def step(self, model, t_end: float) -> None:
        mbs, cfg = model.mbs, model.cfg
        dt = cfg.dt
        t = t_end - dt
        nF = model.nFus
        pB, AB = model.fus_pose  # read once per step by FlightModel._pre_step
        vB = np.asarray(mbs.GetNodeOutput(nF, OVT.Velocity))
        omB = np.asarray(mbs.GetNodeOutput(nF, OVT.AngularVelocity))
        theta_b = math.atan2(AB[2, 0], AB[0, 0])
        q_rate = -(AB.T @ omB)[1]
        U = float(vB[0])
        if not (U > 0.05):
            raise AeroDivergence(f"forward speed {U:.3f} m/s is too low for the strip theory "
                                 f"(U must stay > 0.05 m/s)")
        w_B = -float(vB[2])
        keys = ("left", "right")
        n = self._n
        S = self._scatter()
        states, rows = {}, {"r2": [], "r3": [], "r4": [], "v2": [], "v3": [], "rea": [], "rpr": [],
                            "q2": [], "q3": [], "w2": [], "w3": [], "Aw": [], "ow": []}
        for key in keys:
            W = self.wings[key]
            p, A, r, v, r0, v0, om = W["loads"].state(mbs, rigid_too=True)
            el = float(np.abs(r - r0).max())
            if el > self.max_elastic:
                raise AeroDivergence(
                    f"elastic displacement {el:.3g} m of the {key} wing exceeds half its span: "
                    "the coupled solution diverged (time step too large for the loose coupling?)")
            i2, i3, i4, iea, ipr = W["idx"]
            states[key] = (p, A, r)
            for name, arr, idx in (("r2", r, i2), ("r3", r, i3), ("r4", r, i4), ("v2", v, i2),
                                   ("v3", v, i3), ("rea", r, iea), ("rpr", r, ipr),
                                   ("q2", r0, i2),
                                   ("q3", r0, i3), ("w2", v0, i2), ("w3", v0, i3)):
                rows[name].append(arr[idx])
            # the wing's floating frame per strip (Eq. 5 undoes the flapping rotation)
            rows["Aw"].append(np.broadcast_to(A, (n, 3, 3)))
            rows["ow"].append(np.broadcast_to(om, (n, 3)))
        R = {k_: np.concatenate(v_) for k_, v_ in rows.items()}          # (2n, 3) each
        kin = strip_kinematics(R["r2"], R["r3"], R["r4"], R["v2"], R["v3"], theta_b,
                               R["Aw"], R["ow"], AB, omB)
        th = kin["theta"]
        # accelerations (apparent-mass terms) from the floating-frame (rigid) motion only: the
        # apparent mass of a strip is as large as the membrane wing's own mass there, and a
        # lagged (explicit) apparent-mass load of that size on the elastic modes is unstable
        if self.acceleration_source == "rigid":
            _, thd0 = section_angle(R["q2"] - R["q3"], R["w2"] - R["w3"], R["Aw"], R["ow"], AB,
                                    omB)
            rates = np.concatenate([-R["w2"][:, 2], thd0])
        else:
            rates = np.concatenate([kin["hdot"], kin["theta_dot"]])
        # running mean pitch over the last flapping period, backward-difference accelerations
        f = cfg.frequency_hz
        n_hist = max(int(round(1.0 / (f * dt))), 1) if f > 0 else 1
        if self._theta_hist is None or self._theta_hist.shape[0] != n_hist:
            self._theta_hist = np.repeat(th[None, :], n_hist, axis=0)
            self._hist_sum = self._theta_hist.sum(0)
            self._hist_i = 0
            self._prev = rates.copy()
        if self._restart_diffs is not None:   # restarted from a stored state (orbit.py)
            d1, d2 = self._restart_diffs
            self._prev = rates - d1
            self._prev2 = None if d2 is None else self._prev - d2
            self._restart_diffs = None
        j = self._hist_i % n_hist
        self._hist_sum += th - self._theta_hist[j]
        self._theta_hist[j] = th
        self._hist_i += 1
        theta_bar = self._hist_sum / n_hist
        acc = backward_acceleration(rates, self._prev, self._prev2, dt, self.order)
        self._diffs = (rates - self._prev,
                       None if self._prev2 is None else self._prev - self._prev2)
        self._prev2, self._prev = self._prev, rates
        s0 = self.wings["left"]["strips"]
        if not hasattr(self, "_chord2"):
            self._chord2, self._width2 = np.tile(s0.chord, 2), np.tile(s0.width, 2)
        out = section_loads(kin, self._chord2, self._width2, U, acc[:2 * n], acc[2 * n:],
                            theta_bar, theta_b, 2 * math.pi * f, self.mst, self.use_camber)
        N, Fx = out["N"], out["Fx"]
        if not (np.all(np.isfinite(N)) and np.all(np.isfinite(Fx))):
            raise AeroDivergence("the strip aerodynamics produced NaN")
        ct, st_ = np.cos(th), np.sin(th)
        F = np.zeros((2 * n, 3))
        F[:, 0] = Fx * ct - N * st_
        F[:, 2] = Fx * st_ + N * ct
        # strip couple about the elastic axis: the leading-edge moment plus the transfer of F
        C = _cross(R["r2"] - R["rea"], F)
        C[:, 1] -= out["M_le"]           # nose-up about -y_G
        if not self.use_moment:
            C[:] = 0.0
        # ... applied as a force pair on the PAIR node (+fp) and the EA node (-fp): both on
        # stiffeners (aero/strips.py); the component of C along the pair arm is dropped
        dpair = R["rpr"] - R["rea"]
        d2 = (dpair * dpair).sum(1)
        fp = _cross(C, dpair) / np.where(d2 > 0.0, d2, 1.0)[:, None]   # no pair: fp = 0
        mom = np.zeros(3)
        forces_all = {}
        for w_i, key in enumerate(keys):
            sl = slice(w_i * n, (w_i + 1) * n)
            Sw = S[key]
            fn = Sw["ea"] @ (F[sl] - fp[sl]) + Sw["pair"] @ fp[sl]
            forces_all[key] = fn
            p, A, r = states[key]
            W = self.wings[key]
            FT = W["loads"].resultant(fn, p, r)
            mom += FT[1] + _cross(p - pB, FT[0])
            if self.apply_loads:
                W["loads"].apply(mbs, fn, p, A, r, FT=FT)
        # tail
        de = model.tail_angle(t)
        de_dot = (model.tail_angle(t + 1e-6) - model.tail_angle(t - 1e-6)) / 2e-6
        tl = tail_loads(U, w_B, q_rate, theta_b, de, de_dot, self.tail_lx, self.tail_p)
        TL = self.tail_loads
        pt = np.asarray(mbs.GetNodeOutput(TL.nR, OVT.Position))
        At = np.asarray(mbs.GetNodeOutput(TL.nR, OVT.RotationMatrix)).reshape(3, 3)
        qt = np.asarray(mbs.GetNodeOutput(TL.nG, OVT.Coordinates))
        r_cp = pt + At @ (self.tail_x_cp + self.tail_psi_cp @ qt)
        Ft = np.zeros(3)
        Ft[0], Ft[2] = tl["F_xz"]
        mom += _cross(r_cp - pB, Ft)
        if self.apply_loads:
            if self.tail_path == "fast":
                TL.apply(mbs, None, pt, At, None, Q=self.tail_psi_cp.T @ (At.T @ Ft),
                         FT=(Ft, _cross(r_cp - pt, Ft)))
            else:
                TL.apply(mbs, self.tail_w[:, None] * Ft[None, :], pt, At, None)
        # fuselage parasite drag at the CG, against the CG velocity (no moment about the CG)
        Fd = -0.5 * self.tail_p.rho * self.fus_drag_area * float(np.linalg.norm(vB)) * vB
        if self.apply_loads and self.fus_drag_area > 0:
            raw = [np.asarray(Fd, float)]
            self._fd_last = [float(c) for c in
                             extrapolate_midpoint(raw, self._fd_prev, self.order)[0]]
            self._fd_prev = raw
            mbs.SetLoadParameter(self.lFusDrag, "loadVector", self._fd_last)
        # records (state time t)
        rc = self.records
        rc["fuselage_drag_N"].append(float(-Fd[0]))
        rc["t"].append(t)
        rc["lift_N"].append(float(F[:, 2].sum()) + Ft[2] + float(Fd[2]))
        rc["thrust_N"].append(float(F[:, 0].sum()) + Ft[0] + float(Fd[0]))
        rc["moment_cg_Nm"].append(-float(mom[1]))  # nose-up positive
        rc["tail_lift_N"].append(tl["L"])
        rc["tail_drag_N"].append(tl["D"])
        rc["aero_power_W"].append(float(out["P"].sum()))
        rc["separated_strips"].append(int(np.count_nonzero(out["regime"] == 2)))
        rc["twist_max_deg"].append(math.degrees(float(np.abs(th - theta_b).max())))
        self.strip_twist_left.append(th[:n] - theta_b)
        if self.record_nodal_forces:  # ~2.4 kB per step: only when asked (Fig. 5)
            self.strip_F_left.append(forces_all["left"])


def resample_memory(mem: dict, n_new: int) -> dict:
    """The coupling memory of another frequency or step (running-mean history of n_old samples
    over one period) resampled to n_new samples over one period (continuation over a sweep)."""
    hist = np.asarray(mem["theta_hist"], float)
    n_old = hist.shape[0]
    if n_old == n_new:
        return mem
    j = int(mem["hist_i"]) % n_old
    chron = np.concatenate([hist[j:], hist[:j]])          # oldest first
    s_old = (np.arange(n_old) + 0.5) / n_old
    s_new = (np.arange(n_new) + 0.5) / n_new
    new = np.stack([np.interp(s_new, s_old, chron[:, i]) for i in range(hist.shape[1])], 1)
    return {**mem, "theta_hist": new, "hist_i": 0}


def _nodal_areas(X: np.ndarray, T: np.ndarray) -> np.ndarray:
    a = 0.5 * np.linalg.norm(_cross(X[T[:, 1]] - X[T[:, 0]], X[T[:, 2]] - X[T[:, 0]]), axis=1)
    w = np.zeros(len(X))
    for j in range(3):
        np.add.at(w, T[:, j], a / 3.0)
    return w
