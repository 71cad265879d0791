r"""Loose fluid-structure coupling (paper Sec. II.D): the Exudyn shell of the per-step kernel.

At the start of step j+1 (Exudyn's preStep; its ``t`` is already the END of the step, the state
is that of the start) the hook

1. reads the whole state in one bulk call (``systemData.GetODE2Coordinates`` and ``_t``) and
   turns the Euler-parameter rigid nodes into poses (``rotations.py``): a ``KernelState``;
2. calls the pure per-step kernel (``aero/coupling_kernel.py``, or its compiled twin
   ``coupling_kernel_numba.py``, ``FlightConfig.coupling_kernel``): strip kinematics (Eqs.
   5-8), running mean pitch, accelerations, MST strip loads, tail loads, and per body the
   force, torque and modal loads of the nodal forces (strip force at the elastic-axis node,
   strip couple as a force pair on two stiffener nodes; ``aero/strips.py``);
3. applies the loads, held constant during the step: per body one reference-node force, one
   torque and the m modal loads Q = Psi^T A^T f as the force vector of one massless
   ``ObjectGenericODE2`` on the modal node (docs/notes/exudyn.md §4.4; one write for all modes), and
   the fuselage parasite drag at the CG.

Exudyn's generalized-alpha integrator (Arnold and Bruls' form) enforces the equations of
motion at the END of the step, so a load held during step j+1 is second-order accurate only if
it is the load at t_j+1 (tests/test_coupling_order.py measures this on an oscillator with a
known answer: loads at the end converge at order 2, at the midpoint or the start at order 1).
With ``coupling_order`` 1 the loads of state j act during step j+1 (a lag of dt) and the strip
accelerations are first-order backward differences (dt/2 behind): O(dt). With
``coupling_order`` 2 (the default) the loads are extrapolated to the step end, 2 L_j - L_j-1,
and the accelerations are second-order backward differences (BDF2): O(dt^2)
(docs/MODEL.md#time-step, ``studies/timestep_orbit.py``). ``load_path='nodal'``
applies the same loads as one Exudyn force per loaded node instead (slower; used by the test
that the two paths agree).
"""
from __future__ import annotations


import numpy as np

import exudyn as exu
import exudyn.itemInterface as eii

from orni_exudyn.aero.coupling_kernel import (KernelDivergence, KernelMemory, KernelState,  # noqa: F401
                                   backward_acceleration, build_geometry)
from orni_exudyn.aero.mst import MSTParams
from orni_exudyn.aero.strips import build_strips
from orni_exudyn.aero.tail import TailParams, tail_elastic_angle
from orni_exudyn.errors import OrniError
from orni_exudyn.dynamics.rotations import ep_angular_velocities, ep_rotation_matrices, rotvec_rotation_matrices
from orni_exudyn.aero import coupling_kernel_function
from orni_exudyn.fem.mesh import nodal_areas_normals
from orni_exudyn.fem.planform import Planform

OVT = exu.OutputVariableType


class AeroDivergence(OrniError):
    pass


#: loose-coupling schemes (FlightConfig.coupling_order)
COUPLING_ORDERS = {
    1: "loads of the state at the start of a step held during the step; strip accelerations "
       "by a backward difference of the rates (they lag by dt and dt/2)",
    2: "loads extrapolated to the step end (where the generalized-alpha integrator enforces "
       "the equations of motion), 2 L_n - L_n-1; strip accelerations by "
       "the second-order backward difference (3 r_n - 4 r_n-1 + r_n-2) / (2 dt)",
}

#: the mirror image about the x-z plane: of a rotation matrix S A S (elementwise), of a
#: pseudo-vector (angular velocity) -S w
_MIRROR_SS = np.outer([1.0, -1.0, 1.0], [1.0, -1.0, 1.0])
_MIRROR_PS = np.array([-1.0, 1.0, -1.0])

#: the kernel's outputs recorded every step (AeroCoupling.records, besides "t")
RECORDED = ("lift_N", "thrust_N", "moment_cg_Nm", "tail_lift_N", "tail_drag_N", "aero_power_W",
            "separated_strips", "twist_max_deg", "fuselage_drag_N", "wing_lift_N",
            "wing_thrust_N")


def extrapolate_to_step_end(raw: list, prev: list | None, order: int) -> list:
    """Loads to apply during the step from the loads of the current state ``raw`` and of the
    previous one ``prev`` (lists of arrays): order 1 the current ones, order 2 the linear
    extrapolation to the step's end 2 raw - prev (the first step: raw), the time at which
    Exudyn's generalized-alpha integrator enforces the equations of motion."""
    if order == 1 or prev is None:
        return raw
    return [2.0 * a - b for a, b in zip(raw, prev)]


