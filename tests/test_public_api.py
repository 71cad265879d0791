"""The public Python API matches the CLI: the same functions, the same defaults, the same
objects (the CLI prints what the API returns)."""
from __future__ import annotations

import argparse
import inspect

import pytest

import orni_exudyn as o
from orni_exudyn import api
from orni_exudyn.cli import build_parser


def _subparser(name: str) -> argparse.ArgumentParser:
    p = build_parser()
    sub = next(a for a in p._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices[name]


def _default(cmd: str, dest: str):
    return next(a.default for a in _subparser(cmd)._actions if a.dest == dest)


def test_the_package_exports_the_flight_commands():
    for name in ("fly", "tethered", "fsi_compare", "trim", "sweep", "load_vehicle"):
        assert callable(getattr(o, name)) and name in o.__all__
        assert getattr(o, name) is getattr(api, name)


@pytest.mark.parametrize("cmd, fn", [("trim", api.trim), ("sweep", api.sweep)])
def test_trim_and_sweep_default_to_the_cli_method_and_workers(cmd, fn):
    sig = inspect.signature(fn).parameters
    assert sig["method"].default == _default(cmd, "method") == "shooting"
    assert sig["workers"].default == _default(cmd, "workers")


def test_fly_defaults_are_the_cli_defaults():
    sig = inspect.signature(api.fly).parameters
    assert sig["tail_angle_deg"].default == _default("fly", "tail_angle")
    assert sig["duration"].default == _default("fly", "duration")
    assert sig["dof"].default == _default("fly", "dof")


def test_the_cli_floquet_choices_are_the_declared_ones():
    """The CLI lists the Floquet methods without importing the trim (no Exudyn for `modes`):
    its list is the declaration's."""
    from orni_exudyn.cli import FLOQUET_METHODS
    from orni_exudyn.trimming.shooting import SHOOTING_SETTINGS

    assert set(FLOQUET_METHODS) == set(SHOOTING_SETTINGS["floquet_method"].choices)


def test_the_internal_sweep_defaults_to_shooting_too():
    from orni_exudyn.parametric.sweep import sweep

    assert inspect.signature(sweep).parameters["method"].default == "shooting"


@pytest.mark.parametrize("call, field", [
    (lambda: api.fly(12.0, dof="3dof"), "dof"),
    (lambda: api.fly(0.0), "frequency_hz"),
    (lambda: api.trim(12.0, method="newton"), "method"),
    (lambda: api.trim(12.0, max_time_s=10.0), "max_time_s"),
    (lambda: api.trim(12.0, floquet="eigen"), "floquet"),
    (lambda: api.trim(12.0, method="time", floquet="fit"), "floquet"),
    (lambda: api.sweep([12.0], vehicle="/nonexistent.vehicle.toml"), "vehicle"),
    (lambda: api.tethered(12.0, 10.0, 0.0, main_wing="no_such_wing"), "main_wing"),
    (lambda: api.tethered(12.0, -1.0, 0.0), "speed_mps"),
    (lambda: api.tethered(12.0, 10.0, 70.0), "pitch_deg"),
    (lambda: api.tethered(12.0, 10.0, 0.0, amplitude_deg=90.0), "amplitude_deg"),
    (lambda: api.screen(12.0, neighbour_hz=9.0), "neighbour_hz"),
])
def test_bad_arguments_name_the_argument_before_computing(call, field, no_computation):
    with pytest.raises(o.InputError) as e:
        call()
    assert e.value.field == field
    assert no_computation == []


def test_load_vehicle_is_the_shipped_vehicle_by_default():
    v = o.load_vehicle()
    assert v.main_wing and v.tail_wing and len(v.content_hash()) >= 16
