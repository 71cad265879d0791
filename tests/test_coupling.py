"""Loose FSI coupling: load paths, FSI switch, rigid wings, aerodynamic divergence, CLI."""
import json
import math

import numpy as np
import pytest

from orni_exudyn.cli import main
from orni_exudyn.multibody.flight import FlightConfig, FlightModel


def tethered(**kw):
    base = dict(frequency_hz=0.0, duration=0.05, dt=5e-4, dof="tethered", tether_pitch_deg=5.0,
                tether_speed=5.0, vehicle={"gravity": 0.0, "tail_angle_deg": 0.0})
    base.update(kw)
    m = FlightModel(FlightConfig(**base))
    return m, m.run()


@pytest.mark.slow
def test_fast_load_path_equals_per_node_path():
    """Reference-node force/torque + modal loads are the exact generalized forces of the nodal
    forces: with the wing frames at rest (steady wing, fuselage held) both paths give the same
    motion to solver precision."""
    _, a = tethered(load_path="fast")
    _, b = tethered(load_path="nodal")
    for k in ("tip_P1_left_dz_m", "q_left_1", "q_left_2", "q_right_3", "tail_tip_dz_m"):
        scale = np.abs(a[k]).max()
        assert scale > 0
        assert np.abs(a[k] - b[k]).max() < 1e-6 * scale, k


def test_fsi_off_is_vacuum_motion():
    """FSI off: the air loads are computed (and recorded) but not applied, so the structure moves
    exactly as without aerodynamics."""
    kw = dict(frequency_hz=12.0, duration=0.1)
    _, off = tethered(fsi=False, **kw)
    _, vac = tethered(aero=False, **kw)
    assert np.array_equal(off["tip_P1_left_dz_m"], vac["tip_P1_left_dz_m"])
    assert "aero_lift_N" in off.series and "aero_lift_N" not in vac.series
    assert np.abs(off["aero_lift_N"]).max() > 0.01


def test_steady_wing_lift_is_finite_wing_theory():
    """Steady tethered wing at 5 m/s and 5 deg: the total lift of the two main wings (rigid)
    equals the finite-wing thin-airfoil lift 2 pi AR/(AR+2) alpha q S of the strips (+ tail, at
    delta_e 0 and without its elastic incidence, which tail_loads does not see)."""
    m, r = tethered(rigid=True, duration=0.1, tail_params={"elastic_flow": False})
    from orni_exudyn.aero.strips import build_strips
    from orni_exudyn.aero.tail import tail_loads

    s = build_strips(m.main)
    q = 0.5 * 1.225 * 5.0 ** 2
    ar = m.aero.mst.aspect_ratio
    a = math.radians(5.0)
    # DeLaurier's steady normal force (note T2) with V = U cos(theta)... per strip, summed x2
    N = 2 * (q * 2 * math.pi * ar / (ar + 2) * a * (s.chord * s.width)).sum()
    tl = tail_loads(5.0, 0.0, 0.0, a, 0.0, 0.0, m.aero.tail_lx, m.aero.tail_p)
    lift = r["aero_lift_N"][-1]
    assert lift == pytest.approx(N * math.cos(a) + tl["F_xz"][1], rel=0.03)


def test_rigid_wings_have_no_elastic_motion():
    _, r = tethered(rigid=True, frequency_hz=12.0, duration=0.05)
    assert np.abs(r["q_left_1"]).max() < 1e-10
    assert np.abs(r["tip_P1_left_dz_m"]).max() < 1e-10


@pytest.mark.parametrize("which", ["main", "tail"])
def test_rigid_wings_freezes_one_part_and_leaves_the_other_elastic(which):
    """rigid_wings switches one flexibility off: the frozen part's modes stay at zero, the
    other's tip moves (flexible: 0.1-1 mm within 0.05 s of flapping)."""
    _, r = tethered(rigid=True, rigid_wings=which, frequency_hz=12.0, duration=0.05)
    tips = {"main": ("q_left_1", "tip_P1_left_dz_m"), "tail": ("q_tail_1", "tail_tip_dz_m")}
    other = "tail" if which == "main" else "main"
    assert np.abs(r[tips[which][0]]).max() < 1e-10
    assert np.abs(r[tips[which][1]]).max() < 1e-10
    assert np.abs(r[tips[other][1]]).max() > 1e-5


