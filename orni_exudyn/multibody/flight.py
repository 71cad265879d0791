"""Exudyn flight model: rigid fuselage, two flapping CB-FFRF main wings, a CB-FFRF tail.

Bodies and joints (paper Sec. II.B, Fig. 3; frames in AXES.md):

- fuselage: rigid body whose node is the vehicle CG (origin of B), gravity on;
- left / right main wing: ``ObjectFFRFreducedOrder`` bodies from the main-wing design (the
  right one mirrored), reference frames at J1 / J1 mirrored, joined to the fuselage by an
  ``ObjectJointGeneric`` with all 6 axes locked and the rotation offset ``±kappa(t)`` about
  x_B: the flapping angle is imposed exactly at position level (docs/notes/exudyn.md §4.1);
- tail: ``ObjectFFRFreducedOrder`` from the tail design at J3, locked joint with the offset
  ``delta_e(t)`` about y_B (trailing edge up positive), changeable during a run with a C2 ramp;
- degrees of freedom: ``longitudinal`` (a generic joint to ground locks y, roll and yaw),
  ``6dof`` (free), ``tethered`` (CG held at a fixed pitch, optionally moving at constant speed
  along x_G, like a wind-tunnel mount);
- symmetric half vehicle (``FlightConfig.half_vehicle``, longitudinal only, the default): the
  vehicle is mirror-symmetric about the body x-z plane and so is its longitudinal motion, so
  one left-wing body carries the pair. Its mass, stiffness and damping terms are doubled
  (``bridge.add_wing_body(scale=2)``; gravity follows the mass) and so are its air loads
  (``coupling.py``; the kernel sees the right wing as the left's mirror image): its equations
  are twice the left wing's, so it moves as the left wing of the two-wing model, and its joint
  reaction on the fuselage is twice the left wing's. The longitudinal components of that are
  the pair's (left + mirrored right); the lateral ones (y force, x and z moments), which cancel
  in the two-wing model, are taken by the ground joint, whose locked axes are exactly y, roll
  and yaw. The records (``recording.py``) halve the body's joint reaction and add the right
  wing as the mirror image of the left one;
- hand launch: a force at the CG during ``launch_time``; every body starts with the launch
  speed along x_G.

Per-step loads: ``FlightModel.load_hooks`` is a list of callables ``hook(model, t)`` run in the
preStep user function (state of the start of the step, loads applied during the step); the
aerodynamics plug in there. Divergence (NaN, Newton failure, |pitch| > 90 deg, altitude below
the floor) stops the run with one message and keeps what was computed.
"""
from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

import exudyn as exu
import exudyn.itemInterface as eii
import exudyn.utilities as exuu

from orni_exudyn.multibody.bridge import add_wing_body
from orni_exudyn.errors import InputError
from orni_exudyn.dynamics.kinematics import Flapping, smoothstep5
from orni_exudyn.vehicle.parameters import box_inertia, pitch_from_rotation, rot_x, rot_y
from orni_exudyn.multibody.wingmodel import ReducedWing, mirror_wing, reduce_wing

if TYPE_CHECKING:
    from orni_exudyn.io.results import FlightResult

from orni_exudyn.vehicle.config import (DEFAULT_DT, DOF_MODES, LINEAR_SOLVERS, MAX_STEPS,  # noqa: F401
                     FlightConfig)
from orni_exudyn.dynamics.rotations import RIGID_NODE_TYPES
from orni_exudyn.aero.mst import MSTParams
from orni_exudyn.aero.tail import TailParams
from orni_exudyn.multibody.coupling import AeroCoupling
from orni_exudyn.fem.planform import Planform
from orni_exudyn.multibody.recording import flight_result
from orni_exudyn.io.results import write_json_atomic

OVT = exu.OutputVariableType

INTERRUPTED = "interrupted by the user"


def solver_failure_reason(e: Exception) -> str:
    """The stop reason of an exception out of Exudyn's solve. A Ctrl-C that arrives while
    Exudyn runs a Python user function (a joint offset, the preStep) comes out as a
    "USER FUNCTION" error with KeyboardInterrupt in its text: that is an interruption, not a
    Newton failure (a trim or sweep must never keep it as a result)."""
    msg = str(e).strip()
    if "KeyboardInterrupt" in msg:
        return f"{INTERRUPTED} (during the solve)"
    return f"solver failure (Newton did not converge): {msg}"


