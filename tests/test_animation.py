"""A saved flight animates again (`orni-exudyn animate RUN_DIR`) from its time series, body
frames and recorded designs; `fly --solution-file` writes Exudyn's solution file with every
coordinate of the model (what its SolutionViewer reads)."""
from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from orni_exudyn.cli import main


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("anim")
    sol = d / "flight.sol"
    assert main(["fly", "--frequency", "12", "--tail-angle", "30", "--duration", "0.1",
                 "--out", str(d / "run"), "--solution-file", str(sol), "--json"]) == 0
    return d


@pytest.mark.slow
def test_a_saved_run_reloads_with_its_frames(run_dir):
    from orni_exudyn.io.results import load_run
    from orni_exudyn.multibody.wingmodel import run_wings

    r = load_run(run_dir / "run")
    n = len(r.t)
    assert n > 100 and set(r.extra["frames"]) == {"fuselage", "left", "right", "tail"}
    assert r.extra["frames"]["left"]["A"].shape == (n, 3, 3)
    w = run_wings(r)
    # left and right wing frames are mirror images about the body x-z plane
    A_f = r.extra["frames"]["fuselage"]["A"][-1]
    yl = A_f.T @ (r.extra["frames"]["left"]["pos"][-1] - r.extra["frames"]["fuselage"]["pos"][-1])
    yr = A_f.T @ (r.extra["frames"]["right"]["pos"][-1] - r.extra["frames"]["fuselage"]["pos"][-1])
    assert yl[1] == pytest.approx(-yr[1], abs=1e-9)
    assert w["left"].n_modes == sum(1 for k in r.series if k.startswith("q_left_"))


@pytest.mark.slow
def test_animate_run_dir_writes_a_gif(run_dir, capsys):
    from PIL import Image

    gif = run_dir / "again.gif"
    assert main(["animate", str(run_dir / "run"), "--out", str(gif), "--frames", "24"]) == 0
    assert "24 frames" in capsys.readouterr().out
    assert Image.open(gif).n_frames == 24


@pytest.mark.slow
def test_animate_refuses_a_changed_design_and_a_run_without_frames(run_dir, tmp_path, capsys):
    d = tmp_path / "run"
    shutil.copytree(run_dir / "run", d)
    run = json.loads((d / "run.json").read_text())
    run["summary"]["designs"]["main_wing"]["content_hash"] = "0" * 64
    (d / "run.json").write_text(json.dumps(run))
    assert main(["animate", str(d)]) == 2
    err = capsys.readouterr().err
    assert "changed since the run" in err and "RUN_DIR" in err and len(err.splitlines()) == 1
    shutil.rmtree(d)
    shutil.copytree(run_dir / "run", d)
    (d / "frames.npz").unlink()
    assert main(["animate", str(d)]) == 2
    assert "no body frames" in capsys.readouterr().err
    assert main(["animate", str(tmp_path / "nothing")]) == 2
    assert "RUN_DIR" in capsys.readouterr().err


@pytest.mark.slow
def test_the_solution_file_has_every_coordinate(run_dir):
    from exudyn.utilities import LoadSolutionFile

    from orni_exudyn.multibody.flight import FlightConfig, FlightModel

    sol = LoadSolutionFile(str(run_dir / "flight.sol"), verbose=False)
    m = FlightModel(FlightConfig(frequency_hz=12, vehicle={"tail_angle_deg": 30}))
    n2 = m.mbs.systemData.ODE2Size()
    t = sol["data"][:, 0]
    assert t[-1] == pytest.approx(0.1, abs=1e-9)
    assert np.allclose(np.diff(t), 1e-3)      # solution_write_period
    # columns: time, ODE2 coordinates, their velocities and accelerations, algebraic ones
    assert sol["nColumns"] >= 1 + 3 * n2


@pytest.mark.slow
def test_a_reloaded_run_has_the_same_cycles_and_statistics(tmp_path):
    from orni_exudyn.multibody.flight import FlightConfig, FlightModel
    from orni_exudyn.io.results import load_run

    r = FlightModel(FlightConfig(frequency_hz=12, duration=0.5, aero=False)).run()
    r.write(tmp_path)
    back = load_run(tmp_path)
    assert back.cycle_starts == pytest.approx(r.cycle_starts, abs=1e-12)
    for k in ("pitch_deg", "vx_mps"):   # the CSV keeps 9 significant digits
        assert back.stats(k, 3)["mean"] == pytest.approx(r.stats(k, 3)["mean"], rel=1e-7)
