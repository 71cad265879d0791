"""Shooting and Floquet kernels on systems with known answers, and the restart
property of the flight's period map that the shooting trim relies on."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from orni_exudyn.dynamics.shooting import (broyden_update, fd_monodromy, floquet_modes,
                                           reduced_monodromy, solve_shooting, time_to_decay)

# a linear T-periodic system solvable in closed form: x' = R(t) A0 R(t)^T x with
# R(t) = expm(W t), W skew; with x = R y, y' = (A0 - W) y, so M = expm((A0 - W) T) exactly
OM = 2.0 * math.pi            # R(T) = I for T = 1
W = np.array([[0.0, -OM], [OM, 0.0]])
A0 = np.array([[-0.3, 1.7], [-2.9, -0.1]])
T = 1.0


def _rhs(t, x):
    R = expm(W * t)
    return R @ A0 @ R.T @ x


def _flow(x0, t1=T):
    s = solve_ivp(_rhs, (0.0, t1), x0, rtol=1e-12, atol=1e-14, method="DOP853")
    return s.y[:, -1]


def test_monodromy_and_multipliers_of_an_analytic_periodic_system():
    M_exact = expm((A0 - W) * T)
    M = fd_monodromy(_flow, np.zeros(2), 1e-3)        # linear: forward differences are exact
    assert np.allclose(M, M_exact, atol=1e-9)
    mu = sorted((complex(*m["multiplier"]) for m in floquet_modes(M, T)), key=lambda z: z.imag)
    mu_exact = sorted(np.linalg.eigvals(M_exact), key=lambda z: z.imag)
    assert np.allclose(mu, mu_exact, atol=1e-6)
    # Liouville: det M = exp(trace(A0) T)
    assert abs(np.prod(mu) - math.exp(np.trace(A0) * T)) < 1e-6


def test_floquet_mode_period_and_damping_from_a_known_exponent():
    lam = complex(-0.2, 3.0)                          # continuous-time exponent, T = 0.1
    mu = np.exp(lam * 0.1)
    M = np.array([[mu.real, -mu.imag], [mu.imag, mu.real]])
    m = floquet_modes(M, 0.1)[0]
    assert m["period_s"] == pytest.approx(2 * math.pi / 3.0, rel=1e-12)
    assert m["damping_ratio"] == pytest.approx(0.2 / abs(lam), rel=1e-12)
    assert time_to_decay(floquet_modes(M, 0.1), 0.05) == pytest.approx(math.log(20) / 0.2)


def _forced_damped_mathieu(z0, p, t1=2 * math.pi):
    """x'' + 2 zeta x' + (1 + eps cos t) x = p + 0.3 cos t, one period 2 pi."""
    zeta, eps = 0.1, 0.4

    def f(t, z):
        return [z[1], -2 * zeta * z[1] - (1 + eps * math.cos(t)) * z[0] + p + 0.3 * math.cos(t)]
    s = solve_ivp(f, (0.0, t1), z0, rtol=1e-11, atol=1e-13, method="DOP853", dense_output=True)
    return s


def _mathieu_residuals(us):
    """The shooting residuals of the forced damped Mathieu oscillator for unknowns
    (x0, v0, p): periodicity over one period and a mean-value condition (mean x = 0.5)."""
    out = []
    for u in us:
        s = _forced_damped_mathieu(u[:2], u[2])
        tt = np.linspace(0, 2 * math.pi, 401)
        mean_x = np.trapezoid(s.sol(tt)[0], tt) / (2 * math.pi)
        out.append((np.r_[s.y[:, -1] - u[:2], mean_x - 0.5], None))
    return out


def test_shooting_finds_the_periodic_orbit_and_its_parameter():
    """Unknowns (x0, v0, p); residuals: periodicity and a mean-value condition (mean x = 0.5),
    the structure of the vehicle's trim (slow states + delta_e, periodicity + zero climb)."""
    sol = solve_shooting(_mathieu_residuals, [0.0, 0.0, 0.0], fd_step=[1e-6] * 3,
                         tol=[1e-9] * 3, max_step=[1.0] * 3, max_iterations=20)
    assert sol["converged"], sol["reason"]
    u = sol["u"]
    s = _forced_damped_mathieu(u[:2], u[2])
    assert np.allclose(s.y[:, -1], u[:2], atol=1e-8)          # periodic
    # multipliers of the orbit: det M = exp(-2 zeta T) (Liouville), |mu| < 1
    M = fd_monodromy(lambda z: _forced_damped_mathieu(z, u[2]).y[:, -1], u[:2], 1e-4)
    modes = floquet_modes(M, 2 * math.pi)
    prod = np.prod([complex(*m["multiplier"]) for m in modes])
    assert abs(prod - math.exp(-2 * 0.1 * 2 * math.pi)) < 1e-6
    assert max(m["modulus"] for m in modes) < 1.0