@dataclass
class WingBody:
    name: str
    rw: ReducedWing
    side: float                 # +1 left / tail, -1 right
    body: dict                  # Exudyn dict (nRigidBody, nGenericODE2, oFFRFreducedOrder)
    joint: int = -1
    position0: np.ndarray = None
    sensors: dict = field(default_factory=dict)


#: the degrees of freedom whose flights are mirror-symmetric, flown with the half vehicle
#: (FlightConfig.half_vehicle): tethered at 12 Hz the pair of bodies and the half vehicle agree
#: to 1e-9 relative in every cycle mean, the half vehicle 25 % faster (tests/test_half_vehicle.py)
HALF_VEHICLE_DOFS = ("longitudinal", "tethered")


class FlightModel:
    """Build with a FlightConfig; ``run()`` integrates and returns a FlightResult."""

    def __init__(self, config: FlightConfig, main: ReducedWing | None = None,
                 tail: ReducedWing | None = None):
        self.cfg = config.validated()
        v = self.cfg.vehicle
        self.main = main if main is not None else reduce_wing(self.cfg.main_design)
        self.tail = tail if tail is not None else reduce_wing(self.cfg.tail_design)
        self.main_right = mirror_wing(self.main)
        #: the reduced wings flown, keys left / right / tail (with a half vehicle the right one
        #: is the left's mirror image, not a body of its own)
        self.wing_models = {"left": self.main, "right": self.main_right, "tail": self.tail}
        #: longitudinal flight with one main-wing body for the symmetric pair (module docstring)
        self.half = bool(self.cfg.half_vehicle) and self.cfg.dof in HALF_VEHICLE_DOFS
        self.flap = Flapping(self.cfg.frequency_hz, math.radians(v["kappa_mean_deg"]),
                             math.radians(v["kappa_amplitude_deg"]), v["ramp_time"])
        self._tail_from = math.radians(v["tail_angle_deg"])
        self._tail_to = self._tail_from
        self._tail_t0 = 0.0
        self.load_hooks: list = []
        self.stop_reason: str | None = None
        self.stop_time: float | None = None
        self.finish_reason: str | None = None   # a hook ended the run early on purpose
        self._launch_on = None                  # launch force currently applied (None: unset)
        self._interrupt = False                 # Ctrl-C during the solve (FlightModel.solve)
        self._build()

    # ------------------------------------------------------------------ tail deflection
    def tail_angle(self, t: float) -> float:
        """Commanded delta_e (rad) at time t (C2 ramp between set values)."""
        T = self.cfg.vehicle["tail_ramp_time"]
        if T <= 0 or t >= self._tail_t0 + T:
            return self._tail_to
        r = smoothstep5((t - self._tail_t0) / T)[0]
        return self._tail_from + r * (self._tail_to - self._tail_from)

    def set_tail_angle(self, deg: float, t_now: float) -> None:
        """Change the tail mean deflection during a run (smooth C2 ramp from now on)."""
        if not (math.isfinite(deg) and -45 <= deg <= 45):
            raise InputError(f"tail angle {deg!r} deg out of range [-45, 45]", "tail_angle_deg")
        self._tail_from = self.tail_angle(t_now)
        self._tail_to = math.radians(deg)
        self._tail_t0 = t_now

    # ------------------------------------------------------------------ build
    def _build(self) -> None:
        """The Exudyn model: fuselage, the three flexible bodies and their joints, the
        fuselage's degrees of freedom, the external loads, the air-load coupling, sensors."""
        cfg = self.cfg
        self.SC = exu.SystemContainer()
        mbs = self.mbs = self.SC.AddSystem()
        A0, p0, vel0 = _initial_state(self)
        g = [0.0, 0.0, -cfg.vehicle["gravity"]]
        rws, A_BW, r_BW = _placements(self)
        _add_fuselage(self, mbs, A0, p0, vel0, g, rws, A_BW, r_BW)
        oGround = mbs.AddObject(eii.ObjectGround())
        _add_wings(self, mbs, A0, p0, vel0, g, rws, A_BW, r_BW)
        _fuselage_dof(self, mbs, oGround, A0, p0)
        _add_external_loads(self, mbs)
        self.aero = _air_loads(self) if cfg.aero else None
        if cfg.rigid:
            _freeze_modes(self, mbs)
        _add_sensors(self)
        mbs.SetPreStepUserFunction(self._pre_step)
        mbs.Assemble()

    # ------------------------------------------------------------------ run
    def _pre_step(self, mbs, t: float) -> bool:
        if self._interrupt:   # Ctrl-C during the solve (FlightModel.solve)
            return self._stop(f"{INTERRUPTED} at t = {t - self.cfg.dt:.4f} s", t - self.cfg.dt)
        try:
            r_B__G = np.asarray(mbs.GetNodeOutput(self.nFus, OVT.Position))
            A_GB = np.asarray(mbs.GetNodeOutput(self.nFus, OVT.RotationMatrix)).reshape(3, 3)
            self.fus_pose = (r_B__G, A_GB)  # the start-of-step state, for the load hooks
            t_state = t - self.cfg.dt
            # on Python floats: two np.all(np.isfinite(...)) reductions of these 3 and 9
            # numbers cost ~14 us per step, more than the test
            if not all(map(math.isfinite, r_B__G.tolist() + A_GB.ravel().tolist())):
                return self._stop(f"NaN or infinity in the fuselage state at t = {t_state:.4f} s",
                                  t_state)
            pitch = math.degrees(pitch_from_rotation(A_GB))
            if abs(pitch) > 90.0:
                return self._stop(f"pitch {pitch:.1f} deg beyond +-90 deg at t = {t_state:.4f} s",
                                  t_state)
            if self.cfg.dof != "tethered" and r_B__G[2] < self.cfg.floor_altitude:
                return self._stop(f"altitude {r_B__G[2]:.3f} m below the floor "
                                  f"{self.cfg.floor_altitude:g} m at t = {t_state:.4f} s", t_state)
            on = t <= self.cfg.launch["launch_time"] + 1e-12
            if on != self._launch_on:   # written when it changes (a restart sets it again)
                F_launch__G = self.F_launch if on else np.zeros(3)
                mbs.SetLoadParameter(self.lLaunch, "loadVector", list(F_launch__G))
                self._launch_on = on
            for hook in self.load_hooks:
                hook(self, t)
            if self.finish_reason is not None:
                return False
            if self.cfg.progress and (t >= self._next_progress
                                      or time.perf_counter() >= self._next_progress_wall):
                _print_progress(self, t)
            set_joint_offsets(self, t)   # the prescribed motion at the step's end
            return True
        except KeyboardInterrupt:  # Ctrl-C: stop after this step and keep what was computed
            return self._stop(f"interrupted by the user at t = {t - self.cfg.dt:.4f} s",
                              t - self.cfg.dt)
        except Exception as e:  # noqa: BLE001 - a user-function error must stop the run cleanly
            return self._stop(f"error in the per-step update at t = {t:.4f} s: {e}", t)

    def checkpoint_to(self, out_dir, every_s: float = 0.5) -> None:
        """Write the run to ``out_dir`` as it goes (``add_checkpoint_hook``)."""
        add_checkpoint_hook(self, out_dir, every_s)

    def set_disturbance(self, force__G=(0.0, 0.0, 0.0), torque__G=(0.0, 0.0, 0.0)) -> None:
        """External force and torque on the fuselage at the CG, global frame (held until
        changed; a load hook can shape pulses with it, see ``disturbance.py``)."""
        self.mbs.SetLoadParameter(self.lDistF, "loadVector", [float(c) for c in force__G])
        self.mbs.SetLoadParameter(self.lDistM, "loadVector", [float(c) for c in torque__G])

    def finish(self, reason: str) -> None:
        """End the run successfully after this step (e.g. a trim search has converged)."""
        self.finish_reason = reason

    def _stop(self, reason: str, t: float) -> bool:
        self.stop_reason = reason
        self.stop_time = t
        return False

    def simulation_settings(self) -> exu.SimulationSettings:
        return simulation_settings(self.cfg)

    def solve(self, ss) -> bool:
        """``SolveDynamic`` with these settings, quiet and interruptible (``solve_quietly``)."""
        set_joint_offsets(self, ss.timeIntegration.startTime)
        return solve_quietly(self, ss)

    def run(self) -> "FlightResult":
        ss = self.simulation_settings()
        self._t_wall0 = time.perf_counter()
        self._next_progress = 0.0
        self._next_progress_wall = math.inf   # set by the first line
        ok = self.solve(ss)
        wall = time.perf_counter() - self._t_wall0
        if not ok and self.stop_reason is None and self.finish_reason is None:
            self.stop_reason = "solver failure (Newton did not converge)"
        return flight_result(self, wall)


