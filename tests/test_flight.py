"""Flight model in vacuum: free fall of the system centre of mass, momentum, symmetry,
imposed flapping, tethered attitude, tail command, launch impulse, power, divergence stops."""
import math

import numpy as np
import pytest

import exudyn.itemInterface as eii

from orni_exudyn import InputError
from orni_exudyn.multibody.flight import FlightConfig, FlightModel

G = 9.81


def fly(**kw):
    kw.setdefault("frequency_hz", 12.0)
    kw.setdefault("duration", 0.4)
    kw.setdefault("aero", False)
    # these tests check the integrator's conservation and dt^2 convergence: Newton is set tight
    # (1e-8, not the default 1e-5) so that its residual is far below the time-step error
    kw.setdefault("newton_tolerance", 1e-8)
    launch = kw.pop("launch", {"launch_force": 0.0})
    return FlightModel(FlightConfig(launch=launch, **kw)).run()


@pytest.fixture(scope="module")
def free_fall_runs():
    return {dt: fly(dt=dt, dof="6dof") for dt in (2e-3, 1e-3)}


def _com_error(r):
    t, c = r.t, r.system_com
    v0 = r.linear_momentum[0] / r.extra["total_mass_kg"]
    ref = c[0] + np.outer(t, v0) + np.outer(0.5 * t * t, [0, 0, -G])
    return np.abs(c - ref).max()


def test_system_com_free_fall_converges_second_order(free_fall_runs):
    """Whatever the flapping, the vehicle's centre of mass falls exactly like a point mass
    (no external force but gravity). Generalized-alpha with the rotating FFRF coordinates
    conserves this to O(dt^2): 1 ms gives ~1e-5 m over 0.4 s of flapping with 0.1 m tip
    motion, and halving dt divides the error by ~4."""
    e2, e1 = _com_error(free_fall_runs[2e-3]), _com_error(free_fall_runs[1e-3])
    assert e1 < 2e-5
    assert e2 / e1 > 3.0
    r = free_fall_runs[1e-3]
    fall = r.system_com[0, 2] - r.system_com[-1, 2]
    assert fall == pytest.approx(0.5 * G * r.t[-1] ** 2, rel=1e-4)


@pytest.mark.slow
def test_linear_momentum_conserved_without_gravity():
    r1 = fly(dt=1e-3, dof="6dof", vehicle={"gravity": 0.0})
    r2 = fly(dt=5e-4, dof="6dof", vehicle={"gravity": 0.0})
    M = r1.extra["total_mass_kg"]
    d1 = np.abs(r1.linear_momentum - r1.linear_momentum[0]).max() / M
    d2 = np.abs(r2.linear_momentum - r2.linear_momentum[0]).max() / M
    # O(dt^2) to zero; relative to the ~0.3 m/s momentum velocity of the flapping wings
    assert d1 < 1e-3 and d1 / d2 > 3.0


def test_longitudinal_free_fall_same_as_6dof(free_fall_runs):
    r = fly(dt=1e-3, dof="longitudinal")
    assert np.allclose(r.system_com, free_fall_runs[1e-3].system_com, atol=1e-9)


def test_symmetric_vehicle_stays_symmetric_in_6dof(free_fall_runs):
    r = free_fall_runs[1e-3]
    assert np.abs(r["y_m"]).max() < 1e-9
    # Newton stops at a relative residual of 1e-8, so round-off asymmetry of that order is
    # integrated: 1e-4 deg is 5 orders below the pitch oscillation caused by flapping
    assert np.abs(r["roll_deg"]).max() < 1e-4
    assert np.abs(r["yaw_deg"]).max() < 1e-4
    assert np.allclose(r["tip_P1_left_dz_m"], r["tip_P1_right_dz_m"], atol=1e-7)


def test_flapping_angle_tracks_kappa(free_fall_runs):
    r = free_fall_runs[1e-3]
    assert np.abs(r["kappa_left_deg"] - r["kappa_cmd_deg"]).max() < 1e-5
    assert np.abs(r["kappa_right_deg"] - r["kappa_cmd_deg"]).max() < 1e-5
    assert r["kappa_cmd_deg"][0] == pytest.approx(10.0)


