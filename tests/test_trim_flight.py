"""The in-flight trim of issue #5 on the coupled vehicle.

With the default main wing of issue #9 (reading B) and the paper's strip kinematics, the
default vehicle has no flapping-locked trim that the in-flight search can verify: a slow,
phugoid-period oscillation persists at 8, 12 and 16 Hz (README "Trim and the paper"), so a
full search runs its 60 s of flight (5 min) and reports *not converged*. Here the search runs
with a short flight-time limit and must report that honestly: one JSON object on stdout with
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
    assert len(s["search"]) >= 1            # every tail angle tried is logged
    lines = p.stderr.strip().splitlines()
    assert lines[-1].startswith("orni-exudyn: error: no trim at 12 Hz:")
    assert "Traceback" not in p.stderr
    # magnitudes of the flight it did fly: an 80 g ornithopter at a few m/s on a few watts
    assert 1.0 < s["mean_speed_mps"] < 15.0
    assert 0.5 < s["mean_flapping_power_W"] < 30.0
