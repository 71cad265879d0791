"""Tail lumped-vortex model and strip kinematics (pure functions)."""
import math

import numpy as np
import pytest

from orni_exudyn.aero.strips import build_strips, strip_kinematics
from orni_exudyn.aero.tail import TailParams, tail_loads


def test_tail_steady_lift_and_drag():
    """Steady tail at incidence a: C_L = 2 pi eAR/(2+eAR) sin a, C_D = C_D0 + C_L^2/(pi e AR),
    lift normal and drag parallel to the free stream."""
    p = TailParams()
    U, a = 5.0, math.radians(4.0)
    out = tail_loads(U, 0.0, 0.0, a, 0.0, 0.0, 0.2, p)
    q = 0.5 * p.rho * U * U * p.area
    eAR = p.oswald * p.aspect_ratio
    CL = 2 * math.pi * eAR / (2 + eAR) * math.sin(a)
    assert out["L"] == pytest.approx(q * CL, rel=1e-12)
    assert out["D"] == pytest.approx(q * (p.cd0 + CL ** 2 / (math.pi * eAR)), rel=1e-12)
    # in global axes the free stream is along -x: lift is +z, drag is -x
    assert out["F_xz"] == pytest.approx([-out["D"], out["L"]], rel=1e-12)


def test_tail_deflection_and_plunge_signs():
    p = TailParams()
    base = tail_loads(5.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.2, p)["L"]
    assert base == pytest.approx(0.0, abs=1e-15)
    # trailing edge up (delta_e > 0) lowers the tail incidence: negative lift (nose-up moment)
    assert tail_loads(5.0, 0.0, 0.0, 0.0, math.radians(3), 0.0, 0.2, p)["L"] < 0
    # the body sinking (w_down__G > 0, down) and a nose-up pitch rate both raise the tail incidence
    assert tail_loads(5.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.2, p)["L"] > 0
    assert tail_loads(5.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.2, p)["L"] > 0
    # antisymmetry in the incidence
    a = tail_loads(5.0, 0.0, 0.0, 0.05, 0.0, 0.0, 0.2, p)
    b = tail_loads(5.0, 0.0, 0.0, -0.05, 0.0, 0.0, 0.2, p)
    assert a["L"] == pytest.approx(-b["L"]) and a["D"] == pytest.approx(b["D"])


def test_tail_bad_speed():
    with pytest.raises(ValueError, match="U must be > 0"):
        tail_loads(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.2)


def test_strip_kinematics_of_rigid_flapping_plate(main_wing):
    """A rigid plate flapping by kappa about x_B on a body pitched by theta_b: the strip pitch is
    theta_b at any kappa (Eq. 5 with the flapping rotation undone, aero/strips.py), its rate
    the body pitch rate, and the plunge velocity (h down) is -d/dt[y sin(kappa) cos(theta_b)]
    of the leading edge."""
    s = build_strips(main_wing)
    X = main_wing.mesh.nodes
    kap, kd, th, thd = 0.4, 7.0, math.radians(5), 0.3

    def Rx(k):
        c, s_ = math.cos(k), math.sin(k)
        return np.array([[1, 0, 0], [0, c, -s_], [0, s_, c]])

    def Ry(t):  # nose up by t
        c, s_ = math.cos(t), math.sin(t)
        return np.array([[c, 0, -s_], [0, 1, 0], [s_, 0, c]])

    def pos(idx, k, t):
        return X[idx] @ (Ry(t) @ Rx(k)).T

    eps = 1e-7
    r = {n: pos(getattr(s, n), kap, th) for n in ("p2", "p3", "p4")}
    v = {n: (pos(getattr(s, n), kap + kd * eps, th + thd * eps) - r[n]) / eps for n in ("p2", "p3")}
    Aw, Ab = Ry(th) @ Rx(kap), Ry(th)
    om_b = np.array([0.0, -thd, 0.0])             # nose-up rate = rotation about -y
    om_w = om_b + Ab @ np.array([kd, 0.0, 0.0])   # plus the flapping rate about x_B
    k = strip_kinematics(r["p2"], r["p3"], r["p4"], v["p2"], v["p3"], th, Aw, om_w, Ab, om_b)
    assert np.allclose(k["theta"], th, atol=1e-12)
    assert np.allclose(k["alpha0"], 0.0, atol=1e-12)        # flat plate: no camber
    assert np.allclose(k["theta_dot"], thd, rtol=1e-5)
    y = X[s.p2, 1]
    hdot = -(y * kd * math.cos(kap) * math.cos(th) - y * math.sin(kap) * math.sin(th) * thd)
    assert np.allclose(k["hdot"], hdot, rtol=1e-5, atol=1e-6)
    assert np.allclose(k["hdot_star"], hdot, rtol=1e-5, atol=1e-6)  # theta_k = theta_b


