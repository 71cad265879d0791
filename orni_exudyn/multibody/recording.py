"""A model's record: its sensors read into a :class:`~orni_exudyn.io.results.FlightResult`
(the derived states, flapping power, modal coordinates, air loads, the bodies' frames, the
system centre of mass and momentum), and what it flew. The Exudyn side of the results."""
from __future__ import annotations

from dataclasses import asdict

import numpy as np

from orni_exudyn.io.results import FlightResult
from orni_exudyn.vehicle.parameters import pitch_from_rotation


def _data(mbs, s):
    d = np.asarray(mbs.GetSensorStoredData(s))
    return d if d.ndim == 2 else d.reshape(1, -1)



def _fuselage_states(m):
    """The fuselage sensors: t (n,), pos (n, 3), vel (n, 3), A (n, 3, 3), omega (n, 3)."""
    mbs = m.mbs
    pos = _data(mbs, m.sFus["pos"])
    n = len(pos)
    t = pos[:, 0]
    vel = _data(mbs, m.sFus["vel"])[:n, 1:]
    A = _data(mbs, m.sFus["A"])[:n, 1:].reshape(-1, 3, 3)
    om = _data(mbs, m.sFus["omega"])[:n, 1:]
    pos = pos[:, 1:]
    return t, pos, vel, A, om


def _fuselage_series(m, t, pos, vel, A, om) -> dict:
    """The commands and the fuselage's position, velocity, attitude and pitch rate:
    name -> (values, unit)."""
    pitch = np.array([pitch_from_rotation(a) for a in A])
    roll = np.arctan2(A[:, 2, 1], A[:, 2, 2])
    yaw = np.arctan2(A[:, 1, 0], A[:, 0, 0])
    S = {}
    S["kappa_cmd_deg"] = (np.degrees([m.flap.kappa(x) for x in t]), "deg")
    S["tail_angle_cmd_deg"] = (np.degrees([m.tail_angle(x) for x in t]), "deg")
    for k, u in (("x_m", 0), ("y_m", 1), ("z_m", 2)):
        S[k] = (pos[:, u], "m")
    for k, u in (("vx_mps", 0), ("vy_mps", 1), ("vz_mps", 2)):
        S[k] = (vel[:, u], "m/s")
    S["pitch_deg"] = (np.degrees(pitch), "deg")
    S["roll_deg"] = (np.degrees(roll), "deg")
    S["yaw_deg"] = (np.degrees(yaw), "deg")
    om_B__B = np.einsum("nji,nj->ni", A, om)
    S["pitch_rate_deg_s"] = (-np.degrees(om_B__B[:, 1]), "deg/s")
    return S


def _tail_series(S: dict, wb, d: dict, A_rel) -> None:
    """The tail's angle, tip deflection, aeroelastic angle and hinge torque into ``S``."""
    S["tail_angle_deg"] = (np.degrees(np.arctan2(A_rel[:, 0, 2], A_rel[:, 0, 0])),
                           "deg")
    S["tail_tip_dz_m"] = (d["tip"][:, 2], "m")
    # aeroelastic tail angle: delta_e plus the tip deflection over its distance
    # behind J3 (trailing edge up positive, as delta_e)
    arm = abs(float(wb.rw.mesh.nodes[wb.tip_node, 0]))
    S["tail_elastic_angle_deg"] = (S["tail_angle_deg"][0] + np.degrees(
        np.arctan2(d["tip"][:, 2], arm)), "deg")
    S["tail_hinge_torque_Nm"] = (d["torque"][:, 1], "N m")


def _main_wing_series(S: dict, key: str, side: float, d: dict, A_rel) -> None:
    """A main wing's flapping angle, tip deflection and hinge torque into ``S``."""
    kap = np.arctan2(A_rel[:, 2, 1], A_rel[:, 1, 1]) * side
    S[f"kappa_{key}_deg"] = (np.degrees(kap), "deg")
    S[f"tip_P1_{key}_dz_m"] = (d["tip"][:, 2], "m")
    S[f"hinge_torque_{key}_Nm"] = (d["torque"][:, 0], "N m")


def _wing_series(m, n: int, A, S: dict) -> dict:
    """Every wing's sensors (key -> name -> (n, ...) array, "A" as (n, 3, 3)); its series
    into ``S``. A half vehicle's left body carries the pair: its joint reaction is halved and
    the right wing recorded as the left's mirror image (:func:`mirrored_wing`)."""
    wings = {}
    for key in ("left", "right", "tail"):
        if key in m.wings:
            d = {k: _data(m.mbs, s)[:n, 1:] for k, s in m.wings[key].sensors.items()}
            d["A"] = d["A"].reshape(-1, 3, 3)
            if key == "left" and "right" not in m.wings:
                d["torque"], d["force"] = 0.5 * d["torque"], 0.5 * d["force"]
        else:
            d = mirrored_wing(wings["left"], float(m.p0[1]))
        wings[key] = d
        A_rel = np.einsum("nji,njk->nik", A, d["A"])  # A_B_W
        if key == "tail":
            _tail_series(S, m.wings[key], d, A_rel)
        else:
            _main_wing_series(S, key, -1.0 if key == "right" else 1.0, d, A_rel)
    return wings