@pytest.mark.parametrize("kernel", ["numpy", "numba"])
def test_aero_nan_stops_with_cause(monkeypatch, kernel):
    """A NaN reaching the strip loads (here: in the modal rates from step 21 on) stops the run
    with that cause and the time, with either kernel."""
    import orni_exudyn.multibody.coupling as cp
    from orni_exudyn.aero import numba_available

    if kernel == "numba" and not numba_available():
        pytest.skip("numba (extra [fast]) not installed")
    real = cp.AeroCoupling.kernel_state

    def bad(self, model, t):
        s = real(self, model, t)
        if bad.n > 20:
            s.qd_W = s.qd_W * np.nan
        bad.n += 1
        return s

    bad.n = 0
    monkeypatch.setattr(cp.AeroCoupling, "kernel_state", bad)
    m, r = tethered(frequency_hz=12.0, duration=0.1, coupling_kernel=kernel)
    assert not r.status["ok"]
    assert "NaN" in r.status["reason"] and "t =" in r.status["reason"]
    assert len(r.t) < 30


@pytest.mark.parametrize("argv,match", [
    (["--frequency", "12", "--speed", "-5", "--pitch", "5"], "speed"),
    (["--frequency", "12", "--speed", "5", "--pitch", "95"], "pitch"),
    (["--frequency", "-1", "--speed", "5", "--pitch", "5"], "frequency"),
    (["--frequency", "nan", "--speed", "5", "--pitch", "5"], "finite"),
    (["--frequency", "12", "--speed", "5", "--pitch", "5", "--amplitude", "120"], "amplitude"),
])
def test_tethered_bad_input(capsys, argv, match):
    assert main(["tethered"] + argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("orni-exudyn: error:") and len(err.splitlines()) == 1 and match in err


def test_tethered_steady_json(capsys):
    assert main(["tethered", "--frequency", "0", "--speed", "5", "--pitch", "5", "--duration",
                 "0.1", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    for k in ("mean_lift_N", "mean_thrust_N", "mean_flapping_power_W",
              "mean_pitching_moment_cg_Nm"):
        assert k in s
    assert 0.1 < s["mean_lift_N"] < 1.0          # ~0.3 N: a few tenths of the 0.78 N weight
    assert s["mean_flapping_power_W"] == pytest.approx(0.0, abs=1e-9)  # no flapping


def test_diverging_coupled_solution_is_reported():
    """With a light structural damping (beta = 1e-4 s, a quarter of the default) and no skin
    air damping the loosely coupled steady wing diverges at 30 m/s (measured 2026-12-22: at
    t = 0.020 s; with the skin's air damping it stays bounded over the 0.3 s; docs/MODEL.md,
    coupling stability): the run must stop with that cause instead of returning garbage."""
    from orni_exudyn.multibody.flight import FlightConfig, FlightModel

    r = FlightModel(FlightConfig(frequency_hz=0.0, duration=0.3, dof="tethered",
                                 tether_speed=30.0, tether_pitch_deg=3.0,
                                 vehicle={"gravity": 0.0, "structural_damping": 1e-4,
                                          "skin_air_damping_speed": 0.0})).run()
    assert not r.status["ok"]
    assert "diverged" in r.status["reason"] or "NaN" in r.status["reason"]
    assert r.t[-1] < 0.3


@pytest.mark.slow
def test_drive_power_balances_air_power():
    """Tethered, periodic flapping: over whole cycles the drive's mean power equals the mean
    power absorbed by the air (MST dP) plus the small structural dissipation (beta = 1e-4 s)
    and the O(dt) work of the one-step load lag: within 10 %."""
    _, r = tethered(frequency_hz=12.0, duration=0.85, tether_speed=5.0)
    w = r.window_last_cycles(6)
    P_drive = r["flapping_power_W"][w].mean()
    P_air = r["aero_aero_power_W"][w].mean()
    assert P_drive > 0 and P_air > 0
    assert P_drive == pytest.approx(P_air, rel=0.10)
    assert P_drive >= P_air * 0.99   # dissipation makes the drive supply a little more


def test_fuselage_parasite_drag_is_half_rho_cds_v_squared():
    """The optional parasite drag (vehicle setting fuselage_drag_area_m2) acts at the CG against
    its velocity: tethered at 8 m/s it is 1/2 rho C_D S U^2 and lowers the net x-force by just
    that (the wings see the same flow: the fuselage is held)."""
    from orni_exudyn.multibody.flight import FlightConfig, FlightModel

    out = {}
    for cds in (0.0, 0.01):
        r = FlightModel(FlightConfig(frequency_hz=0.0, duration=0.1, dof="tethered",
                                     tether_speed=8.0, tether_pitch_deg=4.0,
                                     vehicle={"gravity": 0.0,
                                              "fuselage_drag_area_m2": cds})).run()
        out[cds] = r
    D = 0.5 * 1.225 * 0.01 * 8.0 ** 2
    np.testing.assert_allclose(out[0.01]["aero_fuselage_drag_N"][5:], D, rtol=1e-9)
    assert np.all(out[0.0]["aero_fuselage_drag_N"] == 0.0)
    dx = out[0.01]["aero_thrust_N"] - out[0.0]["aero_thrust_N"]
    np.testing.assert_allclose(dx[5:], -D, rtol=1e-9)


@pytest.mark.slow
def test_fsi_compare_json_reports_twist_amplitudes_and_speed(capsys):
    """`fsi-compare --frequency 12 --pitch 3.21 --json`: twist amplitudes with and
    without the air loads (most-twisting strip, first harmonic) and the inflow speed beside the
    phases. With the default wing (elastic axis on EA1-2) the air loads leave the twist
    amplitude of the most-twisting strip unchanged (measured x0.99; the paper: "the same
    value"); the flat-strip wing, with the axis on the leading edge, x5. The bound 1.5
    separates the two readings."""
    assert main(["fsi-compare", "--frequency", "12", "--pitch", "3.21", "--speed", "11.7",
                 "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    for k in ("twist_amplitude_deg_fsi_on", "twist_amplitude_deg_fsi_off", "speed_mps",
              "bending_phase_deg_fsi_on", "twist_phase_deg_fsi_off", "max_twist_strip"):
        assert k in s, k
    assert s["speed_mps"] == 11.7 and s["speed_source"] == "given"
    assert len(s["twist_amplitude_deg_per_strip_fsi_on"]) == 27
    k = s["max_twist_strip"] - 1
    assert s["twist_amplitude_deg_fsi_on"] == pytest.approx(
        s["twist_amplitude_deg_per_strip_fsi_on"][k])
    ratio = s["twist_amplitude_deg_fsi_on"] / s["twist_amplitude_deg_fsi_off"]
    assert 1.0 / 1.5 < ratio < 1.5


@pytest.mark.slow
def test_fsi_compare_out_writes_figs_5_and_6(capsys, tmp_path):
    """Fig. 5 draws the nodal air forces from the coupling's loaded nodes (a refactor of the
    coupling broke it once without a test noticing)."""
    assert main(["fsi-compare", "--out", str(tmp_path), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    names = sorted(p.name for p in tmp_path.iterdir())
    assert "fig5_fsi_deformed_wing.png" in names and "fig6_fsi_time_histories.png" in names
    assert len(s["files"]) == 3


def test_strip_camber_is_a_declared_switch_that_changes_the_loads():
    """FlightConfig.strip_camber (a declared switch, no hidden knob): off, every strip takes the
    MST's alpha0 instead of its deformed camber; the flight runs and the mean lift moves."""
    from orni_exudyn.multibody.tunnel import tethered, tethered_summary

    on = tethered_summary(*tethered(12.0, 5.4, 3.21, duration=0.06))
    off = tethered_summary(*tethered(12.0, 5.4, 3.21, duration=0.06, strip_camber=False))
    assert off["mean_lift_N"] != on["mean_lift_N"]
    assert abs(off["mean_lift_N"] - on["mean_lift_N"]) < 0.5 * abs(on["p2p_lift_N"])