class StateReader:
    """The kernel's state from one bulk read of Exudyn's coordinates (``GetODE2Coordinates``
    and ``_t``; Euler-parameter or rotation-vector rigid nodes, ``rotations.py``)."""

    def __init__(self, model, compiled: bool = False):
        mbs = model.mbs
        self._compiled = None
        if compiled:
            from orni_exudyn.aero.coupling_kernel_numba import rigid_states

            self._compiled = rigid_states
        sd = mbs.systemData
        self.sd = sd
        # a half vehicle (flight.py) has no right-wing body: its state is the left's mirror image
        self.keys = [k for k in ("left", "right", "tail") if k in model.wings]
        self.half = "right" not in model.wings
        self.y_mirror = float(model.p0[1])   # the symmetry plane y = y_mirror (the fuselage's)
        rigid = [model.nFus] + [model.wings[k].body["nRigidBody"] for k in self.keys]
        if self.half:   # the left frame read twice: the second copy becomes the mirror image
            rigid.insert(2, rigid[1])
        types = {str(mbs.GetNode(nr)["nodeType"]) for nr in rigid}
        if types == {"RigidBodyEP"}:
            self.kind = 0
        elif types == {"RigidBodyRotVecLG"}:
            self.kind = 1
        else:
            raise TypeError(f"the coupling reads Euler-parameter or rotation-vector (Lie group) "
                            f"rigid nodes of one kind, got {sorted(types)}")
        self.i_rigid = np.array([sd.GetNodeLTGODE2(n) for n in rigid], int)      # (4, 7 | 6)
        self.ref_rigid = np.array([mbs.GetNodeParameter(n, "referenceCoordinates")
                                   for n in rigid], float)
        self.i_modal = {k: np.asarray(sd.GetNodeLTGODE2(model.wings[k].body["nGenericODE2"]),
                                      int) for k in self.keys}
        if self.half:
            self.i_modal["right"] = self.i_modal["left"]   # mirrored modes: q_right = q_left
        self.i_wing_modal = np.stack([self.i_modal["left"], self.i_modal["right"]])

    def read(self):
        u = self.sd.GetODE2Coordinates()
        ut = self.sd.GetODE2Coordinates_t()
        if self._compiled is not None:
            p, A, v, om = self._compiled(u, ut, self.i_rigid, self.ref_rigid, self.kind)
        else:
            c = self.ref_rigid + u[self.i_rigid]               # (4, 7 | 6) position, rotation
            ct = ut[self.i_rigid]
            if self.kind == 0:
                A = ep_rotation_matrices(c[:, 3:])
                om = ep_angular_velocities(c[:, 3:], ct[:, 3:])
            else:   # velocity coordinates: the body-frame angular velocity
                A = rotvec_rotation_matrices(c[:, 3:])
                om = np.einsum("kij,kj->ki", A, ct[:, 3:])
            p, v = c[:, :3], ct[:, :3]
        if self.half:
            p, A, v, om = self._with_mirror(p, A, v, om)
        return p, A, v, om, u, ut

    def _with_mirror(self, p, A, v, om):
        """Rows (fuselage, left, left, tail) -> (fuselage, left, right, tail) in place: the
        right wing's frame the mirror image of the left's about the plane y = y_mirror:
        position and velocity (vectors) y -> -y, the angular velocity (a pseudo-vector) x, z ->
        -x, -z, the rotation S A S with S = diag(1, -1, 1) (mirror_wing's nodes are S x)."""
        p[2, 1] = 2.0 * self.y_mirror - p[2, 1]
        A[2] *= _MIRROR_SS
        v[2, 1] = -v[2, 1]
        om[2] *= _MIRROR_PS
        return p, A, v, om


