r"""The flight model as a flapping-period map, for the shooting trim (Exudyn side).

One :class:`PeriodMap` owns one longitudinal :class:`~orni_exudyn.multibody.flight.FlightModel` at one
flapping frequency f and integrates it over whole flapping periods T = 1/f from a given state,
always starting at the same flap phase 0 (t0 = ramp_time / 2 + k T after the C2 start ramp, where
the imposed motion is exactly T-periodic). The time step is T / N with N = ceil(T / dt), so a
period is a whole number of steps and successive maps start and end on flap phase 0 exactly.

State at flap phase 0 (:class:`OrbitState`):

- the **slow states** of the longitudinal vehicle ``y = [vx__G, vz__G, q, theta]`` (fuselage
  node = vehicle CG, m/s, m/s, rad/s nose up, rad nose up) and the position ``p_CG__G`` (x and
  altitude are free: nothing depends on them);
- the **ride-along states**: the modal coordinates and rates of the three FFRF bodies, the
  coupling's memory (running-mean pitch over the last period, the last strip accelerations,
  ``AeroCoupling.get_memory``) and the joint reaction forces (Exudyn's algebraic coordinates,
  used as the first Newton guess only).

:func:`PeriodMap.write_state` rebuilds every rigid node from the fuselage state and the imposed
joint motion at t0: wing frames ``A_G_W = A_G_B rot_x(side kappa(t0))`` at J1, angular velocity
``omega_B + A_G_B (side kappa_dot(t0), 0, 0)``, tail ``A_G_B rot_y(delta_e)`` at J3, and CG
velocity plus ``omega x r`` for the frame origins; so any slow state or tail angle gives a state
that satisfies all joint constraints at position and velocity level (no start-up jolt). The
modal states are body-frame quantities and are carried over unchanged.

Restarting Exudyn from a stored state reproduces a continuous run to 2e-6 in the modal
coordinates after two periods (measured; the generalized-alpha accelerations are recomputed at
each start).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

import exudyn as exu
from exudyn.rigidBodyUtilities import (AngularVelocity2EulerParameters_t,
                                       RotationMatrix2EulerParameters,
                                       RotationMatrix2RotationVector)

from orni_exudyn.vehicle.parameters import pitch_from_rotation, rot_x, rot_y
from orni_exudyn.multibody.flight import DEFAULT_DT, FlightConfig, FlightModel
from orni_exudyn.multibody.recording import flight_result

OVT = exu.OutputVariableType
SLOW_NAMES = ("vx_mps", "vz_mps", "q_rad_s", "theta_rad")


@dataclass
class OrbitState:
    """The vehicle state at flap phase 0 (see module docstring). Picklable."""
    p_CG__G: np.ndarray                      # (3,)
    y: np.ndarray                            # (4,) vx, vz, q, theta
    modal: dict                              # body key -> (q, q_t)
    memory: dict | None = None               # AeroCoupling memory
    ae: np.ndarray | None = None             # algebraic coordinates (Lagrange multipliers)
    frequency_hz: float = 0.0
    tail_angle_deg: float = 0.0
    #: body key -> (dv__B, domega__B): the integrator's velocity-level joint defect (the index-3
    #: solver keeps the joints exact at position level only), kept through restarts
    joint_defect: dict = field(default_factory=dict)

    def copy(self) -> "OrbitState":
        mem = None if self.memory is None else {k: (v.copy() if isinstance(v, np.ndarray) else v)
                                                  for k, v in self.memory.items()}
        return OrbitState(self.p_CG__G.copy(), self.y.copy(),
                          {k: (a.copy(), b.copy()) for k, (a, b) in self.modal.items()}, mem,
                          None if self.ae is None else self.ae.copy(), self.frequency_hz,
                          self.tail_angle_deg,
                          {k: (a.copy(), b.copy()) for k, (a, b) in self.joint_defect.items()})


def fuselage_from_slow(y) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A_G_B, v_CG__G, omega_B__G) of the longitudinal fuselage from y = [vx, vz, q, theta]."""
    vx, vz, q, theta = (float(c) for c in y)
    A_G_B = rot_y(-theta)                       # nose up = negative rotation about y_B
    return A_G_B, np.array([vx, 0.0, vz]), np.array([0.0, -q, 0.0])


def slow_from_fuselage(A_G_B, v__G, omega__G) -> np.ndarray:
    q = -float((np.asarray(A_G_B).T @ np.asarray(omega__G))[1])
    return np.array([float(v__G[0]), float(v__G[2]), q, pitch_from_rotation(np.asarray(A_G_B))])


