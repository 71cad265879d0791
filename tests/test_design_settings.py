"""A design's own values set by key (orni_exudyn/fem/design_settings.py): groups by glob, the
schema's checks naming the key, the mass closure exact, the written file the same design."""
import pytest

from orni_exudyn import DesignError, build_fe_model, load_design, mass_properties
from orni_exudyn.fem.design import write_design
from orni_exudyn.fem.design_settings import (NUMERICAL, close_mass, polyline_length,
                                             with_design_settings)


@pytest.fixture(scope="module")
def base():
    return load_design("main_wing")


def _fe_mass(d):
    fe = build_fe_model(d)
    return mass_properties(fe.M, fe.nodes)["mass"]


def test_a_group_key_sets_every_member_and_nothing_else(base):
    d = with_design_settings(base, {"stiffeners.EA*.thickness": 4e-3,
                                    "materials.carbon_strip.E": 150e9, "skin.thickness": 5e-5})
    st = {s["name"]: s for s in d.stiffeners}
    assert st["EA1"]["thickness"] == st["EA2"]["thickness"] == 4e-3
    assert st["CS1"]["thickness"] == 6.5e-3           # not in the group
    assert d.materials["carbon_strip"]["E"] == 150e9 and d.skin["thickness"] == 5e-5
    assert d.content_hash() != base.content_hash()
    # the base is untouched
    assert {s["name"]: s for s in base.stiffeners}["EA1"]["thickness"] == 6.5e-3


@pytest.mark.parametrize("key, value, field", [
    ("stiffeners.EA*.thickness", -1e-3, "stiffeners.EA*.thickness"),  # the schema's bound
    ("stiffeners.XX*.thickness", 1e-3, "stiffeners.XX*.thickness"),   # no such stiffener
    ("stiffeners.EA1.colour", 1, "stiffeners.EA1.colour"),            # no such field
    ("stiffeners.EA1.name", "EA9", "stiffeners.EA1.name"),            # an identity
    ("materials.nylon_main.nu", 0.7, "materials.nylon_main.nu"),
    ("reduction.n_mode", 3, "reduction.n_mode"),
    ("wing.span", 0.3, "wing.span"),
])
def test_bad_keys_and_values_name_the_key(base, key, value, field):
    with pytest.raises(DesignError) as e:
        with_design_settings(base, {key: value})
    assert e.value.field == field


def test_mass_closure_is_exact_and_refuses_a_negative_line_mass(base):
    d = with_design_settings(base, {"skin.nonstructural_mass": 0.010})
    c = close_mass(d, 3.84e-3, ["LE*"], _fe_mass)
    assert _fe_mass(c) == pytest.approx(3.84e-3, rel=1e-9)   # affine in the line mass
    le = [s for s in c.stiffeners if s["name"].startswith("LE")]
    assert le[0]["nonstructural_mass"] == le[1]["nonstructural_mass"] > 0
    assert sum(polyline_length(s["points"]) for s in le) == pytest.approx(0.27)
    with pytest.raises(DesignError) as e:
        close_mass(d, 1.0e-3, ["LE*"], _fe_mass)
    assert e.value.field == "mass_closure"


def test_a_varied_design_written_out_is_the_same_design(base, tmp_path):
    d = with_design_settings(base, {"stiffeners.CS*.width": 0.5e-3}, name="my_wing")
    p = write_design(d, tmp_path / "my_wing.toml")
    e = load_design(str(p))
    assert e.content_hash() == d.content_hash() and e.name == "my_wing"


def test_numerical_keys_are_design_settings():
    """The resolution keys are settable (a convergence study sets them) and listed apart."""
    d = with_design_settings(load_design("tail_wing"), {k: v for k, v in (
        ("reduction.n_modes", 2), ("mesh.size", 0.008))})
    assert d.reduction["n_modes"] == 2 and d.mesh["size"] == 0.008
    assert "reduction.n_modes" in NUMERICAL and "mesh.size" in NUMERICAL
