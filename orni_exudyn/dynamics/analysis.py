"""Analysis of periodic flight signals: first-harmonic amplitude and phase relative to the
imposed flapping motion (positive = leads), cycle windows."""
from __future__ import annotations

import math

import numpy as np


def harmonic(t: np.ndarray, x: np.ndarray, f: float) -> complex:
    """Complex first-harmonic amplitude X of x(t) at frequency f by least squares on
    [1, cos, sin]: x ~ a + Re(X e^{i w t}) ... returned so that sin(w t + phi) -> |X| e^{i phi}
    up to a common factor (only ratios and angles are used)."""
    w = 2 * math.pi * f
    M = np.column_stack([np.ones_like(t), np.sin(w * t), np.cos(w * t)])
    (a, s, c), *_ = np.linalg.lstsq(M, x, rcond=None)
    return complex(s, c)   # s sin + c cos = |X| sin(w t + angle(X))


def phase_deg(t: np.ndarray, x: np.ndarray, ref: np.ndarray, f: float) -> float:
    """Phase of x relative to ref at frequency f, degrees in (-180, 180]; positive = x leads."""
    X, R = harmonic(t, x, f), harmonic(t, ref, f)
    d = math.degrees(np.angle(X / R))
    return float(d if d > -180 else d + 360)


def amplitude(t: np.ndarray, x: np.ndarray, f: float) -> float:
    return float(abs(harmonic(t, x, f)))


def reference_cycle(t: np.ndarray, x: np.ndarray, phase: np.ndarray, t_end: float):
    """The last complete flapping cycle of x before t_end as a periodic function of the
    flapping phase: returns (phase fraction in [0, 1), values), sorted by phase."""
    k_end = math.floor(np.interp(t_end, t, phase))
    sel = (phase >= k_end - 1) & (phase < k_end) & (t <= t_end)
    ph = phase[sel] - (k_end - 1)
    order = np.argsort(ph)
    return ph[order], x[sel][order]


def orbit_distance(t, signals: dict, phase, t_ref_end: float) -> np.ndarray:
    """Distance of the state (e.g. pitch and pitch rate) from the undisturbed limit cycle,
    phase-locked to the flapping motion: the reference is the last cycle before t_ref_end;
    each signal's error is scaled by that cycle's peak-to-peak value, and the distance is the
    root-sum-square over the signals (dimensionless, 0 on the limit cycle)."""
    t = np.asarray(t, float)
    phase = np.asarray(phase, float)
    frac = phase - np.floor(phase)
    d2 = np.zeros_like(t)
    for x in signals.values():
        x = np.asarray(x, float)
        ph_r, x_r = reference_cycle(t, x, phase, t_ref_end)
        ref = np.interp(frac, ph_r, x_r, period=1.0)
        scale = max(float(np.ptp(x_r)), 1e-12)
        d2 += ((x - ref) / scale) ** 2
    return np.sqrt(d2)


def recovery_time(t, distance, t_pulse_end: float, tol: float) -> float:
    """Time after t_pulse_end at which the distance last exceeded tol (0 if never; inf if it
    is still above tol at the end of the record)."""
    t = np.asarray(t)
    d = np.asarray(distance)
    after = t >= t_pulse_end
    if not np.any(after):
        return math.inf
    ta, da = t[after], d[after]
    above = np.nonzero(da > tol)[0]
    if len(above) == 0:
        return 0.0
    if above[-1] == len(da) - 1:
        return math.inf
    return float(ta[above[-1] + 1] - t_pulse_end)
