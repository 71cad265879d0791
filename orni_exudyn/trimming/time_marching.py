"""Trim search for longitudinal level flight (paper Sec. III.A, Eqs. 15-16).

For one flapping frequency the tail mean deflection delta_e is the only trim variable (the
paper's ornithopter has a passive tail). A trim is a delta_e at which the free flight, from a
hand launch, settles on a bounded limit cycle whose cycle means do not drift and whose mean
climb rate is zero:

- Eq. 15 (means converge): the means of forward speed, pitch and climb rate over the last
  ``window_cycles`` flapping cycles and over the ``window_cycles`` before them agree within
  ``speed_tol_mps``, ``pitch_tol_deg`` and ``climb_tol_mps``, and so does the drift still to
  come, extrapolated from three windows (:func:`remaining_drift`): a slowly decaying mode
  changes the means little per window while far from its limit;
- Eq. 16 (bounded): over the last window every sample of pitch stays within
  ``pitch_bound_deg`` of its mean, the forward speed stays positive;
- level: ``|mean climb rate| <= climb_tol_mps`` over the last window, and extrapolated.

The search is a secant (regula falsi once a bracket is known, Illinois-modified) on the
residual r(delta_e) = mean climb rate, run **in flight**: one continuous simulation in which
delta_e is moved with the model's C2 ramp, each evaluation waiting ``settle_time_s`` for the
transient and then averaging the climb rate over ``eval_time_s`` (about one phugoid period, so
the phugoid averages out). When ``|r| <= search_tol_mps`` delta_e is frozen and the flight goes
on until the criteria above hold on consecutive windows (converged) or ``max_time_s`` is
reached (not converged: the residuals are reported, never a trim). If r keeps one sign at a
bound of the allowed delta_e range, no trim exists there and the search says so.

Pure parts (:func:`cycle_table`, :func:`check_trim`, :func:`secant_step`) take plain arrays and
are tested alone; :class:`TrimSearch` is the per-step hook; :func:`trim` runs one frequency.
"""
from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from orni_exudyn.errors import InputError
from orni_exudyn.settings import S
from orni_exudyn.vehicle.parameters import check_settings, pitch_from_rotation
from orni_exudyn.multibody.flight import FlightConfig, FlightModel
from orni_exudyn.versions import versions

#: name: Setting (settings.py) -- declared once (SHARPy style)
TRIM_SETTINGS = {
    "window_cycles": S(10, "cycles", "cycles per window for the means (paper: 10)", lo=2),
    "climb_tol_mps": S(0.003, "m/s", "level-flight tolerance on |mean climb rate| and on its "
                       "window change (the slow branch carries the speed with it: at 12 Hz "
                       "two launches stopping at climb +-0.009 m/s ended 0.081 m/s apart, "
                       "about 4.5 m/s of speed per m/s of climb; 0.003 keeps that below 0.03 "
                       "m/s)", lo=0, lo_open=True),
    "speed_tol_mps": S(0.005, "m/s", "Eq. 15: change of mean speed between consecutive "
                       "windows and the drift still to come (the 12 Hz orbit's slow real mode, "
                       "|mu| 0.997 per period, relaxes in 28 s: on the change alone the search "
                       "stopped 0.04 m/s short of where it settles)", lo=0, lo_open=True),
    "pitch_tol_deg": S(0.2, "deg", "Eq. 15: change of mean pitch between consecutive windows "
                       "and the drift still to come",
                       lo=0, lo_open=True),
    "pitch_bound_deg": S(45.0, "deg", "Eq. 16: C2 bound on |pitch - mean pitch|", lo=0,
                         lo_open=True),
    "search_tol_mps": S(0.03, "m/s", "freeze delta_e when the averaged climb-rate residual is "
                        "below this", lo=0, lo_open=True),
    "launch_settle_s": S(20.0, "s", "wait after the hand launch before the first evaluation "
                         "(from the 4 m/s launch at the 12 Hz orbit's delta_e the cycle-mean "
                         "climb rate is -0.25 / -0.10 / -0.03 m/s over 10-15 / 15-20 / 20-30 s)",
                         lo=0),
    "settle_time_s": S(15.0, "s", "wait after each delta_e change (about three phugoid "
                       "periods at the 12 Hz orbit's 12.1 m/s, sqrt(2) pi U/g = 5.5 s: with "
                       "one period, 5 s, and a 5.5 s average the 12 Hz search hunted between "
                       "delta_e 8.30 and 8.48 deg for 800 s, each residual read before the "
                       "slow mode had relaxed; docs/MODEL.md#trim-time-marching-search)", lo=0),
    "eval_time_s": S(11.0, "s", "averaging time of the climb-rate residual (two phugoid "
                     "periods, so that the phugoid averages out)", lo=0, lo_open=True),
    "max_time_s": S(600.0, "s", "simulated time limit of one trim search (at 12 Hz the "
                    "search settles after 311 s of flight from a 9 m/s level launch and "
                    "163 s from the default hand launch)", lo=0, lo_open=True),
    "tail_min_deg": S(-45.0, "deg", "lowest delta_e tried", lo=-45, hi=45),
    "tail_max_deg": S(45.0, "deg", "highest delta_e tried", lo=-45, hi=45),
    "max_step_deg": S(2.0, "deg", "largest delta_e change per secant step (1 deg moves the "
                      "12 Hz climb rate by 0.4-1.0 m/s)", lo=0, lo_open=True),
    "slope_guess_mps_per_deg": S(-0.5, "m/s/deg", "d(climb rate)/d(delta_e) for the first "
                                 "step (measured at the 12 Hz orbit: -0.40 m/s for +1 deg, "
                                 "+1.05 m/s for -1 deg; the secant learns the true slope)",
                                 nonzero=True),
}