def test_tethered_mode_holds_attitude_and_speed():
    r = fly(dof="tethered", tether_pitch_deg=3.21, tether_speed=5.0)
    assert np.abs(r["pitch_deg"] - 3.21).max() < 1e-6
    assert np.abs(r["x_m"] - r["x_m"][0] - 5.0 * r.t).max() < 1e-9
    assert np.abs(r["z_m"] - r["z_m"][0]).max() < 1e-9


def test_tail_angle_changed_during_run():
    cfg = FlightConfig(frequency_hz=12.0, duration=0.3, aero=False, dof="tethered",
                       vehicle={"tail_angle_deg": 0.0})
    m = FlightModel(cfg)
    m.load_hooks.append(lambda mdl, t: mdl.set_tail_angle(4.0, t) if abs(t - 0.1) < 1e-9 else None)
    r = m.run()
    assert r["tail_angle_deg"][0] == pytest.approx(0.0, abs=1e-9)
    assert r["tail_angle_deg"][-1] == pytest.approx(4.0, abs=1e-6)
    assert np.abs(r["tail_angle_deg"] - r["tail_angle_cmd_deg"]).max() < 1e-5


def test_launch_impulse():
    """Without gravity the launch force changes the linear momentum by F * T."""
    F, T = 0.8, 0.1
    r = fly(duration=0.2, dof="6dof", vehicle={"gravity": 0.0},
            launch={"launch_force": F, "launch_angle_deg": 30.0, "launch_time": T})
    dP = r.linear_momentum[-1] - r.linear_momentum[0]
    a = math.radians(30.0)
    assert np.allclose(dP, [F * T * math.cos(a), 0.0, F * T * math.sin(a)], atol=2e-3 * F * T)


def test_flapping_power_is_rate_of_work():
    """Slow flapping against gravity, fuselage held: the drive work between the lowest and the
    highest wing position equals the potential-energy gain of the two main wings."""
    f = 1.0  # quasi-static: the lowest wing mode is 12.9 Hz
    cfg = FlightConfig(frequency_hz=f, duration=1.4, dt=2e-3, aero=False, dof="tethered",
                       vehicle={"ramp_time": 0.25})
    m = FlightModel(cfg)
    r = m.run()
    t = r.t
    ph = np.array([m.flap.phase(x) for x in t])
    # after the ramp, kappa is lowest at phase n + 3/4 and highest at n + 1/4
    ta = t[np.argmin(np.abs(ph - 0.75))]
    tb = t[np.argmin(np.abs(ph - 1.25))]
    w = (t >= ta) & (t <= tb)
    W = np.trapezoid(r["flapping_power_W"][w], t[w])
    # turning points within a time step: kinetic energy ~ I kappa_dot^2 / 2 < 1e-7 J
    assert abs(m.flap.kappa_dot(ta)) < 0.05 and abs(m.flap.kappa_dot(tb)) < 0.05
    mw = m.main.mass
    # wing COM height: J1 + rot_x(kappa) com, both wings the same height change
    from orni_exudyn.vehicle.parameters import rot_x

    def zc(k):
        return (rot_x(k) @ m.main.com)[2]

    dPE = 2 * mw * G * (zc(m.flap.kappa(tb)) - zc(m.flap.kappa(ta)))
    assert dPE > 0
    assert W == pytest.approx(dPE, rel=0.02)


def test_floor_stops_run_and_keeps_data(tmp_path):
    r = fly(duration=2.0, dt=2e-3, launch={"launch_force": 0.0, "initial_altitude": 1.0})
    assert not r.status["ok"]
    assert "below the floor" in r.status["reason"]
    assert 0.4 < r.status["stop_time_s"] < 0.5   # sqrt(2 * 1 m / g) = 0.45 s
    files = r.write(tmp_path)
    assert all(__import__("os").path.getsize(f) > 0 for f in files)
    assert r.t[-1] < 0.5


def test_pitch_beyond_90_stops_run():
    cfg = FlightConfig(frequency_hz=12.0, duration=1.0, dt=2e-3, aero=False, dof="longitudinal",
                       launch={"launch_force": 0.0}, vehicle={"gravity": 0.0})
    m = FlightModel(cfg)
    mk = m.mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=m.nFus))
    m.mbs.AddLoad(eii.LoadTorqueVector(markerNumber=mk, loadVector=[0, -0.05, 0]))
    m.mbs.Assemble()
    r = m.run()
    assert not r.status["ok"] and "pitch" in r.status["reason"]
    # the check reads the state at each step's start (the preStep), so the run stops in the
    # step after the one that crossed 90 deg: at most two steps' rotation beyond it
    step_deg = abs(r["pitch_rate_deg_s"][-1]) * cfg.dt
    assert 90.0 < abs(r["pitch_deg"][-1]) <= 90.0 + 2.0 * step_deg


