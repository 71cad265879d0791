"""The loose-coupling schemes of issue #10 (coupling.COUPLING_ORDERS): the pure load
extrapolation and the backward-difference accelerations on signals with known answers, and
the scheme setting."""
import numpy as np
import pytest

from orni_exudyn.coupling import backward_acceleration, extrapolate_midpoint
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
    from orni_exudyn.flight import FlightConfig

    with pytest.raises(InputError, match="coupling_order"):
        FlightConfig(coupling_order=bad).validated()