def trim_options(values: dict | None = None) -> dict:
    o = check_settings(values or {}, TRIM_SETTINGS)
    o["window_cycles"] = int(o["window_cycles"])
    if o["tail_min_deg"] >= o["tail_max_deg"]:
        raise InputError("tail_min_deg must be below tail_max_deg", "tail_min_deg")
    return o


# ---------------------------------------------------------------------------- pure kernels
def cycle_table(t: np.ndarray, x: np.ndarray, z: np.ndarray, pitch_deg: np.ndarray,
                cycle_starts) -> dict:
    """Per-cycle means of one flight: arrays t0, t1, speed (mean dx/dt), climb (mean dz/dt),
    pitch (time mean), pitch_min, pitch_max. Cycle k spans [cycle_starts[k],
    cycle_starts[k+1]] exactly: x, z and the pitch are interpolated linearly to the cycle
    boundaries between the samples around them (at 0.5 ms a 12 Hz cycle is 166.67 steps: on
    the nearest samples the boundaries wander by up to a step with a 3-cycle pattern, which
    moved 10-cycle window means of the speed by ~1e-4 m/s, as much as the slow mode's change
    per window near the orbit); the mean speed and climb rate are displacement / time."""
    t = np.asarray(t, float)
    cs = np.asarray([c for c in cycle_starts if t[0] - 1e-12 <= c <= t[-1] + 1e-12], float)
    xb, zb, pb = (np.interp(cs, t, np.asarray(v, float)) for v in (x, z, pitch_deg))
    out = {k: [] for k in ("t0", "t1", "speed", "climb", "pitch", "pitch_min", "pitch_max")}
    for k in range(len(cs) - 1):
        c0, c1 = cs[k], cs[k + 1]
        T = c1 - c0
        if T <= 0:
            continue
        inside = (t > c0) & (t < c1)
        ts = np.concatenate([[c0], t[inside], [c1]])
        ps = np.concatenate([[pb[k]], np.asarray(pitch_deg, float)[inside], [pb[k + 1]]])
        out["t0"].append(c0)
        out["t1"].append(c1)
        out["speed"].append((xb[k + 1] - xb[k]) / T)
        out["climb"].append((zb[k + 1] - zb[k]) / T)
        out["pitch"].append(np.trapezoid(ps, ts) / T)
        out["pitch_min"].append(ps.min())
        out["pitch_max"].append(ps.max())
    return {k: np.asarray(v, float) for k, v in out.items()}


