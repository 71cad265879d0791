"""The symmetric half vehicle of longitudinal flight (``FlightConfig.half_vehicle``, flight.py):
one left-wing body with doubled mass, stiffness, damping and air loads carries the mirror-
symmetric pair. Its equations are twice the left wing's, so it is the same model as the
two-wing one: both are flown here with Newton converged far below the default tolerance
(``newton_tolerance`` 1e-10), so that what remains is round-off, not Newton's tolerance:
at the earlier default 1e-5 two Newton solutions of the same equations differ by their Newton errors
(measured on a 1 s flight at 12 Hz: the half vehicle 1e-4 in mean speed and 1e-3 in mean pitch
from the 6-DOF one; the two-wing model alone 2e-5 and 3e-4 from its solution at 1e-9)."""
import numpy as np
import pytest

from orni_exudyn.multibody.flight import FlightConfig, FlightModel
from orni_exudyn.multibody.recording import mirrored_wing

#: 0.12 s of 12 Hz flight from the hand launch: the launch, the flapping ramp and the first
#: regime switches of the strips, the tail at 10 deg
FLIGHT = dict(frequency_hz=12.0, duration=0.12, newton_tolerance=1e-10,
              vehicle={"tail_angle_deg": 10.0}, launch={"launch_speed": 6.0})

#: difference allowed, relative to each series' largest value. Measured over this flight: at
#: most 3.2e-9 at Newton tolerance 1e-10 and 2.8e-9 at 1e-12 (the air power, moment and hinge
#: torques): a floor of round-off, which the strips' backward-difference accelerations amplify
#: by about 1/dt, not of Newton's tolerance. 1e-7 is 30 times that floor and 1e3-1e4 times
#: below what the default tolerance 1e-5 leaves between the two models
REL = 1e-7
#: the same for the joint reactions (constraint forces, Newton's algebraic unknowns): measured
#: 7e-9 / 1.4e-8 (force / torque) at Newton 1e-10, 2.6e-8 / 5.5e-8 at 1e-12 and up to 1.5e-7 in a
#: suite run with the one-mode tail: a round-off floor that a tighter Newton does not lower;
#: 1e-6 is 7x its largest value and still 100x below what a 1e-5 tolerance leaves
REL_REACTION = 1e-6


@pytest.fixture(scope="module")
def flights(wings):
    main, tail = wings
    half = FlightModel(FlightConfig(**FLIGHT), main=main, tail=tail)
    two = FlightModel(FlightConfig(half_vehicle=False, **FLIGHT), main=main, tail=tail)
    return half, half.run(), two, two.run()


@pytest.fixture(scope="module")
def wings():
    from orni_exudyn import reduce_wing

    return reduce_wing("main_wing"), reduce_wing("tail_wing")


def test_the_half_vehicle_has_one_main_wing_body_with_doubled_mass_and_stiffness(flights):
    half, _, two, _ = flights
    assert half.half and not two.half
    assert sorted(half.wings) == ["left", "tail"] and sorted(two.wings) == ["left", "right",
                                                                           "tail"]
    oh = half.mbs.GetObject(half.wings["left"].body["oFFRFreducedOrder"])
    ot = two.mbs.GetObject(two.wings["left"].body["oFFRFreducedOrder"])
    for k in ("mass", "inertia", "mPhitTPsi", "mPhitTPsiTilde", "mXRefTildePsi",
              "mXRefTildePsiTilde", "mPsiTildePsi", "mPsiTildePsiTilde"):
        assert np.array_equal(np.asarray(oh[k]), 2.0 * np.asarray(ot[k])), k
    assert np.array_equal(np.asarray(oh["centerOfMass"]), np.asarray(ot["centerOfMass"]))
    assert half.total_mass == two.total_mass
    assert np.array_equal(half.r_fus_com__B, two.r_fus_com__B)


def test_six_degrees_of_freedom_fly_both_wings_and_a_tethered_run_the_half_vehicle(wings):
    m = FlightModel(FlightConfig(frequency_hz=12.0, duration=0.01, dof="6dof"), *wings)
    assert not m.half and sorted(m.wings) == ["left", "right", "tail"]
    m = FlightModel(FlightConfig(frequency_hz=12.0, duration=0.01, dof="tethered",
                                 tether_speed=5.0), *wings)
    assert m.half and sorted(m.wings) == ["left", "tail"]


def test_a_tethered_half_vehicle_makes_the_loads_of_the_pair(wings):
    """Tethered at 12 Hz, 12.3 m/s, 3.25 deg for 0.1 s (1.2 cycles, through the ramp): the
    half vehicle's air loads, power and tip deflection are those of the two wing bodies to
    1e-8 of their scale (measured 1e-10 over 14 cycles: Newton's 1e-8 relative tolerance
    on a mirror-symmetric state, summed over two bodies or one doubled)."""
    runs = {}
    for half in (False, True):
        cfg = FlightConfig(frequency_hz=12.0, duration=0.1, dof="tethered", tether_speed=12.3,
                           tether_pitch_deg=3.25, half_vehicle=half,
                           vehicle={"gravity": 0.0})
        runs[half] = FlightModel(cfg, *wings).run()
    for k in ("aero_lift_N", "aero_thrust_N", "aero_moment_cg_Nm", "flapping_power_W",
              "tip_P1_left_dz_m"):
        a, b = runs[False][k], runs[True][k]
        assert np.max(np.abs(a - b)) <= 1e-8 * np.max(np.abs(a)), k


