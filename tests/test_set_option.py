"""`--set TABLE.KEY=VALUE`: any vehicle setting from the command line, read and checked by the
vehicle file's own declarations, applied over the vehicle file, recorded in the result and
covered by the vehicle's content hash; a flight with it equals the flight of a vehicle file
that states the value."""
import json
import math

import pytest

from orni_exudyn import api
from orni_exudyn.cli import main
from orni_exudyn.errors import InputError
from orni_exudyn.parametric.sweep import sweep_key
from orni_exudyn.vehicle.config import FlightConfig
from orni_exudyn.vehicle.vehicle_file import (VEHICLE_FILE_SCHEMA, load_vehicle, parse_settings,
                                              write_vehicle_file)


def _file_with(tmp_path, key: str, text: str):
    """A copy of the default vehicle file with ``key`` set to ``text`` (a TOML value)."""
    p = write_vehicle_file(tmp_path / "v.vehicle.toml", "v")
    sec, k = key.split(".")
    lines, cur = [], None
    for ln in p.read_text().splitlines():
        if ln.startswith("["):
            cur = ln.strip("[]")
        if cur == sec and ln.split("=")[0].strip() == k:
            ln = f"{k} = {text}"
        lines.append(ln)
    p.write_text("\n".join(lines) + "\n")
    return p


def test_the_issue_examples_are_read_by_their_declarations():
    s = parse_settings(["mst.eta_s=0", "geometry.J1=[0.03,0,0.015]",
                        "fuselage.drag_area=0.001", "vehicle.main_wing=main_wing_flat_strips"])
    assert s == {"mst.eta_s": 0.0, "geometry.J1": [0.03, 0.0, 0.015],
                 "fuselage.drag_area": 0.001, "vehicle.main_wing": "main_wing_flat_strips"}
    assert parse_settings({"mst.eta_s": 0.5}) == {"mst.eta_s": 0.5}   # the API's dict form


@pytest.mark.parametrize("item, named", [
    ("fuselage.drag_area=-1", "fuselage.drag_area"),       # below its declared bound
    ("fuselage.drag=0.1", "fuselage.drag"),                 # no such key
    ("wing.span=0.5", "wing.span"),                         # no such table
    ("mst.eta_s=abc", "mst.eta_s"),                         # not a value
    ("geometry.J1=[0.03,0]", "geometry.J1"),                # 2 of 3 numbers
    ("environment.gravity=true", "environment.gravity"),    # a bool for a number
    ("vehicle.main_wing=no_such_wing", "vehicle.main_wing"),
    ("mst.eta_s", "--set"),                                 # no '='
])
def test_a_bad_setting_is_one_error_naming_it(item, named):
    with pytest.raises(InputError) as e:
        parse_settings([item])
    assert named in str(e.value) and "\n" not in str(e.value)


def test_every_declared_key_can_be_set_to_its_default():
    items = [f"{k}={json.dumps(list(st.default) if isinstance(st.default, tuple) else st.default)}"
             for k, (st, _t) in VEHICLE_FILE_SCHEMA.items() if k != "vehicle.name"]
    v = load_vehicle(None, items)
    assert v.content_hash() == load_vehicle().content_hash()   # the default vehicle again


def test_settings_over_the_file_equal_a_file_with_the_value(tmp_path):
    p = _file_with(tmp_path, "fuselage.drag_area", "0.001")
    by_set = load_vehicle(None, ["fuselage.drag_area=0.001"])
    by_file = load_vehicle(p)
    assert by_set.settings == by_file.settings and by_set.aero_params == by_file.aero_params
    assert by_set.content_hash() == by_file.content_hash() != load_vehicle().content_hash()
    rec = by_set.record()   # recorded with every result (FlightResult.extra["vehicle"])
    assert rec["settings"] == {"fuselage.drag_area": 0.001}
    assert "settings" not in by_file.record()


def test_settings_over_another_vehicle_file(tmp_path):
    p = _file_with(tmp_path, "mst.eta_s", "0.5")
    v = load_vehicle(p, {"fuselage.drag_area": 0.002})
    assert v.aero_params["eta_s"] == 0.5 and v.settings["fuselage_drag_area_m2"] == 0.002