def test_broyden_updates_find_the_same_orbit_with_one_evaluation_per_iteration():
    """With step limits (the vehicle's approach to its orbit is step-limited), Broyden's
    rank-one updates replace the n + 1 evaluations of every Jacobian after the first: the same
    orbit (to the tolerance), the same number of iterations here, 10 evaluations instead of 28
    (deterministic: the same flights every run)."""
    kw = dict(fd_step=[1e-6] * 3, tol=[1e-9] * 3, max_step=[0.1] * 3, max_iterations=40)
    fd = solve_shooting(_mathieu_residuals, [0.0, 0.0, 0.0], **kw)
    br = solve_shooting(_mathieu_residuals, [0.0, 0.0, 0.0], broyden=True, **kw)
    assert fd["converged"] and br["converged"]
    assert np.allclose(br["u"], fd["u"], atol=1e-8)
    assert [h["jacobian"] for h in br["history"]] == (["finite differences"]
                                                        + ["Broyden"] * (br["iterations"] - 1))
    assert br["evaluations"] == 4 + br["iterations"] - 1 < fd["evaluations"]


def test_an_iterate_within_tolerance_is_held_while_the_ride_along_states_settle():
    """hold_in_tolerance: once the residual is within tolerance, the caller's refusals (its
    ride-along states not yet settled) re-fly the same point, one evaluation each."""
    A = np.array([[2.0, 0.3], [-0.4, 1.5]])
    noise = iter(np.random.default_rng(2).uniform(-0.5e-6, 0.5e-6, (100, 2)))
    evaluate = lambda us: [(A @ (np.asarray(u) - [1.0, 2.0]) + next(noise), None)  # noqa: E731
                           for u in us]
    refusals = iter([False, False, False])
    sol = solve_shooting(evaluate, [0.0, 0.0], fd_step=[1e-3] * 2, tol=[1e-6] * 2,
                         max_step=[10.0] * 2, broyden=True, hold_in_tolerance=True,
                         accept=lambda aux: next(refusals, True))
    assert sol["converged"]
    held = [h for h in sol["history"] if h["residual_norm"] <= 1.0]
    assert len(held) == 4 and all(h["u"] == held[0]["u"] for h in held)
    assert all(h["evaluations"] == 1 for h in held[1:])


def test_newton_stops_when_the_residual_stalls_above_its_tolerance():
    """A residual with a floor at 3 times the tolerance (noise of a map that is not smooth at
    that scale): with stall_iterations 5 Newton stops after 5 iterations without a 10 %
    improvement of its best, reason "stalled"; without it, it runs to max_iterations. A
    linear map converges alike with and without the stall test."""
    def floor(us):   # |r| >= 3e-6 wherever u is: a kink at u = 1 lifted by 3e-6
        return [(np.abs(np.asarray(u) - 1.0) + 3e-6, None) for u in us]
    kw = dict(fd_step=[1e-3] * 2, tol=[1e-6] * 2, max_step=[10.0] * 2, max_iterations=30)
    sol = solve_shooting(floor, [0.0, 0.0], stall_iterations=5, **kw)
    assert not sol["converged"] and sol["reason"].startswith("stalled")
    assert sol["iterations"] < 15
    assert solve_shooting(floor, [0.0, 0.0], **kw)["iterations"] == 30
    A = np.array([[2.0, 0.3], [-0.4, 1.5]])
    lin = lambda us: [(A @ (np.asarray(u) - [1.0, 2.0]), None) for u in us]  # noqa: E731
    a = solve_shooting(lin, [0.0, 0.0], stall_iterations=5, **kw)
    b = solve_shooting(lin, [0.0, 0.0], **kw)
    assert a["converged"] and a["iterations"] == b["iterations"]
    assert np.array_equal(a["u"], b["u"])


def test_broyden_update_satisfies_the_secant_equation_with_the_smallest_scaled_change():
    rng = np.random.default_rng(5)
    J, du, dr = rng.standard_normal((3, 3)), rng.standard_normal(3), rng.standard_normal(3)
    sc = np.array([1.0, 10.0, 0.1])
    J1 = broyden_update(J, du, dr, sc)
    assert np.allclose(J1 @ du, dr, atol=1e-12)
    # the change is rank one along the scaled step: zero on every scaled direction normal to it
    w = np.cross(du / sc, rng.standard_normal(3))
    assert np.allclose((J1 - J) @ (w * sc), 0.0, atol=1e-12)


