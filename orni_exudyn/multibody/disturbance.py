"""External disturbances during trimmed flight (paper Sec. III.B, Fig. 8).

A :class:`Pulse` is a force and/or torque on the fuselage at the CG, in the global frame, of
constant value during [t0, t0 + duration] (the model holds it for the whole steps that start
in that interval). :class:`PulseTrain` is the per-step hook (``FlightModel.load_hooks``) that
applies a list of them. The recovery is measured with :func:`orni_exudyn.dynamics.analysis.orbit_distance`
against the undisturbed limit cycle.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from orni_exudyn.errors import InputError


@dataclass
class Pulse:
    t0: float
    duration: float
    force__G: tuple = (0.0, 0.0, 0.0)     # N
    torque__G: tuple = (0.0, 0.0, 0.0)    # N m (about +y_G: nose down, AXES.md)
    name: str = ""

    def __post_init__(self):
        for k in ("t0", "duration"):
            v = getattr(self, k)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise InputError(f"expected a finite number >= 0, got {v!r}", k)
        for k in ("force__G", "torque__G"):
            v = getattr(self, k)
            if len(v) != 3 or not all(math.isfinite(c) for c in v):
                raise InputError(f"expected 3 finite numbers, got {v!r}", k)

    def active(self, t: float) -> bool:
        return self.t0 <= t < self.t0 + self.duration

    @property
    def t1(self) -> float:
        return self.t0 + self.duration


class PulseTrain:
    """Per-step hook: the sum of the active pulses at the start of each step."""

    def __init__(self, pulses):
        self.pulses = list(pulses)
        self._last = None

    def __call__(self, model, t: float) -> None:
        ts = t - model.cfg.dt
        F, M = np.zeros(3), np.zeros(3)
        for p in self.pulses:
            if p.active(ts):
                F += p.force__G
                M += p.torque__G
        key = (tuple(F), tuple(M))
        if key != self._last:
            model.set_disturbance(F, M)
            self._last = key
