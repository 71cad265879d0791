"""Trim criteria (Eqs. 15-16 + level flight), the secant on delta_e, the in-flight cycle table
and the sweep's input handling: pure, on synthetic signals with known answers."""
import math
import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import pytest

from orni_exudyn.errors import InputError
from orni_exudyn.dynamics.kinematics import Flapping
from orni_exudyn.parametric.sweep import chains, parse_frequencies
from orni_exudyn.trimming.time_marching import TrimSearch, check_trim, cycle_table, secant_step, trim_options

F = 12.0


def synthetic(U=6.0, w=0.0, th0=5.0, dU=0.0, n_cycles=30, dt=5e-4, pitch_amp=3.0,
              phugoid=0.0):
    """Limit-cycle flight at F Hz: x = U t + ..., z = w t + ..., pitch = th0 + sin; optional
    speed drift dU (m/s per s) and a phugoid of amplitude `phugoid` (m/s in climb rate)."""
    t = np.arange(0.0, n_cycles / F + 1e-12, dt)
    s = np.sin(2 * math.pi * F * t)
    x = U * t + 0.5 * dU * t * t + 0.01 * s
    wp = 2 * math.pi / 2.0
    z = w * t + 0.002 * s + phugoid / wp * (1 - np.cos(wp * t))
    p = th0 + pitch_amp * s
    cs = list(np.arange(0, n_cycles + 1) / F)
    return t, x, z, p, cs


def test_cycle_table_means_are_exact_on_a_limit_cycle():
    t, x, z, p, cs = synthetic(U=6.0, w=-0.3, th0=5.0)
    c = cycle_table(t, x, z, p, cs)
    assert len(c["t0"]) == 30
    # displacement over whole cycles: exact; the sine's trapezoid mean on 166-167 samples
    # per cycle is O(dt) of the amplitude at the nearest-sample cycle boundaries
    np.testing.assert_allclose(c["speed"], 6.0, atol=0.01 * 2 * math.pi * F * 5e-4 * 12)
    np.testing.assert_allclose(c["climb"], -0.3, atol=0.002 * 2 * math.pi * F * 5e-4 * 12)
    np.testing.assert_allclose(c["pitch"], 5.0, atol=3.0 * 2 * math.pi * F * 5e-4)
    np.testing.assert_allclose(c["pitch_max"] - c["pitch_min"], 6.0, atol=1e-3)


def test_converged_limit_cycle_meets_all_criteria():
    o = trim_options()
    chk = check_trim(cycle_table(*synthetic(w=0.002)), o)
    assert chk["converged"], chk
    assert abs(chk["mean_climb"] - 0.002) < 1e-3
    assert chk["max_pitch_deviation_deg"] == pytest.approx(3.0, abs=1e-3)


@pytest.mark.parametrize("kw, failed", [
    ({"w": 0.05}, "level"),                           # climbing 5 cm/s: not level
    ({"dU": 0.1}, "change_speed"),                    # speed drifts 0.1 m/s per s (Eq. 15)
    ({"pitch_amp": 50.0}, "bounded"),                 # beyond the Eq. 16 bound
    ({"phugoid": 0.5}, "change_climb"),               # an undecayed phugoid
])
def test_each_violated_criterion_is_named(kw, failed):
    chk = check_trim(cycle_table(*synthetic(**kw)), trim_options())
    assert not chk["converged"]
    assert failed in chk["reason"]


def test_too_few_cycles_is_not_converged():
    chk = check_trim(cycle_table(*synthetic(n_cycles=15)), trim_options())
    assert not chk["converged"] and "30 needed" in chk["reason"]


def test_remaining_drift_of_a_geometric_approach_is_its_limit():
    """Windows of a mean approaching its limit m_inf by rho per window: the remainder after
    the third is exactly m_inf - m2; noise (changes of opposite sign) and changes below 1 % of
    the tolerance give 0; a drift that does not shrink, infinity."""
    from orni_exudyn.trimming.time_marching import remaining_drift

    m_inf, a, rho = 12.1, -0.5, 0.97          # the 12 Hz slow mode: 0.997 per period, 10 periods
    m = [m_inf + a * rho ** k for k in range(3)]
    assert remaining_drift(*m, tol=0.005) == pytest.approx(m_inf - m[2], rel=1e-9)
    assert remaining_drift(1.0, 1.002, 1.0005, tol=0.005) == 0.0          # opposite signs
    assert remaining_drift(1.0, 1.0, 1.0 + 1e-6, tol=0.005) == 0.0        # below 1 % of tol
    assert remaining_drift(1.0, 1.001, 1.002, tol=0.005) == math.inf      # linear drift