# ------------------------------------------------------------------ build
def _initial_state(model):
    """A_GB, r_B__G and v_B__G at t = 0 (tethered: the mount's pitch and inflow)."""
    cfg, L = model.cfg, model.cfg.launch
    if cfg.dof == "tethered":
        theta0, U0 = math.radians(cfg.tether_pitch_deg), cfg.tether_speed
    else:
        theta0, U0 = math.radians(L["initial_pitch_deg"]), L["launch_speed"]
    A0 = rot_y(-theta0)  # nose up = negative rotation about y_B (AXES.md)
    p0 = np.array([0.0, 0.0, L["initial_altitude"]])
    model.A_fus0, model.p0 = A0, p0
    return A0, p0, [U0, 0.0, 0.0]


def _placements(model):
    """The reduced wings and their undeformed placements in B at t = 0 (A_BW, r_BW)."""
    v = model.cfg.vehicle
    J1 = np.array(v["J1"])
    km = math.radians(v["kappa_mean_deg"])
    de0 = math.radians(v["tail_angle_deg"])
    A_BW = {"left": rot_x(km), "right": rot_x(-km), "tail": rot_y(de0)}
    r_BW = {"left": J1, "right": J1 * [1, -1, 1], "tail": np.array(v["J3"])}
    rws = {"left": model.main, "right": model.main_right, "tail": model.tail}
    return rws, A_BW, r_BW