def test_the_half_vehicle_flies_as_the_two_wing_model(flights):
    """Every recorded series (fuselage, both wings with the right one mirrored, hinge torques,
    flapping power, modal coordinates, air loads), the system centre of mass and momentum and
    the bodies' frames agree within REL of their scale."""
    _, rh, _, rt = flights
    assert rh.status["ok"] and rt.status["ok"]
    assert len(rh.t) == len(rt.t) > 200
    assert set(rh.series) == set(rt.series)
    for k, (v, _) in rt.series.items():
        w = rh.series[k][0]
        scale = max(float(np.abs(v).max()), 1e-6)   # y, roll, yaw: 0 to round-off (1e-33)
        assert np.abs(w - v).max() <= REL * scale, (k, np.abs(w - v).max() / scale)
    for a, b in ((rh._com, rt._com), (rh._mom, rt._mom)):
        assert np.abs(a - b).max() <= REL * np.abs(b).max()
    fh, ft = rh.extra["frames"], rt.extra["frames"]
    assert list(fh) == list(ft)
    for body in ft:
        for q in ("pos", "A"):
            assert np.abs(fh[body][q] - ft[body][q]).max() <= REL * np.abs(ft[body][q]).max()


def test_the_ground_joint_takes_the_lateral_reaction_of_the_pair(flights):
    """The left body's joint reaction is twice the left wing's: its lateral parts (y force, x
    and z moments), which cancel in the two-wing model, are taken by the longitudinal ground
    joint (locked y, roll and yaw), so the fuselage stays exactly in the plane."""
    half, rh, two, rt = flights
    for k in ("y_m", "vy_mps", "roll_deg", "yaw_deg"):   # round-off: 1e-33
        assert np.abs(rh.series[k][0]).max() < 1e-20, k
    d = {k: np.asarray(half.mbs.GetSensorStoredData(s))[:, 1:]
         for k, s in half.wings["left"].sensors.items() if k in ("force", "torque")}
    e = {k: np.asarray(two.mbs.GetSensorStoredData(s))[:, 1:]
         for k, s in two.wings["left"].sensors.items() if k in ("force", "torque")}
    for k in d:
        assert np.abs(d[k][:, 1]).max() > 0.1 * np.abs(d[k]).max()   # a real lateral part
        assert np.abs(0.5 * d[k] - e[k]).max() <= REL_REACTION * np.abs(e[k]).max(), k


def test_the_mirror_image_of_a_wing_record():
    """mirrored_wing: vectors S v, pseudo-vectors -S v, frames S A S, modal coordinates kept;
    mirroring twice gives the record back."""
    rng = np.random.default_rng(1)
    d = {k: rng.normal(size=(4, 3)) for k in ("pos", "vel", "force", "tip", "omega", "torque")}
    d["A"] = rng.normal(size=(4, 3, 3))
    d["q"] = rng.normal(size=(4, 5))
    d["q_t"] = rng.normal(size=(4, 5))
    m = mirrored_wing(d, 0.25)
    S = np.diag([1.0, -1.0, 1.0])
    assert np.allclose(m["pos"], d["pos"] @ S + [0, 0.5, 0], atol=0, rtol=1e-15)
    assert np.array_equal(m["torque"], -d["torque"] @ S)
    assert np.array_equal(m["A"], S @ d["A"] @ S)
    assert np.array_equal(m["q"], d["q"])
    back = mirrored_wing(m, 0.25)
    for k in d:
        assert np.allclose(back[k], d[k], rtol=0, atol=1e-15), k


def test_the_per_node_load_path_of_the_half_vehicle(wings):
    """load_path 'nodal' (one Exudyn force per loaded node): the half vehicle's left body takes
    twice the left wing's nodal forces and flies as the two-wing model does (REL)."""
    kw = dict(FLIGHT, duration=0.03, load_path="nodal")
    rh = FlightModel(FlightConfig(**kw), *wings).run()
    rt = FlightModel(FlightConfig(half_vehicle=False, **kw), *wings).run()
    assert rh.status["ok"] and rt.status["ok"]
    for k in ("tip_P1_left_dz_m", "tip_P1_right_dz_m", "q_left_1", "q_right_3", "pitch_deg",
              "vx_mps", "hinge_torque_left_Nm", "flapping_power_W", "tail_tip_dz_m"):
        v, w = rt.series[k][0], rh.series[k][0]
        assert np.abs(v).max() > 0, k
        assert np.abs(w - v).max() <= REL * np.abs(v).max(), (k, np.abs(w - v).max())
