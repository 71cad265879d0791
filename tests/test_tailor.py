"""`orni-exudyn tailor` (parametric/tailor.py): a plan is checked field by field (numerical
design keys refused); a grid over a design setting with the mass closure evaluates each design
once, writes it as a design file and its row (parameters, outputs, objective, feasibility,
design hash) as it goes; a rerun reuses every point; the seeded differential evolution gives
the same rows on one process and on a pool of two."""
import json
import math
from pathlib import Path

import pytest

from orni_exudyn.cli import main
from orni_exudyn.fem.design import load_design
from orni_exudyn.parametric import tailor as T

PLAN = """[tailor]
name = "t"
base = "main_wing"
[parameters]
"stiffeners.CS*.thickness" = [0.8e-3, 1.4e-3]
[closure]
mass_kg = 3.84e-3
on = ["LE*"]
[evaluate]
modes = true
[objective]
targets = {"modes.first_frequency_hz" = {value = 30.0, tol = 1.0}}
[constraints]
"modes.axis_distance_c" = {max = 0.05}
[search]
method = "grid"
points = 3
budget = 5
"""


def _plan(tmp_path, text=PLAN, name="plan.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


@pytest.mark.parametrize("edit, field", [
    (("[closure]", "[bogus]\n[closure]"), "bogus"),
    (('"stiffeners.CS*.thickness" = [0.8e-3, 1.4e-3]', '"reduction.n_modes" = [10, 20]'),
     "parameters.reduction.n_modes"),
    (("[0.8e-3, 1.4e-3]", "[1.4e-3, 0.8e-3]"), "parameters.stiffeners.CS*.thickness"),
    (('"stiffeners.CS*.thickness"', '"stiffeners.CS*.colour"'),
     "parameters.stiffeners.CS*.colour"),                       # no design setting
    (("[0.8e-3, 1.4e-3]", "[-1e-3, 1.4e-3]"), "parameters.stiffeners.CS*.thickness"),
    (("modes = true", 'tethered = {frequency_hz = 12.0}'), "evaluate.tethered"),
    (("budget = 5", "budget = 2"), "search.budget"),
    (('method = "grid"', 'method = "random"'), "search.method"),
    (("tol = 1.0", "tol = 0.0"), "objective.targets.modes.first_frequency_hz"),
])
def test_a_bad_plan_field_is_one_line_naming_it(tmp_path, capsys, edit, field):
    p = _plan(tmp_path, PLAN.replace(*edit))
    assert main(["tailor", str(p), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"'{field}'" in err, err
    assert not (tmp_path / "out" / "points").exists()


def test_a_grid_writes_every_design_and_its_row_and_a_rerun_reuses_them(tmp_path, monkeypatch):
    plan = T.load_plan(_plan(tmp_path))
    r = T.run_tailor(plan, tmp_path / "out", workers=1)
    rows = r["rows"]
    assert [row["stiffeners.CS*.thickness"] for row in rows] == pytest.approx([8e-4, 1.1e-3,
                                                                                1.4e-3])
    for row in rows:
        # the closure keeps Table 2's 3.84 g (the FE mass, to its rounding)
        assert row["modes.mass_kg"] == pytest.approx(3.84e-3, rel=1e-9)
        d = load_design(tmp_path / "out" / "designs" / f"{row['design_hash'][:16]}.toml")
        assert d.content_hash() == row["design_hash"]
        assert row["objective"] == pytest.approx((row["modes.first_frequency_hz"] - 30.0) ** 2)
        assert row["feasible"] is True and row["modes.axis_distance_c"] <= 0.05
    # stiffer cross stiffeners (their mass taken off the leading edge) raise the skin mode
    f = [row["modes.first_frequency_hz"] for row in rows]
    assert f == sorted(f)
    assert r["best"]["design_hash"] == rows[2]["design_hash"]
    csv = (tmp_path / "out" / "results.csv").read_text().splitlines()
    assert len(csv) == 4 and csv[0].startswith("stiffeners.CS*.thickness,design_hash")
    # the rerun evaluates nothing: every design's point is read back
    monkeypatch.setattr(T, "evaluate_design", lambda *a: pytest.fail("evaluated twice"))
    r2 = T.run_tailor(plan, tmp_path / "out", workers=1)
    assert json.dumps(r2["rows"]) == json.dumps(rows)


def test_a_constraint_makes_a_design_infeasible_and_the_cli_says_none_is(tmp_path, capsys):
    p = _plan(tmp_path, PLAN.replace("{max = 0.05}", "{max = 0.001}"))
    assert main(["tailor", str(p), "--out", str(tmp_path / "out"), "--workers", "1"]) == 3
    assert "none feasible" in capsys.readouterr().out
    rows = json.loads((tmp_path / "out" / "results.json").read_text())["rows"]
    assert all(not r["feasible"] and r["violated"] == "modes.axis_distance_c" for r in rows)
    assert all(r["objective"] >= T.INFEASIBLE for r in rows)


@pytest.mark.slow
def test_the_seeded_evolution_gives_the_same_rows_on_one_process_and_on_two(tmp_path):
    text = PLAN.replace('method = "grid"', 'method = "de"').replace("budget = 5", "budget = 10")
    plan = T.load_plan(_plan(tmp_path, text))
    a = T.run_tailor(plan, tmp_path / "one", workers=1)
    b = T.run_tailor(plan, tmp_path / "two", workers=2)
    assert a["evaluated"] == b["evaluated"] == 10
    key = lambda rows: [(r["design_hash"], r["objective"]) for r in rows]  # noqa: E731
    assert key(a["rows"]) == key(b["rows"])
    assert not math.isnan(a["best"]["objective"])


@pytest.mark.parametrize("edit, field", [
    (('targets = {"modes.first_frequency_hz"', 'targets = {"tethered.mean_wing_thrust_N"'),
     "objective.targets.tethered.mean_wing_thrust_N"),
    (('"modes.axis_distance_c" = {max = 0.05}', '"modes.nothing" = {max = 0.05}'),
     "constraints.modes.nothing"),
    (("mass_kg = 3.84e-3", "mass_kg = 1.0e-3"), "closure"),   # below the members' own mass
])
def test_an_output_no_evaluation_makes_or_an_impossible_closure_is_refused(tmp_path, capsys,
                                                                           edit, field):
    p = _plan(tmp_path, PLAN.replace(*edit))
    assert main(["tailor", str(p), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"'{field}'" in err, err


@pytest.mark.slow
def test_a_target_bending_frequency_is_found_as_bisection_finds_it(tmp_path):
    """The issue's check: the EA1-2 height (one grouped parameter) for a first bending mode
    (found by its shape, the mode kinds) of 72 Hz, by the evolution and the polish in <= 30
    evaluations, within 1 % of the height bisection on the modes finds."""
    from orni_exudyn.fem.design_settings import with_design_settings
    from orni_exudyn.multibody.wingmodel import reduce_wing

    def f_bend(h):
        d = with_design_settings(load_design("main_wing"), {"stiffeners.EA*.thickness": h})
        s = reduce_wing(d).summary()
        return s["frequencies_hz"][s["first_bending_mode"] - 1]

    lo, hi = 4.0e-3, 7.0e-3
    assert f_bend(lo) < 72.0 < f_bend(hi)
    for _ in range(14):                       # to 2.4e-7 m, far inside 1 %
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f_bend(mid) < 72.0 else (lo, mid)
    text = """[tailor]
name = "bending"
base = "main_wing"
[parameters]
"stiffeners.EA*.thickness" = [4.0e-3, 7.0e-3]
[evaluate]
modes = true
[objective]
targets = {"modes.first_bending_frequency_hz" = {value = 72.0, tol = 0.5}}
[search]
method = "de"
budget = 30
seed = 1
polish = true
"""
    r = T.run_tailor(T.load_plan(_plan(tmp_path, text)), tmp_path / "out", workers=2)
    assert r["evaluated"] <= 30
    h = r["best"]["stiffeners.EA*.thickness"]
    assert h == pytest.approx(0.5 * (lo + hi), rel=0.01)
    told = json.loads((tmp_path / "out" / "tailor.json").read_text())
    assert told["parameters"]["stiffeners.EA*.thickness"] == h
    assert (tmp_path / "out" / "best.toml").exists() and (tmp_path / "out" / "tailor.png").exists()


@pytest.mark.slow
def test_the_process_pool_and_a_dask_local_cluster_give_identical_rows(tmp_path):
    pytest.importorskip("distributed")
    text = PLAN.replace('method = "grid"', 'method = "de"').replace("budget = 5", "budget = 10")
    plan = T.load_plan(_plan(tmp_path, text))
    a = T.run_tailor(plan, tmp_path / "pool", workers=2, engine="processes")
    b = T.run_tailor(plan, tmp_path / "dask", workers=2, engine="dask")
    assert a["evaluated"] == b["evaluated"] == 10
    strip = lambda rows: json.dumps(rows, sort_keys=True)  # noqa: E731
    assert strip(a["rows"]) == strip(b["rows"])


@pytest.mark.slow
def test_a_killed_tailoring_run_resumes_without_evaluating_a_design_twice(tmp_path):
    """kill -9 of the command while it evaluates (its pool workers end with it): the rerun
    reads every point saved before the kill (their files untouched), evaluates the rest and
    ends with the uninterrupted run's best design."""
    import os
    import signal
    import subprocess
    import sys
    import time

    from subprocess_env import checkout_env, child_pids

    text = PLAN.replace('method = "grid"', 'method = "de"').replace("budget = 5", "budget = 10")
    p = _plan(tmp_path, text)
    ref = T.run_tailor(T.load_plan(p), tmp_path / "ref", workers=1)
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "orni_exudyn.cli", "tailor", str(p), "--out", str(out),
           "--workers", "2"]
    proc = subprocess.Popen(cmd, env=checkout_env(), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.monotonic() + 600
    while len(list(out.glob("points/*.json"))) < 3:
        assert proc.poll() is None and time.monotonic() < deadline
        time.sleep(0.05)
    kids = child_pids(proc.pid)
    assert kids, "the pool's workers run"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=60)
    time.sleep(2.0)                     # the workers notice their parent's death
    alive = [k for k in kids if Path(f"/proc/{k}").exists()
             and "Z" not in Path(f"/proc/{k}/stat").read_text().rsplit(")", 1)[1].split()[0]]
    assert not alive, f"processes of the killed run left: {alive}"
    before = {f.name: f.stat().st_mtime_ns for f in out.glob("points/*.json")}
    assert 3 <= len(before) < 10
    r = subprocess.run(cmd, env=checkout_env(), capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "taking over the stale lock" in r.stderr
    for name, t in before.items():      # not evaluated (nor written) again
        assert (out / "points" / name).stat().st_mtime_ns == t
    best = json.loads((out / "tailor.json").read_text())["best"]
    assert best["design_hash"] == ref["best"]["design_hash"]
