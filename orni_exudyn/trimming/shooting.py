r"""Trim by shooting: the flapping-locked periodic orbit of level flight and its Floquet
multipliers (paper Sec. III.A; the method of multiflap, Ducci et al., J. Nonlinear Sci. 2021).

Unknowns ``u = [vx__G, vz__G, q, theta, delta_e]`` at flap phase 0 (CG velocity, m/s; pitch
rate, rad/s nose up; pitch, rad nose up; tail mean deflection, rad); residuals: periodicity of
the four slow states over one flapping period and zero mean climb rate over it. One period,
not several: the orbit is flapping-locked (period T) and a one-period map has the smallest
nonlinearity per Newton step; a subharmonic orbit would show as a multiplier crossing -1.

The elastic modes of the three FFRF bodies and the coupling's memory ride along
(Newton-Picard, ``shooting.py``): every flight of one Newton iteration starts from the same
ride-along state, and an accepted iterate moves it to the end of its base flight. Measured in
tethered flight (10 Hz, 8.3 m/s): the modal periodicity error falls by 0.5 per period, so each
iteration settles them by that factor; the search stops only when they are periodic too
(``tol_elastic``). Newton (``shooting.solve_shooting``) uses forward-difference Jacobians whose
n + 1 flights run in parallel on ``workers`` processes, Broyden updates (one flight) between
them while the updated Jacobian predicts the residual (``jacobian_update``), chord steps while
it converges fast, step limits and halving when a residual grows or a trial flight fails.

Floquet stability (``floquet_method``). 'monodromy': from the converged orbit, eight
one-period flights with one slow state perturbed by +-h (h = ``floquet_scale`` x the
finite-difference steps); the central differences of their slow states give the one-period
monodromy of the slow states with the elastic and memory states started at the orbit's (the
reduction of the monodromy onto the slow states; the elastic states are not slaved to the slow
ones within that period). Its eigenvalues are the multipliers; ``modulus_resolution`` is half
the spread of the largest modulus of the two one-sided monodromies (+h, -h: the flights'
nonlinearity and noise at this perturbation; 0.009-0.039 measured). Measured against the 'fit'
on the same orbit (the first period of the fit's own flights, 6 orbits at 8, 12 and 16 Hz): the
largest |mu|, the one that decides stability, 0.001-0.006 below the fit on four, 0.030 (16 Hz)
and 0.066 (8 Hz) below on two, never above: the elastic states start at the orbit's, not on
the slow manifold, and relax by ~0.5 per period (tethered, 10 Hz), no faster than the weak slow
modes, so within one period they are not slaved; skipping the first period and fitting 4-8
periods still misses by up to 0.02 at 16 Hz (two close real multipliers). The weaker |mu|
differ by 0.06-0.6, but the fit does not resolve those either (its estimates from the first
half of its window differ by up to 0.16). With the strips' regime switch blended (the map's
noise floor ~1e-9; the fit's resolution 0.0002-0.004) the same holds: 12 Hz +0.002, 16 Hz
-0.011, 8 Hz -0.037 (largest |mu|, monodromy - fit): the bias is the slaving, not the noise.
'subspace' (the default): the fit's 8 central-difference flights (each slow state perturbed by
+-h, h = ``floquet_subspace_scale`` (2) x the finite-difference steps), restarted each period,
but only ``floquet_subspace_periods`` (5) periods long; :func:`shooting.reduced_monodromy` fits
periods 2-5, the slow subspace once the elastic directions have decayed (by ~0.5 per period):
40 periods against the fit's 128. Against the fit on the same orbits (2026-12-22, the default):
largest |mu| 0.8979 / 0.9885 / 0.9937 against 0.9034 / 0.9903 / 0.9943 at 8 / 12 / 16 Hz
(-0.006, -0.0018, -0.0006; with 6 periods 0.8973 / 0.9889 / 0.9938, with 4 0.8992 / 0.9882 /
0.9936); a free flight from the 12 Hz orbit perturbed by +-0.1 m/s decays by
0.9903 per period over periods 30-60 (the fit 0.9903). Its first form, five one-sided flights
(+h = 0.2 x the step, against an unperturbed one flown the same way: 30 periods), was
-0.013 / -0.0066 / -0.0025 off the fit and insensitive to the window (6, 10 and 16 periods gave
0.889 / 0.889 / 0.888 at 8 Hz): the one-sided difference, not the window, was its error.
Newton's own forward-difference Jacobian is not used: it is taken at an earlier ride-along
state, one-sided, at half the perturbation, and (with ``jacobian_update`` 'broyden') updated
by secants; measured at 12 Hz its largest |mu| is 0.011 off the fit, its second 0.36.

'fit' (default): eight flights with one slow state perturbed by +-h run ``floquet_periods``
periods; the central differences X_k of their slow states after k periods give the slow monodromy as the least-squares fit of ``X_{k+1} = M X_k`` over the
periods after the first ``floquet_skip_periods`` (``shooting.reduced_monodromy``: by then the
elastic states have settled on the slow manifold). Central, not forward, differences: at
perturbations above the flights' noise floor (~1e-3 m/s per period: the strips' hard
attached/separated switch moves by whole time steps) the forward difference is biased by the
nonlinearity. Measured at 12 Hz on the default vehicle (coupling scheme 1), phugoid |mu| per
period: forward 0.978-0.991; central 1.000-1.020 at perturbations 0.1 m/s, 10 deg/s, 0.4 deg
and 1.006-1.026 at twice that, with the fit window 8-24 periods. The moduli differ by up to ~0.01-0.02 with
the window, so each trim reports ``modulus_resolution`` (the change of the largest |mu| when
the fit uses only the first half of the window) and a ``stability_verdict``: stable / unstable when |mu| is farther
from 1 than that, else "neutral within the resolution". The eigenvalues of M are the
multipliers, each with modulus, period, damping ratio and a label from its eigenvector in body
axes (phugoid-like: speed change larger than incidence change; short-period-like: the
reverse). ``stable`` = all |mu| < 1 (best estimate). An unstable orbit is a result, reported as
such.

Finally the orbit is flown ``window_cycles`` periods without restarts (sensors every step) for
the trim's cycle statistics, time series and figure (the same keys as the time-marching trim).
"""
from __future__ import annotations