def test_reduced_monodromy_recovers_the_slow_map_beside_fast_states():
    """A 4-state slow map coupled to two fast states (multipliers 0.05): the fit over the
    periods after the second recovers the dominant slow multipliers; without fast states it
    recovers the map exactly."""
    rng = np.random.default_rng(3)
    Ms = np.array([[0.98, 0.15, 0.0, 0.0], [-0.15, 0.97, 0.02, 0.0],
                   [0.0, 0.01, -0.1, 0.4], [0.0, 0.0, -0.4, -0.1]])
    full = np.zeros((6, 6))
    full[:4, :4] = Ms
    full[4:, 4:] = np.diag([0.05, -0.05])
    full[:4, 4:] = 0.3 * rng.standard_normal((4, 2))
    full[4:, :4] = 0.3 * rng.standard_normal((2, 4))
    mu_slow = np.linalg.eigvals(full)
    mu_slow = mu_slow[np.argsort(-np.abs(mu_slow))][:4]

    def fly(x0, K=12):
        xs = [x0]
        for _ in range(K):
            xs.append(full @ xs[-1])
        return np.array(xs)[:, :4]
    base = np.zeros(6)
    Yb = fly(base)
    Yp = np.stack([fly(base + 1e-2 * np.eye(6)[i]) for i in range(4)])
    red = reduced_monodromy(Yb, Yp, first_period=2)
    key = lambda z: (-round(abs(z), 6), z.imag)  # noqa: E731
    mu = sorted(np.linalg.eigvals(red["M"]), key=key)
    mu_slow = sorted(mu_slow, key=key)
    # the dominant (phugoid-like) pair to 2e-3; the weaker pair (|mu| 0.33, decayed to 1/9 after
    # the two periods skipped) carries the fast states' residue: within 0.1
    assert np.allclose(mu[:2], mu_slow[:2], atol=2e-3)
    assert np.allclose(mu[2:], mu_slow[2:], atol=0.1)
    # no fast states: exact
    Yp4 = np.stack([np.array([np.linalg.matrix_power(Ms, k) @ (1e-2 * np.eye(4)[i])
                              for k in range(6)]) for i in range(4)])
    red4 = reduced_monodromy(np.zeros((6, 4)), Yp4, first_period=0)
    assert np.allclose(red4["M"], Ms, atol=1e-10)


# ---------------------------------------------------------------------------- the flight map
@pytest.fixture(scope="module")
def period_map():
    from orni_exudyn.multibody.orbit import PeriodMap

    pm = PeriodMap(12.0, launch={"initial_altitude": 500.0},
                   config_overrides={"aero_params": {"eta_s": 0.0}})
    s = pm.warmup(None, 4.0)          # to the first flap-phase-0 instant after the ramp
    return pm, s


@pytest.mark.slow
def test_period_map_rebuilds_the_integrator_state_and_restarts_like_a_continuous_flight(
        period_map):
    import exudyn as exu

    pm, s = period_map
    sd = pm.model.mbs.systemData
    I = exu.ConfigurationType.Initial
    # at flap phase 0, rebuilding the state from (fuselage, imposed joint motion, modal,
    # velocity defects) gives the integrator's coordinates
    pm.run(s, periods=1)
    pm.write_state(pm.read_state())
    q_new = np.asarray(sd.GetODE2Coordinates(configuration=I))
    v_new = np.asarray(sd.GetODE2Coordinates_t(configuration=I))
    # (the integrator's Euler parameters are unit and its joints exact only to its Newton
    # tolerance; the rebuilt ones exactly: measured differences <= 1.2e-6 and 1.7e-6 of EP
    # rates ~23 1/s)
    assert np.allclose(q_new, np.asarray(sd.GetODE2Coordinates()), atol=1e-5)
    assert np.allclose(v_new, np.asarray(sd.GetODE2Coordinates_t()), atol=1e-4)
    # two periods restarted at flap phase 0 = two periods in one run, within 1/20 of the
    # shooting tolerances (5e-3 m/s, 5e-3 m/s, 0.035 rad/s, 8.7e-4 rad), so that a restart
    # never moves an orbit by a visible part of them. Measured with the hard regime switch:
    # 1e-5 m/s, 2e-6 m/s, 1.1e-3 rad/s, 6e-5 rad (the pitch rate at phase 0 swings by
    # +-4.8 rad/s within the period); with the blended switch (the default since
    # 2026-12-19): 6.6e-6 m/s, 1.04e-4 m/s, 2.2e-4 rad/s, 4.2e-6 rad -- the vertical speed's
    # restart difference grew 50x with the blend; with the strip-rate history rebuilt by
    # extrapolating the stored differences (2026-12-22 night; the default vehicle at its 12 Hz
    # delta_e): 2.4e-6 m/s, 6.9e-6 m/s, 1.1e-5 rad/s, 1.1e-6 rad (the stale difference d1
    # alone had left an O(dt) error in the first step's strip accelerations)
    a = pm.run(s, periods=2)
    b = pm.run(s, periods=2, record=True)
    assert a["ok"] and b["ok"]
    d = np.abs(a["y_periods"][-1] - b["y_periods"][-1])
    assert np.all(d < np.array([5e-3, 5e-3, 0.035, 8.7e-4]) / 20), d
    # the recorded flight starts at t0 and ends two periods later at flap phase 0
    r = b["result"]
    assert r.t[0] == pytest.approx(pm.t0) and r.t[-1] == pytest.approx(pm.t0 + 2 * pm.T)


