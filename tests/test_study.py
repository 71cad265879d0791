"""Studies (parametric/study.py): a plan is read and checked field by field; its points are
frequencies x a grid of vehicle settings, trimmed with continuation along frequency, saved as
they finish (the sweep's point files and keys), resumed, tabulated with exactly the issue's
columns; an interrupted point is never saved; the local process pool, a Dask LocalCluster and
a separately started scheduler with two workers give the same rows."""
import csv
import json
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from subprocess_env import checkout_env

from orni_exudyn.cli import main
from orni_exudyn.parametric import study as st
from orni_exudyn.parametric.sweep import WINDOW_SERIES, sweep_key
from orni_exudyn.trimming import shooting
from orni_exudyn.vehicle.vehicle_file import load_vehicle

#: a hang guard only (a loaded machine may be slow; nothing here asserts a speed)
HANG_S = 900
#: the columns of results.csv (issue), the grid keys after frequency_hz
COLUMNS = ["converged", "tail_angle_deg", "mean_speed_mps", "mean_pitch_deg", "p2p_pitch_deg",
           "mean_flapping_power_W", "stable", "stability_verdict", "max_floquet_modulus",
           "vehicle_hash", "reason"]

ISSUE_PLAN = """
[study]
name = "suction"
frequencies = [11.0, 12.0]
method = "shooting"

[grid]
"mst.eta_s" = [0.5, 0.98]
"geometry.J1" = [[0.03, 0.0, 0.015], [0.05, 0.0, 0.015]]
"""


