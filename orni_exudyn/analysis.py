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