import math
import sys
import time
from concurrent.futures import as_completed

import numpy as np

from orni_exudyn.multibody.budget import fly_budget
from orni_exudyn.errors import InputError
from orni_exudyn.multibody.orbit import OrbitState, PeriodMap
from orni_exudyn.multibody.tunnel import tethered, tethered_summary
from orni_exudyn.dynamics.shooting import (ShootingFailure, floquet_modes, reduced_monodromy, solve_shooting,
                       time_to_decay)
from orni_exudyn.settings import S
from orni_exudyn.trimming.time_marching import speed_pitch_statistics
from orni_exudyn.vehicle.parameters import check_settings
from orni_exudyn.trimming.time_marching import check_trim_inputs, default_initial_tail
from orni_exudyn.versions import versions
from orni_exudyn.processes import DEFAULT_WORKERS, process_pool
from orni_exudyn.trimming.time_marching import cycle_table

#: name: Setting (settings.py) -- declared once, as TRIM_SETTINGS
_POS = {"lo": 0, "lo_open": True}
SHOOTING_SETTINGS = {
    "warmup_s": S(1.0, "s", "flight from the hand launch before the first shooting iterate "
                  "(cold start only): settles the elastic modes", lo=0),
    "max_iterations": S(40, "1", "Newton iterations (accepted iterates) before giving up (the "
                        "elastic states settle by ~0.5 per held iterate after the orbit is "
                        "located: 14.5 Hz from the cold start needs 23 without the distance "
                        "criterion, more with it)",
                        lo=1, hi=200),
    "stall_iterations": S(10, "1", "Newton stops (stalled) when the scaled residual, above "
                          "its tolerance, has not fallen 10 % below its best in this many "
                          "iterations (0: never; the default's 14 Hz point hovers at 3-7 "
                          "times the tolerance for 35 iterations)", lo=0, hi=200),
    "tol_speed_mps": S(5e-3, "m/s", "periodicity of vx and vz over one period", **_POS),
    "tol_pitch_rate_deg_s": S(2.0, "deg/s", "periodicity of the pitch rate", **_POS),
    "tol_pitch_deg": S(0.05, "deg", "periodicity of the pitch", **_POS),
    "tol_climb_mps": S(3e-3, "m/s", "mean climb rate over the period", **_POS),
    "tol_distance_speed_mps": S(1e-2, "m/s", "distance to the orbit (the Newton step) in vx "
                                "and vz: locates the orbit along its slow directions, which "
                                "the periodicity residual alone does not (a residual r leaves "
                                "r / (1 - mu) there)", **_POS),
    "tol_distance_pitch_deg": S(1e-2, "deg", "distance to the orbit in the pitch", **_POS),
    "tol_distance_pitch_rate_deg_s": S(0.4, "deg/s", "distance to the orbit in the pitch rate",
                                       **_POS),
    "tol_distance_tail_deg": S(1e-2, "deg", "distance to the orbit in delta_e", **_POS),
    "tol_elastic": S(0.05, "1", "periodicity of the modal coordinates and of the modal rates "
                     "of every body (2-norm of the change / 2-norm)", **_POS),
    "fd_speed_mps": S(0.05, "m/s", "finite-difference step of vx and vz", **_POS),
    "fd_pitch_rate_deg_s": S(5.0, "deg/s", "finite-difference step of q", **_POS),
    "fd_pitch_deg": S(0.2, "deg", "finite-difference step of theta", **_POS),
    "fd_tail_deg": S(0.5, "deg", "finite-difference step of delta_e", **_POS),
    "max_step_speed_mps": S(1.5, "m/s", "largest Newton step of vx, vz", **_POS),
    "max_step_pitch_rate_deg_s": S(60.0, "deg/s", "largest Newton step of q", **_POS),
    "max_step_pitch_deg": S(4.0, "deg", "largest Newton step of theta", **_POS),
    "max_step_tail_deg": S(4.0, "deg", "largest Newton step of delta_e", **_POS),
    "tail_min_deg": S(-45.0, "deg", "lowest delta_e tried", lo=-45, hi=45),
    "tail_max_deg": S(45.0, "deg", "highest delta_e tried", lo=-45, hi=45),
    "jacobian_update": S("broyden", "-", "Newton's Jacobian between finite-difference "
                         "rebuilds: 'broyden' (rank-one secant updates while they predict the "
                         "residual; an iterate within tolerance is held while the elastic "
                         "states settle) or 'chord' (reused while the residual falls fast; "
                         "the trim before Broyden)", choices=("broyden", "chord")),
    "floquet_method": S("subspace", "-", "Floquet multipliers from 'fit' (the least-squares fit "
                        "over 8 flights of floquet_periods periods) or 'monodromy' (the "
                        "one-period slow-state monodromy at the orbit by central differences,"
                        " 8 one-period flights: 16x fewer periods, largest |mu| 0.066 below "
                        "to 0.002 above the fit, measured at 8-16 Hz) or 'subspace' (the "
                        "fit's 8 central-difference flights, floquet_subspace_periods long: "
                        "the slow subspace once the elastic directions have decayed; largest "
                        "|mu| within 0.006 of the 16-period fit at 8, 12, 16 Hz)",
                        choices=("fit", "monodromy", "subspace")),
    "floquet_subspace_periods": S(5, "periods", "length of the 8 flights of floquet_method "
                                  "'subspace' (40 periods against the fit's 128; 4, 5 and 6 "
                                  "periods agree to 0.002 at 8-16 Hz, and 5 is the shortest that "
                                  "leaves a half window for its resolution)", lo=3, hi=60),
    "floquet_subspace_scale": S(2.0, "1", "perturbations +-h of the 'subspace' flights in "
                                "units of the finite-difference steps (central differences, as "
                                "the fit's; one-sided ones at 0.2 were 0.003-0.013 below the fit "
                                "at 8-16 Hz)", **_POS),
    "floquet_periods": S(16, "periods", "length of the perturbed flights for the monodromy "
                         "fit (floquet_method 'fit')", lo=2, hi=60),
    "floquet_skip_periods": S(2, "periods", "periods skipped before the monodromy fit "
                              "(elastic settling; floquet_method 'fit')", lo=0, hi=20),
    "floquet_scale": S(2.0, "1", "perturbations of the Floquet flights in units of the "
                       "finite-difference steps (above the flights' noise floor)", **_POS),
    "window_cycles": S(10, "cycles", "periods flown on the orbit for the cycle statistics "
                       "(paper: 10)", lo=1),
}

