"""The trim of issue #5 in flight: `orni-exudyn trim --frequency 12 --json` converges to level
flight, and a different hand launch finds the same trim (paper Sec. III.A: the trim is unique
for a given frequency). About 3 min: the two slowest tests of the suite."""
import json
import subprocess
import sys

import pytest

from orni_exudyn.trim import trim

KEYS = ("frequency_hz", "converged", "tail_angle_deg", "mean_speed_mps", "mean_pitch_deg",
        "rms_pitch_deg", "p2p_pitch_deg", "mean_climb_rate_mps", "p2p_tail_tip_m",
        "cycles_simulated", "wall_time_s")


@pytest.fixture(scope="module")
def trim12_cli():
    p = subprocess.run([sys.executable, "-m", "orni_exudyn.cli", "trim", "--frequency", "12",
                        "--json"], capture_output=True, text=True)
    return p


def test_cli_trim_at_12_hz_converges_to_level_flight(trim12_cli):
    p = trim12_cli
    assert p.returncode == 0, p.stderr
    s = json.loads(p.stdout)          # the whole stdout is one JSON object
    for k in KEYS:
        assert k in s
    assert s["converged"] and s["frequency_hz"] == 12.0
    assert abs(s["mean_climb_rate_mps"]) <= 0.01
    c = s["criteria"]
    assert c["ok_level"] and c["ok_bounded"]
    assert abs(c["change_speed"]) <= 0.02 and abs(c["change_pitch"]) <= 0.2
    assert -45 < s["tail_angle_deg"] < 45
    # magnitudes: an 80 g ornithopter flies at a few m/s on a few watts
    assert 1.0 < s["mean_speed_mps"] < 15.0
    assert 0.5 < s["mean_flapping_power_W"] < 30.0


def test_a_different_hand_launch_finds_the_same_trim(trim12_cli):
    a = json.loads(trim12_cli.stdout)
    b, _ = trim(12.0, launch={"launch_force": 1.2, "launch_angle_deg": 35.0,
                              "launch_time": 0.15, "launch_speed": 3.0,
                              "initial_pitch_deg": 10.0}, initial_tail_deg=25.0)
    assert b["converged"], b["reason"]
    # both satisfy |climb| <= 0.01 m/s; with d(climb)/d(delta_e) ~ -0.06 m/s/deg the trim angle
    # is fixed to +-0.17 deg, so two trims may differ by 0.35 deg; speed and pitch then follow
    # within the window tolerances (0.02 m/s, 0.2 deg) plus that spread
    assert b["tail_angle_deg"] == pytest.approx(a["tail_angle_deg"], abs=0.4)
    assert b["mean_speed_mps"] == pytest.approx(a["mean_speed_mps"], abs=0.05)
    assert b["mean_pitch_deg"] == pytest.approx(a["mean_pitch_deg"], abs=0.5)