def coupling_geometry(model):
    """The kernel's fixed geometry of a model: per main wing its strips, loaded nodes and their
    index map (``wings``), the kernel's ``Geometry``, the tail's nodal weights and its lift
    arm. The tail's lift and drag are distributed over its nodes with area weights shifted so
    that the resultant acts at the quarter-chord point of the mean aerodynamic chord (the
    mid-chord of a triangle)."""
    wings = {}
    strips, xs, psis = [], [], []
    for key in ("left", "right"):
        rw = model.wing_models[key]
        s = build_strips(rw)
        nodes, inv = np.unique(s.nodes().ravel(), return_inverse=True)
        wings[key] = {"strips": s, "nodes": nodes, "idx": inv.reshape(5, -1)}
        strips.append(s)
        xs.append(rw.mesh.nodes)
        psis.append(rw.phi.reshape(rw.n_nodes, 6, -1)[:, :3, :])
    rt = model.wing_models["tail"]
    Xt = rt.mesh.nodes
    w = nodal_areas_normals(Xt, rt.mesh.triangles)[0]
    c0 = float(rt.design.planform["root_chord"])
    x_cp = -0.5 * c0 if rt.design.planform["family"] == "triangle" else -0.25 * c0
    xm = (w * Xt[:, 0]).sum() / w.sum()
    vx = ((w * (Xt[:, 0] - xm) ** 2).sum()) / w.sum()
    beta = (x_cp - xm) / vx
    tail_w = w * (1.0 + beta * (Xt[:, 0] - xm)) / w.sum()   # sum 1, first moment x_cp
    psi_t = rt.phi.reshape(rt.n_nodes, 6, -1)[:, :3, :]
    J3 = np.asarray(model.cfg.vehicle["J3"])
    tail_lx = float(-J3[0] + (c0 / 3.0 if rt.design.planform["family"] == "triangle"
                              else 0.0))
    geom = build_geometry(
        tuple(strips), tuple(xs), tuple(psis), tail_x_cp__T=tail_w @ Xt,
        tail_psi_cp=np.einsum("k,kim->im", tail_w, psi_t), tail_lx=tail_lx,
        fuselage_drag_area=float(model.cfg.vehicle["fuselage_drag_area_m2"]),
        max_elastic=0.5 * float(np.abs(model.main.mesh.nodes[:, 1]).max()))
    # a half vehicle (flight.py) reads its right wing as the left's mirror image (StateReader)
    geom.mirrored = "right" not in model.wings
    return wings, geom, tail_w, tail_lx


class _LoadTargets:
    """The Exudyn loads the kernel's loads are written to. Fast path: per body a force and
    a torque on the reference node and the modal loads as the force vector of one
    ``ObjectGenericODE2`` on the modal node (one write for all modes; it has no mass,
    stiffness or damping). Nodal path: one force per loaded node. Both: the fuselage drag at
    the CG."""

    def __init__(self, model, load_path: str, wings: dict, geom):
        mbs = self.mbs = model.mbs
        self.load_path, self.geom = load_path, geom
        self.lFusDrag = mbs.AddLoad(eii.LoadForceVector(markerNumber=model.mFusNode,
                                                        loadVector=[0, 0, 0]))
        self.targets = {}
        self._writes = None
        # a half vehicle (flight.py): the left body carries the pair, so it takes twice the
        # left wing's loads (the right wing's are their mirror image) and the right has none
        self.factor = {"left": 2.0} if "right" not in model.wings else {}
        # offsets of the bodies' nodal forces in the nodal load vector (left, right, tail)
        self.offsets = {"left": 0, "right": 3 * len(wings["left"]["nodes"]),
                        "tail": 3 * (len(wings["left"]["nodes"]) + len(wings["right"]["nodes"]))}
        for key in [k for k in ("left", "right", "tail") if k in model.wings]:
            wb = model.wings[key]
            nR, nG = wb.body["nRigidBody"], wb.body["nGenericODE2"]
            if load_path == "fast":
                mR = mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=nR))
                self.targets[key] = (
                    mbs.AddLoad(eii.LoadForceVector(markerNumber=mR, loadVector=[0, 0, 0])),
                    mbs.AddLoad(eii.LoadTorqueVector(markerNumber=mR, loadVector=[0, 0, 0])),
                    mbs.AddObject(eii.ObjectGenericODE2(nodeNumbers=[nG],
                                                        forceVector=[0.0] * wb.rw.n_modes)))
            else:
                nodes = wings[key]["nodes"] if key != "tail" else np.arange(wb.rw.n_nodes)
                o = wb.body["oFFRFreducedOrder"]
                self.targets[key] = [mbs.AddLoad(eii.LoadForceVector(
                    markerNumber=mbs.AddMarker(eii.MarkerSuperElementPosition(
                        bodyNumber=o, meshNodeNumbers=[int(i)], weightingFactors=[1.0])),
                    loadVector=[0, 0, 0])) for i in nodes]

    def write(self, L: np.ndarray) -> None:
        """Set the Exudyn loads to the flat load vector L (fast: the kernel's layout; nodal:
        the nodal forces of the three bodies, then the drag)."""
        mbs = self.mbs
        if self._writes is None:
            lay = self.geom.layout
            if self.load_path == "fast":
                self._writes = [(f, t, q, *lay.slices(k), self.factor.get(k))
                                for k, (f, t, q) in self.targets.items()]
            else:
                self._writes = [(l, self.offsets[k] + 3 * i, self.factor.get(k))
                                for k, loads in self.targets.items()
                                for i, l in enumerate(loads)]
        if self.load_path == "fast":
            for lF, lT, oQ, sF, sT, sQ, c in self._writes:
                if c is None:
                    mbs.SetLoadParameter(lF, "loadVector", L[sF])
                    mbs.SetLoadParameter(lT, "loadVector", L[sT])
                    mbs.SetObjectParameter(oQ, "forceVector", L[sQ])
                else:
                    mbs.SetLoadParameter(lF, "loadVector", c * L[sF])
                    mbs.SetLoadParameter(lT, "loadVector", c * L[sT])
                    mbs.SetObjectParameter(oQ, "forceVector", c * L[sQ])
        else:
            for lN, o, c in self._writes:
                f = L[o:o + 3]
                mbs.SetLoadParameter(lN, "loadVector", f if c is None else c * f)
        if self.geom.fuselage_drag_area > 0:
            mbs.SetLoadParameter(self.lFusDrag, "loadVector", L[-3:])