def _ep_near(A, ep_ref) -> np.ndarray:
    """Euler parameters of A with the sign nearest to ep_ref (both signs are the same rotation)."""
    ep = np.asarray(RotationMatrix2EulerParameters(A), float)
    return -ep if float(ep @ ep_ref) < 0 else ep


#: Newton's relative tolerance of the period-map flights (FlightConfig.newton_tolerance, the
#: same as the flights' default since it became 1e-8). The shooting Newton differences these flights and restarts them
#: from rebuilt states, so they are solved tightly: at 1e-8 two restarted periods equal two
#: continuous ones to 1e-5 m/s (tests/test_shooting.py), at 1e-5 only to 1.4e-4 m/s and 0.0065
#: deg (13 % of the pitch tolerance of the trim).
PERIOD_MAP_NEWTON_TOLERANCE = 1e-8


class PhaseZeroStates:
    """Step 1 of a period map: the vehicle state at flap phase 0 read from and written into
    Exudyn's coordinates (module docstring). Needs ``model``, ``t0``, ``J1__B``, ``J3__B``,
    ``steps_per_period``, ``frequency_hz``, ``tail_angle_deg`` and the node tables ``_ltg``,
    ``_ref`` (set by :class:`PeriodMap`)."""

    def set_tail_angle(self, deg: float) -> None:
        """delta_e held constant (no ramp) from now on."""
        m = self.model
        m._tail_from = m._tail_to = math.radians(deg)
        m._tail_t0 = -1e9
        self.tail_angle_deg = float(deg)

    def read_state(self) -> OrbitState:
        """The model's current state (Exudyn's current configuration) as an OrbitState."""
        m = self.model
        mbs = m.mbs
        pos = np.asarray(mbs.GetNodeOutput(m.nFus, OVT.Position))
        A = np.asarray(mbs.GetNodeOutput(m.nFus, OVT.RotationMatrix)).reshape(3, 3)
        vel = np.asarray(mbs.GetNodeOutput(m.nFus, OVT.Velocity))
        om = np.asarray(mbs.GetNodeOutput(m.nFus, OVT.AngularVelocity))
        modal, defect = {}, {}
        for key, wb in m.wings.items():
            nr = wb.body["nRigidBody"]
            r__B, _, om_rel__B = self._joint_motion(key)
            v_w = np.asarray(mbs.GetNodeOutput(nr, OVT.Velocity))
            om_w = np.asarray(mbs.GetNodeOutput(nr, OVT.AngularVelocity))
            defect[key] = (A.T @ (v_w - vel - np.cross(om, A @ r__B)),
                           A.T @ (om_w - om) - om_rel__B)
            ng = wb.body["nGenericODE2"]
            modal[key] = tuple(np.atleast_1d(np.asarray(mbs.GetNodeOutput(ng, o), float)).copy()
                               for o in (OVT.Coordinates, OVT.Coordinates_t))   # 1 mode: a float
        mem = m.aero.get_memory() if m.aero is not None else None
        ae = np.asarray(mbs.systemData.GetAECoordinates(), float).copy()
        return OrbitState(pos.copy(), slow_from_fuselage(A, vel, om), modal, mem, ae,
                          self.frequency_hz, self.tail_angle_deg, defect)

    def _joint_motion(self, key: str, tail_angle_deg: float | None = None):
        """(r__B, A_B_W, omega_rel__B) of body ``key``'s frame at t0: the imposed joint motion."""
        m = self.model
        if key == "tail":
            de = self.tail_angle_deg if tail_angle_deg is None else tail_angle_deg
            return self.J3__B, rot_y(math.radians(de)), np.zeros(3)
        side = m.wings[key].side
        return (self.J1__B * [1.0, side, 1.0], rot_x(side * m.flap.kappa(self.t0)),
                np.array([side * m.flap.kappa_dot(self.t0), 0.0, 0.0]))

    def write_state(self, s: OrbitState, y=None, tail_angle_deg: float | None = None) -> None:
        """Set Exudyn's initial configuration to state ``s`` with the slow states ``y`` (default
        s.y) and the tail angle (default s.tail_angle_deg), consistent with every joint at t0."""
        m = self.model
        sd = m.mbs.systemData
        y = s.y if y is None else np.asarray(y, float)
        de = s.tail_angle_deg if tail_angle_deg is None else float(tail_angle_deg)
        self.set_tail_angle(de)
        A_G_B, v_CG__G, om__G = fuselage_from_slow(y)
        p_CG__G = np.asarray(s.p_CG__G, float)
        q = np.asarray(sd.GetODE2Coordinates(), float).copy()
        qt = np.zeros_like(q)

        def set_rigid(n, p, A, v, om):
            idx, ref = self._ltg[int(n)], self._ref[int(n)]
            q[idx[:3]] = p - ref[:3]
            qt[idx[:3]] = v
            if len(idx) == 7:       # Euler parameters (and their rates)
                ep = _ep_near(A, ref[3:7] + q[idx[3:7]])
                q[idx[3:7]] = ep - ref[3:7]
                qt[idx[3:7]] = AngularVelocity2EulerParameters_t(om, ep)
            else:                   # rotation vector (Lie group): body-frame angular velocity
                q[idx[3:6]] = np.asarray(RotationMatrix2RotationVector(A), float) - ref[3:6]
                qt[idx[3:6]] = A.T @ om

        set_rigid(m.nFus, p_CG__G, A_G_B, v_CG__G, om__G)
        for key, wb in m.wings.items():
            r__B, A_B_W, om_rel__B = self._joint_motion(key, de)
            dv__B, dom__B = s.joint_defect.get(key, (np.zeros(3), np.zeros(3)))
            r__G = A_G_B @ r__B
            set_rigid(wb.body["nRigidBody"], p_CG__G + r__G, A_G_B @ A_B_W,
                      v_CG__G + np.cross(om__G, r__G) + A_G_B @ dv__B,
                      om__G + A_G_B @ (om_rel__B + dom__B))
            idx = self._ltg[int(wb.body["nGenericODE2"])]
            qm, qmt = s.modal[key]
            q[idx] = qm
            qt[idx] = qmt
        I = exu.ConfigurationType.Initial
        sd.SetODE2Coordinates(q.tolist(), configuration=I)
        sd.SetODE2Coordinates_t(qt.tolist(), configuration=I)
        if s.ae is not None and len(s.ae) == sd.AEsize():
            sd.SetAECoordinates(s.ae.tolist(), configuration=I)
        if m.aero is not None and s.memory is not None:
            m.aero.set_memory(s.memory, self.steps_per_period,
                              theta_shift=float(y[3] - s.y[3]))


