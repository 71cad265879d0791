"""The bad-input corpus: every entry must give a non-zero exit, ONE line on
stderr starting with "orni-exudyn: error:" that names the option or field, no traceback, no
file outside the test's folder, and no computation before the refusal (conftest's
no_computation: no flight model, wing mesh, reduced wing or worker pool is created; a fact,
not a wall-clock limit that a loaded machine breaks)."""
import os

import pytest

from orni_exudyn.cli import main

pytestmark = pytest.mark.usefixtures("no_computation")

BASE = {"fly": ["fly", "--frequency", "12"],
        "tethered": ["tethered", "--frequency", "12", "--speed", "5", "--pitch", "3"],
        "fsi-compare": ["fsi-compare"],
        "trim": ["trim", "--frequency", "12"],
        "sweep": ["sweep", "--frequencies", "11,12"],
        "run": ["run"]}
NUMERIC = {"fly": ["--frequency", "--tail-angle", "--duration", "--dt", "--launch-force",
                   "--launch-angle", "--launch-time", "--launch-speed"],
           "tethered": ["--frequency", "--speed", "--pitch", "--amplitude", "--duration",
                        "--dt"],
           "fsi-compare": ["--frequency", "--pitch", "--speed"],
           "trim": ["--frequency", "--initial-tail", "--max-time", "--launch-force",
                    "--launch-angle", "--launch-time", "--launch-speed", "--initial-pitch"],
           "sweep": ["--max-time", "--launch-force", "--launch-speed", "--initial-pitch"],
           "run": ["--max-time"]}
NOT_A_NUMBER = ["nan", "inf", "-inf", "abc", "1e400", ""]

CASES = []
for cmd, opts in NUMERIC.items():
    for opt in opts:
        for v in NOT_A_NUMBER:
            CASES.append((BASE[cmd] + [opt, v], opt))
RANGE = [
    (["fly", "--frequency", "0"], "--frequency"), (["fly", "--frequency", "41"], "--frequency"),
    (["fly", "--frequency", "12", "--duration", "0"], "--duration"),
    (["fly", "--frequency", "12", "--duration", "1e5"], "--duration"),
    (["fly", "--frequency", "12", "--dt", "0.1"], "--dt"),
    (["fly", "--frequency", "12", "--tail-angle", "-80"], "--tail-angle"),
    (["fly", "--frequency", "12", "--launch-speed", "100"], "--launch-speed"),
    (["fly", "--frequency", "12", "--launch-time", "6"], "--launch-time"),
    (["fly", "--frequency", "12", "--dof", "tethered"], "--dof"),
    (["tethered", "--frequency", "12", "--speed", "0", "--pitch", "3"], "speed"),
    (["tethered", "--frequency", "12", "--speed", "5", "--pitch", "70"], "pitch"),
    (["tethered", "--frequency", "-1", "--speed", "5", "--pitch", "3"], "frequency"),
    (["tethered", "--frequency", "12", "--speed", "5", "--pitch", "3", "--amplitude", "-5"],
     "amplitude"),
    (["fsi-compare", "--frequency", "0"], "frequency"),
    (["fsi-compare", "--frequency", "50"], "frequency"),
    (["trim", "--frequency", "30"], "frequenc"), (["trim", "--frequency", "2"], "frequenc"),
    (["trim", "--frequency", "12", "--initial-tail", "60"], "initial"),
    (["trim", "--frequency", "12", "--max-time", "5"], "--max-time"),
    (["trim", "--frequency", "12", "--workers", "0"], "--workers"),
    (["trim", "--frequency", "12", "--workers", "x"], "--workers"),
    (["trim", "--frequency", "12", "--method", "guess"], "--method"),
    (["sweep", "--frequencies", ""], "--frequencies"),
    (["sweep", "--frequencies", "6:14"], "--frequencies"),
    (["sweep", "--frequencies", "14:6:1"], "--frequencies"),
    (["sweep", "--frequencies", "6:14:0"], "--frequencies"),
    (["sweep", "--frequencies", "6:14:-1"], "--frequencies"),
    (["sweep", "--frequencies", "6:inf:1"], "--frequencies"),
    (["sweep", "--frequencies", "6:14:1e-12"], "--frequencies"),
    (["sweep", "--frequencies", "12,12"], "--frequencies"),
    (["sweep", "--frequencies", "12,abc"], "--frequencies"),
    (["sweep", "--frequencies", "3,12"], "--frequencies"),
    (["sweep", "--frequencies", "11,12", "--workers", "0"], "--workers"),
    (["sweep", "--frequencies", "11,12", "--max-time", "5"], "--max-time"),
    (["run", "--max-time", "5"], "--max-time"),
    (["run", "--method", "x"], "--method"),
    (["modes", "main_wing", "--modes", "0"], "--modes"),
    (["modes", "main_wing", "--modes", "-3"], "--modes"),
    (["modes", "main_wing", "--modes", "2.5"], "--modes"),
    (["modes", "no_such_design"], "design"),
    (["nosuchcommand"], "nosuchcommand"),
    (["fly"], "--frequency"), (["tethered", "--frequency", "12"], "--speed"),
    (["trim"], "--frequency"), (["sweep"], "--frequencies"), (["modes"], "design"),
    (["fly", "--frequency", "12", "--no-such-option"], "--no-such-option"),
    (["export", "tail_wing"], "--out"), (["export", "no_such_design", "--out", "x"], "design"),
    (["export", "tail_wing", "--format", "nastran", "--out", "x"], "--format"),
    (["vehicle"], "action"), (["vehicle", "new"], "file"), (["vehicle", "drive"], "action"),
    (["vehicle", "show", "no_such.vehicle.toml"], "vehicle"),
]
CASES += RANGE


