"""Sweep bookkeeping without flying: points are saved as they finish, a rerun resumes from
them, a point made with other parameters is never reused, continuation passes the neighbour's
trim on, and any concurrent.futures executor can run the chains."""
import pytest
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from orni_exudyn.parametric import sweep as sw
from orni_exudyn.trimming import time_marching


class _FakeResult:
    """What a point's record (``PointRecord.of``) reads from a FlightResult."""

    def __init__(self, f):
        self.t = np.linspace(0, 1, 11)
        z = np.zeros(11)
        self.series = {k: (z + f, "") for k in ("pitch_deg", "pitch_rate_deg_s", "vx_mps",
                                                "vz_mps", "tail_tip_dz_m",
                                                "tail_elastic_angle_deg")}
        self.config = {"frequency_hz": f}
        self.extra = {"designs": None}

    def window_last_cycles(self, n):
        return np.ones(11, bool)

    def __getitem__(self, k):
        return self.series[k][0]


def _fake_trim(calls):
    def trim(f, launch=None, vehicle=None, options=None, initial_tail_deg=None, progress=False,
             config_overrides=None):
        calls.append((f, initial_tail_deg, dict(launch or {})))
        s = {"frequency_hz": f, "converged": f != 9.0, "reason": "fake",
             "tail_angle_deg": 2.0 * f, "mean_speed_mps": f / 2, "mean_pitch_deg": 20 - f,
             "window_cycles": 10, "wall_time_s": 0.0, "p2p_pitch_deg": 7.0,
             "p2p_tail_angle_deg": 3.0, "mean_climb_rate_mps": 0.0}
        return s, _FakeResult(f)
    return trim


def test_points_are_saved_and_a_rerun_resumes(tmp_path, monkeypatch):
    calls = []
    monkeypatch.setattr(time_marching, "trim", _fake_trim(calls))
    freqs = [8.0, 9.0, 10.0, 11.0]
    pts = sw.sweep(freqs, workers=1, out_dir=tmp_path, method="time")
    assert [p["frequency_hz"] for p in pts] == freqs and len(calls) == 4
    assert len(list((tmp_path / "points").glob("f_*.json"))) == 4
    # continuation: each point starts from the previous converged one, without launch force
    by_f = {c[0]: c for c in calls}
    assert by_f[8.0][1] is None                         # cold start of the chain
    assert by_f[10.0][1] == 2.0 * 8.0                   # 9 Hz did not converge: seed stays 8
    assert by_f[11.0][1] == 2.0 * 10.0 and by_f[11.0][2]["launch_force"] == 0.0
    assert by_f[11.0][2]["launch_speed"] == 5.0
    calls.clear()
    again = sw.sweep(freqs, workers=1, out_dir=tmp_path, method="time")
    assert calls == [] and again == pts                 # everything resumed
    w = sw.load_window(tmp_path, 10.0)
    assert set(w) >= {"pitch_deg", "tail_tip_vz_mps"} and np.all(w["pitch_deg"] == 10.0)


def test_points_of_other_parameters_are_not_reused(tmp_path, monkeypatch):
    calls = []
    monkeypatch.setattr(time_marching, "trim", _fake_trim(calls))
    sw.sweep([10.0], workers=1, out_dir=tmp_path, method="time")
    sw.sweep([10.0], workers=1, out_dir=tmp_path, options={"climb_tol_mps": 0.005},
             method="time")
    sw.sweep([10.0], workers=1, out_dir=tmp_path, vehicle={"kappa_amplitude_deg": 30.0},
             method="time")
    assert len(calls) == 3
    # the default tolerance is the same key as no option
    assert sw.sweep_key({}, {}, {}, "time") == sw.sweep_key({}, {}, {"climb_tol_mps": 0.003}, "time")


def test_any_executor_runs_the_chains(tmp_path, monkeypatch):
    calls = []
    monkeypatch.setattr(time_marching, "trim", _fake_trim(calls))
    with ThreadPoolExecutor(2) as ex:
        pts = sw.sweep([7.0, 8.0, 12.0, 13.0], executor=ex, workers=2, out_dir=tmp_path,
                       method="time")
    assert [p["frequency_hz"] for p in pts] == [7.0, 8.0, 12.0, 13.0]
    assert sorted(c[0] for c in calls) == [7.0, 8.0, 12.0, 13.0]