class PeriodMap(PhaseZeroStates):
    """A longitudinal flight model run over whole flapping periods from given states (step 2:
    the integration; step 1, the states at flap phase 0, is :class:`PhaseZeroStates`)."""

    def __init__(self, frequency_hz: float, vehicle: dict | None = None,
                 launch: dict | None = None, config_overrides: dict | None = None,
                 tail_angle_deg: float = 0.0):
        over = dict(config_overrides or {})
        over.setdefault("newton_tolerance", PERIOD_MAP_NEWTON_TOLERANCE)
        dt_max = float(over.pop("dt", DEFAULT_DT))
        self.frequency_hz = float(frequency_hz)
        self.T = 1.0 / self.frequency_hz
        self.steps_per_period = int(math.ceil(self.T / dt_max - 1e-9))
        self.dt = self.T / self.steps_per_period
        veh = dict(vehicle or {})
        veh["tail_angle_deg"] = float(tail_angle_deg)
        cfg = FlightConfig(frequency_hz=self.frequency_hz, duration=1.0, dt=self.dt,
                           dof="longitudinal", vehicle=veh, launch=dict(launch or {}), **over)
        self.model = m = FlightModel(cfg)
        v = m.cfg.vehicle
        # first flap-phase-0 instant after the start ramp and the hand launch
        t_min = max(v["ramp_time"], m.cfg.launch["launch_time"]) + 1e-9
        self.k0 = int(math.ceil((t_min - 0.5 * v["ramp_time"]) * self.frequency_hz))
        self.t0 = 0.5 * v["ramp_time"] + self.k0 * self.T
        assert abs(m.flap.phase(self.t0) - self.k0) < 1e-9
        self.J1__B = np.asarray(v["J1"], float)
        self.J3__B = np.asarray(v["J3"], float)
        sd = m.mbs.systemData
        self._ltg = {n: np.asarray(sd.GetNodeLTGODE2(n), int)
                     for n in range(sd.NumberOfNodes())}
        self._ref = {n: np.asarray(m.mbs.GetNodeParameter(n, "referenceCoordinates"), float)
                     for n in self._ltg}
        self.tail_angle_deg = float(tail_angle_deg)

    # ------------------------------------------------------------------ integration
    def _solve(self, t_start: float, n_steps: int, record: bool) -> None:
        m = self.model
        ss = m.simulation_settings()
        ti = ss.timeIntegration
        ti.startTime = t_start
        ti.endTime = t_start + n_steps * self.dt
        ti.numberOfSteps = n_steps
        if not record:   # sensors only for flights that are kept
            ss.solution.sensors.writePeriod = 1e9
        ok = m.solve(ss)
        if not ok and m.stop_reason is None:
            m.stop_reason = "solver failure (Newton did not converge)"

    def run(self, s: OrbitState, y=None, tail_angle_deg: float | None = None,
            periods: int = 1, record: bool = False) -> dict:
        """Integrate ``periods`` flapping periods from state s (slow states y, tail angle).

        Returns ``ok``, ``reason``, ``y_periods`` (periods+1, 4: the slow states at the start
        and after every period), ``climb_mps`` (mean climb rate over all
        periods), ``end``
        (OrbitState after the last period) and, with ``record``, ``result`` (a FlightResult of
        the whole flight, sensors every step)."""
        m = self.model
        m.stop_reason = m.stop_time = m.finish_reason = None
        if m.aero is not None:
            m.aero.clear_records()
        self.write_state(s, y, tail_angle_deg)
        y0 = s.y if y is None else np.asarray(y, float)
        ys = [np.asarray(y0, float).copy()]
        z0 = float(s.p_CG__G[2])
        out = {"ok": True, "reason": None}
        if record:
            self._run_recorded(periods, ys, out)
        else:
            self._run_restarted(periods, ys)
        if m.stop_reason is not None:
            out.update(ok=False, reason=m.stop_reason)
            return out
        end = self.read_state()
        out["y_periods"] = np.asarray(ys)
        out["climb_mps"] = (float(end.p_CG__G[2]) - z0) / (periods * self.T)
        out["speed_mps"] = (float(end.p_CG__G[0]) - float(s.p_CG__G[0])) / (periods * self.T)
        end.p_CG__G = end.p_CG__G.copy()
        out["end"] = end
        return out

    def _run_recorded(self, periods: int, ys: list, out: dict) -> None:
        """One solve over all periods, sensors every step: the slow states at each period end
        from the sensors (appended to ``ys``), the FlightResult in ``out["result"]``."""
        import time as _time
        wall0 = _time.perf_counter()
        self._solve(self.t0, periods * self.steps_per_period, True)
        if self.model.stop_reason is None:
            res = self._result(_time.perf_counter() - wall0)
            out["result"] = res
            N = self.steps_per_period
            for k in range(1, periods + 1):
                i = k * N
                ys.append(np.array([res["vx_mps"][i], res["vz_mps"][i],
                                    math.radians(res["pitch_rate_deg_s"][i]),
                                    math.radians(res["pitch_deg"][i])]))

    def _run_restarted(self, periods: int, ys: list) -> None:
        """One solve per period, restarted at flap phase 0 (same t0: T-periodic) from the state
        read back; the slow states after each period appended to ``ys``."""
        for k in range(periods):
            if k:
                st = self.read_state()
                self.write_state(st)
            self._solve(self.t0, self.steps_per_period, False)
            if self.model.stop_reason is not None:
                break
            ys.append(self.read_state().y)

    def _result(self, wall: float):
        return flight_result(self.model, wall)

    def warmup(self, duration_s: float | None = None,
               tail_angle_deg: float | None = None) -> OrbitState:
        """Fly from the hand launch (the model's t = 0 state) to the flap-phase-0 instant t0 + k T
        at or after ``duration_s`` and return the state there (time-invariance after the ramp:
        the returned state is then used at t0). ``tail_angle_deg`` is reached from the built
        angle with the model's C2 tail ramp from t = 0."""
        m = self.model
        m._tail_from = m._tail_to = math.radians(m.cfg.vehicle["tail_angle_deg"])
        m._tail_t0 = 0.0
        if tail_angle_deg is not None:
            m.set_tail_angle(tail_angle_deg, 0.0)
            self.tail_angle_deg = float(tail_angle_deg)
        t_end = self.t0 if duration_s is None else (
            0.5 * m.cfg.vehicle["ramp_time"]
            + math.ceil((max(duration_s, self.t0) - 0.5 * m.cfg.vehicle["ramp_time"])
                        * self.frequency_hz - 1e-9) * self.T)
        n = int(math.ceil(t_end / self.dt - 1e-9))
        ss = m.simulation_settings()
        ss.timeIntegration.endTime = t_end
        ss.timeIntegration.numberOfSteps = n
        ss.solution.sensors.writePeriod = 1e9
        m.stop_reason = None
        m.solve(ss)
        if m.stop_reason is not None:
            if m.stop_reason.startswith("interrupted by the user"):
                raise KeyboardInterrupt   # never a result (sweep resume rules)
            raise RuntimeError(f"warm-up flight stopped: {m.stop_reason}")
        return self.read_state()