def _window_mean(cyc: dict, name: str, lo: int, hi: int) -> float:
    T = cyc["t1"][lo:hi] - cyc["t0"][lo:hi]
    return float(np.sum(cyc[name][lo:hi] * T) / np.sum(T))


def remaining_drift(m0: float, m1: float, m2: float, tol: float) -> float:
    """The drift still to come after three consecutive window means m0, m1, m2 (oldest first)
    if they approach their limit geometrically, as along a slow real Floquet mode: the changes
    c1 = m1 - m0, c2 = m2 - m1 give the ratio rho = c2 / c1 per window and the remainder
    c2 rho / (1 - rho) (signed). A change below 1 % of ``tol`` counts as none (0); changes of
    opposite sign (noise, an oscillation) give 0, which leaves the change itself to Eq. 15;
    a drift that does not shrink (rho >= 1) gives +-inf."""
    c1, c2 = m1 - m0, m2 - m1
    if abs(c2) <= 0.01 * tol or c1 * c2 <= 0.0:
        return 0.0
    rho = c2 / c1
    if rho >= 1.0:
        return math.copysign(math.inf, c2)
    return c2 * rho / (1.0 - rho)


def check_trim(cyc: dict, opts: dict) -> dict:
    """Trim criteria (Eqs. 15-16 and level flight) on a cycle table; returns the residuals and
    ``converged``. Needs three windows of ``window_cycles`` cycles: Eq. 15 asks of each of
    speed, pitch and climb rate that the change between the last two windows and the drift
    still to come (:func:`remaining_drift`, the distance to the orbit along its slowest mode:
    at 12 Hz that mode's multiplier is 0.997 per period, so a change of 0.005 m/s per 10-cycle
    window leaves 0.16 m/s to go) are both within its tolerance; level flight asks it of the
    climb rate extrapolated by that drift."""
    n = opts["window_cycles"]
    N = len(cyc["t0"])
    out = {"cycles": N, "converged": False}
    if N < 3 * n:
        out["reason"] = f"only {N} cycles, {3 * n} needed for three windows"
        return out
    last, prev, first = (N - n, N), (N - 2 * n, N - n), (N - 3 * n, N - 2 * n)
    res = {}
    for name, tol in (("speed", opts["speed_tol_mps"]), ("pitch", opts["pitch_tol_deg"]),
                      ("climb", opts["climb_tol_mps"])):
        m2, m1, m0 = (_window_mean(cyc, name, *w) for w in (last, prev, first))
        rem = remaining_drift(m0, m1, m2, tol)
        res[f"mean_{name}"] = m2
        res[f"change_{name}"] = m2 - m1
        res[f"remaining_{name}"] = rem
        res[f"ok_change_{name}"] = bool(abs(m2 - m1) <= tol and abs(rem) <= tol)
    res["extrapolated_climb"] = res["mean_climb"] + (res["remaining_climb"]
                                                     if math.isfinite(res["remaining_climb"])
                                                     else 0.0)
    mp = res["mean_pitch"]
    dev = max(np.max(cyc["pitch_max"][last[0]:]) - mp, mp - np.min(cyc["pitch_min"][last[0]:]))
    res["max_pitch_deviation_deg"] = float(dev)
    res["ok_bounded"] = bool(dev <= opts["pitch_bound_deg"] and np.all(cyc["speed"][last[0]:] > 0))
    res["ok_level"] = bool(abs(res["mean_climb"]) <= opts["climb_tol_mps"]
                           and abs(res["extrapolated_climb"]) <= opts["climb_tol_mps"])
    out.update(res)
    out["converged"] = bool(res["ok_level"] and res["ok_bounded"] and res["ok_change_speed"]
                            and res["ok_change_pitch"] and res["ok_change_climb"])
    if not out["converged"]:
        failed = [k[3:] for k in res if k.startswith("ok_") and not res[k]]
        out["reason"] = "criteria not met: " + ", ".join(failed)
    return out


#: two evaluations this close in delta_e [deg] with residuals of opposite sign: the older one
#: was taken off the attractor the flight is on now (a transient, or another limit cycle)
CONTRADICTION_DEG = 0.05


