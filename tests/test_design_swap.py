"""Fly your own wing: --main-wing / --tail-wing on the flight commands,
the designs' content hashes in every result and in the sweep's resume key."""
import json
from pathlib import Path

import pytest

from orni_exudyn.cli import main
from orni_exudyn.fem.design import load_design, design_dir


@pytest.fixture(scope="module")
def thick_le1(tmp_path_factory):
    """A copy of the default main wing with the LE1 rod 3 mm instead of 2 mm thick."""
    s = (design_dir() / "main_wing.toml").read_text()
    s = s.replace('name = "main_wing"', 'name = "thick_le1"', 1)
    i = s.index('name = "LE1"')
    j = s.index("[[stiffeners]]", i)
    block = s[i:j]
    assert "thickness = 2.0e-3" in block
    s = s[:i] + block.replace("thickness = 2.0e-3", "thickness = 3.0e-3") + s[j:]
    p = tmp_path_factory.mktemp("designs") / "thick_le1.toml"
    p.write_text(s)
    return p


def _tethered(capsys, *extra):
    assert main(["tethered", "--frequency", "12", "--speed", "6", "--pitch", "3.21",
                 "--duration", "0.5", "--json", *extra]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.slow
def test_tethered_flies_a_copied_design_and_records_its_hash(capsys, thick_le1, tmp_path):
    """A thicker leading-edge rod (EI x 5 for a round rod 1.5x thicker) makes the wing stiffer
    in bending: the tip deflection amplitude drops; run.json names the file and its hash."""
    mine = _tethered(capsys, "--main-wing", str(thick_le1), "--out", str(tmp_path / "mine"))
    ref = _tethered(capsys)
    assert mine["p2p_tip_P1_dz_m"] < 0.95 * ref["p2p_tip_P1_dz_m"]
    run = json.loads((tmp_path / "mine" / "run.json").read_text())
    d = run["summary"]["designs"]["main_wing"]
    assert d["name"] == "thick_le1" and Path(d["source"]) == thick_le1.resolve()
    assert d["content_hash"] == load_design(thick_le1).content_hash()
    assert run["summary"]["designs"]["tail_wing"]["name"] == "tail_wing"


@pytest.mark.parametrize("cmd", [["fly", "--frequency", "12"],
                                 ["tethered", "--frequency", "12", "--speed", "5", "--pitch", "3"],
                                 ["fsi-compare"], ["trim", "--frequency", "12"],
                                 ["sweep", "--frequencies", "11,12"], ["run"]])
@pytest.mark.parametrize("opt", ["--main-wing", "--tail-wing"])
def test_a_missing_design_file_is_one_line_naming_the_option(capsys, cmd, opt, tmp_path):
    assert main(cmd + [opt, str(tmp_path / "nope.toml")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and opt in err and "not found" in err


def test_sweep_key_includes_the_designs(thick_le1):
    from orni_exudyn.parametric.sweep import sweep_key

    base = sweep_key({}, {}, {}, "shooting")
    assert sweep_key({}, {}, {}, "shooting", {"main_design": "main_wing"}) == base
    assert sweep_key({}, {}, {}, "shooting", {"main_design": str(thick_le1)}) != base
    assert sweep_key({}, {}, {}, "shooting", {"tail_design": str(thick_le1)}) != base


@pytest.mark.slow
def test_time_trim_with_a_design_file_records_it(capsys, thick_le1, tmp_path):
    """A short time-marching trim (not converged in 0.6 s, exit 2) still writes trim.json with
    the designs it flew."""
    rc = main(["trim", "--frequency", "12", "--method", "time", "--max-time", "0.6",
               "--main-wing", str(thick_le1), "--out", str(tmp_path / "t"), "--json"])
    assert rc == 2
    t = json.loads((tmp_path / "t" / "trim.json").read_text())
    assert t["designs"]["main_wing"]["content_hash"] == load_design(thick_le1).content_hash()
    assert t["parameters"]["main_design"] == str(thick_le1.resolve())


@pytest.mark.slow
def test_fly_animate_writes_a_gif_of_the_last_cycles(capsys, tmp_path):
    """`fly ... --animate flight.gif` writes a GIF of >= 20 frames (40 by default)."""
    from PIL import Image

    gif = tmp_path / "flight.gif"
    assert main(["fly", "--frequency", "12", "--tail-angle", "30", "--duration", "0.4",
                 "--animate", str(gif)]) == 0
    im = Image.open(gif)
    assert im.n_frames >= 20 and im.size[0] >= 400


@pytest.mark.parametrize("name,match", [("flight.avi", "unknown animation format"),
                                        ("no_such_dir/flight.gif", "does not exist")])
def test_a_bad_animation_file_is_refused_before_flying(capsys, tmp_path, name, match):
    assert main(["fly", "--frequency", "12", "--duration", "5", "--animate",
                 str(tmp_path / name)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--animate" in err and match in err


@pytest.mark.slow
def test_sweep_cli_with_a_design_file_records_it_in_every_point(capsys, thick_le1, tmp_path):
    rc = main(["sweep", "--frequencies", "12", "--method", "time", "--max-time", "0.6",
               "--workers", "1", "--main-wing", str(thick_le1), "--out", str(tmp_path / "s"),
               "--json"])
    assert rc == 2       # not converged in 0.6 s: the point is still saved with its designs
    pts = list((tmp_path / "s" / "points").glob("*.json"))
    assert len(pts) == 1
    d = json.loads(pts[0].read_text())
    assert d["designs"]["main_wing"]["content_hash"] == load_design(thick_le1).content_hash()