def _add_fuselage(model, mbs, A0, p0, vel0, g, rws, A_BW, r_BW) -> None:
    """The rigid fuselage, its centre of mass placed so that the vehicle CG is B's origin."""
    cfg, v = model.cfg, model.cfg.vehicle
    mf = v["fuselage_mass"]
    first = sum(rw.mass * (r_BW[k] + A_BW[k] @ rw.com) for k, rw in rws.items())
    model.r_fus_com__B = -first / mf
    model.total_mass = mf + sum(rw.mass for rw in rws.values())
    I_fus = box_inertia(mf, v["fuselage_length"], v["fuselage_width"], v["fuselage_height"])
    inertia = exuu.RigidBodyInertia(mass=mf, inertiaTensor=I_fus, com=model.r_fus_com__B,
                                    inertiaTensorAtCOM=True)
    node_type = getattr(exu.NodeType, RIGID_NODE_TYPES[cfg.rigid_nodes])
    model.oFus = mbs.CreateRigidBody(inertia=inertia, referencePosition=list(p0),
                                     referenceRotationMatrix=A0, initialVelocity=vel0,
                                     gravity=g, nodeType=node_type)
    model.nFus = mbs.GetObject(model.oFus)["nodeNumber"]
    model.mFusNode = mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=model.nFus))


