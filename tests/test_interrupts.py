"""Ctrl-C (SIGINT) never falsifies a result: an interrupted sweep saves none of
the interrupted points and a rerun retries them; an interrupted trim says so."""
import json
import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")

#: a hang guard only (a loaded machine may be slow; nothing here asserts a speed)
HANG_S = 900


class _Run:
    """The CLI in a subprocess (its own session: Ctrl-C reaches the whole process group), its
    stdout and stderr read line by line as they come, so a test can wait for a line the
    program prints (a progress line: the flight is being solved) instead of sleeping."""

    def __init__(self, args, cwd):
        self.p = subprocess.Popen([sys.executable, "-m", "orni_exudyn.cli", *args], cwd=cwd,
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                  bufsize=1, start_new_session=True)
        self.out, self.err = [], []
        self._closed = 0                      # pipes read to the end
        self._cond = threading.Condition()
        self._threads = [threading.Thread(target=self._read, args=(f, lines), daemon=True)
                         for f, lines in ((self.p.stdout, self.out), (self.p.stderr, self.err))]
        for t in self._threads:
            t.start()

    def _read(self, f, lines):
        for line in f:
            with self._cond:
                lines.append(line)
                self._cond.notify_all()
        with self._cond:
            self._closed += 1
            self._cond.notify_all()

    def wait_for_stderr(self, *patterns):
        """Until every regex has matched a stderr line; fails if the program ends (its pipes
        close) first."""
        todo = [re.compile(pt) for pt in patterns]

        def seen():
            return all(any(pt.search(ln) for ln in self.err) for pt in todo)

        with self._cond:
            ok = self._cond.wait_for(lambda: seen() or self._closed == 2, HANG_S)
            if not seen():
                pytest.fail(f"no stderr line matching {patterns} (exit {self.p.poll()}, "
                            f"{'hang guard' if not ok else 'ended'}): {''.join(self.err)}")

    def finish(self, sig=None):
        """Send ``sig`` to the process group (SIGINT: the terminal's Ctrl-C), wait for the
        end; (exit status, stdout, stderr)."""
        if sig is not None:
            os.killpg(self.p.pid, sig)
        self.p.wait(timeout=HANG_S)
        for t in self._threads:
            t.join(timeout=HANG_S)
        return self.p.returncode, "".join(self.out), "".join(self.err)


def _progress(f_hz):
    """The flight's progress line on stderr ("  12 Hz: t =   0.001 / 40 s (...), wall ...")."""
    return rf"^\s*{f_hz:g} Hz: t = "


@pytest.mark.slow
def test_an_interrupted_sweep_saves_nothing_and_a_rerun_retries(tmp_path):
    out = tmp_path / "sweep"
    args = ["sweep", "--frequencies", "11,12", "--method", "time", "--workers", "2",
            "--out", str(out)]
    run = _Run(args + ["--max-time", "40"], tmp_path)
    run.wait_for_stderr(_progress(11), _progress(12))   # both points are being flown
    rc, _, err = run.finish(signal.SIGINT)
    assert rc != 0 and "Traceback" not in err
    saved = list((out / "points").glob("*.json")) if (out / "points").exists() else []
    assert saved == []                       # no interrupted point kept as a result
    p = subprocess.run([sys.executable, "-m", "orni_exudyn.cli", *args, "--max-time", "0.6",
                        "--json"], cwd=tmp_path, capture_output=True, text=True, timeout=HANG_S)
    pts = sorted((out / "points").glob("f_*.json"))
    assert len(pts) == 2                     # both retried and saved now
    for f in pts:
        t = json.loads(f.read_text())["trim"]
        assert "interrupt" not in str(t.get("reason", "")).lower()
        assert "KeyboardInterrupt" not in json.dumps(t)
    assert p.returncode == 2                 # 0.6 s: honestly not converged


@pytest.mark.slow
def test_an_interrupted_trim_is_reported_as_interrupted(tmp_path):
    run = _Run(["trim", "--frequency", "12", "--method", "time", "--max-time", "40", "--out",
                str(tmp_path / "t")], tmp_path)
    run.wait_for_stderr(_progress(12))                  # the trim flight is being solved
    rc, _, err = run.finish(signal.SIGINT)
    assert rc == 130 and "interrupted" in err
    assert "Newton" not in err and "Traceback" not in err
    assert not (tmp_path / "t" / "trim.json").exists()


@pytest.mark.slow
def test_a_killed_fly_run_leaves_its_data_up_to_the_last_checkpoint(tmp_path):
    """kill -9 of `fly --out`: run.json (status running, the parameters) exists from the
    start and the time series up to the last checkpoint is complete and readable."""
    import csv

    out = tmp_path / "run"
    proc = _Run(["fly", "--frequency", "12", "--tail-angle", "16.2", "--duration", "60",
              "--out", str(out)], tmp_path)
    deadline = time.monotonic() + HANG_S
    while not _checkpointed(out / "run.json"):   # the first checkpoint is complete
        assert proc.p.poll() is None, "".join(proc.err)
        assert time.monotonic() < deadline, "hang guard"
        time.sleep(0.05)
    proc.finish(signal.SIGKILL)
    run = json.loads((out / "run.json").read_text())
    assert run["parameters"]["frequency_hz"] == 12.0 and run["parameters"]["duration"] == 60.0
    st = run["summary"]["status"]
    assert st["running"] is True and st["partial"] is True and st["ok"] is None
    rows = list(csv.reader(open(out / "timeseries.csv")))
    assert rows[0][0] == "time [s]" and len(rows) > 100
    t = [float(r[0]) for r in rows[1:]]
    assert t[-1] == pytest.approx(st["t_end_s"]) and t[-1] >= 0.45


def _checkpointed(p: Path) -> bool:
    """run.json holds a checkpoint (it is written after the time series of the checkpoint;
    both atomically)."""
    try:
        st = json.loads(p.read_text())["summary"]["status"]
    except (OSError, ValueError, KeyError):
        return False
    return bool(st.get("partial"))