def _run(argv, tmp_path, capsys):
    before = set(os.listdir(tmp_path.parent))
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        rc = main(argv)
    finally:
        os.chdir(cwd)
    err = capsys.readouterr().err.strip()
    assert rc != 0, argv
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("orni-exudyn: error:"), (argv, err)
    assert "Traceback" not in err
    assert set(os.listdir(tmp_path.parent)) == before      # nothing beside the test folder
    return lines[0]


@pytest.mark.parametrize("argv,token", CASES, ids=[" ".join(c[0])[:60] for c in CASES])
def test_bad_option(capsys, tmp_path, argv, token):
    line = _run(argv, tmp_path, capsys)
    assert token in line, line


DESIGN_EDITS = [
    ('thickness = 0.04e-3', 'thickness = -0.04e-3', "skin.thickness"),
    ('size = 0.006', 'size = 0', "mesh.size"),
    ('size = 0.006', 'size = 20e-6', "mesh.size"),
    ('span = 0.27 ', 'span = 1e6 ', "mesh.size"),
    ('n_modes = 12 ', 'n_modes = 0 ', "reduction.n_modes"),
    ('n_strips = 27', 'n_strips = 100000', "aero.n_strips"),
    ('name = "main_wing"', 'name = ""', "design.name"),
    ('[mesh]', '[meshes]', "meshes"),
    ('material = "carbon_LE1"', 'material = "unobtainium"', "material"),
    ('points = [[0.0, 0.0], [0.0, 0.15]]', 'points = [[0.0, 0.1], [0.0, 0.1]]', "LE1"),
    ('points = [[0.0, 0.0], [0.0, 0.15]]', 'points = [[0.0, 0.0], [0.5, 0.15]]', "LE1"),
    ('points = [[0.0, 0.0], [0.0, 0.15]]', 'points = [[0.0, 0.0]]', "LE1"),
    ('n_modes = 12 ', 'n_modes = "many" ', "reduction.n_modes"),
    ('span = 0.27 ', 'span = -0.27 ', "span"),
    ('root_chord = 0.12322', 'root_chord = 0', "root_chord"),
    ('[design]', '[design', "malformed"),
]


@pytest.mark.parametrize("old,new,token", DESIGN_EDITS, ids=[e[2] + ":" + e[1][:20]
                                                              for e in DESIGN_EDITS])
@pytest.mark.parametrize("how", ["modes", "--main-wing"])
def test_bad_design_file(capsys, tmp_path, old, new, token, how):
    from orni_exudyn.fem.design import design_dir

    s = (design_dir() / "main_wing.toml").read_text()
    assert old in s, old
    p = tmp_path / "bad.toml"
    p.write_text(s.replace(old, new, 1))
    argv = (["modes", str(p)] if how == "modes" else
            ["tethered", "--frequency", "12", "--speed", "5", "--pitch", "3", "--main-wing",
             str(p)])
    line = _run(argv, tmp_path, capsys)
    assert token in line, line
    if how == "--main-wing":
        assert "--main-wing" in line


@pytest.mark.parametrize("cmd", list(BASE))
@pytest.mark.parametrize("what", ["missing", "folder", "not-toml"])
@pytest.mark.parametrize("option,suffix", [("--main-wing", ".toml"),
                                           ("--vehicle", ".vehicle.toml")])
def test_bad_design_or_vehicle_path(capsys, tmp_path, cmd, what, option, suffix):
    p = {"missing": tmp_path / f"nope{suffix}", "folder": tmp_path,
         "not-toml": tmp_path / f"x{suffix}"}[what]
    if what == "not-toml":
        p.write_text("this is = = not toml")
    line = _run(BASE[cmd] + [option, str(p)], tmp_path, capsys)
    assert option in line


def test_the_corpus_is_at_least_150_entries():
    n = len(CASES) + 2 * len(DESIGN_EDITS) + 6 * len(BASE)
    assert n >= 150, n
