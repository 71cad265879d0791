"""No stray files: an output path that starts with '-' is refused (a mistyped option once
wrote a folder named --help into the repository), and the tracked tree holds no such path and
no binary artefact outside tests/ and docs/."""
import os
import shutil
import subprocess
from pathlib import Path

import pytest

from orni_exudyn.cli import main

ROOT = Path(__file__).resolve().parents[1]
ARTEFACTS = (".npz", ".npy", ".png", ".gif", ".mp4", ".pkl", ".h5")

DASH_PATHS = [
    (["run", "--out=--help"], "--out"),
    (["fly", "--frequency", "12", "--out=--help"], "--out"),
    (["tethered", "--frequency", "12", "--speed", "5", "--pitch", "3", "--out=-o"], "--out"),
    (["fsi-compare", "--out=-o"], "--out"),
    (["trim", "--frequency", "12", "--out=-o"], "--out"),
    (["sweep", "--frequencies", "11,12", "--out=-o"], "--out"),
    (["export", "tail_wing", "--out=--help"], "--out"),
    (["animate", "some_run", "--out=-a.gif"], "--out"),
    (["modes", "tail_wing", "--plot=-p"], "--plot"),
    (["fly", "--frequency", "12", "--animate=-a.gif"], "--animate"),
    (["fly", "--frequency", "12", "--solution-file=-s.sol"], "--solution-file"),
    (["run", "--out", "--help"], "--out"),          # argparse: "expected one argument"
]


@pytest.mark.parametrize("argv,option", DASH_PATHS, ids=[" ".join(a) for a, _ in DASH_PATHS])
def test_an_output_path_starting_with_a_dash_is_refused(capsys, tmp_path, monkeypatch,
                                                        no_computation, argv, option):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("orni-exudyn: error:"), err
    assert option in lines[0] and "Traceback" not in err
    assert os.listdir(tmp_path) == []        # nothing written, no folder made
    assert no_computation == []


def test_a_dash_name_is_still_possible_as_a_relative_path(capsys, tmp_path, monkeypatch):
    """./-x is a path, not an option: accepted (the message says how to write such a name)."""
    monkeypatch.chdir(tmp_path)
    assert main(["run", "--out=-x"]) == 2
    assert "./-x" in capsys.readouterr().err
    from orni_exudyn.api import out_dir as _out_dir

    assert _out_dir("./-x") == "-x" and (tmp_path / "-x").is_dir()


def _tracked() -> list[str]:
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    p = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, timeout=120)
    if p.returncode != 0:
        pytest.skip("not a git checkout")
    return [f for f in p.stdout.decode("utf-8", "surrogateescape").split("\0") if f]


def test_no_tracked_path_starts_with_a_dash():
    bad = [f for f in _tracked() if any(part.startswith("-") for part in f.split("/"))]
    assert bad == []


def test_no_binary_artefact_is_tracked_outside_tests_and_docs():
    bad = [f for f in _tracked() if f.lower().endswith(ARTEFACTS)
           and not f.startswith(("tests/", "docs/"))]
    assert bad == []