def test_strips_cover_the_wing(main_wing):
    s = build_strips(main_wing)
    assert s.n == 27
    assert np.all(np.diff(s.y_center) > 0)
    area = (s.chord * s.width).sum()
    from orni_exudyn.fem.planform import Planform

    assert area == pytest.approx(Planform.from_design(main_wing.design).area(), rel=0.01)
    X = main_wing.mesh.nodes
    # P2 on the leading edge, P4 on the trailing edge, EA between, all in one row
    assert np.allclose(X[s.p2, 1], X[s.p4, 1]) and np.allclose(X[s.p2, 1], X[s.ea, 1])
    assert np.all(X[s.p2, 0] >= X[s.ea, 0]) and np.all(X[s.ea, 0] >= X[s.p4, 0])


def test_strip_loads_act_at_the_computed_elastic_axis(main_wing):
    """Paper Sec. II.C.1: the strip force at the structural node nearest the elastic axis. For
    the default wing the load node is a stiffener node on every strip, within 0.03 c of the
    computed axis on strips 3-25 (the EA1-2 crossings; the outer strips 26-27, beyond EA2,
    are loaded at their nearest stiffener node too), and the couple's pair nodes are
    stiffener nodes as well."""
    s = build_strips(main_wing)
    beam_nodes = set(np.asarray(main_wing.mesh.beams).ravel().tolist())
    assert all(int(e) in beam_nodes for e in s.ea)
    assert all(int(p) in beam_nodes for p in s.pair)
    # the couple's second node differs, except on the tip strips 26-27, whose rows have no
    # second stiffener node (no pair: the couple is dropped rather than put on the skin)
    assert np.all(s.pair[:25] != s.ea[:25]) and np.all(s.pair[25:] == s.ea[25:])
    x_axis = main_wing.elastic_axis["x_over_c"]
    assert np.abs(s.ea_x_over_c - x_axis)[2:25].max() <= 0.03
def test_tail_elastic_angle_is_the_load_point_rise_over_its_arm():
    """The elastic incidence of the tail chord: atan(z/arm) of the load point's elastic rise z
    (tail frame) at its distance arm behind the hinge, trailing edge up positive as delta_e;
    its rate the derivative of that angle (checked by a central difference)."""
    from orni_exudyn.aero.tail import tail_elastic_angle

    psi = np.array([[0.1, 0.0], [0.0, 0.0], [0.4, -0.2]])     # (3, 2) mode rows
    x_cp = np.array([-0.08, 0.0, 0.0])
    q, qd = np.array([0.01, 0.005]), np.array([0.3, -0.1])
    a, a_dot = tail_elastic_angle(psi, x_cp, q, qd)
    z = 0.4 * 0.01 - 0.2 * 0.005
    assert a == pytest.approx(math.atan(z / 0.08), rel=1e-14) and a > 0
    h = 1e-6
    ap, _ = tail_elastic_angle(psi, x_cp, q + h * qd, qd)
    am, _ = tail_elastic_angle(psi, x_cp, q - h * qd, qd)
    assert a_dot == pytest.approx((ap - am) / (2 * h), rel=1e-8)


def test_the_tail_that_sees_its_elastic_incidence_carries_less_load_in_proportion():
    """Tethered at 12 Hz and 11.68 m/s, 2.9 deg: with ``elastic_flow`` the tail's upward
    deflection under its lift lowers its incidence, so its mean lift and its mean tip
    deflection fall together -- by the same ratio, as a linear structure's deflection follows
    its load (1 % between the two ratios: the tip's and the load point's shapes differ only
    by the other modes, the tail has one). The wings are untouched."""
    from orni_exudyn.multibody import tunnel

    out = {}
    for on in (False, True):
        m, r = tunnel.tethered(12.0, 11.68, 2.9, tail_params={"elastic_flow": on},
                               vehicle={"tail_angle_deg": 0.0})
        s = tunnel.tethered_summary(m, r)
        w = r.window_last_cycles(3)
        out[on] = (s["mean_lift_N"] - s["mean_wing_lift_N"], float(np.mean(r["tail_tip_dz_m"][w])),
                   s["mean_wing_lift_N"])
    (l0, z0, w0), (l1, z1, w1) = out[False], out[True]
    assert 0 < l1 < l0 and 0 < z1 < z0
    assert l1 / l0 == pytest.approx(z1 / z0, rel=0.01)
    assert w1 == pytest.approx(w0, rel=1e-9)      # the solver's rounding only
