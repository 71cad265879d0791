"""Wind-tunnel runs (fuselage CG-constrained at a fixed attitude in a uniform inflow) and the
FSI on/off comparison of the paper's Sec. II.D (Figs. 5-6)."""
from __future__ import annotations


import numpy as np

from orni_exudyn.dynamics.analysis import amplitude, phase_deg
from orni_exudyn.errors import InputError
from orni_exudyn.multibody.flight import DEFAULT_DT, FlightConfig, FlightModel
from orni_exudyn.versions import versions
from orni_exudyn.settings import field_settings
from orni_exudyn.vehicle.parameters import VEHICLE_SETTINGS, rot_x, rot_y


#: FlightConfig's fields by the names of the public API's arguments (orni_exudyn.tethered,
#: orni_exudyn.fsi_compare): the declarations check, the errors name the argument
API_NAMES = {"frequency_hz": "frequency_hz", "tether_speed": "speed_mps",
             "tether_pitch_deg": "pitch_deg"}


def _config(**fields) -> FlightConfig:
    """The tethered run's FlightConfig, checked by its declarations."""
    try:
        return FlightConfig(**fields).validated()
    except InputError as e:
        raise (e.renamed(API_NAMES[e.field]) if e.field in API_NAMES else e) from None


def tethered(frequency_hz: float, speed_mps: float, pitch_deg: float,
             amplitude_deg: float | None = None,
             rigid: bool = False, duration: float | None = None, dt: float = DEFAULT_DT,
             fsi: bool = True, aero: bool = True, progress: bool = False,
             vehicle: dict | None = None, **kw):
    """A tethered run; returns (FlightModel, FlightResult). ``amplitude_deg`` None: the
    vehicle's flapping amplitude; ``vehicle``: vehicle-setting overrides (gravity is off)."""
    F = field_settings(FlightConfig)
    f = F["frequency_hz"].coerce(frequency_hz, "frequency_hz")   # the duration needs it
    veh = {**(vehicle or {}), "gravity": 0.0}
    if amplitude_deg is not None:   # else the vehicle file's flapping amplitude
        veh["kappa_amplitude_deg"] = VEHICLE_SETTINGS["kappa_amplitude_deg"].coerce(
            amplitude_deg, "amplitude_deg")
    if duration is None:
        duration = 1.0 if f == 0 else max(0.5, 0.25 + 14.0 / f)
    cfg = _config(frequency_hz=frequency_hz, duration=duration, dt=dt, dof="tethered",
                  tether_pitch_deg=pitch_deg, tether_speed=speed_mps, aero=aero, fsi=fsi,
                  rigid=rigid, progress=progress and duration >= 1.0, vehicle=veh, **kw)
    m = FlightModel(cfg)
    return m, m.run()


def tethered_summary(m, r) -> dict:
    out = {"frequency_hz": r.frequency_hz, "speed_mps": r.config["tether_speed"],
           "pitch_deg": r.config["tether_pitch_deg"],
           "amplitude_deg": r.config["vehicle"]["kappa_amplitude_deg"],
           "rigid": r.config["rigid"], "duration_s": float(r.t[-1]), "dt_s": r.config["dt"],
           "wall_time_s": r.wall_time_s, "status": r.status,
           "window": "last 10 flapping cycles" if r.frequency_hz > 0 else "second half"}
    for name, key in (("aero_lift_N", "lift_N"), ("aero_thrust_N", "thrust_N"),
                      ("aero_wing_lift_N", "wing_lift_N"), ("aero_wing_thrust_N", "wing_thrust_N"),
                      ("flapping_power_W", "flapping_power_W"),
                      ("aero_moment_cg_Nm", "pitching_moment_cg_Nm"),
                      ("aero_aero_power_W", "aero_power_W"), ("tip_P1_left_dz_m", "tip_P1_dz_m"),
                      ("aero_separated_strips", "separated_strips")):
        if name in r.series:
            s = r.stats(name)
            out[f"mean_{key}"] = s["mean"]
            out[f"p2p_{key}"] = s["p2p"]
    out["versions"] = versions()
    return out


