"""The wings' own propulsion (fsi-compare's ``propulsion`` block, multibody/tunnel.py) and the
trim budget's tethered counterpart: what is reported, and that it is the cycle's own numbers."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from orni_exudyn.dynamics.kinematics import Flapping
from orni_exudyn.multibody.tunnel import propulsion, thrust_by_tenth


class _Run:
    """A FlightResult stand-in: series on a time grid, the last cycles as the window."""

    def __init__(self, t, series, window):
        self.t, self.series, self._w = t, series, window

    def __getitem__(self, k):
        return self.series[k]

    def window_last_cycles(self, n=10):
        return self._w

    def stats(self, k, n=10):
        x = self.series[k][self._w]
        return {"mean": float(x.mean())}


def _run(f=12.0, thrust=lambda frac: np.cos(2 * np.pi * frac), power=2.0):
    flap = Flapping(f, ramp_time=0.0)
    t = np.arange(0.0, 14 / f, 1e-4)
    w = t >= 4 / f
    frac = np.mod(f * t - 0.25, 1.0)       # from the top of the stroke (kappa max)
    return SimpleNamespace(flap=flap), _Run(t, {"aero_wing_thrust_N": thrust(frac),
                                                 "flapping_power_W": np.full_like(t, power)}, w)


def test_tenths_count_from_the_top_of_the_stroke():
    """A thrust that is 1 in one tenth of the cycle and 0 elsewhere shows up in that tenth only;
    the tenth of kappa's maximum is the first (kappa = mean + A sin(2 pi f t): top at f t = 1/4)."""
    for k in (0, 4, 9):
        m, r = _run(thrust=lambda fr, k=k: ((fr * 10).astype(int) == k).astype(float))
        tenths = thrust_by_tenth(m, r)
        assert np.argmax(tenths) == k and tenths[k] == pytest.approx(1.0)
        assert sum(tenths) == pytest.approx(1.0)
    m, r = _run()
    kappa = np.array([m.flap.kappa(x) for x in r.t[r.window_last_cycles()]])
    frac = np.mod(12.0 * r.t[r.window_last_cycles()] - 0.25, 1.0)
    assert frac[np.argmax(kappa)] == pytest.approx(0.0, abs=2e-3) or \
        frac[np.argmax(kappa)] == pytest.approx(1.0, abs=2e-3)


def test_propulsion_means_and_ratios():
    """The block is the runs' cycle means and their ratios (mean of each tenth: the mean of
    tenths is the cycle mean)."""
    m, on = _run(thrust=lambda fr: 0.05 + 0.3 * np.sin(2 * np.pi * fr), power=2.0)
    _, rig = _run(thrust=lambda fr: 0.02 + 0.0 * fr, power=2.5)
    p = propulsion(m, on, rig)
    assert p["wing_thrust_N"] == pytest.approx(0.05, abs=1e-4)
    assert p["rigid_wing_thrust_N"] == pytest.approx(0.02)
    assert p["thrust_to_power_N_per_W"] == pytest.approx(p["wing_thrust_N"] / 2.0)
    assert p["rigid_thrust_to_power_N_per_W"] == pytest.approx(0.02 / 2.5)
    assert np.mean(p["wing_thrust_by_tenth_N"]) == pytest.approx(0.05, abs=1e-3)
    assert math.isfinite(p["wing_power_W"])
