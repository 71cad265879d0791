"""The loose-coupling schemes (coupling.COUPLING_ORDERS): the pure load
extrapolation and the backward-difference accelerations on signals with known answers, and
the scheme setting."""
import numpy as np
import pytest

from orni_exudyn.multibody.coupling import backward_acceleration, extrapolate_midpoint
from orni_exudyn.errors import InputError


def test_midpoint_extrapolation_is_exact_for_loads_linear_in_time():
    dt, a, b = 5e-4, np.array([0.3, -1.0, 2.0]), np.array([40.0, 7.0, -3.0])
    L = lambda t: a + b * t  # noqa: E731
    t = 0.1
    out = extrapolate_midpoint([L(t)], [L(t - dt)], 2)[0]
    assert np.allclose(out, L(t + 0.5 * dt), rtol=0, atol=1e-14)
    assert np.array_equal(extrapolate_midpoint([L(t)], [L(t - dt)], 1)[0], L(t))   # scheme 1
    assert np.array_equal(extrapolate_midpoint([L(t)], None, 2)[0], L(t))          # first step


def test_bdf2_acceleration_is_exact_for_quadratic_rates_and_first_order_lags():
    dt, c = 1e-3, np.array([3.0, -2.0])
    r = lambda t: c * t * t  # noqa: E731   rate; its derivative 2 c t
    t = 0.2
    a2 = backward_acceleration(r(t), r(t - dt), r(t - 2 * dt), dt, 2)
    a1 = backward_acceleration(r(t), r(t - dt), r(t - 2 * dt), dt, 1)
    assert np.allclose(a2, 2 * c * t, rtol=1e-10)
    assert np.allclose(a1, 2 * c * (t - 0.5 * dt), rtol=1e-10)   # = the derivative dt/2 ago
    # without two previous rates scheme 2 falls back to the first-order difference
    assert np.array_equal(backward_acceleration(r(t), r(t - dt), None, dt, 2), a1)


@pytest.mark.parametrize("bad", [0, 3, True, 1.5])
def test_unknown_coupling_order_is_refused(bad):
    from orni_exudyn.multibody.flight import FlightConfig

    with pytest.raises(InputError, match="coupling_order"):
        FlightConfig(coupling_order=bad).validated()


@pytest.mark.slow
@pytest.mark.parametrize("mode", ["tethered", "free"])
def test_halving_the_default_step_changes_the_12hz_cycle_means_by_less_than_1_percent(mode):
    """Issue #10 on a short case (the full study: studies/timestep_convergence.py --coupled):
    the coupled vehicle at 12 Hz at the mean state of its orbit (the pinned trim of
    tests/reference_values.py), the default scheme and step against half the step. Forces in %
    of the weight, pitch of max(|pitch|, 1 deg); the study measured 0.24 % (tethered) and
    0.37 % (free) at 1.5-2 s on an earlier vehicle."""
    from orni_exudyn.multibody.flight import DEFAULT_DT, FlightConfig, FlightModel
    from reference_values import VALUES

    U, th, de = (VALUES[f"trim_12Hz_{k}"]["value"] for k in
                 ("mean_speed_mps", "mean_pitch_deg", "tail_angle_deg"))

    def fly(dt):
        common = dict(frequency_hz=12.0, dt=dt, vehicle={"tail_angle_deg": de})
        if mode == "tethered":
            cfg = FlightConfig(duration=0.6, dof="tethered", tether_pitch_deg=th,
                               tether_speed=U, **common)
        else:
            cfg = FlightConfig(duration=0.8, launch={"launch_speed": U, "launch_force": 0.0,
                                                     "initial_pitch_deg": th,
                                                     "initial_altitude": 100.0}, **common)
        r = FlightModel(cfg).run()
        assert r.status["ok"], r.status
        out = {"tip": (r.stats("tip_P1_left_dz_m")["p2p"], None),
               "power": (r.stats("flapping_power_W")["mean"], None)}
        if mode == "tethered":
            out["lift"] = (r.stats("aero_lift_N")["mean"], 0.784)
            out["xforce"] = (r.stats("aero_thrust_N")["mean"], 0.784)
        else:
            p = r.stats("pitch_deg")["mean"]
            out["pitch"] = (p, max(abs(p), 1.0))
            out["speed"] = (r.stats("vx_mps")["mean"], None)
        return out

    a, b = fly(DEFAULT_DT), fly(0.5 * DEFAULT_DT)
    for k, (va, scale) in a.items():
        vb = b[k][0]
        change = abs(va - vb) / (scale if scale is not None else abs(vb))
        assert change < 0.01, (k, va, vb, change)