def _add_wings(model, mbs, A0, p0, vel0, g, rws, A_BW, r_BW) -> None:
    """The flexible bodies, each on a locked joint whose rotation offset imposes +-kappa(t)
    about x_B (main wings) or delta_e(t) about y_B (tail). A half vehicle has no right wing:
    the left one carries the pair, with doubled mass and stiffness (bridge.add_wing_body)."""
    cfg = model.cfg
    model.wings = {}   # key -> WingBody: the bodies of the model
    # the skin panels' quasi-steady air damping pi rho U_ref (none without air loads acting)
    rho = cfg.aero_params.get("rho", MSTParams.__dataclass_fields__["rho"].default)
    skin_c = (math.pi * rho * cfg.vehicle["skin_air_damping_speed"]
              if cfg.aero and cfg.fsi else 0.0)
    for key in (("left", "tail") if model.half else ("left", "right", "tail")):
        rw = rws[key]
        pos = p0 + A0 @ r_BW[key]
        body = add_wing_body(mbs, rw, position=pos, rotation=A0 @ A_BW[key], velocity=vel0,
                             gravity=g, stiffness_damping=cfg.vehicle["structural_damping"],
                             name=key, rigid_nodes=cfg.rigid_nodes,
                             scale=2.0 if model.half and key == "left" else 1.0,
                             skin_air_damping=(0.0 if key == "tail" else skin_c))
        wb = WingBody(key, rw, -1.0 if key == "right" else 1.0, body, position0=pos)
        mF = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=model.oFus,
                                               localPosition=list(r_BW[key])))
        mW = mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=body["nRigidBody"]))
        # the offset at position level; Exudyn 1.13.6 does not implement the joint's
        # offsetUserFunction_t ("NOT IMPLEMENTED YET" in its docstring), so none is given.
        # The offset function returns its parameters, which set_joint_offsets writes for the
        # step's end time before each step's Newton iteration (one write per joint and step
        # instead of kappa(t) in Python at every constraint evaluation)
        wb.joint = mbs.AddObject(eii.ObjectJointGeneric(
            markerNumbers=[mF, mW], constrainedAxes=[1] * 6,
            offsetUserFunctionParameters=joint_offset(model, wb, 0.0),
            offsetUserFunction=_offset_parameters))
        model.wings[key] = wb


def _offset_parameters(mbs, t, i, p):
    """The prescribed joints' offset function: the offsets written by set_joint_offsets."""
    return p


def joint_offset(model, wb, t: float) -> list:
    """The prescribed offset of a wing's joint at time t: the flap angle side*kappa(t) of a
    main wing about x, the tail angle delta_e(t) about y."""
    if wb.name == "tail":
        return [0.0, 0.0, 0.0, 0.0, model.tail_angle(t), 0.0]
    return [0.0, 0.0, 0.0, wb.side * model.flap.kappa(t), 0.0, 0.0]


def set_joint_offsets(model, t: float) -> None:
    """Write every prescribed joint's offset at time t (the coming step's end, or a solve's
    start time, where the solver evaluates the constraints)."""
    for wb in model.wings.values():
        model.mbs.SetObjectParameter(wb.joint, "offsetUserFunctionParameters",
                                     joint_offset(model, wb, t))


def _fuselage_dof(model, mbs, oGround, A0, p0) -> None:
    """Longitudinal: x-z translation and pitch free; tethered: all held, moving at U along
    x_G; 6dof: free. The ground marker sits at the initial CG with the initial attitude."""
    cfg = model.cfg
    mG = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=oGround,
                                           localHT=exu.HT(rotation=A0, translation=p0)))
    model.jFus = None
    if cfg.dof == "longitudinal":
        model.jFus = mbs.AddObject(eii.ObjectJointGeneric(
            markerNumbers=[mG, model.mFusNode], constrainedAxes=[0, 1, 0, 1, 0, 1]))
    elif cfg.dof == "tethered":
        U = cfg.tether_speed
        # the translation offset acts along the ground marker axes (= x_G), measured

        def off(mbs_, t, i, p, U=U):
            return [U * t, 0, 0, 0, 0, 0]

        model.jFus = mbs.AddObject(eii.ObjectJointGeneric(
            markerNumbers=[mG, model.mFusNode], constrainedAxes=[1] * 6,
            offsetUserFunction=off))


def _add_external_loads(model, mbs) -> None:
    """The hand-launch force (set in preStep) and the disturbance force and torque (G) at
    the CG (zero unless a hook sets them)."""
    cfg, L = model.cfg, model.cfg.launch
    m = model.mFusNode
    model.lLaunch = mbs.AddLoad(eii.LoadForceVector(markerNumber=m, loadVector=[0, 0, 0]))
    model.lDistF = mbs.AddLoad(eii.LoadForceVector(markerNumber=m, loadVector=[0, 0, 0]))
    model.lDistM = mbs.AddLoad(eii.LoadTorqueVector(markerNumber=m, loadVector=[0, 0, 0]))
    a = math.radians(L["launch_angle_deg"])
    model.F_launch = L["launch_force"] * np.array([math.cos(a), 0.0, math.sin(a)])
    if cfg.dof == "tethered":
        model.F_launch = np.zeros(3)