def current_evidence(history: list) -> list:
    """The (delta_e, residual) pairs a bracket may use: every evaluation but those contradicted
    by a later one at nearly the same delta_e (within CONTRADICTION_DEG, the residual of the
    other sign). Measured 2026-12-22: from a steep launch the search kept a negative residual
    at 7.52 deg while the flight at 7.51 deg climbed at +0.95 m/s, and regula falsi stayed at
    7.51 deg for 60 s of flight."""
    out = []
    for i, (d, r) in enumerate(history):
        if not any(abs(d2 - d) <= CONTRADICTION_DEG and r2 * r < 0
                   for d2, r2 in history[i + 1:]):
            out.append((d, r))
    return out


def secant_step(history: list, opts: dict) -> tuple[float, str]:
    """Next delta_e (deg) from the evaluated (delta_e, residual) pairs (latest last).

    Regula falsi (Illinois) when a sign change is known (the latest evaluation of each sign,
    :func:`current_evidence`), else a secant through the last two
    points (or the slope guess for the first), limited to ``max_step_deg`` and clipped to the
    allowed range. Returns (delta_e, note); note is 'bound' when the step was clipped to a
    bound the residual already failed at (no trim in range)."""
    lo_b, hi_b, hmax = opts["tail_min_deg"], opts["tail_max_deg"], opts["max_step_deg"]
    d1, r1 = history[-1]
    live = current_evidence(history)
    pos = [(d, r) for d, r in live if r > 0]
    neg = [(d, r) for d, r in live if r < 0]
    note = "secant"
    if pos and neg:
        # the bracket: the latest evaluation of each sign (each new one replaces the end of its
        # sign; the smallest |r| of each sign instead kept an end the flight had left)
        dp, rp = pos[-1]
        dn, rn = neg[-1]
        # Illinois: halve the residual of the end that was kept twice
        if len(history) >= 2 and (history[-2][1] > 0) == (r1 > 0):
            if r1 > 0:
                rn *= 0.5
            else:
                rp *= 0.5
        d = dp - rp * (dn - dp) / (rn - rp)
        note = "regula falsi"
    else:
        slope = opts["slope_guess_mps_per_deg"]
        if len(history) >= 2:
            d0, r0 = history[-2]
            if d1 != d0 and (r1 - r0) / (d1 - d0) * slope > 0:  # keep the known sign
                slope = (r1 - r0) / (d1 - d0)
        d = d1 - r1 / slope
    d = d1 + float(np.clip(d - d1, -hmax, hmax))
    if d <= lo_b or d >= hi_b:
        d = min(max(d, lo_b), hi_b)
        if any(abs(h[0] - d) < 1e-9 for h in history):
            note = "bound"
    return float(d), note


def cycle_boundary(phase, k: int, a: tuple, b: tuple) -> tuple[float, tuple]:
    """The time tb in [a[0], b[0]] at which ``phase(t)`` reaches the integer k (a cycle
    boundary between two samples a = (t, *values) and b; bisection, as
    ``Flapping.cycle_start_times``) and the values interpolated linearly to it."""
    lo, hi = a[0], b[0]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if phase(mid) < k:
            lo = mid
        else:
            hi = mid
    w = (hi - a[0]) / (b[0] - a[0])
    return hi, tuple(va + w * (vb - va) for va, vb in zip(a[1:], b[1:]))


