"""The shooting trim on the coupled vehicle at 12 Hz (default vehicle, cold start).

One CLI run (~1 min on 2 workers): the periodic orbit must be found, be level and periodic when
flown without restarts, carry its Floquet multipliers and stability, and have the magnitudes
of an 80 g ornithopter. Flown 10 periods without restarts, an orbit that is periodic to the
shooting tolerances (per period: 5e-3 m/s, 0.05 deg, 3e-3 m/s of climb rate) can drift by at
most those tolerances accumulated over the periods, sum_k |mu_max|^k, which for the neutral to
weakly unstable 12 Hz orbit (|mu_max| <= 1.03) is <= 11.5 x the tolerances."""
import pytest
import json
import math
import subprocess
import sys

from orni_exudyn.trimming.shooting import shooting_options


@pytest.mark.slow
def test_cli_shooting_trim_finds_a_level_periodic_orbit_with_floquet_multipliers():
    p = subprocess.run([sys.executable, "-m", "orni_exudyn.cli", "trim", "--frequency", "12",
                        "--method", "shooting", "--json"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr[-2000:]
    s = json.loads(p.stdout)
    assert s["method"] == "shooting" and s["converged"] is True
    assert s["residual_norm"] <= 1.0
    mu = s["floquet_multipliers"]
    mu_max = max(math.hypot(*m) for m in mu)
    assert mu_max <= 1.03
    n = s["orbit_drift"]["cycles"]
    acc = sum(mu_max ** k for k in range(n))            # tolerance accumulation over n periods
    o = shooting_options()      # the declared tolerances (the trim object carries none)
    d = s["orbit_drift"]
    assert abs(d["speed_mps"]) <= acc * o["tol_speed_mps"]
    assert abs(d["pitch_deg"]) <= acc * o["tol_pitch_deg"]
    assert abs(d["climb_mps"]) <= acc * o["tol_climb_mps"]
    assert abs(s["mean_climb_rate_mps"]) <= acc * o["tol_climb_mps"]
    assert len(mu) == 4 and all(len(m) == 2 for m in mu)
    assert s["stable"] == all(math.hypot(*m) < 1.0 for m in mu)
    for m in s["floquet_modes"]:
        assert m["label"] and m["modulus"] >= 0
    # complex multipliers come in conjugate pairs
    assert sorted(round(m[1], 9) for m in mu) == sorted(round(-m[1], 9) for m in mu)
    # magnitudes: an 80 g ornithopter flapping 35 deg at 12 Hz (tip speed 7.9 m/s) flies at a
    # few to 15 m/s on a few to 30 W (the bounds of test_trim_flight's flight), a tail angle
    # inside its range
    assert 2.0 < s["mean_speed_mps"] < 15.0
    assert 0.5 < s["mean_flapping_power_W"] < 30.0
    assert -45.0 < s["tail_angle_deg"] < 45.0
    assert "Traceback" not in p.stderr
    # the budget closes: its inertial term is computed from the momenta, not as the remainder
    # (budget.py); the generalized-alpha end-of-window term is ~1e-5 N on an orbit
    b = s["budget"]
    for name in ("gravity", "tail.lift", "tail.drag", "inertial", "left_wing.circulatory",
                 "right_wing.separated"):
        assert name in b["sources"], name
    assert abs(b["sum"]["x_N"]) < 1e-3 and abs(b["sum"]["z_N"]) < 1e-3
    assert abs(b["sum"]["m_Nm"]) < 1e-4
    # the tethered counterpart at the orbit's mean state, and the body-motion share it leaves:
    # the orbit's wing force minus the held wings' (an 80 g vehicle: well under its weight)
    t = b["tethered"]
    assert t["condition"]["speed_mps"] == s["mean_speed_mps"]
    for c in ("x_N", "z_N"):
        assert b["body_motion_share"][c] == pytest.approx(b["wings_on_orbit"][c] - t["wings"][c])
        assert abs(b["body_motion_share"][c]) < 0.5
    # the 12 Hz trim the docs quote, pinned (tests/reference_values.py: tolerances and reasons)
    from reference_values import check

    check("trim_12Hz_tail_angle_deg", s["tail_angle_deg"])
    check("trim_12Hz_mean_speed_mps", s["mean_speed_mps"])
    check("trim_12Hz_mean_pitch_deg", s["mean_pitch_deg"])


@pytest.mark.slow
def test_subspace_multipliers_match_the_fit_and_a_second_trim_finds_the_same_orbit():
    """The default Floquet method ('subspace': 8 central-difference flights of 5 periods)
    against the 16-period fit on the same 12 Hz orbit: the largest |mu| within 0.01 (measured
    2026-12-22: 0.0018; 8 and 16 Hz: 0.006 and 0.0006, docs/MODEL.md); the second trim in the same process (its period map
    rebuilt for the cold start) finds the same orbit to the distance tolerances (5e-3)."""
    import orni_exudyn as o

    a = o.trim(12.0)
    b = o.trim(12.0, floquet="fit")
    assert a["converged"] and b["converged"]
    assert a["floquet_convergence"]["method"] == "subspace"
    mu = lambda s: max(m["modulus"] for m in s["floquet_modes"])  # noqa: E731
    assert abs(mu(a) - mu(b)) < 0.01
    assert abs(a["mean_speed_mps"] - b["mean_speed_mps"]) < 5e-3
    assert abs(a["mean_pitch_deg"] - b["mean_pitch_deg"]) < 5e-3
    # the Floquet flights' periods (all simulated periods less Newton's and the orbit flight's):
    # at most half of the fit's (40 against 128)
    floq = lambda s: s["cycles_simulated"] - s["flights"] - s["window_cycles"]  # noqa: E731
    assert floq(a) <= 0.5 * floq(b)