def test_error_in_per_step_hook_stops_cleanly():
    cfg = FlightConfig(frequency_hz=12.0, duration=0.1, aero=False)
    m = FlightModel(cfg)

    def bad(mdl, t):
        if t > 0.05:
            raise ValueError("aero produced NaN")

    m.load_hooks.append(bad)
    r = m.run()
    assert not r.status["ok"] and "aero produced NaN" in r.status["reason"]
    assert 0.04 < r.t[-1] < 0.06


def test_non_finite_fuselage_state_stops_the_run():
    """The per-step check of the fuselage state: a NaN or an infinity in its position or
    rotation stops the run with that cause (the check is a scalar test on Python floats)."""
    for bad in (float("nan"), float("inf")):
        m = FlightModel(FlightConfig(frequency_hz=12.0, duration=0.01, aero=False))
        real = m.mbs.GetNodeOutput

        class Spoilt:
            def __getattr__(self, k):
                return getattr(m.mbs, k)

            def GetNodeOutput(self, n, kind):
                v = np.array(real(n, kind), float)
                v.flat[-1] = bad
                return v

        assert m._pre_step(Spoilt(), 0.0005) is False
        assert "NaN or infinity in the fuselage state" in m.stop_reason
    m = FlightModel(FlightConfig(frequency_hz=12.0, duration=0.01, aero=False))
    assert m._pre_step(m.mbs, 0.0005) is True


@pytest.mark.parametrize("kw,field", [
    ({"frequency_hz": -1.0}, "frequency_hz"), ({"frequency_hz": 1e3}, "frequency_hz"),
    ({"dt": 0.0}, "dt"), ({"duration": -1.0}, "duration"), ({"dof": "3dof"}, "dof"),
    ({"dt": float("nan")}, "dt"), ({"vehicle": {"tail_angle_deg": 90.0}}, "tail_angle_deg"),
    ({"launch": {"launch_speed": -2.0}}, "launch_speed"), ({"vehicle": {"J9": 1.0}}, "J9"),
])
def test_bad_config(kw, field):
    with pytest.raises(InputError, match=field):
        FlightConfig(**kw).validated()


def test_interruption_keeps_what_was_computed():
    cfg = FlightConfig(frequency_hz=12.0, duration=0.2, aero=False)
    m = FlightModel(cfg)

    def ctrl_c(mdl, t):
        if t > 0.05:
            raise KeyboardInterrupt

    m.load_hooks.append(ctrl_c)
    r = m.run()
    assert not r.status["ok"] and "interrupted" in r.status["reason"]
    assert 0.04 < r.t[-1] < 0.06 and len(r["pitch_deg"]) == len(r.t)


def test_rigid_wing_hinge_torque_is_inertia_times_angular_acceleration():
    """Wings frozen (rigid), fuselage held, vacuum, no gravity: each wing rotates about the fixed
    flapping axis x_B through J1, so the drive torque about that axis is I_xx * kappa_ddot with
    I_xx the FE inertia about the wing-frame x axis (the bridge's exact inertia)."""
    cfg = FlightConfig(frequency_hz=12.0, duration=0.3, aero=False, dof="tethered",
                       tether_speed=0.0, rigid=True, vehicle={"gravity": 0.0})
    m = FlightModel(cfg)
    r = m.run()
    kdd = np.array([m.flap.kappa_ddot(x) for x in r.t])
    Ixx = m.main.inertia_origin[0, 0]
    tau = -r["hinge_torque_left_Nm"]          # torque of the drive on the left wing (side +1)
    ref = Ixx * kdd
    assert np.abs(ref).max() > 0.05
    assert np.abs(tau - ref).max() < 1e-3 * np.abs(ref).max()
    tau_r = -r["hinge_torque_right_Nm"] * -1.0  # right wing: side -1
    assert np.abs(tau_r - ref).max() < 1e-3 * np.abs(ref).max()