# ---------------------------------------------------------------------------- in-flight search
@dataclass
class TrimSearch:
    """Per-step hook (``FlightModel.load_hooks``) running the in-flight secant on delta_e."""
    opts: dict
    tail_deg: float
    history: list = field(default_factory=list)      # evaluated (delta_e, residual)
    log: list = field(default_factory=list)          # readable search log
    phase: str = "search"
    outcome: dict | None = None

    def __post_init__(self):
        # the first evaluation averages from launch_settle_s on (the hand launch's transient)
        self._t_change = self.opts.get("launch_settle_s", 0.0) - self.opts["settle_time_s"]
        self._k_cycle = None
        self._cyc = {k: [] for k in ("t0", "t1", "speed", "climb", "pitch", "pitch_min",
                                     "pitch_max")}
        self._cur = None        # running sums of the cycle in progress
        self._last = None       # previous sample (t, x, z, pitch)
        self._settled = set()   # delta_e values whose residual was measured settled

    def _state(self, model):
        pos, A = model.fus_pose
        return float(pos[0]), float(pos[2]), math.degrees(pitch_from_rotation(A))

    def __call__(self, model, t: float) -> None:
        ts = t - model.cfg.dt                      # time of the state read this step
        x, z, p = self._state(model)
        ph = model.flap.phase(ts)
        k = math.floor(ph + 1e-9)
        if self._k_cycle is None:                  # the first sample: a cycle starts here
            self._k_cycle = k
            self._cur = {"t0": ts, "x0": x, "z0": z, "int": 0.0, "min": p, "max": p}
            self._last = (ts, x, z, p)
            return
        tl, xl, zl, pl = self._last
        self._last = (ts, x, z, p)
        c = self._cur
        if k == self._k_cycle:                     # trapezoidal pitch integral
            c["int"] += 0.5 * (p + pl) * (ts - tl)
            c["min"], c["max"] = min(c["min"], p), max(c["max"], p)
            return
        tb, (xb, zb, pb) = cycle_boundary(model.flap.phase, k, (tl, xl, zl, pl), (ts, x, z, p))
        c["int"] += 0.5 * (pb + pl) * (tb - tl)
        T = tb - c["t0"]
        for key, v in (("t0", c["t0"]), ("t1", tb), ("speed", (xb - c["x0"]) / T),
                       ("climb", (zb - c["z0"]) / T), ("pitch", c["int"] / T),
                       ("pitch_min", min(c["min"], pb)), ("pitch_max", max(c["max"], pb))):
            self._cyc[key].append(v)
        self._k_cycle = k
        self._cur = {"t0": tb, "x0": xb, "z0": zb, "int": 0.5 * (pb + p) * (ts - tb),
                     "min": min(pb, p), "max": max(pb, p)}
        self._on_cycle_end(model, ts)

    def cycles(self) -> dict:
        """Cycle table of the flight so far (same layout as :func:`cycle_table`)."""
        return {k: np.asarray(v, float) for k, v in self._cyc.items()}

    def _mean_climb_since(self, t_from: float) -> float:
        """Exact mean climb rate over the whole cycles that start at or after t_from."""
        t0 = np.asarray(self._cyc["t0"])
        i = int(np.searchsorted(t0, t_from - 1e-12))
        if i >= len(t0):
            return float("nan")
        T = np.asarray(self._cyc["t1"][i:]) - t0[i:]
        return float(np.sum(np.asarray(self._cyc["climb"][i:]) * T) / np.sum(T))

    def _finish(self, model, ok: bool, reason: str):
        self.outcome = {"converged": ok, "reason": reason}
        model.finish(reason)

    def _on_cycle_end(self, model, ts: float) -> None:
        o = self.opts
        if ts >= o["max_time_s"] - 1.5 * model.cfg.dt - 1.0 / model.cfg.frequency_hz:
            self._finish(model, False, f"not converged within {o['max_time_s']:g} s of flight")
            return
        since = ts - self._t_change
        if self.phase == "search":
            if since < o["settle_time_s"] + o["eval_time_s"]:
                return
            r = self._mean_climb_since(ts - o["eval_time_s"])
            if abs(r) <= o["search_tol_mps"]:
                self._record(ts, r, "freeze")
                self.phase = "verify"
                self._t_change = ts - o["settle_time_s"]   # already settled: verify from now
                return
            self._evaluate(model, ts, r, "secant")
        else:  # verify: delta_e frozen; converged when the criteria hold on the flight since
            n = o["window_cycles"]
            if since < o["settle_time_s"]:
                return
            cyc = self.cycles()
            keep = cyc["t0"] >= self._t_change + o["settle_time_s"] - 1e-12
            sub = {k: v[keep] for k, v in cyc.items()}
            if len(sub["t0"]) >= 3 * n:
                chk = check_trim(sub, o)
                if chk["converged"]:
                    self._finish(model, True, "trim criteria met")
                    return
                if chk["ok_change_speed"] and chk["ok_change_pitch"] and chk["ok_change_climb"]:
                    # settled on a limit cycle but not level: a secant step from this accurate
                    # residual (the windows agree and the drift to come is within the
                    # tolerances, so the phugoid has decayed), extrapolated by that drift
                    self._evaluate(model, ts, chk["extrapolated_climb"], "settled, not level")
                    return
            if since >= o["settle_time_s"] + o["eval_time_s"]:
                r = self._mean_climb_since(ts - o["eval_time_s"])
                if abs(r) > 2 * o["search_tol_mps"]:   # drifted away: back to the secant
                    self.phase = "search"
                    self._evaluate(model, ts, r, "drift in verification")

    def progress_text(self) -> str:
        """The search state for the flight's progress line."""
        last = self.log[-1] if self.log else None
        res = (f", last residual {last['climb_residual_mps']:+.3f} m/s at "
               f"{last['tail_angle_deg']:.2f} deg" if last else "")
        what = "verifying (delta_e frozen)" if self.phase == "verify" else "searching"
        return (f"trim {what}: {len(self.log)} evaluations, delta_e {self.tail_deg:.2f} deg"
                f"{res}")

    def _record(self, ts: float, r: float, note: str) -> None:
        # a later residual at the same delta_e replaces the earlier, less settled one
        self.history = [h for h in self.history if abs(h[0] - self.tail_deg) > 1e-9]
        self.history.append((self.tail_deg, r))
        self.log.append({"t_s": ts, "tail_angle_deg": self.tail_deg, "climb_residual_mps": r,
                         "note": note})

    def _evaluate(self, model, ts: float, r: float, note: str) -> None:
        o = self.opts
        if note == "settled, not level":
            # a settled residual is accurate: from the first one on, the residuals averaged
            # during transients (the launch, the phugoid after a step) leave the secant, so
            # that a stale bracket end cannot hold delta_e off the root (measured at 12 Hz:
            # regula falsi stuck 0.02 deg off, at a settled +0.044 m/s climb)
            self._settled.add(round(self.tail_deg, 12))
            self.history = [h for h in self.history if round(h[0], 12) in self._settled]
        self._record(ts, r, note)
        d, how = secant_step(self.history, o)
        if how == "bound":
            self._finish(model, False, f"no trim in the allowed tail-angle range "
                         f"[{o['tail_min_deg']:g}, {o['tail_max_deg']:g}] deg: the mean climb"
                         f" rate stays {'positive' if r > 0 else 'negative'} at the bound "
                         f"(delta_e, residual: {[(round(a, 2), round(b, 3)) for a, b in self.history]})")
            return
        self._set_tail(model, d, ts)

    def _set_tail(self, model, d: float, ts: float) -> None:
        model.set_tail_angle(d, ts + model.cfg.dt)
        self.tail_deg = d
        self._t_change = ts