def test_a_slow_approach_with_small_window_changes_is_not_converged():
    """Eq. 15 on the change alone passes a flight whose speed still approaches its limit by
    3 % per window: a change of 4e-3 m/s per window with 0.13 m/s still to come (the 12 Hz
    orbit's slow mode) -- the drift to come is what fails."""
    t, x, z, p, cs = synthetic(n_cycles=30)
    T = 1.0 / F
    k = t / (10 * T)                                       # windows elapsed
    v_dev = -0.13 / 0.97 ** 3 * 0.97 ** k                  # speed deviation, 3 % per window
    x = x + np.cumsum(v_dev) * (t[1] - t[0])
    chk = check_trim(cycle_table(t, x, z, p, cs), trim_options())
    assert abs(chk["change_speed"]) <= 0.005, chk          # the change alone would pass
    assert not chk["converged"] and "change_speed" in chk["reason"], chk
    assert chk["remaining_speed"] == pytest.approx(0.13, rel=0.1)


def test_secant_finds_the_root_of_a_linear_residual_in_two_steps():
    o = trim_options({"max_step_deg": 8.0})     # a step limit beyond the root's distance
    root, slope = 23.7, -0.08
    r = lambda d: slope * (d - root)  # noqa: E731
    h = [(30.0, r(30.0))]
    d1, _ = secant_step(h, o)
    assert abs(d1 - 30.0) <= o["max_step_deg"] + 1e-12
    h.append((d1, r(d1)))
    d2, note = secant_step(h, o)
    assert d2 == pytest.approx(root, abs=1e-9)


def test_regula_falsi_stays_inside_the_bracket_and_converges():
    o = trim_options({"max_step_deg": 45.0})
    r = lambda d: 0.3 * math.tanh((20.0 - d) / 5.0)  # noqa: E731  nonlinear, root at 20
    h = [(10.0, r(10.0)), (40.0, r(40.0))]
    for _ in range(30):
        d, note = secant_step(h, o)
        assert 10.0 <= d <= 40.0
        h.append((d, r(d)))
        if abs(h[-1][1]) < 1e-6:
            break
    assert h[-1][0] == pytest.approx(20.0, abs=1e-4)


def test_no_trim_in_range_is_detected_at_the_bound():
    o = trim_options()
    h = [(40.0, 0.5), (45.0, 0.4)]     # still climbing at the upper bound
    d, note = secant_step(h, o)
    assert d == 45.0 and note == "bound"


def test_trim_options_refuse_bad_values():
    with pytest.raises(InputError) as e:
        trim_options({"climb_tol_mps": -1})
    assert e.value.field == "climb_tol_mps"
    with pytest.raises(InputError):
        trim_options({"tail_min_deg": 10, "tail_max_deg": 0})


class _FakeModel:
    """What TrimSearch reads from a FlightModel: fus_pose, cfg.dt, flap.phase, finish."""

    def __init__(self, dt):
        self.cfg = SimpleNamespace(dt=dt, frequency_hz=F)
        self.flap = Flapping(F, 0.0, 0.5, 0.25)
        self.finished = None
        self.tail = []

    def finish(self, reason):
        self.finished = reason

    def set_tail_angle(self, d, t):
        self.tail.append((t, d))