SHOOTING_LAUNCH_DEFAULTS = {"initial_altitude": 500.0}


def shooting_options(values: dict | None = None) -> dict:
    o = check_settings(values or {}, SHOOTING_SETTINGS)
    for k in ("max_iterations", "stall_iterations", "floquet_periods", "floquet_skip_periods",
              "window_cycles"):
        o[k] = int(o[k])
    if o["tail_min_deg"] >= o["tail_max_deg"]:
        raise InputError("tail_min_deg must be below tail_max_deg", "tail_min_deg")
    if o["floquet_skip_periods"] > o["floquet_periods"] - 2:
        raise InputError("must leave at least 2 periods for the fit (floquet_periods)",
                         "floquet_skip_periods")
    return o


# ---------------------------------------------------------------------------- evaluations
_MAPS: dict = {}   # per process: model spec -> PeriodMap (a worker keeps its models)


def _period_map(spec: tuple) -> PeriodMap:
    pm = _MAPS.get(spec)
    if pm is None:
        f, veh, la, over = spec
        if len(_MAPS) > 4:
            _MAPS.clear()
        pm = _MAPS[spec] = PeriodMap(f, _thaw(veh), _thaw(la), _thaw(over))
    return pm


def _freeze(d: dict) -> tuple:
    """A hashable form of a settings dict (nested dicts marked, lists as tuples)."""
    return tuple(sorted((k, ("__dict__", _freeze(v)) if isinstance(v, dict) else
                         (tuple(v) if isinstance(v, list) else v)) for k, v in d.items()))


def _thaw(t) -> dict:
    return {k: (_thaw(v[1]) if isinstance(v, tuple) and len(v) == 2 and v[0] == "__dict__"
                else v) for k, v in t}


def _elastic_change(a: OrbitState, b: OrbitState) -> float:
    worst = 0.0
    for k, (q0, qt0) in a.modal.items():
        q1, qt1 = b.modal[k]
        for x0, x1 in ((q0, q1), (qt0, qt1)):
            s = max(float(np.linalg.norm(x0)), float(np.linalg.norm(x1)), 1e-12)
            worst = max(worst, float(np.linalg.norm(x1 - x0)) / s)
    return worst


class Evaluator:
    """Runs batches of flights in this process or on a process pool of ``workers``."""

    def __init__(self, workers: int):
        self.workers = int(workers)
        self.pool = None
        if self.workers > 1:
            self.pool = process_pool(self.workers)   # workers end with this process

    def prepare(self, spec) -> None:
        """Let the workers build their models of ``spec`` now (in the background, e.g. during
        the warm-up flight), one task per worker."""
        if self.pool is not None:
            for _ in range(self.workers):
                self.pool.submit(_build_model, spec)

    def map(self, spec, jobs: list, done=None) -> list[dict]:
        """jobs: (state, u, periods) each; ``done(k, n)`` after each finished flight (progress
        lines), in the order they finish."""
        tell = done or (lambda k, n: None)
        if self.pool is None or len(jobs) == 1:
            out = []
            for j in jobs:
                out.append(_run_task_local(spec, *j))
                tell(len(out), len(jobs))
            return out
        futs = [self.pool.submit(_run_task_local, spec, *j) for j in jobs]
        for k, _ in enumerate(as_completed(futs), 1):
            tell(k, len(jobs))
        return [fu.result() for fu in futs]

    def close(self):
        if self.pool is not None:
            self.pool.shutdown(wait=False, cancel_futures=True)
            self.pool = None


