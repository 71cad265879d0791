"""The in-flight trim on the coupled vehicle: a search cut short by its flight-time limit
must report that honestly: one JSON object on stdout with
`converged` false and the residuals of every criterion, one line on stderr naming the cause,
exit status 2 (the synthetic-signal tests of the criteria and the secant are in
test_trim_criteria.py)."""
import pytest
import json
import subprocess
import sys

KEYS = ("frequency_hz", "converged", "reason", "tail_angle_deg", "mean_speed_mps",
        "mean_pitch_deg", "rms_pitch_deg", "p2p_pitch_deg", "mean_climb_rate_mps",
        "p2p_tail_tip_m", "cycles_simulated", "criteria", "search", "wall_time_s")


@pytest.mark.slow
def test_cli_trim_that_does_not_settle_reports_not_converged():
    p = subprocess.run([sys.executable, "-m", "orni_exudyn.cli", "trim", "--frequency", "12",
                        "--method", "time", "--max-time", "6", "--json"], capture_output=True, text=True)
    assert p.returncode == 2, p.stderr
    s = json.loads(p.stdout)          # the whole stdout is one JSON object
    for k in KEYS:
        assert k in s, k
    assert s["converged"] is False and s["frequency_hz"] == 12.0
    assert s["simulated_time_s"] <= 6.0 + 1e-9
    c = s["criteria"]
    for k in ("change_speed", "change_pitch", "change_climb", "ok_level", "ok_bounded"):
        assert k in c, k
    # every tail angle tried is logged; the first evaluation waits for the hand launch
    # (trim option launch_settle_s, 20 s), so a 6 s flight has tried none yet
    assert isinstance(s["search"], list) and len(s["search"]) == 0
    lines = p.stderr.strip().splitlines()
    assert lines[-1].startswith("orni-exudyn: error: no trim at 12 Hz:")
    assert "Traceback" not in p.stderr
    # magnitudes of the flight it did fly: an 80 g ornithopter at a few m/s on a few watts
    assert 1.0 < s["mean_speed_mps"] < 15.0
    assert 0.5 < s["mean_flapping_power_W"] < 30.0
