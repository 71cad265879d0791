"""Settings are declared once (settings.Setting): every setting of every table has a unit
and a description, its default obeys its own rule, an out-of-range value is refused with the
allowed range, and docs/SETTINGS.md is generated from the declarations."""
from pathlib import Path

import pytest

from orni_exudyn.fem.design_schema import REQUIRED
from orni_exudyn.settings import Setting, SettingError
from orni_exudyn.settings_doc import settings_markdown, settings_tables

ALL = [(f"{title}: {name}", st) for title, _w, t in settings_tables() for name, st in t.items()]


def test_the_tables_cover_designs_vehicle_launch_trim_flight_mst_and_tail():
    titles = " ".join(t for t, _w, _t in settings_tables())
    for what in ("Design file", "Vehicle file", "Vehicle settings", "Hand launch", "Flight",
                 "Strip theory", "Tail", "trim", "Shooting", "FE export"):
        assert what in titles, what
    assert len(ALL) > 120


@pytest.mark.parametrize("name,st", ALL, ids=[a for a, _ in ALL])
def test_every_setting_has_a_unit_a_description_and_a_default_within_its_rule(name, st):
    assert isinstance(st, Setting)
    assert st.unit.strip(), name
    assert len(st.description.strip()) >= 8, name
    if st.default is not REQUIRED and st.default is not None:
        st.coerce(st.default, name)   # raises if the declared default breaks its own rule


BOUNDED = [(n, st) for n, st in ALL if st.kind in ("float", "int")
           and (st.lo is not None or st.hi is not None)]


@pytest.mark.parametrize("name,st", BOUNDED[::3], ids=[a for a, _ in BOUNDED[::3]])
def test_an_out_of_range_value_is_refused_with_the_allowed_range(name, st):
    bad = (st.lo - 1.0) if st.lo is not None else (st.hi + 1.0)
    with pytest.raises(SettingError, match=r"out of range \(allowed: "):
        st.coerce(bad, name)


def test_docs_settings_md_is_generated_from_the_declarations():
    doc = Path(__file__).resolve().parents[1] / "docs" / "SETTINGS.md"
    assert doc.read_text().strip() == settings_markdown().strip(), (
        "regenerate: python -m orni_exudyn.settings_doc > docs/SETTINGS.md")