# ---------------------------------------------------------------------------- one frequency
def check_trim_inputs(frequency_hz, vehicle: dict | None) -> dict:
    """The checks every trim method makes: the frequency inside ``TRIM_FREQ_RANGE`` and no
    tail angle among the vehicle settings (it is the trim unknown). Returns a copy of vehicle."""
    if isinstance(frequency_hz, bool) or not isinstance(frequency_hz, (int, float)) or not (
            TRIM_FREQ_RANGE[0] <= frequency_hz <= TRIM_FREQ_RANGE[1]):
        raise InputError(f"{frequency_hz!r} Hz is outside the model's range "
                         f"[{TRIM_FREQ_RANGE[0]:g}, {TRIM_FREQ_RANGE[1]:g}] Hz", "frequency_hz")
    vehicle = dict(vehicle or {})
    if "tail_angle_deg" in vehicle:
        raise InputError("the tail angle is the trim unknown; use initial_tail_deg",
                         "tail_angle_deg")
    return vehicle


TRIM_LAUNCH_DEFAULTS = {"initial_altitude": 500.0}


def trim(frequency_hz: float, launch: dict | None = None, vehicle: dict | None = None,
         options: dict | None = None, initial_tail_deg: float | None = None,
         progress: bool = False, config_overrides: dict | None = None):
    """Trim search at one flapping frequency. Returns (TrimResult dict, FlightResult).

    ``launch`` / ``vehicle`` override the hand launch and vehicle settings (``vehicle`` must not
    set ``tail_angle_deg``: that is the unknown; give ``initial_tail_deg`` for the first guess,
    e.g. a neighbouring frequency's trim). The flight starts at 500 m so that the search has
    room; the floor is 0 m."""
    vehicle = check_trim_inputs(frequency_hz, vehicle)
    opts = trim_options(options)
    d0 = time_initial_tail(frequency_hz) if initial_tail_deg is None else initial_tail_deg
    if not (opts["tail_min_deg"] <= d0 <= opts["tail_max_deg"]):
        raise InputError(f"{d0!r} deg is outside [{opts['tail_min_deg']:g}, "
                         f"{opts['tail_max_deg']:g}]", "initial_tail_deg")
    vehicle["tail_angle_deg"] = d0
    launch = {**TRIM_LAUNCH_DEFAULTS, **(launch or {})}
    cfg = FlightConfig(frequency_hz=frequency_hz, duration=opts["max_time_s"], vehicle=vehicle,
                       launch=launch, progress=progress, **(config_overrides or {}))
    model = FlightModel(cfg)
    search = TrimSearch(opts, d0)
    model.load_hooks.append(search)
    t0 = time.perf_counter()
    res = model.run()
    wall = time.perf_counter() - t0
    if str(res.status["reason"] or "").startswith("interrupted by the user"):
        raise KeyboardInterrupt   # an interrupted search is never a (non-converged) trim
    return trim_summary(res, search, wall), res


