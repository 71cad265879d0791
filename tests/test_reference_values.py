"""Pinned reference values of short runs (tests/reference_values.py: value, date, tolerance
and its reason). A change that moves one is either a bug or meant, and then regenerated."""
import pytest
from reference_values import check, tethered_short, vacuum_short


@pytest.fixture(scope="module")
def tethered():
    return tethered_short()


@pytest.mark.parametrize("name", ["tethered_0p1s_mean_lift_N", "tethered_0p1s_tip_P1_p2p_m"])
def test_tethered_fsi_run(tethered, name):
    check(name, tethered[name])


def test_vacuum_flight_pitch():
    check("vacuum_0p4s_final_pitch_deg", vacuum_short()["vacuum_0p4s_final_pitch_deg"])