def test_a_flight_config_resolves_and_records_them():
    cfg = FlightConfig(vehicle_settings={"fuselage.drag_area": 0.001, "mst.eta_s": 0.25,
                                         "geometry.J1": [0.03, 0.0, 0.015]}).validated()
    assert cfg.vehicle["fuselage_drag_area_m2"] == 0.001 and cfg.aero_params["eta_s"] == 0.25
    assert cfg.vehicle["J1"] == (0.03, 0.0, 0.015)
    assert cfg.vehicle_record["settings"]["mst.eta_s"] == 0.25
    # an explicit FlightConfig setting still wins over the vehicle's (a trim's tail angle)
    cfg = FlightConfig(vehicle={"tail_angle_deg": 3.0},
                       vehicle_settings={"tail.tail_angle_deg": 5.0}).validated()
    assert cfg.vehicle["tail_angle_deg"] == 3.0


def test_the_sweep_key_covers_the_settings():
    a = sweep_key({}, {}, {}, "shooting", {"vehicle_settings": {"mst.eta_s": 0.5}})
    b = sweep_key({}, {}, {}, "shooting", {"vehicle_settings": {"mst.eta_s": 0.98}})
    assert a != b != sweep_key({}, {}, {}, "shooting")
    assert a == sweep_key({}, {}, {}, "shooting", {"vehicle_settings": {"mst.eta_s": 0.5}})


@pytest.mark.parametrize("argv", [
    ["fly", "--frequency", "12", "--set", "fuselage.drag_area=-1"],
    ["tethered", "--frequency", "12", "--speed", "5", "--pitch", "3", "--set",
     "fuselage.drag_area=-1"],
    ["trim", "--frequency", "12", "--set", "fuselage.drag_area=-1"],
    ["sweep", "--frequencies", "11,12", "--set", "fuselage.drag_area=-1"],
    ["vehicle", "show", "--set", "fuselage.drag_area=-1"],
])
def test_the_cli_refuses_a_bad_setting_in_one_line_before_computing(argv, capsys,
                                                                     no_computation):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--set fuselage.drag_area" in err
    assert "drag_area" in err and "Traceback" not in err and no_computation == []


def test_a_trim_refuses_the_tail_angle_as_a_setting(capsys, no_computation):
    assert main(["trim", "--frequency", "12", "--set", "tail.tail_angle_deg=3"]) == 2
    assert "--set tail.tail_angle_deg" in capsys.readouterr().err


def test_vehicle_show_prints_the_resolved_vehicle(capsys):
    assert main(["vehicle", "show", "--json", "--set", "mst.eta_s=0.5", "--set",
                 "geometry.J1=[0.03,0,0.015]"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["mst"]["eta_s"] == 0.5 and d["geometry"]["J1"] == [0.03, 0.0, 0.015]
    assert d["settings"] == {"mst.eta_s": 0.5, "geometry.J1": [0.03, 0.0, 0.015]}
    assert d["content_hash"] == load_vehicle(None, {"mst.eta_s": 0.5,
                                                   "geometry.J1": [0.03, 0, 0.015]}).content_hash()


@pytest.mark.slow
def test_a_flight_with_a_setting_equals_the_flight_of_a_file_with_it(tmp_path):
    """The issue's check: --set fuselage.drag_area=0.001 equals the vehicle file with that
    value (every number of the summary), and differs from the default (the drag slows it)."""
    p = _file_with(tmp_path, "fuselage.drag_area", "0.001")
    kw = dict(tail_angle_deg=10.0, duration=0.2)
    a = api.fly(12.0, settings=["fuselage.drag_area=0.001"], **kw)
    b = api.fly(12.0, vehicle=str(p), **kw)
    c = api.fly(12.0, **kw)
    skip = {"wall_time_s", "vehicle", "versions"}
    assert {k: v for k, v in a.items() if k not in skip} == \
        {k: v for k, v in b.items() if k not in skip}
    assert a["vehicle"]["content_hash"] == b["vehicle"]["content_hash"]
    assert a["vehicle"]["settings"] == {"fuselage.drag_area": 0.001}
    assert a["final_velocity_mps"][0] < c["final_velocity_mps"][0]   # parasite drag
    assert math.isfinite(a["mean_speed_mps"])