def _plan(tmp_path, text: str, name: str = "plan.toml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def test_a_plan_is_frequencies_times_the_grid(tmp_path):
    plan = st.load_plan(_plan(tmp_path, ISSUE_PLAN))
    assert plan.name == "suction" and plan.method == "shooting"
    assert plan.frequencies == [11.0, 12.0]
    pts = plan.points()
    assert len(pts) == 4 and pts[0] == {"mst.eta_s": 0.5, "geometry.J1": [0.03, 0.0, 0.015]}
    assert pts[3] == {"mst.eta_s": 0.98, "geometry.J1": [0.05, 0.0, 0.015]}
    # unquoted dotted keys are nested tables in TOML: read the same
    p2 = st.load_plan(_plan(tmp_path, ISSUE_PLAN.replace('"mst.eta_s"', "mst.eta_s"), "b.toml"))
    assert p2.points() == pts


@pytest.mark.parametrize("text, field", [
    ("[study]\nname = 'x'\n", "study.frequencies"),
    ("[study]\nfrequencies = [30.0]\n", "study.frequencies"),
    ("[study]\nfrequencies = [11.0, 11.0]\n", "study.frequencies"),
    ("[study]\nfrequencies = 'x'\n", "study.frequencies"),
    ("[study]\nfrequencies = [12.0]\nmethod = 'euler'\n", "study.method"),
    ("[study]\nfrequencies = [12.0]\nworkers = 3\n", "study.workers"),
    ("[study]\nfrequencies = [12.0]\nvehicle = 'none.vehicle.toml'\n", "study.vehicle"),
    ("[study]\nfrequencies = [12.0]\n[grids]\n", "grids"),
    ("[study]\nfrequencies = [12.0]\n[grid]\n'mst.eta' = [0.5]\n", "grid.mst.eta"),
    ("[study]\nfrequencies = [12.0]\n[grid]\n'mst.eta_s' = [-1.0]\n", "grid.mst.eta_s"),
    ("[study]\nfrequencies = [12.0]\n[grid]\n'mst.eta_s' = 0.5\n", "grid.mst.eta_s"),
    ("[study]\nfrequencies = [12.0]\n[grid]\n'mst.eta_s' = [0.5, 0.5]\n", "grid.mst.eta_s"),
    ("[study]\nfrequencies = [12.0]\n[grid]\n'geometry.J1' = [0.03, 0.0, 0.015]\n",
     "grid.geometry.J1"),
    ("[study]\nfrequencies = [12.0]\n[grid]\n'tail.tail_angle_deg' = [1.0]\n",
     "grid.tail.tail_angle_deg"),
    ("[study]\nfrequencies = [12.0]\n[grid]\n'vehicle.main_wing' = ['nope']\n",
     "grid.vehicle.main_wing"),
    ("[study]\nfrequencies = [12.0]\nmethod = 'time'\n[options]\nmax_time_s = -1.0\n",
     "options.max_time_s"),
    ("[study]\nfrequencies = [12.0]\n[options]\nmax_time_s = 5.0\n", "options.max_time_s"),
    ("[study]\nfrequencies = [12.0]\n[launch]\nlaunch_speed = -3.0\n", "launch.launch_speed"),
])
def test_a_bad_plan_field_is_one_line_naming_it(tmp_path, capsys, no_computation, text,
                                                field):
    p = _plan(tmp_path, text)
    assert main(["study", str(p), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"'{field}'" in err and "Traceback" not in err
    assert no_computation == []


def test_a_grid_point_has_the_key_of_the_same_sweep(tmp_path):
    """`sweep --set mst.eta_s=0.5` and a study's grid point eta_s 0.5 key their points alike."""
    plan = st.load_plan(_plan(tmp_path, PLAN))
    gps = st.grid_points(plan, tmp_path / "out")
    assert gps[0].key == sweep_key({}, {}, {}, "shooting",
                                   {"vehicle_settings": {"mst.eta_s": 0.5}})
    assert gps[0].folder == tmp_path / "out" / "grid" / st.point_id({"mst.eta_s": 0.5})


def test_the_task_graph_continues_along_frequency():
    """Shooting: each chain from its frequency nearest 12 Hz down, then up; as many chains per
    grid point as fit the workers."""
    g = st.task_graph([10.0, 11.0, 12.0, 13.0], 2, "shooting", 2)
    assert [(n.g, n.f) for n in g][:4] == [(0, 12.0), (0, 11.0), (0, 10.0), (0, 13.0)]
    assert [g[n.parent].f if n.parent is not None else None for n in g[:4]] == \
        [None, 12.0, 11.0, 12.0]
    g = st.task_graph([10.0, 11.0, 12.0, 13.0], 1, "shooting", 2)   # 2 chains: 10-11, 12-13
    assert [(n.f, None if n.parent is None else g[n.parent].f) for n in g] == \
        [(11.0, None), (10.0, 11.0), (12.0, None), (13.0, 12.0)]
    g = st.task_graph([10.0, 11.0, 12.0, 13.0], 1, "time", 2)   # the sweep's chains
    assert [(n.f, None if n.parent is None else g[n.parent].f) for n in g] == \
        [(11.0, None), (10.0, 11.0), (12.0, None), (13.0, 12.0)]


class _FakeResult:
    """What a point's record (``sweep.PointRecord.of``) reads from a FlightResult."""

    def __init__(self, f):
        self.t = np.linspace(0, 1, 11)
        self.series = {k: np.zeros(11) + f for k in WINDOW_SERIES}
        self.config = {"frequency_hz": f}
        self.extra = {"designs": None, "vehicle": None}

    def window_last_cycles(self, n):
        return np.ones(11, bool)

    def __getitem__(self, k):
        return self.series[k]


class _FakeOrbit:
    """What the continuation reads of an orbit (OrbitState)."""

    def __init__(self, f):
        self.f, self.y, self.tail_angle_deg = f, np.zeros(4), f

    def copy(self):
        return _FakeOrbit(self.f)


def _fake_shooting(calls, fail=(), interrupt=()):
    """A shooting trim by formula: delta_e = f + 10 eta_s; fails at ``fail`` (no orbit, no
    flight, as a Newton failure), raises KeyboardInterrupt at ``interrupt``."""
    def shooting_trim(f, launch=None, vehicle=None, options=None, initial_tail_deg=None,
                      initial_state=None, workers=2, progress=False, config_overrides=None,
                      evaluator=None):
        eta = (config_overrides or {}).get("vehicle_settings", {}).get("mst.eta_s", 0.0)
        calls.append((f, eta, None if initial_state is None else initial_state.f, workers,
                      initial_tail_deg))
        if (f, eta) in interrupt:
            raise KeyboardInterrupt
        if (f, eta) in fail:
            return ({"frequency_hz": f, "method": "shooting", "converged": False,
                     "reason": "Newton diverged", "tail_angle_deg": float("nan"),
                     "stable": None, "floquet_modes": [], "window_cycles": 10,
                     "wall_time_s": 0.0}, None, None)
        s = {"frequency_hz": f, "method": "shooting", "converged": True, "reason": "orbit",
             "tail_angle_deg": f + 10 * eta, "mean_speed_mps": f, "mean_pitch_deg": eta,
             "p2p_pitch_deg": 1.0, "mean_flapping_power_W": 2.0, "stable": True,
             "stability_verdict": "stable", "window_cycles": 10, "wall_time_s": 0.0,
             "floquet_modes": [{"modulus": 0.9}, {"modulus": 0.5}]}
        return s, _FakeResult(f), _FakeOrbit(f)
    return shooting_trim


def _run(plan_path, out, monkeypatch, calls, **kw):
    monkeypatch.setattr(shooting, "shooting_trim", _fake_shooting(calls, **kw))
    with ThreadPoolExecutor(2) as ex:
        return st.run_study(st.load_plan(plan_path), out, workers=2, executor=ex)


PLAN = """[study]
name = "t"
frequencies = [11.0, 12.0, 13.0]
[grid]
"mst.eta_s" = [0.5, 0.98]
"""


def test_a_study_saves_its_points_and_a_rerun_resumes(tmp_path, monkeypatch):
    calls, out = [], tmp_path / "out"
    p = _plan(tmp_path, PLAN)
    r = _run(p, out, monkeypatch, calls, fail={(13.0, 0.98)})
    assert r["computed"] == 6 and r["loaded"] == 0 and len(calls) == 6
    # continuation: 12 Hz cold (nearest 12 Hz), 11 and 13 Hz from the 12 Hz orbit, in-process
    by = {(f, eta): (st_f, w) for f, eta, st_f, w, _d0 in calls}
    assert by[(12.0, 0.5)] == (None, 1) and by[(11.0, 0.5)] == (12.0, 1)
    assert by[(13.0, 0.98)] == (12.0, 1)
    with open(out / "results.csv") as fh:
        assert not fh.readline().startswith("#")         # a plain CSV: the header first
        fh.seek(0)
        rows = list(csv.DictReader(fh))
    assert list(rows[0]) == ["frequency_hz", "mst.eta_s"] + COLUMNS
    assert len(rows) == 6 and [r_["frequency_hz"] for r_ in rows[:3]] == ["11.0", "12.0", "13.0"]
    bad = [r_ for r_ in rows if r_["converged"] == "False"]
    assert len(bad) == 1 and bad[0]["reason"] == "Newton diverged"   # a row, with its reason
    assert bad[0]["max_floquet_modulus"] == ""
    ok = rows[0]
    assert float(ok["max_floquet_modulus"]) == 0.9 and float(ok["tail_angle_deg"]) == 16.0
    assert ok["vehicle_hash"] == load_vehicle(None, {"mst.eta_s": 0.5}).content_hash()
    assert rows[3]["vehicle_hash"] == load_vehicle(None, {"mst.eta_s": 0.98}).content_hash()
    assert ok["vehicle_hash"] != rows[3]["vehicle_hash"]
    res = json.loads((out / "results.json").read_text())
    assert len(res["points"]) == 6 and res["study"]["grid"] == {"mst.eta_s": [0.5, 0.98]}
    assert (out / "study_outputs.png").stat().st_size > 1000
    # the rerun loads every point (the failed one too: a finished search) and trims nothing
    calls.clear()
    r2 = _run(p, out, monkeypatch, calls)
    assert calls == [] and r2["loaded"] == 6
    assert json.dumps(r2["rows"]) == json.dumps(r["rows"])   # NaN delta_e of the failed one
    # a point of another setting is never reused
    _run(_plan(tmp_path, PLAN.replace("0.98", "0.9"), "p2.toml"), out, monkeypatch, calls)
    assert sorted({c[1] for c in calls}) == [0.9] and len(calls) == 3


def test_an_interrupted_point_is_never_saved(tmp_path, monkeypatch):
    calls, out = [], tmp_path / "out"
    p = _plan(tmp_path, PLAN)
    with pytest.raises(KeyboardInterrupt):
        _run(p, out, monkeypatch, calls, interrupt={(11.0, 0.98)})
    saved = {(json.loads(f.read_text())["trim"]["frequency_hz"], f.parts[-3])
             for f in out.glob("grid/*/points/f_*.json")}
    assert (11.0, st.point_id({"mst.eta_s": 0.98})) not in saved
    assert (12.0, st.point_id({"mst.eta_s": 0.98})) in saved     # finished before: kept
    calls.clear()
    r = _run(p, out, monkeypatch, calls)
    # retried, continued from the saved 12 Hz trim (its delta_e; no orbit state is saved)
    assert (11.0, 0.98, None, 1, 12.0 + 9.8) in calls and len(r["rows"]) == 6


def test_a_two_key_grid_draws_a_map(tmp_path, monkeypatch):
    calls = []
    p = _plan(tmp_path, PLAN.replace("[11.0, 12.0, 13.0]", "[12.0, 13.0]")
              + '"fuselage.drag_area" = [0.0, 0.001]\n')
    r = _run(p, tmp_path / "out", monkeypatch, calls)
    assert len(r["rows"]) == 8
    maps = sorted(Path(f).name for f in r["files"] if "study_map" in f)
    assert maps == ["study_map_12Hz.png", "study_map_13Hz.png"]


# ---------------------------------------------------------------------------- the engines
CHEAP = """# two cheap points: a time-marching trim stopped after 0.3 s of flight (not converged:
# a deterministic row), each the cold start of its chain
[study]
name = "cheap"
frequencies = [11.0, 12.0]
method = "time"
[options]
max_time_s = 0.3
"""


def _rows(out: Path) -> list:
    lines = [ln for ln in (out / "results.csv").read_text().splitlines()
             if not ln.startswith("#")]
    return lines


@pytest.mark.slow
def test_the_same_plan_gives_the_same_rows_on_every_engine(tmp_path):
    pytest.importorskip("distributed")
    from distributed import Client

    p = _plan(tmp_path, CHEAP)
    plan = st.load_plan(p)
    a = st.run_study(plan, tmp_path / "pool", workers=2, engine="processes")
    b = st.run_study(plan, tmp_path / "local", workers=2, engine="dask")
    assert a["computed"] == b["computed"] == 2
    sched_file = tmp_path / "scheduler.json"
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler",
                               "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                               "--scheduler-file", str(sched_file)], env=checkout_env(),
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        deadline = time.monotonic() + HANG_S
        while not sched_file.exists():
            assert procs[0].poll() is None and time.monotonic() < deadline
            time.sleep(0.1)
        for _ in range(2):
            procs.append(subprocess.Popen(
                [sys.executable, "-m", "distributed.cli.dask_worker", "--scheduler-file",
                 str(sched_file), "--nworkers", "1", "--nthreads", "1", "--no-dashboard"],
                env=checkout_env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        with Client(scheduler_file=str(sched_file), timeout=f"{HANG_S}s") as c:
            c.wait_for_workers(2, timeout=HANG_S)
            address = c.scheduler.address
            assert len(c.scheduler_info()["workers"]) == 2
        r = st.run_study(plan, tmp_path / "cluster", workers=2, scheduler=address)
        assert r["computed"] == 2 and r["engine"] == f"dask at {address}"
    finally:
        for q in procs[::-1]:
            q.terminate()
        for q in procs:
            q.wait(timeout=HANG_S)
    rows = _rows(tmp_path / "pool")
    assert len(rows) == 3 and "False" in rows[1]          # header + 2 not-converged rows
    assert rows == _rows(tmp_path / "local") == _rows(tmp_path / "cluster")