def _air_loads(model):
    """The air-load coupling (coupling.AeroCoupling) with the vehicle's MST and tail
    parameters; the strip theory's aspect ratio from the main wing's planform."""
    cfg = model.cfg
    ar = Planform.from_design(model.main.design).aspect_ratio()
    try:
        mst = MSTParams(**{"aspect_ratio": ar, **cfg.aero_params})
        tail = TailParams(**cfg.tail_params)
    except TypeError as e:
        raise InputError(f"unknown aerodynamic parameter ({e})", "aero_params") from None
    return AeroCoupling(model, mst, tail, load_path=cfg.load_path, apply_loads=cfg.fsi,
                        record_nodal_forces=cfg.record_nodal_forces)


def _freeze_modes(model, mbs) -> None:
    """Rigid wings (those of ``rigid_wings``): every modal coordinate held at zero by a
    coordinate constraint."""
    nG = mbs.AddNode(eii.NodePointGround())
    mGc = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=nG, coordinate=0))
    which = model.cfg.rigid_wings
    for key, wb in model.wings.items():
        if which != "all" and (key == "tail") != (which == "tail"):
            continue
        for j in range(wb.rw.n_modes):
            mq = mbs.AddMarker(eii.MarkerNodeCoordinate(
                nodeNumber=wb.body["nGenericODE2"], coordinate=j))
            mbs.AddObject(eii.CoordinateConstraint(markerNumbers=[mGc, mq]))


def _add_sensors(model) -> None:
    """The fuselage's and every body's node states, modal coordinates, joint loads, tip."""
    mbs = model.mbs
    S = lambda **kw: mbs.AddSensor(eii.SensorNode(storeInternal=True, **kw))  # noqa: E731
    model.sFus = {k: S(nodeNumber=model.nFus, outputVariableType=o) for k, o in (
        ("pos", OVT.Position), ("vel", OVT.Velocity), ("A", OVT.RotationMatrix),
        ("omega", OVT.AngularVelocity))}
    for key, wb in model.wings.items():
        n = wb.body["nRigidBody"]
        wb.sensors = {k: S(nodeNumber=n, outputVariableType=o) for k, o in (
            ("pos", OVT.Position), ("vel", OVT.Velocity), ("A", OVT.RotationMatrix),
            ("omega", OVT.AngularVelocity))}
        ng = wb.body["nGenericODE2"]
        wb.sensors["q"] = S(nodeNumber=ng, outputVariableType=OVT.Coordinates)
        wb.sensors["q_t"] = S(nodeNumber=ng, outputVariableType=OVT.Coordinates_t)
        for k, o in (("torque", OVT.TorqueLocal), ("force", OVT.ForceLocal)):
            wb.sensors[k] = mbs.AddSensor(eii.SensorObject(
                objectNumber=wb.joint, outputVariableType=o, storeInternal=True))
        wb.tip_node = tip_node(wb.rw, key)
        wb.sensors["tip"] = mbs.AddSensor(eii.SensorSuperElement(
            bodyNumber=wb.body["oFFRFreducedOrder"], meshNodeNumber=int(wb.tip_node),
            outputVariableType=OVT.DisplacementLocal, storeInternal=True))


def tip_node(rw: ReducedWing, key: str) -> int:
    """The recorded tip node: P1 of a main wing, the tail's trailing edge on the centreline."""
    X = rw.mesh.nodes
    if key == "tail":  # farthest from the joint J3: trailing edge on the centreline
        return int(np.argmin(np.hypot(X[:, 0] - X[:, 0].min(), X[:, 1])))
    le = rw.mesh.node_sets["leading_edge"]  # wingtip point P1: leading-edge tip
    return int(le[np.argmax(np.abs(X[le, 1]))])


#: a progress line at least this often [s of wall time] (besides every tenth of the flight)
PROGRESS_WALL_S = 4.0


def _print_progress(model, t: float) -> None:
    """One progress line on stderr (FlightConfig.progress), then the next one's time."""
    cfg = model.cfg
    el = time.perf_counter() - model._t_wall0
    extra = "".join(f"; {h.progress_text()}" for h in model.load_hooks
                    if hasattr(h, "progress_text"))   # e.g. the trim search's state
    print(f"  {cfg.frequency_hz:g} Hz: t = {t:7.3f} / {cfg.duration:g} s "
          f"({100 * t / cfg.duration:5.1f} %), wall {el:6.1f} s{extra}",
          file=sys.stderr, flush=True)
    if t >= model._next_progress:
        model._next_progress += max(cfg.duration / 10, 0.5)
    model._next_progress_wall = time.perf_counter() + PROGRESS_WALL_S