def _build_model(spec) -> None:
    _period_map(spec)


def _run_task_local(spec, state, u, periods, record=False):
    pm = _period_map(spec)
    out = pm.run(state, y=np.asarray(u[:4], float), tail_angle_deg=math.degrees(u[4]),
                 periods=periods, record=record)
    if not out["ok"] and str(out["reason"]).startswith("interrupted by the user"):
        raise KeyboardInterrupt
    if out["ok"]:
        out["elastic_change"] = _elastic_change(state, out["end"])
    return out


# ---------------------------------------------------------------------------- labels
def _labeler(theta0: float, U0: float, T: float):
    c, s = math.cos(theta0), math.sin(theta0)

    def label(v, mu) -> str:
        # slow-state eigenvector (vx, vz, q, theta) -> body axes: du/U and d(alpha)
        du = (c * v[0] + s * v[1]) / U0
        dw = (-s * v[0] + c * v[1]) / U0          # +z_B up: alpha change = -dw
        da = abs(dw - v[3])                       # incidence = pitch - flight path angle
        kind = "phugoid-like" if abs(du) > abs(da) else "short-period-like"
        if abs(complex(mu).imag) > 1e-9:
            return kind
        return ("speed subsidence" if kind == "phugoid-like" else "incidence/pitch subsidence") \
            + (" (growing)" if abs(mu) > 1 else "") + (" (sign-alternating)"
                                                         if complex(mu).real < 0 else "")
    return label


# ---------------------------------------------------------------------------- the trim

