"""`orni-exudyn modes` and `orni-exudyn run` on the shipped designs."""
import json

import pytest

from orni_exudyn.cli import main

KEYS = {"design", "mass_kg", "center_of_mass_m", "n_nodes", "n_elements", "n_modes",
        "frequencies_hz", "first_bending_mode", "versions"}


@pytest.mark.parametrize("name,n,shapes", [("tail_wing", 1, 0), ("main_wing", 12, 12)])
def test_modes_json(capsys, name, n, shapes):
    assert main(["modes", name, "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert KEYS <= set(s)
    assert s["design"] == name and s["n_modes"] == n + shapes == len(s["frequencies_hz"])
    assert (s["n_normal_modes"], s["n_static_shapes"]) == (n, shapes)
    assert s["mode_kinds"][n:] == ["static"] * shapes
    assert len(s["center_of_mass_m"]) == 3
    assert s["frequencies_hz"][:n] == sorted(s["frequencies_hz"][:n])


@pytest.mark.slow
def test_modes_option_and_plots(capsys, tmp_path):
    assert main(["modes", "tail_wing", "--modes", "6", "--json", "--plot", str(tmp_path)]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["n_modes"] == 6
    for f in ("tail_wing_mesh.png", "tail_wing_modes.png"):
        p = tmp_path / f
        assert p.stat().st_size > 10_000 and p.read_bytes()[:4] == b"\x89PNG"


def test_modes_design_path(capsys, tmp_path):
    from orni_exudyn.fem.design import design_dir

    p = tmp_path / "my_tail.toml"
    p.write_text((design_dir() / "tail_wing.toml").read_text()
                 .replace('name = "tail_wing"', 'name = "my_tail"'))
    assert main(["modes", str(p), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["design"] == "my_tail"


@pytest.mark.slow
def test_run_main_job(capsys, tmp_path):
    """The first command of the README, with the time-marching trim search cut short at 3 s
    of flight (it needs about 73 s to settle on the default vehicle): exit 2 after writing;
    the default method, shooting, is what test_trim_shooting.py runs."""
    assert main(["run", "--out", str(tmp_path), "--method", "time", "--max-time", "3"]) == 2
    s = json.loads((tmp_path / "modes_summary.json").read_text())
    assert set(s) == {"main_wing", "tail_wing"}
    assert len(s["main_wing"]["elastic_axis_x_over_c"]) == 27
    assert (tmp_path / "main_wing_modes.png").exists()
    t = json.loads((tmp_path / "trim_12Hz" / "trim.json").read_text())["trim"]
    assert t["converged"] is False and t["simulated_time_s"] <= 3.0 + 1e-9
    assert (tmp_path / "trim_12Hz" / "flight.png").exists()