#: frequencies the trim accepts (Hz): the paper's 6.5-16 Hz with margin below. With the default
#: main wing (reading B, first bending 78.7 Hz) the tethered tip P1 moves 15-23 mm peak to peak
#: at 13-16 Hz (5 m/s, 15 deg; `python studies/model_choices.py range`), inside the bound a
#: linear modal wing represents (docs/MODEL.md#frequency-range: 0.1 x semispan = 27 mm peak to
#: peak). A softer design that leaves that range (reading A: 0.2-0.3 m at 13-14 Hz) is stopped
#: by the coupling's half-span guard with that cause.
TRIM_FREQ_RANGE = (4.0, 16.0)


def default_initial_tail(frequency_hz: float) -> float:
    """First guess of delta_e (deg) for a cold start (no neighbouring trim): 16.2 deg at 12 Hz,
    1.25 deg/Hz. Not the default vehicle's orbit (8.45 deg at 12 Hz) but a start that
    converges: during the 1 s warm-up from the hand launch a large tail angle holds the nose
    up, while from the orbit's own 8.3-8.5 deg the warm-up pitches down and the 12 Hz Newton
    iteration diverges (measured 2026-12-22: 40 iterations to -44 deg of pitch, against 14
    iterations to the orbit from 16.2 deg). A guess, not a calibration: the trim corrects it
    (a sweep starts its other points from their neighbours' orbits)."""
    return float(np.clip(16.2 + 1.25 * (frequency_hz - 12.0), -40.0, 44.0))


def time_initial_tail(frequency_hz: float) -> float:
    """First guess of delta_e (deg) of the in-flight search: the default vehicle's shooting
    orbits, 9.52 deg at 12 Hz, 11.27 deg at 6.5 Hz, 8.64 deg at 16 Hz (the full sweep,
    docs/MODEL.md, 2026-12-22, with the body's pitch inertia calibrated; -0.3 deg/Hz). Unlike
    the shooting's warm-up (``default_initial_tail``) the search flies on from the hand launch
    at the guess, and a guess 6 deg off makes its first steps across a
    dive. A guess, not a calibration."""
    return float(np.clip(9.5 - 0.3 * (frequency_hz - 12.0), -40.0, 44.0))


def speed_pitch_statistics(res, n: int) -> dict:
    """Trim-object keys of the last ``n`` cycles: mean and p2p forward speed, mean, rms and
    p2p pitch."""
    v, p = res.stats("vx_mps", n), res.stats("pitch_deg", n)
    return {"mean_speed_mps": v["mean"], "p2p_speed_mps": v["p2p"], "mean_pitch_deg": p["mean"],
            "rms_pitch_deg": p["rms"], "p2p_pitch_deg": p["p2p"]}