def test_in_flight_cycle_table_equals_the_offline_one():
    dt = 5e-4
    m = _FakeModel(dt)
    ts = np.arange(0.0, 3.0, dt)
    x = 5.0 * ts + 0.01 * np.sin(40 * ts)
    z = 0.1 * np.sin(3.0 * ts)
    p = 4.0 + 2.0 * np.sin(2 * math.pi * F * ts + 0.3)
    hook = TrimSearch(trim_options({"max_time_s": 100.0}), 10.0)
    for a, b, c, d in zip(ts, x, z, p):
        th = math.radians(d)
        A = np.array([[math.cos(th), 0, -math.sin(th)], [0, 1, 0],
                      [math.sin(th), 0, math.cos(th)]])
        m.fus_pose = (np.array([b, 0.0, c]), A)
        hook(m, a + dt)
    on = hook.cycles()
    cs = m.flap.cycle_start_times(ts[-1])
    off = cycle_table(ts, x, z, p, cs)
    n = len(on["t0"])
    assert n >= 30
    for k in on:
        np.testing.assert_allclose(on[k], off[k][:n], atol=1e-9, err_msg=k)


def test_frequency_specs():
    assert parse_frequencies("6.5:14:0.5") == [6.5 + 0.5 * i for i in range(16)]
    assert parse_frequencies("12,8,14") == [8.0, 12.0, 14.0]
    assert parse_frequencies("12") == [12.0]
    for bad, what in (("", "empty"), ("16:6.5:0.5", "reversed"), ("6:8:0", "step"),
                      ("8,30", "outside"), ("8,8", "repeated"), ("a,b", "cannot read"),
                      ("1:2", "cannot read")):
        with pytest.raises(InputError) as e:
            parse_frequencies(bad)
        assert what in str(e.value) and e.value.field == "--frequencies"


def test_chains_are_contiguous_and_cover_all():
    f = parse_frequencies("6.5:14:0.5")
    c = chains(f, 2)
    assert len(c) == 2 and sorted(c[0] + c[1]) == f
    assert c[0] == f[:8][::-1] and c[1] == f[8:]       # both start in the middle
    assert chains([12.0], 4) == [[12.0]]


@pytest.mark.parametrize("argv, field", [
    (["sweep", "--frequencies", "16:8:1"], "reversed"),
    (["sweep", "--frequencies", ""], "empty"),
    (["sweep", "--frequencies", "2,12"], "outside"),
    (["trim", "--frequency", "50"], "outside"),
])
@pytest.mark.slow
def test_cli_bad_frequencies_give_one_line_and_status_2(argv, field):
    p = subprocess.run([sys.executable, "-m", "orni_exudyn.cli", *argv], capture_output=True,
                       text=True)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and field in lines[0] and "Traceback" not in p.stderr


def test_shooting_chains_split_by_summed_period():
    """A shooting point flies a set number of periods, so its cost goes as 1/f: the 6.5-16 Hz
    sweep on two workers splits where the summed periods balance (6.5-10 | 10.5-16, 0.989
    against 0.922 s per period flown), not by count (6.5-11 | 11.5-16, 1.17 against 0.74)."""
    f = parse_frequencies("6.5:16:0.5")
    lo, hi = chains(f, 2, by_period=True)
    assert lo == f[:8][::-1] and hi == f[8:]
    a, b = (sum(1.0 / x for x in c) for c in (lo, hi))
    assert abs(a - b) < max(1.0 / x for x in f)      # within one point's period
    assert chains([12.0], 4, by_period=True) == [[12.0]]


def test_a_contradicted_evaluation_leaves_the_bracket():
    """The steep launch's search (2026-12-22): a negative residual at 7.52 deg, then +0.95 m/s
    at 7.51 deg. The older one was taken off the attractor: it leaves the bracket, and the
    next step follows the climb (more delta_e, the slope guess's sign) instead of regula falsi
    pinned at 7.51 deg."""
    from orni_exudyn.trimming.time_marching import current_evidence

    h = [(6.43, 1.34), (7.52, -0.128), (7.42, 0.571), (7.51, 0.954)]
    assert current_evidence(h) == [(6.43, 1.34), (7.42, 0.571), (7.51, 0.954)]
    d, note = secant_step(h, trim_options({}))
    assert note == "secant" and d == pytest.approx(7.51 + 0.954 / 0.5)
    # evidence apart by more than CONTRADICTION_DEG stays: a bracket as before
    h2 = [(6.0, 1.0), (8.0, -1.0)]
    assert current_evidence(h2) == h2 and secant_step(h2, trim_options({}))[1] == "regula falsi"
