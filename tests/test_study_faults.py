"""Faults of a study (issue "Faults on the cluster"): a second writer on the same --out is
refused while the first runs, a stale lock is taken over; a truncated, edited or foreign point
file is moved aside with one warning and recomputed to the undisturbed row; an --out that
cannot be written is refused before any flight; a disk that fills during the run stops it with
one line and keeps the finished points. The trims are the formula trims of test_study.py."""
import errno
import json
import os
import socket
import time
from pathlib import Path

import pytest

from orni_exudyn.cli import main
from orni_exudyn.errors import InputError
from orni_exudyn.io import run_lock as rl
from orni_exudyn.parametric import study as st
from orni_exudyn.trimming import shooting

from test_study import PLAN, _plan, _run


def _points(out: Path) -> list:
    return sorted(out.glob("grid/*/points/f_*.json"))


def test_a_second_writer_is_refused_naming_the_first_and_a_stale_lock_is_taken_over(
        tmp_path, monkeypatch, capsys):
    out = tmp_path / "out"
    with rl.RunLock(out, "study first.toml"):
        with pytest.raises(rl.FolderInUse) as e:
            _run(_plan(tmp_path, PLAN), out, monkeypatch, [])
        msg = str(e.value)
        assert "study first.toml" in msg and f"process {os.getpid()}" in msg
        assert socket.gethostname() in msg and "\n" not in msg
        assert _points(out) == []                        # refused before any trim
        # the CLI: one line, exit 2
        assert main(["study", str(_plan(tmp_path, PLAN)), "--out", str(out)]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and "in use by another run" in err
    assert not (out / rl.LOCK_NAME).exists()             # released at the end
    # a dead owner's lock (a pid of this host that does not exist): taken over, said so
    (out / rl.LOCK_NAME).write_text(json.dumps({
        "pid": 2 ** 22 + 12345, "host": socket.gethostname(), "command": "study old.toml",
        "started": time.time(), "heartbeat": time.time()}))
    r = _run(_plan(tmp_path, PLAN), out, monkeypatch, [])
    assert len(r["rows"]) == 6
    assert "taking over the stale lock" in capsys.readouterr().err
    # another host's lock without a heartbeat for longer than STALE_S: taken over
    (out / rl.LOCK_NAME).write_text(json.dumps({
        "pid": 1, "host": "elsewhere", "command": "study x.toml", "started": 0,
        "heartbeat": time.time() - rl.STALE_S - 5}))
    _run(_plan(tmp_path, PLAN), out, monkeypatch, [])
    assert "no heartbeat for" in capsys.readouterr().err
    # another host's live lock (a fresh heartbeat): refused
    (out / rl.LOCK_NAME).write_text(json.dumps({
        "pid": 1, "host": "elsewhere", "command": "study x.toml", "started": 0,
        "heartbeat": time.time()}))
    with pytest.raises(rl.FolderInUse):
        _run(_plan(tmp_path, PLAN), out, monkeypatch, [])


def test_the_heartbeat_keeps_the_lock_fresh(tmp_path):
    lk = rl.RunLock(tmp_path, "x", heartbeat_s=0.05)
    with lk:
        first = json.loads((tmp_path / rl.LOCK_NAME).read_text())["heartbeat"]
        time.sleep(0.3)
        later = json.loads((tmp_path / rl.LOCK_NAME).read_text())["heartbeat"]
        assert later > first
    assert not (tmp_path / rl.LOCK_NAME).exists()


@pytest.mark.parametrize("damage", ["truncate", "edit", "foreign"])
def test_a_damaged_point_file_is_moved_aside_and_recomputed(tmp_path, monkeypatch, capsys,
                                                           damage):
    out, calls = tmp_path / "out", []
    p = _plan(tmp_path, PLAN)
    ref = _run(p, out, monkeypatch, calls)["rows"]
    f = next(x for x in _points(out) if x.name == "f_012.000.json")
    text = f.read_text()
    if damage == "truncate":                 # cut short, as by a full disk
        f.write_text(text[: len(text) // 2])
    elif damage == "edit":                   # a number changed by hand
        d = json.loads(text)
        d["trim"]["mean_speed_mps"] += 1.0
        f.write_text(json.dumps(d))
    else:                                    # a complete point of another vehicle/settings
        d = json.loads(text)
        d["sweep_key"] = "0" * 16
        d.pop("checksum")
        from orni_exudyn.parametric.sweep import write_point
        write_point(f, d)
    capsys.readouterr()
    calls.clear()
    r = _run(p, out, monkeypatch, calls)
    err = capsys.readouterr().err
    assert err.count("warning: point file") == 1 and str(f) in err
    assert f.with_name(f.name + ".rejected").exists()
    assert [c[0] for c in calls] == [12.0]             # that point only, recomputed
    assert json.dumps(r["rows"]) == json.dumps(ref)
    calls.clear()
    _run(p, out, monkeypatch, calls)                   # and then resumed without a warning
    assert calls == [] and "warning" not in capsys.readouterr().err


def test_an_out_that_cannot_be_written_is_refused_before_any_flight(tmp_path, capsys,
                                                                    monkeypatch):
    monkeypatch.setattr(shooting, "shooting_trim", lambda *a, **k: pytest.fail("computed"))
    plan = _plan(tmp_path, PLAN)
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    assert main(["study", str(plan), "--out", str(blocker / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--out" in err and "a_file" in err
    if os.geteuid() != 0:                     # root writes into read-only folders
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o555)
        try:
            assert main(["study", str(plan), "--out", str(ro)]) == 2
            err = capsys.readouterr().err.strip()
            assert len(err.splitlines()) == 1 and "--out" in err
        finally:
            ro.chmod(0o755)


def test_a_disk_that_fills_stops_the_run_with_one_line_and_keeps_the_finished_points(
        tmp_path, monkeypatch, capsys):
    """Fault injection: the third point file's write fails with ENOSPC."""
    from orni_exudyn.parametric import sweep as sw

    out, calls = tmp_path / "out", []
    plan = _plan(tmp_path, PLAN)
    real, n = sw.write_point, {"n": 0}

    def full(path, payload):
        n["n"] += 1
        if n["n"] == 3:
            tmp = Path(path).with_name(f".{Path(path).name}.{os.getpid()}.tmp")
            tmp.write_text("{")              # the partial temporary file of a full disk
            tmp.unlink()
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(tmp))
        return real(path, payload)

    monkeypatch.setattr(st, "write_point", full)
    monkeypatch.setattr(sw, "write_point", full)
    with pytest.raises(InputError) as e:
        _run(plan, out, monkeypatch, calls)
    assert "No space left on device" in str(e.value) and "\n" not in str(e.value)
    kept = _points(out)
    assert len(kept) == 2 and not list(out.glob("grid/*/points/.*tmp"))
    for k in kept:                            # complete, readable points
        assert json.loads(k.read_text())["trim"]["converged"]
    assert not (out / rl.LOCK_NAME).exists()
    monkeypatch.setattr(st, "write_point", real)
    monkeypatch.setattr(sw, "write_point", real)
    calls.clear()
    r = _run(plan, out, monkeypatch, calls)   # the rerun finishes the rest
    assert len(r["rows"]) == 6 and r["loaded"] == 2 and len(calls) == 4


@pytest.mark.slow
def test_the_driver_keeps_a_rows_worth_of_each_finished_point(tmp_path, monkeypatch):
    """Memory stays flat: a finished point's trim object (here with a 0.6 MB log of its own) is
    on disk and the driver keeps its row, so six points per grid point peak no higher than
    three plus the points in flight; keeping them would add six logs (tracemalloc; the test
    fails with the slimming switched off)."""
    import tracemalloc
    from concurrent.futures import ThreadPoolExecutor

    from test_study import _fake_shooting

    n = 20_000
    one_log = n * (24 + 8)              # bytes: a float object and its list slot

    def fake(calls):
        inner = _fake_shooting(calls)

        def shooting_trim(f, **kw):
            s, res, orbit = inner(f, **kw)
            s["log"] = [float(i) for i in range(n)]
            return s, res, orbit
        return shooting_trim

    def peak(freqs, out):
        text = PLAN.replace("frequencies = [11.0, 12.0, 13.0]", f"frequencies = {freqs}")
        plan = st.load_plan(_plan(tmp_path, text, f"{out}.toml"))
        monkeypatch.setattr(shooting, "shooting_trim", fake([]))
        tracemalloc.start()
        with ThreadPoolExecutor(2) as ex:
            st.run_study(plan, tmp_path / out, workers=2, executor=ex)
        p = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        return p

    peak("[11.0, 12.0, 13.0]", "warm")  # first imports and caches, not the study's own
    p3 = peak("[11.0, 12.0, 13.0]", "three")
    p6 = peak("[10.0, 11.0, 12.0, 13.0, 14.0, 15.0]", "six")
    assert p6 - p3 < 2 * one_log, (p3, p6, one_log)     # kept: 6 more logs (2 grid points)
