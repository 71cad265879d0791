"""Vehicle files (vehicle_file.py): the shipped default is the vehicle every flight reads, a
user's file changes the flight, explicit settings override it, results and sweep keys carry
its content hash, and bad files get one line naming the key."""
from __future__ import annotations

import dataclasses
import json
import tomllib
from pathlib import Path

import pytest

from orni_exudyn import cli
from orni_exudyn.aero.mst import MSTParams
from orni_exudyn.aero.tail import TailParams
from orni_exudyn.multibody.flight import FlightConfig
from orni_exudyn.vehicle.parameters import VEHICLE_SETTINGS
from orni_exudyn.vehicle.vehicle_file import (VEHICLE_FILE_SCHEMA, default_vehicle_path, load_vehicle,
                                      settings_table_markdown, write_vehicle_file)


def test_the_shipped_vehicle_states_every_key_at_its_declared_default():
    raw = tomllib.loads(default_vehicle_path().read_text())
    flat = {f"{s}.{k}": v for s, t in raw.items() for k, v in t.items()}
    assert set(flat) == set(VEHICLE_FILE_SCHEMA)
    for key, (st, _target) in VEHICLE_FILE_SCHEMA.items():
        default, unit, desc = st.default, st.unit, st.description
        assert unit and desc, key
        if key not in ("vehicle.name", "vehicle.description"):
            d = list(default) if isinstance(default, tuple) else default
            assert flat[key] == d, key


def test_the_default_vehicle_is_the_declared_vehicle():
    v = load_vehicle()
    assert v.settings == {k: d.default for k, d in VEHICLE_SETTINGS.items()}
    mst = {f.name: f.default for f in dataclasses.fields(MSTParams)}
    assert v.aero_params == {k: mst[k] for k in v.aero_params}
    assert set(v.aero_params) == set(mst) - {"aspect_ratio"}   # AR follows from the planform
    tail = {f.name: f.default for f in dataclasses.fields(TailParams)}
    assert v.tail_params == tail
    assert (v.main_wing, v.tail_wing) == ("main_wing", "tail_wing")


def _cfg(**kw):
    return dataclasses.asdict(FlightConfig(**kw).validated())


def test_naming_the_default_vehicle_changes_nothing():
    a, b = _cfg(vehicle_file=str(default_vehicle_path())), _cfg()
    assert a.pop("vehicle_file") and not b.pop("vehicle_file")
    assert a == b


def _vehicle(tmp_path, name="my", **edits) -> Path:
    p = write_vehicle_file(tmp_path / f"{name}.vehicle.toml", name)
    t = p.read_text()
    for key, value in edits.items():
        sec, k = key.split("__")
        lines = t.splitlines()
        i0 = lines.index(f"[{sec}]")
        j = next(i for i in range(i0, len(lines)) if lines[i].startswith(f"{k} ="))
        lines[j] = f"{k} = {json.dumps(value)}"
        t = "\n".join(lines) + "\n"
    p.write_text(t)
    return p


def test_a_vehicle_file_sets_the_flight_and_explicit_settings_override_it(tmp_path):
    p = _vehicle(tmp_path, flapping__kappa_amplitude_deg=30.0, environment__air_density=1.1,
                 tail_aero__cd0=0.03)
    c = _cfg(vehicle_file=str(p))
    assert c["vehicle"]["kappa_amplitude_deg"] == 30.0
    assert c["aero_params"]["rho"] == c["tail_params"]["rho"] == 1.1   # one air density
    assert c["tail_params"]["cd0"] == 0.03
    c2 = _cfg(vehicle_file=str(p), vehicle={"kappa_amplitude_deg": 20.0},
              tail_params={"cd0": 0.01})
    assert c2["vehicle"]["kappa_amplitude_deg"] == 20.0 and c2["tail_params"]["cd0"] == 0.01


def test_a_design_path_is_relative_to_the_vehicle_file(tmp_path):
    import shutil

    from orni_exudyn.fem.design import design_dir

    (tmp_path / "wings").mkdir()
    shutil.copy(design_dir() / "main_wing.toml", tmp_path / "wings" / "mine.toml")
    p = _vehicle(tmp_path, vehicle__main_wing="wings/mine.toml")
    v = load_vehicle(p)
    assert Path(v.main_wing) == (tmp_path / "wings" / "mine.toml").resolve()
    assert _cfg(vehicle_file=str(p))["main_design"] == v.main_wing
    assert _cfg(vehicle_file=str(p), main_design="main_wing")["main_design"] == "main_wing"


def test_the_content_hash_follows_the_content_not_the_path(tmp_path):
    a = load_vehicle(_vehicle(tmp_path, "a"))
    (tmp_path / "b").mkdir()
    b = load_vehicle(_vehicle(tmp_path / "b", "a"))
    assert a.content_hash() == b.content_hash() == load_vehicle().content_hash()  # names aside
    c = load_vehicle(_vehicle(tmp_path, "a", fuselage__drag_area=1e-4))
    assert c.content_hash() != a.content_hash()