def _twist_series(m):
    tw = np.degrees(np.asarray(m.aero.strip_twist_left))          # (steps, n)
    tr = np.asarray(m.aero.records["t"])
    return tr, tw


def check_fsi_compare(frequency_hz, pitch_deg) -> None:
    """The FSI comparison's own inputs (before any flight or trim)."""
    F = field_settings(FlightConfig)
    if F["frequency_hz"].coerce(frequency_hz, "frequency_hz") == 0:
        raise InputError("must be > 0 Hz (the phases of Figs. 5-6 are per flapping cycle)",
                         "frequency_hz")
    F["tether_pitch_deg"].coerce(pitch_deg, "pitch_deg")


def fsi_compare(frequency_hz: float, pitch_deg: float, speed_mps: float,
                cycles: int = 10, dt: float = DEFAULT_DT, progress: bool = False, **kw):
    """FSI on (air loads applied) vs off (no air loads, same imposed motion), fuselage held.
    ``kw`` goes to :class:`FlightConfig` (e.g. ``main_design``, ``strip_couple``)."""
    check_fsi_compare(frequency_hz, pitch_deg)
    duration = 0.25 + (cycles + 4) / frequency_hz
    runs = {}
    for fsi in (True, False):
        m, r = tethered(frequency_hz, speed_mps, pitch_deg, duration=duration, dt=dt, fsi=fsi,
                        progress=progress, record_nodal_forces=True, **kw)
        if not r.status["ok"]:
            raise InputError(f"the FSI-{'on' if fsi else 'off'} run stopped: "
                             f"{r.status['reason']}", "fsi-compare")
        runs["on" if fsi else "off"] = (m, r)
    res = {"frequency_hz": frequency_hz, "pitch_deg": pitch_deg, "speed_mps": speed_mps}
    m_on, r_on = runs["on"]
    tr, tw_on = _twist_series(m_on)
    w = r_on.window_last_cycles(cycles)
    t_win = r_on.t[w]
    ref = r_on["kappa_cmd_deg"][w]
    # most-twisting strip: largest first-harmonic twist amplitude with FSI on
    wt = (tr >= t_win[0]) & (tr <= t_win[-1])
    amps = [amplitude(tr[wt], tw_on[wt, k], frequency_hz) for k in range(tw_on.shape[1])]
    kmax = int(np.argmax(amps))
    res["max_twist_strip"] = kmax + 1
    series = {}
    for key, (m, r) in runs.items():
        tr, tw = _twist_series(m)
        ref_tr = np.interp(tr[wt], r.t, r["kappa_cmd_deg"])
        res[f"bending_phase_deg_fsi_{key}"] = phase_deg(t_win, r["tip_P1_left_dz_m"][w], ref,
                                                        frequency_hz)
        res[f"twist_phase_deg_fsi_{key}"] = phase_deg(tr[wt], tw[wt, kmax], ref_tr,
                                                       frequency_hz)
        res[f"bending_amplitude_m_fsi_{key}"] = amplitude(t_win, r["tip_P1_left_dz_m"][w],
                                                          frequency_hz)
        res[f"twist_amplitude_deg_fsi_{key}"] = amplitude(tr[wt], tw[wt, kmax], frequency_hz)
        # every strip (root -> tip), e.g. the paper's most-twisting strip 19
        res[f"twist_amplitude_deg_per_strip_fsi_{key}"] = [
            float(amplitude(tr[wt], tw[wt, k], frequency_hz)) for k in range(tw.shape[1])]
        series[key] = {"t": r.t, "kappa": r["kappa_cmd_deg"], "bend": r["tip_P1_left_dz_m"],
                       "t_tw": tr, "twist": tw[:, kmax]}
    m_rg, r_rg = tethered(frequency_hz, speed_mps, pitch_deg, duration=duration, dt=dt,
                          rigid=True,
                          progress=progress, **kw)
    if not r_rg.status["ok"]:
        raise InputError(f"the rigid-wing run stopped: {r_rg.status['reason']}", "fsi-compare")
    runs["rigid"] = (m_rg, r_rg)
    res["propulsion"] = propulsion(m_on, r_on, r_rg, cycles)
    res["paper"] = {"bending_phase_deg_fsi_on": -56.0, "bending_phase_deg_fsi_off": 4.0,
                    "twist_phase_deg_fsi_on": 65.0, "twist_phase_deg_fsi_off": 160.0,
                    "max_twist_strip": 19}
    res["wall_time_s"] = sum(r.wall_time_s for _, r in runs.values())
    res["versions"] = versions()
    return res, runs, series


