"""The wing-model cache verifies what it loads: a corrupted, truncated, empty or
altered cache file is rebuilt with one warning line, never used and never a traceback; an
unwritable cache folder is reported once; design names cannot escape the cache folder."""
import numpy as np
import pytest

from orni_exudyn.multibody import wingmodel
from orni_exudyn.cli import main
from orni_exudyn.multibody.wingmodel import reduce_wing


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("ORNI_EXUDYN_CACHE_DIR", str(tmp_path / "cache"))
    wingmodel._WARNED.clear()
    ref = reduce_wing("tail_wing")
    assert ref.info["cache"] == "stored"
    (path,) = (tmp_path / "cache").glob("*.npz")
    return path, ref.frequencies_hz


def _flip(p):
    b = bytearray(p.read_bytes())
    for i in (len(b) // 3, len(b) // 2):
        b[i] ^= 0xFF
    p.write_bytes(bytes(b))


def _altered(p):
    """A valid npz under the same key whose frequencies were doubled (the checksum kept)."""
    z = dict(np.load(p, allow_pickle=False))
    z["omega2"] = z["omega2"] * 4.0
    np.savez(p, **z)


@pytest.mark.parametrize("damage", [
    _flip, lambda p: p.write_bytes(p.read_bytes()[:1000]), lambda p: p.write_bytes(b""),
    _altered], ids=["flipped-bytes", "truncated", "empty", "altered-content"])
def test_a_damaged_cache_file_is_rebuilt_with_one_warning(cache, capsys, damage):
    path, f_ref = cache
    damage(path)
    rw = reduce_wing("tail_wing")
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "corrupt" in err[0] and "rebuilding" in err[0]
    assert rw.info["cache"] == "stored"
    assert np.allclose(rw.frequencies_hz, f_ref, rtol=1e-12)
    assert reduce_wing("tail_wing").info["cache"] == "hit"       # and the file is good again


def test_the_cli_survives_a_damaged_cache(cache, capsys):
    path, f_ref = cache
    path.write_bytes(b"")
    assert main(["modes", "tail_wing", "--json"]) == 0
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err and "corrupt" in captured.err


def test_an_unwritable_cache_folder_is_reported_once(tmp_path, monkeypatch, capsys):
    f = tmp_path / "a_file"
    f.write_text("x")
    monkeypatch.setenv("ORNI_EXUDYN_CACHE_DIR", str(f / "sub"))   # cannot be created
    wingmodel._WARNED.clear()
    a = reduce_wing("tail_wing")
    b = reduce_wing("tail_wing")
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not writable" in err[0]
    assert a.info["cache"].startswith("not stored") and np.allclose(a.frequencies_hz,
                                                                   b.frequencies_hz)


@pytest.mark.parametrize("name,expect", [("../../escaped_name", "_.._escaped_name"),
                                         ("a/b\\c", "a_b_c"), ("..", "design"),
                                         ("main_wing", "main_wing")])
def test_file_names_from_design_names_stay_in_their_folder(name, expect):
    s = wingmodel.safe_file_name(name)
    assert "/" not in s and "\\" not in s and not s.startswith(".")
    assert s == expect