class AeroCoupling:
    """The Exudyn shell of the coupling kernel (``aero/coupling_kernel.py``): reads the state,
    calls the kernel, applies the predicted loads, records."""

    def __init__(self, model, mst: MSTParams | None = None, tail: TailParams | None = None,
                 load_path: str = "fast", apply_loads: bool = True,
                 record_nodal_forces: bool = False):
        self.m = model
        self.mst = mst or MSTParams(aspect_ratio=self._aspect_ratio(model))
        self.tail_p = tail or TailParams()
        self.apply_loads = apply_loads
        self.record_nodal_forces = record_nodal_forces
        self.order = int(model.cfg.coupling_order)
        self._kernel, self.kernel_name = coupling_kernel_function(model.cfg.coupling_kernel)
        self.use_camber = model.cfg.strip_camber
        self.use_moment = model.cfg.strip_couple
        # the strip couple acts as a force pair on the EA node and the PAIR node (P2, or an EA
        # stiffener node when the axis is on the leading edge; aero/strips.py), both on
        # stiffeners. A pair on skin nodes makes the light membrane carry the aerodynamic
        # torsional stiffness and damping explicitly; measured: it diverges
        # within 20 ms at 12 m/s (P2/P3) or even at 5 m/s (P2/P4).
        self.load_path = load_path
        self.wings, self.geom, self.tail_w, self.tail_lx = coupling_geometry(model)
        self.mem = KernelMemory()
        self._last = None       # the loads applied during the last step (flat vector)
        self._prev_raw = None   # the loads of the previous state (order 2: extrapolation)
        self.targets = _LoadTargets(model, load_path, self.wings, self.geom)
        self._reader = None
        self.records: dict[str, list] = {k: [] for k in ("t", *RECORDED)}
        self._n = self.geom.n
        self.strip_twist_left: list[np.ndarray] = []   # elastic twist theta_k - theta_body (rad)
        self.strip_F_left: list[np.ndarray] = []       # nodal forces of the left wing (N)
        model.load_hooks.append(self.step)

    # ------------------------------------------------------------------ memory (restarts)
    def get_memory(self) -> dict | None:
        """The coupling's memory at the current state: the running-mean pitch history (one
        flapping period of strip angles, a ring buffer), the last strip rate differences and
        the loads of the last step. With :meth:`set_memory` a run restarted from a stored
        state continues as if uninterrupted."""
        mem = self.mem
        if mem.theta_hist is None:
            return None
        d1, d2 = mem.diffs
        return {"theta_hist": mem.theta_hist.copy(), "hist_i": int(mem.hist_i),
                "rate_diffs": (d1.copy(), None if d2 is None else d2.copy()),
                "loads": (None if self._last is None else self._last.copy(),
                          None if self._prev_raw is None else self._prev_raw.copy())}

    def set_memory(self, mem: dict, n_hist: int, theta_shift: float = 0.0) -> None:
        """Restore a memory from :meth:`get_memory` (resampled to ``n_hist`` samples per period
        if it comes from another step or frequency). ``theta_shift`` (rad) shifts the pitch
        history with a body-pitch perturbation of the restarted state. The backward-difference
        accelerations continue from the stored ones: the first step after the restart sets the
        previous rates to ``rates - acc dt`` (no spurious acceleration from a changed rate)."""
        mem = resample_memory(mem, n_hist)
        k = self.mem
        k.theta_hist = np.asarray(mem["theta_hist"], float) + theta_shift
        k.hist_sum = k.theta_hist.sum(0)
        k.hist_i = int(mem["hist_i"])
        d1, d2 = mem["rate_diffs"]
        k.restart_diffs = (np.asarray(d1, float).copy(),
                           None if d2 is None else np.asarray(d2, float).copy())
        k.diffs = k.restart_diffs
        # the loads acting during the last step before the stored state: Exudyn computes the
        # initial accelerations of the restarted solve with them, as in an uninterrupted run
        last, prev = mem.get("loads") or (None, None)
        if last is not None:
            self._last = np.asarray(last, float).copy()
            self._prev_raw = None if prev is None else np.asarray(prev, float).copy()
            self._write(self._last)

    def clear_records(self) -> None:
        for v in self.records.values():
            v.clear()
        self.strip_twist_left.clear()
        self.strip_F_left.clear()

    @staticmethod
    def _aspect_ratio(model) -> float:
        return Planform.from_design(model.main.design).aspect_ratio()

    # ------------------------------------------------------------------ the hook
    def nodal_forces(self, key: str, F: np.ndarray, fp: np.ndarray) -> np.ndarray:
        """Forces (k, 3) on the loaded nodes ``wings[key]["nodes"]`` of one wing from its strip
        forces F (n, 3) at EA and the couple's pair fp (n, 3): -fp on EA, +fp on PAIR."""
        W = self.wings[key]
        i2, i3, i4, iea, ipr = W["idx"]
        f = np.zeros((len(W["nodes"]), 3))
        np.add.at(f, iea, F - fp)
        np.add.at(f, ipr, fp)
        return f

    def _write(self, L: np.ndarray) -> None:
        self.targets.write(L)

    def kernel_state(self, model, t: float) -> KernelState:
        """The kernel's input at the current (start-of-step) configuration; t the state time."""
        if self._reader is None:
            self._reader = StateReader(model, compiled=self.kernel_name == "numba")
        R = self._reader
        p, A, v, om, u, ut = R.read()
        de = model.tail_angle(t)
        de_dot = (model.tail_angle(t + 1e-6) - model.tail_angle(t - 1e-6)) / 2e-6
        q_T, qd_T = u[R.i_modal["tail"]], ut[R.i_modal["tail"]]
        if self.tail_p.elastic_flow:
            e, e_dot = tail_elastic_angle(self.geom.tail_psi_cp, self.geom.tail_x_cp__T, q_T,
                                          qd_T)
            de, de_dot = de + e, de_dot + e_dot
        return KernelState(r_B__G=p[0], A_GB=A[0], v_B__G=v[0], om_B__G=om[0], r_W__G=p[1:3],
                           A_GW=A[1:3], v_W__G=v[1:3], om_W__G=om[1:3], q_W=u[R.i_wing_modal],
                           qd_W=ut[R.i_wing_modal], r_T__G=p[3], A_GT=A[3],
                           q_T=q_T, tail_angle=de, tail_angle_rate=de_dot)

    def step(self, model, t_end: float) -> None:
        cfg = model.cfg
        dt = cfg.dt
        t = t_end - dt
        st = self.kernel_state(model, t)
        nodal = self.load_path == "nodal"
        try:
            out = self._kernel(self.geom, st, self.mem, dt, cfg.frequency_hz, self.mst,
                               self.tail_p, self.order, self.use_camber, self.use_moment,
                               strip_forces=nodal or self.record_nodal_forces)
        except KernelDivergence as e:
            raise AeroDivergence(str(e)) from None
        n = self._n
        if self.record_nodal_forces:  # ~2.4 kB per step: only when asked (Fig. 5)
            self.strip_F_left.append(self.nodal_forces("left", out["F"][:n], out["fp"][:n]))
        if self.apply_loads:
            raw = out["loads"]
            if nodal:
                lay = self.geom.layout
                Ft = raw[lay.slices("tail")[0]]
                raw = np.concatenate([
                    self.nodal_forces("left", out["F"][:n], out["fp"][:n]).ravel(),
                    self.nodal_forces("right", out["F"][n:], out["fp"][n:]).ravel(),
                    (self.tail_w[:, None] * Ft[None, :]).ravel(), raw[lay.drag]])
            self._last = extrapolate_to_step_end([raw], [self._prev_raw]
                                              if self._prev_raw is not None else None,
                                              self.order)[0]
            self._prev_raw = raw
            self._write(self._last)
        # records (state time t)
        rc = self.records
        rc["t"].append(t)
        for k in RECORDED:
            rc[k].append(out[k])
        self.strip_twist_left.append(out["twist_left"])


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


