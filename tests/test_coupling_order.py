"""The loose-coupling schemes (coupling.COUPLING_ORDERS): the pure load
extrapolation and the backward-difference accelerations on signals with known answers, and
the scheme setting."""
import numpy as np
import pytest

from orni_exudyn.multibody.coupling import backward_acceleration, extrapolate_to_step_end
from orni_exudyn.errors import InputError


def test_step_end_extrapolation_is_exact_for_loads_linear_in_time():
    dt, a, b = 5e-4, np.array([0.3, -1.0, 2.0]), np.array([40.0, 7.0, -3.0])
    L = lambda t: a + b * t  # noqa: E731
    t = 0.1
    out = extrapolate_to_step_end([L(t)], [L(t - dt)], 2)[0]
    assert np.allclose(out, L(t + dt), rtol=0, atol=1e-13)
    assert np.array_equal(extrapolate_to_step_end([L(t)], [L(t - dt)], 1)[0], L(t))   # scheme 1
    assert np.array_equal(extrapolate_to_step_end([L(t)], None, 2)[0], L(t))          # first step


def _oscillator_error(dt: float, lag_steps: float) -> float:
    """x(T) of x'' + w0^2 x = sin(wf t), x(0) = x'(0) = 0, integrated by Exudyn's
    generalized-alpha (spectral radius 0.8, as FlightConfig) with the load set in the preStep
    function, as the coupling sets it, to sin(wf (t_end - lag_steps dt)); minus the exact x(T)."""
    import exudyn as exu
    from exudyn.itemInterface import (CoordinateSpringDamper, LoadCoordinate, Mass1D,
                                      MarkerNodeCoordinate, Node1D, NodePointGround)

    w0, wf, T = 2 * np.pi * 5.0, 2 * np.pi * 3.0, 0.93
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    n = mbs.AddNode(Node1D(referenceCoordinates=[0.0]))
    mbs.AddObject(Mass1D(nodeNumber=n, mass=1.0))
    m = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n, coordinate=0))
    g = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=mbs.AddNode(NodePointGround()),
                                           coordinate=0))
    mbs.AddObject(CoordinateSpringDamper(markerNumbers=[g, m], stiffness=w0 ** 2))
    load = mbs.AddLoad(LoadCoordinate(markerNumber=m, load=0.0))

    def pre(mbs, t):   # t: the END of the coming step, as in coupling.AeroCoupling.step
        mbs.SetLoadParameter(load, "load", float(np.sin(wf * (t - lag_steps * dt))))
        return True

    mbs.SetPreStepUserFunction(pre)
    mbs.Assemble()
    ss = exu.SimulationSettings()
    ti = ss.timeIntegration
    ti.numberOfSteps, ti.endTime, ti.verboseMode = int(round(T / dt)), T, 0
    ti.generalizedAlpha.spectralRadius = 0.8
    ti.generalizedAlpha.computeInitialAccelerations = True
    ti.newton.relativeTolerance, ti.newton.absoluteTolerance = 1e-12, 1e-14
    ss.solution.file.write = False
    exu.SolveDynamic(mbs, ss)
    x = mbs.GetNodeOutput(n, exu.OutputVariableType.Coordinates)
    exact = (np.sin(wf * T) - wf / w0 * np.sin(w0 * T)) / (w0 ** 2 - wf ** 2)
    return float(np.ravel(x)[0] - exact)


@pytest.mark.parametrize("lag_steps, order", [(0.0, 2), (0.5, 1), (1.0, 1)])
def test_exudyn_generalized_alpha_wants_the_load_at_the_step_end(lag_steps, order):
    """Why scheme 2 extrapolates to the step END: a load held over the step is second-order
    accurate in Exudyn's generalized-alpha only if it is the load at the step's end; the
    midpoint's or the start's load leave an O(dt) error. Measured 2026-12-22 (Exudyn 1.13.6):
    error ratios on halving dt 4.02, 4.01 (end), 2.23, 2.12 (midpoint), 2.13, 2.06 (start).
    The bounds separate the two orders (4 and 2) with a margin for the next-order terms."""
    e = [abs(_oscillator_error(dt, lag_steps)) for dt in (2e-3, 1e-3, 5e-4)]
    ratios = (e[0] / e[1], e[1] / e[2])
    if order == 2:
        assert all(3.6 < r < 4.4 for r in ratios), (e, ratios)
    else:
        assert all(1.8 < r < 2.5 for r in ratios), (e, ratios)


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
