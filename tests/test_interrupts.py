"""Ctrl-C (SIGINT) never falsifies a result (issue #13): an interrupted sweep saves none of
the interrupted points and a rerun retries them; an interrupted trim says so."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")


def _start(args, cwd):
    return subprocess.Popen([sys.executable, "-m", "orni_exudyn.cli", *args], cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


def _interrupt_after(p, seconds):
    time.sleep(seconds)
    os.killpg(p.pid, signal.SIGINT)      # the terminal's Ctrl-C reaches the whole group
    out, err = p.communicate(timeout=120)
    return p.returncode, out, err


@pytest.mark.slow
def test_an_interrupted_sweep_saves_nothing_and_a_rerun_retries(tmp_path):
    out = tmp_path / "sweep"
    args = ["sweep", "--frequencies", "11,12", "--method", "time", "--workers", "2",
            "--out", str(out)]
    rc, _, err = _interrupt_after(_start(args + ["--max-time", "40"], tmp_path), 12.0)
    assert rc != 0 and "Traceback" not in err
    saved = list((out / "points").glob("*.json")) if (out / "points").exists() else []
    assert saved == []                       # no interrupted point kept as a result
    p = subprocess.run([sys.executable, "-m", "orni_exudyn.cli", *args, "--max-time", "0.6",
                        "--json"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    pts = sorted((out / "points").glob("f_*.json"))
    assert len(pts) == 2                     # both retried and saved now
    for f in pts:
        t = json.loads(f.read_text())["trim"]
        assert "interrupt" not in str(t.get("reason", "")).lower()
        assert "KeyboardInterrupt" not in json.dumps(t)
    assert p.returncode == 2                 # 0.6 s: honestly not converged


@pytest.mark.slow
def test_an_interrupted_trim_is_reported_as_interrupted(tmp_path):
    rc, _, err = _interrupt_after(_start(["trim", "--frequency", "12", "--method", "time",
                                          "--max-time", "40", "--out", str(tmp_path / "t")],
                                         tmp_path), 8.0)
    assert rc == 130 and "interrupted" in err
    assert "Newton" not in err and "Traceback" not in err
    assert not (tmp_path / "t" / "trim.json").exists()


@pytest.mark.slow
def test_a_killed_fly_run_leaves_its_data_up_to_the_last_checkpoint(tmp_path):
    """kill -9 of `fly --out`: run.json (status running, the parameters) exists from the
    start and the time series up to the last checkpoint is complete and readable."""
    import csv

    out = tmp_path / "run"
    p = _start(["fly", "--frequency", "12", "--tail-angle", "16.2", "--duration", "60",
                "--out", str(out)], tmp_path)
    deadline = time.time() + 90
    while time.time() < deadline and not (out / "timeseries.csv").exists():
        time.sleep(0.5)
    time.sleep(1.0)
    p.kill()
    p.communicate(timeout=30)
    run = json.loads((out / "run.json").read_text())
    assert run["parameters"]["frequency_hz"] == 12.0 and run["parameters"]["duration"] == 60.0
    st = run["summary"]["status"]
    assert st["running"] is True and st["partial"] is True and st["ok"] is None
    rows = list(csv.reader(open(out / "timeseries.csv")))
    assert rows[0][0] == "time [s]" and len(rows) > 100
    t = [float(r[0]) for r in rows[1:]]
    assert t[-1] == pytest.approx(st["t_end_s"]) and t[-1] >= 0.45