def thrust_by_tenth(m, r, cycles: int = 10) -> list[float]:
    """The main wings' mean x-force (aerodynamic, G frame: + forward) in ten tenths of the
    flapping cycle, tenth j covering the cycle fraction [j/10, (j+1)/10) counted from the top
    of the stroke (kappa at its maximum, phase 1/4 of Eq. 2's sine): tenths 1-5 the downstroke,
    6-10 the upstroke. Averaged over the last ``cycles`` cycles."""
    w = r.window_last_cycles(cycles)
    frac = np.mod(np.array([m.flap.phase(t) for t in r.t[w]]) - 0.25, 1.0)
    x = r["aero_wing_thrust_N"][w]
    j = np.minimum((frac * 10).astype(int), 9)
    return [float(x[j == k].mean()) if np.any(j == k) else float("nan") for k in range(10)]


def propulsion(m_on, r_on, r_rigid, cycles: int = 10) -> dict:
    """The main wings' own propulsion at the tethered condition: cycle-mean x-force and drive
    (flapping) power with FSI on and for the rigid wing, their ratios, and the flexible wing's
    x-force by tenth of the cycle (:func:`thrust_by_tenth`)."""
    out = {}
    for pre, r in (("", r_on), ("rigid_", r_rigid)):
        T = r.stats("aero_wing_thrust_N", cycles)["mean"]
        P = r.stats("flapping_power_W", cycles)["mean"]
        out[f"{pre}wing_thrust_N"], out[f"{pre}wing_power_W"] = T, P
        out[f"{pre}thrust_to_power_N_per_W"] = T / P if P > 0 else float("nan")
    out["wing_thrust_by_tenth_N"] = thrust_by_tenth(m_on, r_on, cycles)
    out["tenths"] = ("from the top of the stroke (kappa max): 1-5 downstroke, 6-10 upstroke; "
                     "the paper's '4/10 to 5/10 cycle' read as the 5th tenth, the end of the "
                     "downstroke")
    return out


def fsi_snapshots(runs) -> dict:
    """Fig. 5's data from the two runs of :func:`fsi_compare`: per run "on" / "off" the left
    wing at mid-downstroke of the last complete cycle (kappa = kappa_mean, decreasing) in the
    global frame G (exact: wing frame = A_fus R_x(kappa)), deformed (``X``) and undeformed
    (``X0``), its ``triangles``, ``t``, ``kappa_deg`` and, for FSI on, the nodal air forces
    (``forces`` on the ``force_nodes``) of that step."""
    out = {}
    for key in ("on", "off"):
        m, r = runs[key]
        ph = np.array([m.flap.phase(x) for x in r.t])
        j = int(np.argmin(np.abs(ph - (np.floor(ph[-1]) - 0.5))))
        rw = m.main
        q = np.array([r[f"q_left_{k + 1}"][j] for k in range(rw.n_modes)])
        u = rw.phi.reshape(rw.n_nodes, 6, -1)[:, :3, :] @ q
        A_GW = rot_y(-np.radians(r.config["tether_pitch_deg"])) @ rot_x(
            np.radians(r["kappa_cmd_deg"][j]))
        sn = {"X": (rw.mesh.nodes + u) @ A_GW.T, "X0": rw.mesh.nodes @ A_GW.T,
              "triangles": rw.mesh.triangles, "t": float(r.t[j]),
              "kappa_deg": float(r["kappa_cmd_deg"][j]), "forces": None}
        if key == "on" and m.aero is not None and m.aero.strip_F_left:
            sn["forces"] = np.asarray(m.aero.strip_F_left[min(j, len(m.aero.strip_F_left) - 1)])
            sn["force_nodes"] = np.asarray(m.aero.wings["left"]["nodes"])
        out[key] = sn
    return out