def test_the_sweep_key_includes_the_vehicle(tmp_path):
    from orni_exudyn.parametric.sweep import sweep_key

    p0 = _vehicle(tmp_path, "v0")
    p1 = _vehicle(tmp_path, "v1", structure__structural_damping=5e-4)
    k = lambda p: sweep_key({}, {}, {}, "shooting", {"vehicle_file": str(p)})  # noqa: E731
    assert k(p0) == sweep_key({}, {}, {}, "shooting", None)   # the default vehicle's content
    assert k(p1) != k(p0)


@pytest.mark.slow
def test_a_vehicle_file_changes_a_tethered_flight_and_the_result_records_it(tmp_path, capsys):
    p = _vehicle(tmp_path, flapping__kappa_amplitude_deg=25.0)
    out = {}
    for name, extra in (("default", []), ("mine", ["--vehicle", str(p)])):
        assert cli.main(["tethered", "--frequency", "12", "--speed", "5.4", "--pitch", "3.21",
                         "--duration", "0.06", "--json", "--out", str(tmp_path / name)]
                        + extra) == 0
        out[name] = json.loads(capsys.readouterr().out)
    assert out["mine"]["amplitude_deg"] == 25.0 and out["default"]["amplitude_deg"] == 35.0
    assert out["mine"]["p2p_lift_N"] < out["default"]["p2p_lift_N"]  # smaller stroke
    run = json.loads((tmp_path / "mine" / "run.json").read_text())
    rec = run["summary"]["vehicle"]
    assert rec["content_hash"] == load_vehicle(p).content_hash() and rec["source"] == str(p)


BAD = [  # (file text edit, field named, words)
    ({"fuselage__mass": -1.0}, "fuselage.mass", "out of range (allowed: value > 0 kg)"),
    ({"geometry__J1": [0.05, 0.0]}, "geometry.J1", "expected 3 finite numbers"),
    ({"flapping__kappa_amplitude_deg": "35"}, "flapping.kappa_amplitude_deg", "expected a number"),
    ({"mst__eta_s": -0.5}, "mst.eta_s", ">= 0"),
    ({"mst__friction": "transitional"}, "mst.friction", "laminar"),
    ({"environment__air_density": 0.0}, "environment.air_density", "> 0"),
    ({"tail_aero__oswald": 1.5}, "tail_aero.oswald", "allowed: 0 < value <= 1"),
    ({"vehicle__main_wing": "no_such_wing.toml"}, "vehicle.main_wing", "not found"),
    ({"vehicle__name": ""}, "vehicle.name", "missing"),
]


@pytest.mark.parametrize("edit,field,words", BAD, ids=[b[1] for b in BAD])
def test_a_bad_vehicle_file_gets_one_line_naming_the_key(edit, field, words, tmp_path, capsys):
    p = _vehicle(tmp_path, **edit)
    for argv in (["vehicle", "show", str(p)],
                 ["tethered", "--vehicle", str(p), "--frequency", "12", "--speed", "5",
                  "--pitch", "3"]):
        assert cli.main(argv) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and "Traceback" not in err, err
        assert f"field '{field}'" in err and words in err, err


@pytest.mark.parametrize("text,field", [
    ("[vehicle]\nname = 'x'\n[wings]\nmain = 'main_wing'\n", "wings"),
    ("[vehicle]\nname = 'x'\n[fuselage]\nmas = 0.07\n", "fuselage.mas"),
    ("[vehicle\nname = 'x'\n", "malformed TOML"),
])
def test_unknown_sections_keys_and_bad_toml(text, field, tmp_path, capsys):
    p = tmp_path / "bad.vehicle.toml"
    p.write_text(text)
    assert cli.main(["vehicle", "show", str(p)]) == 2
    err = capsys.readouterr().err
    assert field in err and len(err.strip().splitlines()) == 1, err


def test_vehicle_new_writes_the_default_and_refuses_to_overwrite(tmp_path, capsys):
    p = tmp_path / "x.vehicle.toml"
    assert cli.main(["vehicle", "new", str(p)]) == 0
    assert load_vehicle(p).settings == load_vehicle().settings
    assert cli.main(["vehicle", "new", str(p)]) == 2
    assert "not overwritten" in capsys.readouterr().err


def test_the_readme_settings_table_is_generated_from_the_schema():
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    assert settings_table_markdown() in readme


def test_every_error_of_a_vehicle_file_is_reported_at_once(tmp_path):
    """A misspelt key and a wrong type: one error naming both (the first as its field)."""
    from orni_exudyn.errors import DesignError
    from orni_exudyn.vehicle.vehicle_file import load_vehicle

    p = tmp_path / "bad.vehicle.toml"
    p.write_text('[tail]\ntail_angel_deg = 3\n[fuselage]\nmass = "heavy"\n')
    with pytest.raises(DesignError) as e:
        load_vehicle(p)
    assert e.value.field == "tail.tail_angel_deg" and "(and 1 more" in str(e.value)
    assert [f for f, _ in e.value.pairs] == ["tail.tail_angel_deg", "fuselage.mass"]
    assert "\n" not in str(e.value)
