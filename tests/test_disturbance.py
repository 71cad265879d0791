"""Disturbance pulses: impulse = momentum change in vacuum (Newton), torque sign (AXES.md),
and the limit-cycle distance / recovery-time measures on signals with known answers."""
import math

import numpy as np
import pytest

from orni_exudyn.dynamics.analysis import orbit_distance, recovery_time
from orni_exudyn.multibody.disturbance import Pulse, PulseTrain
from orni_exudyn.errors import InputError
from orni_exudyn.multibody.flight import FlightConfig, FlightModel


def test_force_pulse_changes_the_momentum_by_its_impulse():
    cfg = FlightConfig(frequency_hz=0.0, duration=0.2, dt=1e-3, aero=False,
                       vehicle={"gravity": 0.0}, launch={"launch_force": 0.0})
    m = FlightModel(cfg)
    F = (0.3, 0.0, 0.8)
    m.load_hooks.append(PulseTrain([Pulse(0.05, 0.05, force__G=F)]))
    r = m.run()
    assert r.status["ok"]
    dP = r.linear_momentum[-1] - r.linear_momentum[0]
    # 50 steps of 1 ms with the force on: impulse 0.05 s * F (the system momentum is exact)
    np.testing.assert_allclose(dP, 0.05 * np.array(F), rtol=1e-6, atol=1e-9)


def test_torque_about_plus_y_pitches_the_nose_down():
    cfg = FlightConfig(frequency_hz=0.0, duration=0.1, dt=1e-3, aero=False,
                       vehicle={"gravity": 0.0}, launch={"launch_force": 0.0})
    m = FlightModel(cfg)
    m.load_hooks.append(PulseTrain([Pulse(0.0, 0.05, torque__G=(0.0, 0.01, 0.0))]))
    r = m.run()
    assert r["pitch_rate_deg_s"][-1] < 0 and r["pitch_deg"][-1] < 0


def test_pulse_input_is_checked():
    with pytest.raises(InputError) as e:
        Pulse(-1.0, 0.1)
    assert e.value.field == "t0"
    with pytest.raises(InputError):
        Pulse(0.0, 0.1, force__G=(0.0, math.nan, 0.0))


def test_orbit_distance_is_zero_on_the_limit_cycle_and_recovery_time_is_measured():
    f, dt = 12.0, 2e-4
    t = np.arange(0, 4.0, dt)
    phase = f * t
    lc = 5 + 3 * np.sin(2 * np.pi * phase) + np.sin(4 * np.pi * phase)
    lc_rate = np.gradient(lc, t)
    d0 = orbit_distance(t, {"x": lc, "xd": lc_rate}, phase, 1.0)
    assert np.max(d0) < 1e-3
    # a perturbation decaying as e^{-(t - 1)/tau} after t = 1 s
    tau, amp = 0.3, 2.0
    e = np.where(t > 1.0, amp * np.exp(-(t - 1.0) / tau), 0.0)
    d = orbit_distance(t, {"x": lc + e}, phase, 1.0)
    scale = np.ptp(lc[(phase >= 11) & (phase < 12)])
    tol = 0.05
    expected = tau * math.log(amp / scale / tol)   # e(t)/scale = tol
    assert recovery_time(t, d, 1.0, tol) == pytest.approx(expected, abs=2 * dt)
    assert recovery_time(t, d, 1.0, 1e-9) == math.inf
    assert recovery_time(t, d0, 1.0, 0.1) == 0.0