def add_checkpoint_hook(model, out_dir, every_s: float = 0.5) -> None:
    """Write the run to ``out_dir`` as it goes: ``run.json`` with status "running" and the
    parameters now, then the time series and summary so far every ``every_s`` of
    simulated time or a fifth of the time flown, whichever is longer (atomic files): a
    killed run leaves its data up to the last checkpoint, marked ``"partial": true``. The
    final write replaces them."""
    from dataclasses import asdict

    d = Path(out_dir)
    d.mkdir(parents=True, exist_ok=True)
    write_json_atomic(d / "run.json", {"parameters": asdict(model.cfg),
                                       "summary": {"status": {"ok": None,
                                                              "running": True}}})
    nxt = [every_s]

    def hook(model, t):
        if t < nxt[0]:
            return
        nxt[0] = t + max(every_s, 0.2 * t)   # O(n log n) writing for long runs
        r = flight_result(model, time.perf_counter() - model._t_wall0)
        r.status.update({"ok": None, "running": True, "partial": True,
                         "reason": f"checkpoint at t = {float(r.t[-1]):.3f} s"})
        r.write(d)

    model.load_hooks.append(hook)


def simulation_settings(cfg: FlightConfig) -> exu.SimulationSettings:
    """Exudyn's settings of a flight: generalized-alpha, modified Newton, sensors every step."""
    ss = exu.SimulationSettings()
    n = max(int(round(cfg.duration / cfg.dt)), 1)
    ti = ss.timeIntegration
    ti.numberOfSteps = n
    ti.endTime = n * cfg.dt
    ti.verboseMode = 0
    ti.adaptiveStep = False
    ti.generalizedAlpha.spectralRadius = cfg.spectral_radius
    ti.generalizedAlpha.computeInitialAccelerations = True
    ti.newton.useModifiedNewton = True
    ti.newton.relativeTolerance = cfg.newton_tolerance
    ti.newton.absoluteTolerance = 1e-2 * cfg.newton_tolerance
    ss.solution.file.write = bool(cfg.solution_file)
    if cfg.solution_file:   # every coordinate, every solution_write_period (SolutionViewer)
        ss.solution.file.name = str(cfg.solution_file)
        ss.solution.file.writePeriod = max(cfg.solution_write_period, cfg.dt)
    ss.solution.sensors.writePeriod = cfg.dt
    ss.linearSolver.solverType = getattr(exu.LinearSolverType, cfg.linear_solver)
    ss.show.computationTime = False
    ss.show.statistics = False
    return ss


def solve_quietly(model, ss) -> bool:
    """``SolveDynamic`` with these settings: Exudyn's console output off (it warns about
    the preStep's allocations in every step, which would corrupt --json output; solver
    errors still arrive as exceptions and become the stop reason), and Ctrl-C turned into
    a request that the next preStep honours (a clean stop "interrupted by the user", never
    an exception inside Exudyn's C++ callbacks, which would come out as a Newton failure).
    Returns Exudyn's ok."""
    import signal
    import threading

    model._interrupt = False
    main = threading.current_thread() is threading.main_thread()
    old = None
    if main:
        def on_sigint(signum, frame):
            model._interrupt = True

        old = signal.signal(signal.SIGINT, on_sigint)
    exu.config.suppressWarnings = True
    exu.SetWriteToConsole(False)   # the warning is written with Exudyn's own print
    try:
        ok = model.mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    except (RuntimeError, ValueError) as e:
        ok = False
        if model.stop_reason is None or model._interrupt:
            model.stop_reason = (f"{INTERRUPTED} (during the solve)" if model._interrupt
                                else solver_failure_reason(e))
    finally:
        exu.SetWriteToConsole(True)
        exu.config.suppressWarnings = False
        if main:
            signal.signal(signal.SIGINT, old)
    if model._interrupt and not str(model.stop_reason or "").startswith(INTERRUPTED):
        model.stop_reason = f"{INTERRUPTED} (during the solve)"
        ok = False
    return ok