def shooting_trim(frequency_hz: float, launch: dict | None = None, vehicle: dict | None = None,
                  options: dict | None = None, initial_tail_deg: float | None = None,
                  initial_state: OrbitState | None = None, workers: int = DEFAULT_WORKERS,
                  progress: bool = False, config_overrides: dict | None = None,
                  evaluator: "Evaluator | None" = None):
    """Periodic-orbit trim at one frequency. Returns (trim dict, FlightResult or None,
    OrbitState or None: the orbit at flap phase 0, for continuation).

    ``initial_state``: an orbit of a neighbouring frequency (sweep continuation; its slow states
    and delta_e are the first iterate); otherwise a warm-up flight of ``warmup_s`` from the hand
    launch at ``initial_tail_deg`` (default ``trim.default_initial_tail``).
    ``evaluator``: an :class:`Evaluator` to reuse (a sweep keeps its worker processes and
    their models); by default one with ``workers`` processes is made and closed here."""
    vehicle = check_trim_inputs(frequency_hz, vehicle)
    o = shooting_options(options)
    launch = {**SHOOTING_LAUNCH_DEFAULTS, **(launch or {})}
    over = dict(config_overrides or {})
    wall0 = time.perf_counter()
    spec = (float(frequency_hz), _freeze(vehicle), _freeze(launch), _freeze(over))
    if initial_state is None:   # checked before the model is built
        d0 = default_initial_tail(frequency_hz) if initial_tail_deg is None else initial_tail_deg
        if not (o["tail_min_deg"] <= d0 <= o["tail_max_deg"]):
            raise InputError(f"{d0!r} deg is outside [{o['tail_min_deg']:g}, "
                             f"{o['tail_max_deg']:g}]", "initial_tail_deg")
    own = evaluator is None
    say = _teller(progress, frequency_hz, wall0)
    say(f"the model{'' if initial_state is not None else ' and the warm-up from the launch'}")
    ev = Evaluator(workers) if own else evaluator
    ev.prepare(spec)            # the workers build their models during the warm-up
    tm = {}
    if initial_state is None:
        # a cold start warms up from the hand launch, the model's initial state, which a map
        # kept from an earlier trim in this process has overwritten with its last restart
        _MAPS.pop(spec, None)
    pm = _period_map(spec)
    T = pm.T
    if initial_state is None:
        say(f"the model built; the warm-up flight of {o['warmup_s']:g} s")
    if initial_state is not None:
        d0 = initial_state.tail_angle_deg if initial_tail_deg is None else initial_tail_deg
        ride = initial_state.copy()
        ride.frequency_hz = pm.frequency_hz
        warm = "continuation"
    else:
        try:
            ride = pm.warmup(o["warmup_s"], d0)
        except RuntimeError as e:
            if own:
                ev.close()
            return _failed(frequency_hz, str(e), o, launch, wall0), None, None
        ride.tail_angle_deg = d0
        warm = f"warm-up flight of {o['warmup_s']:g} s from the hand launch"
    p_start = np.array([0.0, 0.0, float(launch["initial_altitude"])])
    ride.p_CG__G = p_start.copy()
    u0 = np.concatenate([ride.y, [math.radians(d0)]])
    fd, tol, dist_tol, max_step, lower, upper = _newton_vectors(o)
    box, log = {"ride": ride}, []

    def evaluate(us):
        outs = ev.map(spec, [(box["ride"], u, 1) for u in us],
                      done=(lambda k, n: say(f"Newton: {k} of {n} one-period flights done"))
                      if len(us) > 1 else None)
        res = []
        for u, out in zip(us, outs):
            if not out["ok"]:
                res.append((None, out["reason"]))
                continue
            yT = out["y_periods"][-1]
            r = np.concatenate([yT - u[:4], [out["climb_mps"]]])
            res.append((r, out))
        return res

    def on_accept(out):
        end = out["end"]
        end.p_CG__G = p_start.copy()
        end.tail_angle_deg = box["ride"].tail_angle_deg
        box["ride"] = end
        box["elastic"] = out["elastic_change"]

    def accept(out):
        return out["elastic_change"] <= o["tol_elastic"]

    logger = _newton_logger(log, progress, frequency_hz)
    tm["start_s"] = time.perf_counter() - wall0
    say(f"{warm} done; Newton on the one-period map")
    try:
        try:
            sol = solve_shooting(evaluate, u0, fd, tol, max_step, u_scale=max_step,
                                 lower=lower, upper=upper, max_iterations=o["max_iterations"],
                                 stall_iterations=o["stall_iterations"],
                                 on_accept=on_accept, accept=accept, log=logger,
                                 broyden=o["jacobian_update"] == "broyden",
                                 hold_in_tolerance=o["jacobian_update"] == "broyden",
                                 distance_tol=dist_tol)
        except ShootingFailure as e:
            if own:
                ev.close()
            return _failed(frequency_hz, str(e), o, launch, wall0, log), None, None
        u = sol["u"]
        tm["newton_s"] = time.perf_counter() - wall0 - tm["start_s"]
        # the ride-along state has moved to the end of the accepted base flight: the orbit
        orbit = box["ride"].copy()
        orbit.y = np.asarray(u[:4], float).copy()
        orbit.tail_angle_deg = math.degrees(u[4])
        floq = None
        # the orbit flown without restarts, sensors every step (statistics and figure),
        # together with the Floquet flights
        rec_job = (orbit, u, o["window_cycles"], True)
        if sol["converged"]:
            say(f"orbit located; Floquet flights ({o['floquet_method']}) and the orbit flown")
            # the long recorded flight first: one worker flies it, the other the short ones
            outs = ev.map(spec, [rec_job] + floquet_jobs(orbit, u, fd, o),
                          done=lambda k, n: say(f"Floquet and orbit flights: {k} of {n} done"))
            fl = outs[0]
            floq = floquet_from_flights(outs[1:], u, o, T, fl)
        else:
            fl = ev.map(spec, [rec_job])[0]
    except BaseException:
        if own:
            ev.close()
        raise
    if own and not sol["converged"]:
        ev.close()   # converged: the pool flies the budget's held run, then closes
    res = fl.get("result")
    tm["floquet_and_orbit_flight_s"] = time.perf_counter() - wall0 - sum(tm.values())
    # the force and moment budget of one period of the orbit, by source (budget.py)
    say("the force budget of one period and its tethered counterpart")
    s = _summary(frequency_hz, sol, floq, fl, o, launch, orbit, u, T, warm, log, wall0)
    held = None
    try:
        if sol["converged"] and ev.pool is not None:   # the held run on a worker meanwhile
            held = ev.pool.submit(held_run, frequency_hz, counterpart_condition(s), vehicle,
                                  over)
        budget = fly_budget(pm, orbit, u) if sol["converged"] else None
        if budget is not None:   # with the wings held at the orbit's mean state
            say("the budget's period flown; its tethered counterpart")
            h = held.result() if held is not None else held_run(
                frequency_hz, counterpart_condition(s), vehicle, over)
            s["budget"] = {**budget, **tethered_counterpart(budget, h)}
    finally:
        if own and sol["converged"]:
            ev.close()
    say("done")
    s["wall_time_s"] = time.perf_counter() - wall0   # the tethered counterpart included
    tm["budget_s"] = s["wall_time_s"] - sum(tm.values())
    s["wall_time_parts_s"] = tm
    s["versions"] = versions()
    return s, res, (orbit if sol["converged"] else None)


def _newton_logger(log: list, progress: bool, frequency_hz: float):
    """The Newton iteration's record keeper: each record into ``log`` with its tail angle and
    pitch in degrees, and its progress line (with ``progress``)."""
    def logger(rec):
        rec = dict(rec)
        if "u" in rec:
            u = rec["u"]
            rec["tail_angle_deg"] = math.degrees(u[4])
            rec["pitch_deg"] = math.degrees(u[3])
        log.append(rec)
        if progress:
            print(f"  shooting {frequency_hz:g} Hz it {rec['iteration']}: |R|/tol = "
                  f"{rec.get('residual_norm', float('nan')):.3g}, distance/tol = "
                  f"{rec.get('distance_norm', float('nan')):.3g}, delta_e "
                  f"{rec['tail_angle_deg']:.3f} deg, {rec['evaluations']} flights"
                  f"{' (rejected)' if rec.get('rejected') else ''}"
                  f"{' FAILED: ' + rec['failed'] if 'failed' in rec else ''}", file=sys.stderr,
                  flush=True)
    return logger


