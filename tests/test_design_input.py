"""Bad input: one clear error naming the cause and the field (API and CLI, exit status 2)."""
import subprocess
import sys

import pytest

from orni_exudyn import DesignError, InputError, load_design, reduce_wing
from orni_exudyn.cli import main
from orni_exudyn.fem.design import validate


def _err(raw, match):
    with pytest.raises(DesignError, match=match):
        validate(raw)


def test_defaults_load():
    for name in ("main_wing", "tail_wing"):
        d = load_design(name)
        assert d.name == name
        assert d.calibrations, "every calibration of a shipped design is declared"


def test_unknown_design_name():
    with pytest.raises(DesignError, match="unknown design 'no_such_wing'"):
        load_design("no_such_wing")


def test_missing_and_unreadable_file(tmp_path):
    with pytest.raises(DesignError, match="file not found"):
        load_design(tmp_path / "missing.toml")
    bad = tmp_path / "binary.toml"
    bad.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(DesignError, match="cannot read|malformed"):
        load_design(bad)


def test_malformed_toml(tmp_path):
    p = tmp_path / "broken.toml"
    p.write_text("[design\nname = 'x'\n")
    with pytest.raises(DesignError, match="malformed TOML"):
        load_design(p)


def test_unknown_key(raw_design):
    raw = raw_design("tail_wing")
    raw["skin"]["thicknes"] = 1e-4
    _err(raw, r"field 'skin\.thicknes': unknown key")


def test_unknown_section(raw_design):
    raw = raw_design("tail_wing")
    raw["skins"] = {}
    _err(raw, "field 'skins': unknown section")


def test_unknown_material(raw_design):
    raw = raw_design("tail_wing")
    raw["stiffeners"][0]["material"] = "unobtainium"
    _err(raw, r"stiffeners\.STIF1\.material.*unknown material 'unobtainium'")


@pytest.mark.parametrize("path,value,field", [
    (("skin", "thickness"), 0.0, r"skin\.thickness"),
    (("skin", "thickness"), -1e-5, r"skin\.thickness"),
    (("materials", "carbon_STIF", "E"), -3e11, r"materials\.carbon_STIF\.E"),
    (("materials", "nylon_tail", "rho"), 0.0, r"materials\.nylon_tail\.rho"),
    (("materials", "nylon_tail", "nu"), 0.7, r"materials\.nylon_tail\.nu"),
    (("mesh", "size"), 0.0, r"mesh\.size"),
    (("planform", "span"), -0.1, r"planform\.span"),
])
def test_non_physical_values(raw_design, path, value, field):
    raw = raw_design("tail_wing")
    t = raw
    for k in path[:-1]:
        t = t[k]
    t[path[-1]] = value
    _err(raw, field + r".*out of range \(allowed: ")   # the message states the range


def test_wrong_type(raw_design):
    raw = raw_design("tail_wing")
    raw["skin"]["thickness"] = "thin"
    _err(raw, r"skin\.thickness.*expected float")


def test_stiffener_thickness_non_positive(raw_design):
    raw = raw_design("main_wing")
    raw["stiffeners"][0]["thickness"] = 0.0
    _err(raw, r"stiffeners\[0\]\.thickness")


def test_stiffener_outside_planform(raw_design):
    raw = raw_design("main_wing")
    raw["stiffeners"][2]["points"][1] = [-0.2, 0.14]  # behind the trailing edge
    _err(raw, r"stiffeners\.EA1\.points\[1\].*outside the planform")


def test_empty_interface_set(raw_design):
    raw = raw_design("main_wing")
    # an oblique segment (not along a station, so no node is forced onto it), thinner than
    # the mesh: inside the wing but between nodes
    raw["interfaces"][1] = {"name": "J2", "segment": [[-0.0601, 0.0503], [-0.0611, 0.0517]],
                            "tolerance": 1e-6}
    d = validate(raw)
    with pytest.raises(DesignError, match=r"interfaces\.J2.*selects no mesh node"):
        reduce_wing(d, use_cache=False)


def test_no_interfaces(raw_design):
    raw = raw_design("tail_wing")
    raw["interfaces"] = []
    _err(raw, "interfaces")


def test_mesh_too_coarse_for_modes(raw_design):
    raw = raw_design("tail_wing")
    raw["mesh"]["size"] = 0.05
    d = validate(raw)
    with pytest.raises(DesignError, match=r"mesh\.size.*too coarse"):
        reduce_wing(d, n_modes=30, use_cache=False)


def test_modes_non_positive_or_beyond_model():
    with pytest.raises(InputError, match="modes"):
        reduce_wing("tail_wing", n_modes=0)
    with pytest.raises(InputError, match="modes"):
        reduce_wing("tail_wing", n_modes=-3)
    with pytest.raises((InputError, DesignError), match="modes|too coarse"):
        reduce_wing("tail_wing", n_modes=100000)


@pytest.mark.parametrize("argv,match", [
    (["modes", "no_such_wing"], "unknown design"),
    (["modes", "tail_wing", "--modes", "0"], "positive integer"),
    (["modes", "tail_wing", "--modes", "abc"], "positive integer"),
    (["modes", "tail_wing", "--modes", "100000"], "modes|too coarse"),
    (["modes", "/nonexistent/wing.toml"], "file not found"),
    (["fly-to-the-moon"], "invalid choice"),
])
def test_cli_bad_input_exit_2_one_line(capsys, argv, match):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("orni-exudyn: error:")
    assert len(err.splitlines()) == 1
    assert __import__("re").search(match, err)


@pytest.mark.slow
def test_cli_no_traceback_subprocess(tmp_path):
    p = tmp_path / "w.toml"
    p.write_text("[design]\nname = 'w'\n")
    r = subprocess.run([sys.executable, "-m", "orni_exudyn.cli", "modes", str(p)],
                       capture_output=True, text=True)
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    assert "missing required section" in r.stderr


@pytest.mark.parametrize("name", ["main_wing", "main_wing_flat_strips", "tail_wing"])
def test_written_design_file_loads_to_the_same_content(name, tmp_path):
    """fem.design.write_design: a complete design file whose load has the same content hash
    (so a varied design is a file a user can fly and a cache key that names it)."""
    from orni_exudyn.fem.design import load_design, write_design

    d = load_design(name)
    p = write_design(d.with_overrides(reduction={"n_modes": 7}), tmp_path / "w.toml", "a copy")
    e = load_design(str(p))
    assert e.reduction["n_modes"] == 7
    assert e.content_hash() == d.with_overrides(reduction={"n_modes": 7}).content_hash()


def test_every_error_of_a_design_file_is_reported_at_once(tmp_path):
    """An unknown key in [mesh] and a text where [reduction] wants a count: one error naming
    both sections' fields."""
    import re

    from orni_exudyn.errors import DesignError
    from orni_exudyn.fem.design import design_dir, load_design

    s = (design_dir() / "main_wing.toml").read_text().replace("[mesh]", "[mesh]\nbogus_key = 1", 1)
    s = re.sub(r"(\[reduction\]\n(?:.*\n)*?n_modes = )\d+", r'\1"many"', s, count=1)
    p = tmp_path / "bad.toml"
    p.write_text(s)
    with pytest.raises(DesignError) as e:
        load_design(str(p))
    assert [f for f, _ in e.value.pairs] == ["mesh.bogus_key", "reduction.n_modes"]
    assert "(and 1 more" in str(e.value) and "\n" not in str(e.value)
