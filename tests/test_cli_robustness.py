"""CLI faults: negative numbers as values, --out checked before computing, a
closed stdout pipe. One line on stderr, non-zero exit, no traceback."""
import os
import subprocess
import sys

import pytest

from orni_exudyn.cli import main


@pytest.mark.parametrize("value", ["-1e9", "-1E3", "-.5e-3", "-2.5"])
def test_negative_numbers_are_values_not_options(capsys, value):
    """`--launch-force -1e9` said "expected one argument"; now the value reaches the check."""
    assert main(["fly", "--frequency", "12", "--duration", "0.01", "--launch-force",
                 value]) in (0, 2, 3)
    err = capsys.readouterr().err
    assert "expected one argument" not in err and "Traceback" not in err


CMDS = [["fly", "--frequency", "12", "--duration", "60"],
        ["tethered", "--frequency", "12", "--speed", "5", "--pitch", "3", "--duration", "60"],
        ["fsi-compare"], ["trim", "--frequency", "12"], ["sweep", "--frequencies", "11,12"],
        ["run"]]


@pytest.mark.parametrize("cmd", CMDS, ids=lambda c: c[0])
@pytest.mark.parametrize("kind", ["file", "under-a-file"])
def test_a_bad_out_folder_is_refused_before_computing(capsys, tmp_path, cmd, kind,
                                                      no_computation):
    f = tmp_path / "a_file"
    f.write_text("x")
    out = f if kind == "file" else f / "sub"
    assert main(cmd + ["--out", str(out)]) == 2      # refused before any flight
    assert no_computation == []
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--out" in err and "Traceback" not in err


@pytest.mark.parametrize("argv", [["designs"], ["vehicle", "show", "--json"]],
                         ids=["designs", "vehicle-show-json"])
@pytest.mark.parametrize("buffered", [True, False], ids=["buffered", "unbuffered"])
def test_a_closed_stdout_pipe_ends_quietly(argv, buffered):
    """`orni-exudyn ... | head -1`: the reader has gone; exit 141, no BrokenPipeError. The
    read end of stdout is closed before the CLI starts, so the write always fails: while
    printing (unbuffered stdout) or at the final flush (block-buffered, the usual pipe: this
    once escaped the handler and failed at interpreter shutdown with exit 120)."""
    code = ("import os, sys; r, w = os.pipe(); os.close(r); os.dup2(w, 1); "
            f"from orni_exudyn.cli import main; sys.exit(main({argv!r}))")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}
    if not buffered:
        env["PYTHONUNBUFFERED"] = "1"
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       env=env, timeout=300)   # a hang guard, not a speed limit
    assert p.returncode == 141, (p.returncode, p.stderr)
    assert p.stderr == "", p.stderr       # no "Exception ignored ... BrokenPipeError"


@pytest.mark.parametrize("argv,option,match", [
    (["fly", "--frequency", "12", "--dt", "1e-300"], "--dt", "out of range"),
    (["fly", "--frequency", "12", "--dt", "1e-5", "--duration", "3000"], "--dt", "steps"),
    (["sweep", "--frequencies", "6:inf:1"], "--frequencies", "finite"),
    (["sweep", "--frequencies", "6:14:1e-12"], "--frequencies", "at most 200"),
    (["sweep", "--frequencies", ",".join(str(6 + 0.01 * i) for i in range(300))],
     "--frequencies", "at most 200"),
    (["fly", "--frequency", "100"], "--frequency", "out of range"),
    (["trim", "--frequency", "12", "--method", "time", "--max-time", "1e9"], "--max-time",
     "out of range"),
])
def test_absurd_values_are_refused_at_once_naming_the_option(capsys, argv, option, match,
                                                             no_computation):
    assert main(argv) == 2      # "at once": before any model, mesh or worker is made
    assert no_computation == []
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"option '{option}'" in err and match in err


def _design(tmp_path, old, new, name="bad.toml"):
    from orni_exudyn.fem.design import design_dir

    s = (design_dir() / "main_wing.toml").read_text()
    assert old in s, old
    p = tmp_path / name
    p.write_text(s.replace(old, new, 1))
    return p


@pytest.mark.parametrize("old,new,field,match", [
    ("size = 0.006", "size = 20e-6", "mesh.size", "nodes"),
    ("span = 0.27 ", "span = 1e6 ", "mesh.size", "nodes"),
    ('name = "main_wing"', 'name = "  "', "design.name", "empty"),
    ("points = [[0.0, 0.0], [0.0, 0.15]]", "points = [[0.0, 0.1], [0.0, 0.1]]",
     "stiffeners.LE1.points", "zero length"),
    ("n_strips = 27", "n_strips = 100000", "aero.n_strips", ""),
], ids=["mesh-20um", "span-1e6", "empty-name", "zero-length-stiffener", "n_strips"])
def test_nonsense_designs_are_refused_before_building(capsys, tmp_path, old, new, field, match,
                                                      no_computation):
    p = _design(tmp_path, old, new)
    assert main(["modes", str(p)]) == 2      # before the mesh is generated
    assert no_computation == []
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and field in err and match in err


def test_a_launch_longer_than_a_hand_launch_is_refused(capsys):
    assert main(["fly", "--frequency", "12", "--launch-time", "1e9"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--launch-time" in err


@pytest.mark.parametrize("argv,word", [
    (["trim", "--frequncy", "12"], "'--frequncy' (did you mean --frequency?)"),
    (["fly", "--frequency", "12", "--tail-angel=3"], "'--tail-angel' (did you mean --tail-angle?)"),
    (["sweep", "--frequencies", "8", "--bogus"], "'--bogus'"),
])
def test_an_unknown_option_is_named_before_anything_else(argv, word, capsys):
    """A misspelt option is named (with the nearest known one), not reported as a missing
    required option; one line, exit 2, nothing computed."""
    from orni_exudyn.cli import main

    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"unknown option {word}" in err


def test_an_abbreviated_option_still_works():
    from orni_exudyn.cli import build_parser

    a = build_parser().parse_args(["trim", "--freq", "12"])
    assert a.frequency == 12.0