def _newton_vectors(o: dict) -> tuple:
    """The shooting Newton's vectors over (u, w, q, theta, delta_e) from the options: the
    finite-difference steps, the residual and distance tolerances, the step limits and the
    bounds."""
    d2r = math.radians
    fd = np.array([o["fd_speed_mps"], o["fd_speed_mps"], d2r(o["fd_pitch_rate_deg_s"]),
                   d2r(o["fd_pitch_deg"]), d2r(o["fd_tail_deg"])])
    tol = np.array([o["tol_speed_mps"], o["tol_speed_mps"], d2r(o["tol_pitch_rate_deg_s"]),
                    d2r(o["tol_pitch_deg"]), o["tol_climb_mps"]])
    dist_tol = np.array([o["tol_distance_speed_mps"], o["tol_distance_speed_mps"],
                         d2r(o["tol_distance_pitch_rate_deg_s"]),
                         d2r(o["tol_distance_pitch_deg"]), d2r(o["tol_distance_tail_deg"])])
    max_step = np.array([o["max_step_speed_mps"], o["max_step_speed_mps"],
                         d2r(o["max_step_pitch_rate_deg_s"]), d2r(o["max_step_pitch_deg"]),
                         d2r(o["max_step_tail_deg"])])
    lower = np.array([0.5, -20.0, -1e3, -math.pi / 3, d2r(o["tail_min_deg"])])
    upper = np.array([30.0, 20.0, 1e3, math.pi / 3, d2r(o["tail_max_deg"])])
    return fd, tol, dist_tol, max_step, lower, upper


def _teller(progress: bool, frequency_hz: float, wall0: float):
    """A progress line of the shooting trim with its elapsed time (nothing without progress)."""
    def say(text: str) -> None:
        if progress:
            print(f"  shooting {frequency_hz:g} Hz: {text} "
                  f"({time.perf_counter() - wall0:.0f} s)", file=sys.stderr, flush=True)
    return say


#: FlightConfig fields a tethered run sets itself (the rest of a trim's overrides carry over)
_TETHER_SETS = ("dof", "duration", "tether_speed", "tether_pitch_deg", "vehicle", "progress",
                "launch", "half_vehicle")


def counterpart_condition(s: dict) -> dict:
    """The orbit's mean state a tethered counterpart is held at: mean speed, mean pitch and
    tail angle of the trim object ``s``."""
    return {"speed_mps": s["mean_speed_mps"], "pitch_deg": s["mean_pitch_deg"],
            "tail_angle_deg": s["tail_angle_deg"]}


def held_run(frequency_hz: float, cond: dict, vehicle: dict, over: dict) -> dict:
    """The tethered run at ``cond`` (gravity off; the trim's designs and settings): its wings'
    and the whole vehicle's cycle-mean air loads, or the reason it stopped. Module level: a
    pool worker runs it while the trim flies its budget period."""
    t0 = time.perf_counter()
    veh = {**(vehicle or {}), "tail_angle_deg": cond["tail_angle_deg"]}
    kw = {k: v for k, v in over.items() if k not in _TETHER_SETS}
    m, r = tethered(frequency_hz, cond["speed_mps"], cond["pitch_deg"], vehicle=veh, **kw)
    if not r.status["ok"]:
        return {"error": f"the tethered run stopped: {r.status['reason']}"}
    t = tethered_summary(m, r)
    return {"condition": cond,
            "wings": {"x_N": t["mean_wing_thrust_N"], "z_N": t["mean_wing_lift_N"]},
            "all_air_loads": {"x_N": t["mean_thrust_N"], "z_N": t["mean_lift_N"],
                              "m_Nm": t["mean_pitching_moment_cg_Nm"]},
            "wall_time_s": time.perf_counter() - t0}


def tethered_counterpart(budget: dict, held: dict) -> dict:
    """The orbit's main-wing loads beside the same wings held at the orbit's mean state
    (:func:`held_run`): ``body_motion_share`` is the orbit's wing force minus the held one (R_X,
    R_Z: what the body's own pitch and heave oscillation adds to the wings' force)."""
    if "error" in held:
        return {"tethered": held}
    wings = [v for k, v in budget["sources"].items() if k.startswith(("left_wing", "right_wing"))]
    orbit = {c: sum(v[c] for v in wings) for c in ("x_N", "z_N")}
    teth = held["wings"]
    return {"tethered": held, "wings_on_orbit": orbit,
            "body_motion_share": {c: orbit[c] - teth[c] for c in orbit}}


#: Floquet flights of every method: each of the 4 slow states perturbed by +-h
FLOQUET_FLIGHTS = 8


def _floquet_periods(o) -> int:
    if o["floquet_method"] == "subspace":
        return o["floquet_subspace_periods"]
    return 1 if o["floquet_method"] == "monodromy" else o["floquet_periods"]


def floquet_jobs(orbit, u, fd, o) -> list:
    """The 8 flights, each slow state perturbed by +-h, of one period ('monodromy'),
    ``floquet_periods`` periods ('fit', h = floquet_scale x the finite-difference step) or
    ``floquet_subspace_periods`` periods ('subspace', h = floquet_subspace_scale x the step)."""
    K = _floquet_periods(o)
    scale = o["floquet_subspace_scale"] if o["floquet_method"] == "subspace" else o["floquet_scale"]
    h = scale * fd
    return [(orbit, u + sg * h[i] * np.eye(5)[i], K) for i in range(4) for sg in (1.0, -1.0)]