@pytest.mark.slow
def test_cli_sweep_writes_finished_points_and_names_the_failures(tmp_path, monkeypatch, capsys):
    """`orni-exudyn sweep ... --json`: the list of trim objects on stdout, one stderr line
    naming the frequency without a trim, exit 2, and the finished points, CSV and figures
    written all the same."""
    import json

    from orni_exudyn.cli import main

    calls = []
    monkeypatch.setattr(time_marching, "trim", _fake_trim(calls))
    rc = main(["sweep", "--frequencies", "8:10:1", "--workers", "1", "--json",
               "--method", "time",
               "--out", str(tmp_path)])
    out, err = capsys.readouterr()
    assert rc == 2
    pts = json.loads(out)
    assert [p["frequency_hz"] for p in pts] == [8.0, 9.0, 10.0]
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "no trim at 9 Hz" in lines[0]
    for f in ("sweep.csv", "sweep.json", "fig11_peak_to_peak.png", "fig12_means.png",
              "fig9_pitch_phase_portraits.png"):
        assert (tmp_path / f).exists(), f
    rows = (tmp_path / "sweep.csv").read_text().splitlines()
    assert rows[0].startswith("# ") and len(rows) == 2 + 3


def _linear_branch_orbit(f):
    """A fake shooting trim's return on a branch linear in f: slow states y = (5 + 0.1 f,
    -0.5, 0, 0.01 f), delta_e 1.3 f."""
    import numpy as np

    from orni_exudyn.multibody.orbit import OrbitState

    y = np.array([5.0 + 0.1 * f, -0.5, 0.0, 0.01 * f])
    st = OrbitState(np.zeros(3), y, {}, tail_angle_deg=1.3 * f)
    return ({"frequency_hz": f, "converged": True, "tail_angle_deg": 1.3 * f,
             "mean_speed_mps": 5.0, "mean_pitch_deg": 10.0, "wall_time_s": 0.0,
             "stable": True, "reason": "periodic orbit found"}, None, st)


def test_shooting_sweep_continues_from_12_hz_down_then_up_with_a_linear_predictor(monkeypatch):
    """Order 12, 11, 10, then 13, 14; each point after the first starts from its neighbour's
    orbit, extrapolated linearly in f from the last two (exact for a linear branch); the
    method is part of the resume key."""
    import numpy as np

    import orni_exudyn.trimming.shooting as ts

    calls = []

    def fake(f, launch=None, vehicle=None, options=None, initial_tail_deg=None,
             initial_state=None, progress=False, evaluator=None, **kw):
        calls.append((f, None if initial_state is None else
                      (initial_state.y.copy(), initial_state.tail_angle_deg)))
        return _linear_branch_orbit(f)

    monkeypatch.setattr(ts, "shooting_trim", fake)
    pts = sw.sweep([10.0, 11.0, 12.0, 13.0, 14.0], workers=1, method="shooting")
    assert [c[0] for c in calls] == [12.0, 11.0, 10.0, 13.0, 14.0]
    assert calls[0][1] is None                                   # cold start at 12 Hz
    for f, (y, de) in calls[1:]:
        if f in (10.0, 14.0):                                    # predictor from two orbits
            assert np.allclose(y, [5.0 + 0.1 * f, -0.5, 0.0, 0.01 * f])
            assert abs(de - 1.3 * f) < 1e-12
    assert [p["frequency_hz"] for p in pts] == [10.0, 11.0, 12.0, 13.0, 14.0]
    assert sw.sweep_key({}, {}, {}, "shooting") != sw.sweep_key({}, {}, {}, "time")


def test_a_point_that_fails_between_two_orbits_is_retried_from_their_interpolation(
        monkeypatch):
    """11 Hz fails from its branch's side (extrapolated from 12 Hz); after the chain it is
    started once more from the interpolation of the 10 and 12 Hz orbits (exact for a linear
    branch) and found; a point with an orbit on one side only is not retried."""
    import numpy as np

    import orni_exudyn.trimming.shooting as ts

    calls = []

    def fake(f, launch=None, vehicle=None, options=None, initial_tail_deg=None,
             initial_state=None, progress=False, evaluator=None, **kw):
        calls.append((f, None if initial_state is None else initial_state.y.copy()))
        if f == 9.0 or (f == 11.0 and sum(c[0] == 11.0 for c in calls) == 1):
            return ({"frequency_hz": f, "converged": False, "reason": "Newton diverged",
                     "tail_angle_deg": float("nan"), "wall_time_s": 0.0}, None, None)
        return _linear_branch_orbit(f)

    monkeypatch.setattr(ts, "shooting_trim", fake)
    pts = sw.sweep([9.0, 10.0, 11.0, 12.0], workers=1, method="shooting")
    assert [c[0] for c in calls] == [12.0, 11.0, 10.0, 9.0, 11.0]     # 9 Hz: no orbit below
    assert np.allclose(calls[-1][1], [5.0 + 1.1, -0.5, 0.0, 0.11])
    p11 = pts[2]
    assert p11["converged"] and p11["retried_between_hz"] == [10.0, 12.0]
    assert not pts[0]["converged"] and "retried_between_hz" not in pts[0]
