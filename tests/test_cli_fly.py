"""`orni-exudyn fly`: the issue's done-when command, outputs and bad options."""
import csv
import json
import subprocess
import sys

import pytest

from subprocess_env import checkout_env

from orni_exudyn.cli import main

G = 9.81


@pytest.mark.slow
def test_fly_free_fall_summary(capsys, tmp_path):
    code = main(["fly", "--frequency", "12", "--no-aero", "--duration", "1",
                 "--launch-force", "0", "--json", "--out", str(tmp_path)])
    assert code == 0
    s = json.loads(capsys.readouterr().out)
    for k in ("frequency_hz", "duration_s", "dt_s", "steps", "wall_time_s", "initial_position_m",
              "final_position_m", "initial_velocity_mps", "final_velocity_mps", "final_pitch_deg",
              "mean_pitch_deg", "rms_pitch_deg", "p2p_pitch_deg", "mean_speed_mps",
              "mean_climb_rate_mps", "p2p_tail_tip_m", "versions"):
        assert k in s, k
    assert s["duration_s"] == pytest.approx(1.0)
    # free fall of the system centre of mass in vacuum, whatever the flapping
    z0, z1 = s["system_com_initial_m"][2], s["system_com_final_m"][2]
    assert z0 - z1 == pytest.approx(0.5 * G, rel=1e-4)
    x0, x1 = s["system_com_initial_m"][0], s["system_com_final_m"][0]
    assert x1 - x0 == pytest.approx(s["initial_velocity_mps"][0] * 1.0, rel=1e-4)
    with open(tmp_path / "timeseries.csv") as f:
        header = next(csv.reader(f))
    assert header[0] == "time [s]" and "pitch_deg [deg]" in header and "z_m [m]" in header
    run = json.loads((tmp_path / "run.json").read_text())
    assert run["parameters"]["frequency_hz"] == 12.0 and "versions" in run["summary"]
    assert (tmp_path / "flight.png").stat().st_size > 10_000


@pytest.mark.parametrize("argv,match", [
    (["--frequency", "-3"], "frequency"), (["--frequency", "abc"], "number"),
    (["--frequency", "500"], "frequency"), (["--frequency", "12", "--dt", "0"], "dt"),
    (["--frequency", "12", "--duration", "-1"], "duration"),
    (["--frequency", "12", "--dof", "3dof"], "dof"),
    (["--frequency", "12", "--tail-angle", "80"], "--tail-angle"),
    (["--frequency", "12", "--launch-speed", "-1"], "--launch-speed"),
    (["--frequency", "nan"], "finite"),
])
def test_fly_bad_options_exit_2(capsys, argv, match):
    assert main(["fly", "--no-aero"] + argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("orni-exudyn: error:") and len(err.splitlines()) == 1
    assert match in err


@pytest.mark.slow
def test_fly_divergence_reports_and_keeps_data(capsys, tmp_path):
    # in vacuum the vehicle falls below the floor (altitude 0) after ~1.5 s
    code = main(["fly", "--frequency", "12", "--no-aero", "--duration", "3", "--dt", "0.002",
                 "--launch-force", "0", "--out", str(tmp_path), "--json"])
    assert code == 3
    err = capsys.readouterr().err
    assert "below the floor" in err
    rows = (tmp_path / "timeseries.csv").read_text().splitlines()
    assert 600 < len(rows) < 900


@pytest.mark.slow
def test_fly_with_every_default_flies_into_the_neighbourhood_of_the_12hz_orbit():
    """The vehicle's default tail angle (its 12 Hz orbit's delta_e) and the default hand launch:
    10 s of flight stay airborne (exit 0, the whole duration) and the last cycles' mean speed is
    within 15 % of the pinned 12 Hz orbit's (the flight is still settling along the slow speed
    mode, |mu| 0.996 per period, so it is near the orbit, not on it)."""
    from reference_values import VALUES

    p = subprocess.run([sys.executable, "-m", "orni_exudyn.cli", "fly", "--frequency", "12",
                        "--duration", "10", "--json"], capture_output=True, text=True,
                       env=checkout_env(), timeout=900)
    assert p.returncode == 0, p.stderr[-2000:]
    s = json.loads(p.stdout)
    assert s["duration_s"] == pytest.approx(10.0)
    U = VALUES["trim_12Hz_mean_speed_mps"]["value"]
    assert abs(s["mean_speed_mps"] - U) < 0.15 * U