def trim_summary(res, search: TrimSearch, wall: float) -> dict:
    """The trim object (``--json``): issue keys first, then residuals, search log, versions."""
    out = {"frequency_hz": res.frequency_hz, "method": "time"}
    flight_ok = res.status["ok"]
    oc = search.outcome or {"converged": False,
                            "reason": res.status["reason"] or "flight ended before convergence"}
    if not flight_ok:
        oc = {"converged": False, "reason": f"flight stopped: {res.status['reason']}"}
    n = search.opts["window_cycles"]
    w = res.window_last_cycles(n)
    out["converged"] = bool(oc["converged"])
    out["reason"] = oc["reason"]
    out["tail_angle_deg"] = float(search.tail_deg)
    out.update(speed_pitch_statistics(res, n))
    tw = res.t[w]
    z = res["z_m"][w]
    out["mean_climb_rate_mps"] = float((z[-1] - z[0]) / (tw[-1] - tw[0])) if len(tw) > 1 else 0.0
    out["p2p_tail_tip_m"] = res.stats("tail_tip_dz_m", n)["p2p"]
    out["p2p_tail_angle_deg"] = res.stats("tail_elastic_angle_deg", n)["p2p"]
    out["mean_tail_elastic_angle_deg"] = res.stats("tail_elastic_angle_deg", n)["mean"]
    out["rms_pitch_rate_deg_s"] = res.stats("pitch_rate_deg_s", n)["rms"]
    out["mean_flapping_power_W"] = res.stats("flapping_power_W", n)["mean"]
    # slow (phugoid-period) content of the last 5 s: the mean climb rate over them and the half
    # range of the per-cycle mean climb rates (a flapping-locked limit cycle has ~0)
    cyc_all = search.cycles()
    last5 = cyc_all["t0"] >= res.t[-1] - 5.0 if len(cyc_all["t0"]) else np.zeros(0, bool)
    if np.count_nonzero(last5) >= 2:
        T = cyc_all["t1"][last5] - cyc_all["t0"][last5]
        out["mean_climb_rate_5s_mps"] = float(np.sum(cyc_all["climb"][last5] * T) / T.sum())
        out["slow_climb_oscillation_mps"] = float(0.5 * np.ptp(cyc_all["climb"][last5]))
    out["cycles_simulated"] = int(max(len([c for c in res.cycle_starts if c <= res.t[-1]]) - 1, 0))
    out["simulated_time_s"] = float(res.t[-1])
    out["wall_time_s"] = float(wall)
    out["window_cycles"] = n
    chk = check_trim(cyc_all, search.opts)
    out["criteria"] = {k: v for k, v in chk.items() if k != "converged"}
    if not out["converged"] and "change_speed" in chk:
        parts = [f"{name} {chk['change_' + key]:+.3g} {unit}" for name, key, unit in (
            ("speed", "speed", "m/s"), ("pitch", "pitch", "deg"), ("climb rate", "climb", "m/s"))
            if not chk[f"ok_change_{key}"]]
        if parts:
            out["reason"] += (f"; the last two {n}-cycle windows still differ ({', '.join(parts)}):"
                              " the flight has not settled on a flapping-locked limit cycle")
        elif not chk["ok_level"]:
            out["reason"] += f"; settled but mean climb rate {chk['mean_climb']:+.4f} m/s"
    out["search"] = search.log
    out["options"] = search.opts
    out["launch"] = res.config["launch"]
    out["versions"] = versions()
    return out


def write_trim(out_dir, summary: dict, res) -> list[str]:
    """trim.json (trim object + parameters) and the flight's files (``FlightResult.write``);
    the CLI adds Fig. 7 (``plots.plot_fig7``) as flight.png."""
    d = Path(out_dir)
    d.mkdir(parents=True, exist_ok=True)
    files = res.write(d)
    p = d / "trim.json"
    p.write_text(json.dumps({"trim": summary, "parameters": res.config,
                             "designs": res.extra.get("designs"),
                             "vehicle": res.extra.get("vehicle")}, indent=1, default=str))
    return [str(p)] + files