def test_trim_monodromy_by_central_differences_is_exact_for_a_quadratic_period_map():
    """The trim's one-period monodromy (floquet_method 'monodromy') from the 8 flights of
    floquet_jobs: central differences cancel a quadratic term exactly, so M is recovered to
    rounding; the one-sided monodromies (its resolution) differ by the quadratic term."""
    from orni_exudyn.trimming.shooting import (floquet_from_flights, floquet_jobs,
                                               shooting_options)

    rng = np.random.default_rng(11)
    M = np.diag([0.97, 0.7, 0.3, 0.05]) + 0.05 * rng.standard_normal((4, 4))
    y_orbit = np.array([11.7, -0.7, -2.7, 0.08])
    c = y_orbit - M @ y_orbit                      # the orbit is a fixed point
    Q = 0.5 * rng.standard_normal((4, 4))

    def P(y, quad):
        d = y - y_orbit
        return M @ y + c + quad * (Q @ (d * d))

    u = np.r_[y_orbit, 0.05]
    fd = np.array([0.05, 0.05, math.radians(5.0), math.radians(0.2), math.radians(0.5)])
    o = shooting_options({"floquet_method": "monodromy"})
    T = 1.0 / 12.0
    for quad in (0.0, 1.0):
        jobs = floquet_jobs(None, u, fd, o)
        assert len(jobs) == 8 and all(j[2] == 1 for j in jobs)
        outs = [{"ok": True, "y_periods": np.array([j[1][:4], P(j[1][:4], quad)])}
                for j in jobs]
        base = {"y_periods": np.array([y_orbit, P(y_orbit, quad)])}
        fl = floquet_from_flights(outs, u, o, T, base)
        assert np.allclose(fl["M"], M, atol=1e-9)
        mu = sorted(np.abs(np.linalg.eigvals(M)), reverse=True)
        assert np.allclose([m["modulus"] for m in fl["modes"]], mu, atol=1e-9)
        if quad == 0.0:
            assert fl["modulus_resolution"] < 1e-9
        else:
            assert fl["modulus_resolution"] > 1e-6


def _trim_at(f, mu):
    return {"frequency_hz": f, "mean_speed_mps": 12.0,
            "floquet_modes": [{"multiplier": [mu.real, mu.imag], "modulus": abs(mu)}]}


@pytest.mark.parametrize("below, above, kind", [
    (0.99 + 0j, 0.5 + 0j, "fold"),                     # a real multiplier near +1
    (-0.98 + 0j, 0.3 + 0j, "period doubling"),         # near -1
    (0.6 + 0.78j, 0.6 + 0.78j, "torus"),               # a complex pair near the circle
    (0.5 + 0j, 0.4 + 0.1j, "not classified"),          # both well inside
])
def test_a_gap_is_classified_by_its_neighbours_multipliers(below, above, kind):
    from orni_exudyn.dynamics.shooting import classify_gap

    c = classify_gap(14.0, _trim_at(13.5, below), _trim_at(14.5, above))
    assert c["kind"] == kind and c["neighbours"] == [13.5, 14.5] and len(c["evidence"]) == 2
    assert classify_gap(14.0, None, None)["kind"] == "not classified"