def floquet_from_flights(outs, u, o, T, base=None) -> dict:
    """Slow monodromy by central differences from the flights of :func:`floquet_jobs`
    (central differences remove the first-order nonlinearity; module docstring)."""
    bad = [x["reason"] for x in outs if not x["ok"]]
    if bad:
        return {"error": f"a perturbed flight failed: {bad[0]}"}
    if o["floquet_method"] == "monodromy":
        return _floquet_monodromy(outs, u, o, T, base)
    K = _floquet_periods(o)
    Yp = np.stack([0.5 * (outs[2 * i]["y_periods"] - outs[2 * i + 1]["y_periods"])
                   for i in range(4)])
    Yb = np.zeros_like(Yp[0])
    k0 = o["floquet_skip_periods"]
    red = reduced_monodromy(Yb, Yp, first_period=k0)
    # resolution: the same fit on the first half of the window only
    K2 = max(k0 + 2, (K + k0) // 2)
    half = reduced_monodromy(Yb[:K2 + 1], Yp[:, :K2 + 1], first_period=k0)
    theta0, U0 = float(u[3]), float(math.hypot(u[0], u[1]))
    modes = floquet_modes(red["M"], T, _labeler(theta0, U0, T))
    other = floquet_modes(half["M"], T)
    first = floquet_modes(red["M_first"], T)
    # resolution of the verdict: the change of the largest modulus (the one that decides
    # stability; weaker modes are resolved less well, shooting.reduced_monodromy)
    res_mod = abs(modes[0]["modulus"] - other[0]["modulus"])
    return {"modes": modes, "M": red["M"], "modulus_resolution": res_mod,
            "half_window_moduli": [m["modulus"] for m in other],
            "fit_residual": red["fit_residual"],
            "first_period_multipliers": [m["multiplier"] for m in first], "periods": K}


def _floquet_monodromy(outs, u, o, T, base) -> dict:
    """The one-period slow-state monodromy at the orbit, M = dP/dy by central differences of
    the 8 one-period flights (the elastic and memory states start at the orbit's: the
    reduction of the monodromy onto the slow states, module docstring). Its resolution: half
    the spread of the largest modulus of the two one-sided monodromies (+h and -h, against the
    first period of the recorded flight on the orbit), i.e. the flights' nonlinearity and noise
    floor at this perturbation."""
    y1p = np.stack([outs[2 * i]["y_periods"][1] for i in range(4)], axis=1)
    y1m = np.stack([outs[2 * i + 1]["y_periods"][1] for i in range(4)], axis=1)
    h = np.array([outs[2 * i]["y_periods"][0][i] - outs[2 * i + 1]["y_periods"][0][i]
                  for i in range(4)]) / 2.0
    M = (y1p - y1m) / (2.0 * h[None, :])
    theta0, U0 = float(u[3]), float(math.hypot(u[0], u[1]))
    modes = floquet_modes(M, T, _labeler(theta0, U0, T))
    one_sided, res_mod = [], float("nan")
    yb = None if base is None or base.get("y_periods") is None else base["y_periods"][1]
    if yb is not None:
        Mp = (y1p - yb[:, None]) / h[None, :]
        Mm = (yb[:, None] - y1m) / h[None, :]
        one_sided = [floquet_modes(X, T)[0]["modulus"] for X in (Mp, Mm)]
        res_mod = 0.5 * abs(one_sided[0] - one_sided[1])
    return {"modes": modes, "M": M, "modulus_resolution": res_mod,
            "one_sided_largest_moduli": one_sided, "periods": 1, "method": "monodromy"}


def _failed(f, reason, o, launch, wall0, log=None) -> dict:
    return {"frequency_hz": float(f), "method": "shooting", "converged": False,
            "reason": reason, "tail_angle_deg": float("nan"), "stable": None,
            "floquet_multipliers": [], "floquet_modes": [], "newton_iterations": 0,
            "residual_norm": None, "search": log or [], "options": o, "launch": launch,
            "wall_time_s": time.perf_counter() - wall0, "window_cycles": o["window_cycles"]}


def stability_verdict(max_modulus: float, resolution: float) -> str:
    """stable / unstable when the largest |mu| is farther from 1 than its resolution, else
    neutral within the resolution."""
    if max_modulus + resolution < 1.0:
        return "stable"
    if max_modulus - resolution > 1.0:
        return "unstable"
    return f"neutral within the resolution (|mu| {max_modulus:.4f} +- {resolution:.4f})"


def _repeat_period(hist: list, max_p: int = 6) -> int | None:
    """Smallest p such that the last accepted residual vectors repeat every p iterations (a
    ride-along state on a p-period cycle), or None."""
    rs = [np.asarray(h["r"]) for h in hist if h.get("accepted") and "r" in h]
    for p in range(2, max_p + 1):
        if len(rs) >= 3 * p:
            a, b, c = rs[-p:], rs[-2 * p:-p], rs[-3 * p:-2 * p]
            scale = max(float(np.abs(np.concatenate(a)).max()), 1e-300)
            if all(np.abs(x - y).max() <= 0.1 * scale and np.abs(y - z).max() <= 0.1 * scale
                   for x, y, z in zip(a, b, c)):
                return p
    return None


def _summary(f, sol, floq, fl, o, launch, orbit, u, T, warm, log, wall0) -> dict:
    out = {"frequency_hz": float(f), "method": "shooting", "converged": bool(sol["converged"])}
    reason = sol["reason"]
    dist = sol.get("distance_norm")
    el = None if sol.get("aux") is None else float(sol["aux"]["elastic_change"])
    if (not sol["converged"] and el is not None and sol["residual_norm"] <= 1.0
            and el <= o["tol_elastic"] and dist is not None and dist > 1.0):
        reason += (f": the residual is within tolerance ({sol['residual_norm']:.2f}) but the "
                   f"orbit is not located (the Newton step is {dist:.3g} of the distance "
                   f"tolerances)")
    elif not sol["converged"] and el is not None and sol["residual_norm"] <= 1.0:
        reason += (f": the slow states are periodic (residual {sol['residual_norm']:.2f} of the"
                   f" tolerance) but the elastic states are not (periodicity {el:.3f} >"
                   f" {o['tol_elastic']:g}), so there is no T-periodic orbit here")
        p = _repeat_period(sol["history"])
        if p:
            reason += (f"; the iterates repeat every {p} periods: a {p}T-periodic (subharmonic)"
                       " elastic response")
    if sol["converged"] and floq is not None and "error" in floq:
        reason += f"; Floquet multipliers not available ({floq['error']})"
    out["reason"] = reason
    out["tail_angle_deg"] = math.degrees(float(u[4]))
    out["orbit_phase0"] = {"vx_mps": float(u[0]), "vz_mps": float(u[1]),
                           "pitch_rate_deg_s": math.degrees(float(u[2])),
                           "pitch_deg": math.degrees(float(u[3]))}
    res = fl.get("result")
    n = o["window_cycles"]
    if res is not None:
        out.update(speed_pitch_statistics(res, n))
        z = res["z_m"]
        out["mean_climb_rate_mps"] = float((z[-1] - z[0]) / (res.t[-1] - res.t[0]))
        out["p2p_tail_tip_m"] = res.stats("tail_tip_dz_m", n)["p2p"]
        out["p2p_tail_angle_deg"] = res.stats("tail_elastic_angle_deg", n)["p2p"]
        out["mean_tail_elastic_angle_deg"] = res.stats("tail_elastic_angle_deg", n)["mean"]
        out["rms_pitch_rate_deg_s"] = res.stats("pitch_rate_deg_s", n)["rms"]
        out["mean_flapping_power_W"] = res.stats("flapping_power_W", n)["mean"]
        # drift of the per-cycle means over the flight on the orbit (continuous, no restarts)
        cyc = cycle_table(res.t, res["x_m"], res["z_m"], res["pitch_deg"], res.cycle_starts)
        if len(cyc["t0"]) >= 2:
            out["orbit_drift"] = {"speed_mps": float(cyc["speed"][-1] - cyc["speed"][0]),
                                  "climb_mps": float(cyc["climb"][-1] - cyc["climb"][0]),
                                  "pitch_deg": float(cyc["pitch"][-1] - cyc["pitch"][0]),
                                  "cycles": int(len(cyc["t0"]))}
    else:
        out["reason"] += f"; the flight on the orbit stopped: {fl.get('reason')}"
    out["newton_iterations"] = int(sol["iterations"])
    out["flights"] = int(sol["evaluations"])
    out["residual_norm"] = sol["residual_norm"]
    out["distance_norm"] = sol.get("distance_norm")
    out["residual"] = None if sol["r"] is None else [float(x) for x in sol["r"]]
    out["elastic_periodicity"] = None if sol.get("aux") is None else float(
        sol["aux"]["elastic_change"])
    if floq is not None and "modes" in floq:
        modes = floq["modes"]
        out["floquet_multipliers"] = [m["multiplier"] for m in modes]
        out["floquet_modes"] = [{"modulus": m["modulus"], "period_s": m["period_s"],
                                 "damping_ratio": m["damping_ratio"], "label": m["label"],
                                 "multiplier": m["multiplier"]} for m in modes]
        mx = max(m["modulus"] for m in modes)
        out["stable"] = bool(mx < 1.0)
        res_ = floq["modulus_resolution"]
        out["stability_margin"] = 1.0 - mx
        out["stability_verdict"] = stability_verdict(mx, res_)
        out["floquet_convergence"] = {
            "method": o["floquet_method"], "periods": floq["periods"],
            "modulus_resolution": res_,
            **{k: floq[k] for k in ("fit_residual", "half_window_moduli",
                                    "first_period_multipliers", "one_sided_largest_moduli")
               if k in floq}}
        out["decay_time_5pct_s"] = time_to_decay(modes, 0.05)
    else:
        out["floquet_multipliers"], out["floquet_modes"], out["stable"] = [], [], None
    out["cycles_simulated"] = int(sol["evaluations"]
                                  + (FLOQUET_FLIGHTS * _floquet_periods(o) if floq else 0)
                                  + n)
    out["simulated_time_s"] = out["cycles_simulated"] * T
    out["wall_time_s"] = time.perf_counter() - wall0
    out["window_cycles"] = n
    out["start"] = warm
    out["search"] = log
    out["options"] = o
    out["launch"] = launch
    return out