def mirrored_wing(d: dict, y_mirror: float) -> dict:
    """The records of the right wing as the mirror image of the left wing's ``d`` about the
    plane y = y_mirror (the fuselage's symmetry plane in longitudinal flight), S = diag(1, -1,
    1): vectors (position, velocity, joint force in B, tip displacement in W) S v, pseudo-
    vectors (angular velocity, joint torque in B) -S v, the frame S A S (``mirror_wing``'s
    nodes are S x, its modes S psi, so the modal coordinates are the left's)."""
    s, ps = np.array([1.0, -1.0, 1.0]), np.array([-1.0, 1.0, -1.0])
    out = {k: d[k] * s for k in ("pos", "vel", "force", "tip")}
    out["pos"][:, 1] += 2.0 * y_mirror
    out.update({k: d[k] * ps for k in ("omega", "torque")})
    out["A"] = d["A"] * np.outer(s, s)
    out.update({k: d[k] for k in d if k not in out})   # q, q_t
    return out


def _flapping_power(m, t, wings: dict):
    """Flapping power: drive torque about x_B times the imposed rate, both wings.
    Exudyn's TorqueLocal of the joint is the torque on marker 0 (the fuselage), so the
    torque the drive applies to the wing is its negative."""
    kd = np.array([m.flap.kappa_dot(x) for x in t])
    return sum(-wings[k]["torque"][:, 0] * side * kd for k, side in (("left", 1.0),
                                                                      ("right", -1.0)))


def _modal_series(S: dict, wings: dict) -> None:
    """The modal coordinates q_<wing>_<j> (j from 1) into ``S``."""
    for key in ("left", "right", "tail"):
        q = wings[key]["q"]
        for j in range(q.shape[1]):
            S[f"q_{key}_{j + 1}"] = (q[:, j], "1")


def _aero_series(m, t, S: dict) -> None:
    """The air-load records (if any) interpolated to the samples t, as aero_* into ``S``."""
    if m.aero is not None and m.aero.records["t"]:
        rec = m.aero.records
        units = {"lift_N": "N", "thrust_N": "N", "moment_cg_Nm": "N m", "tail_lift_N": "N",
                 "tail_drag_N": "N", "aero_power_W": "W", "separated_strips": "1",
                 "twist_max_deg": "deg", "fuselage_drag_N": "N", "wing_lift_N": "N",
                 "wing_thrust_N": "N"}
        tr = np.asarray(rec["t"])
        for k, u in units.items():
            S[f"aero_{k}"] = (np.interp(t, tr, np.asarray(rec[k], float)), u)


def _status(m, t) -> dict:
    """How the run ended: ok, reason, finished early, stop time and the last sample time."""
    return {"ok": m.stop_reason is None, "reason": m.stop_reason,
            "finished_early": m.finish_reason,
            "stop_time_s": m.stop_time,
            "t_end_s": float(t[-1]) if len(t) else 0.0}


def _extra(m, pos, A, wings: dict) -> dict:
    """FlightResult.extra: total mass, the designs and vehicle flown and the bodies' frames."""
    return {"total_mass_kg": m.total_mass, "designs": designs_record(m),
            "vehicle": getattr(m.cfg, "vehicle_record", None),
            # floating frames of the bodies (G) at every sample: the animation
            "frames": {"fuselage": {"pos": pos, "A": A},
                       **{k: {"pos": d["pos"], "A": d["A"]} for k, d in wings.items()}}}


def flight_result(m, wall: float) -> FlightResult:
    """The FlightResult of a FlightModel ``m`` after (part of) a run; ``wall`` in s."""
    t, pos, vel, A, om = _fuselage_states(m)
    n = len(t)
    S = _fuselage_series(m, t, pos, vel, A, om)
    wings = _wing_series(m, n, A, S)
    S["flapping_power_W"] = (_flapping_power(m, t, wings), "W")
    _modal_series(S, wings)
    _aero_series(m, t, S)
    r = FlightResult(t=t, series=S, config=asdict(m.cfg), status=_status(m, t),
                     wall_time_s=wall, frequency_hz=m.cfg.frequency_hz,
                     cycle_starts=m.flap.cycle_start_times(float(t[-1])) if n else [])
    r.extra = _extra(m, pos, A, wings)
    r._com, r._mom = _system_com_momentum(m, pos, vel, A, om, wings)
    return r


def designs_record(m) -> dict:
    """The wing designs a model flew: name, source (built-in or file) and content hash."""
    return {k: {"name": rw.design.name, "source": rw.design.source,
                "content_hash": rw.design.content_hash()}
            for k, rw in (("main_wing", m.main), ("tail_wing", m.tail))}


def _system_com_momentum(m, pos, vel, A, om, wings):
    """Centre of mass and linear momentum of the whole vehicle (fuselage + 3 flexible bodies)
    from the stored states: a flexible body's COM is p + A (chi + S q / m) with the exact
    6-DOF first moment S = T_t^T M Phi (wing frame)."""
    mf = m.cfg.vehicle["fuselage_mass"]
    r = m.r_fus_com__B
    com = mf * (pos + np.einsum("nij,j->ni", A, r))
    mom = mf * (vel + np.cross(om, np.einsum("nij,j->ni", A, r)))
    for key, d in wings.items():
        rw = m.wing_models[key]
        c_W = rw.com[None, :] * rw.mass + d["q"] @ rw.m_trans_flex.T      # (n, 3) mass-weighted
        cd_W = d["q_t"] @ rw.m_trans_flex.T
        c_G = np.einsum("nij,nj->ni", d["A"], c_W)
        com += rw.mass * d["pos"] + c_G
        mom += rw.mass * d["vel"] + np.cross(d["omega"], c_G) + np.einsum("nij,nj->ni", d["A"], cd_W)
    return com / m.total_mass, mom
