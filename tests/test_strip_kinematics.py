"""Strip kinematics (Eqs. 5-8) and their hand-over to the MST kernel: the defects of the first
release stay fixed (Eq. 5 twist times cos(kappa), the sign of the camber, Eq. 8 applied twice)."""
import math

import numpy as np
import pytest

from orni_exudyn.aero.mst import MSTParams, strip_loads
from orni_exudyn.aero.strips import section_angle, section_loads, strip_kinematics


def _rot(axis, a):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(a) * K + (1 - math.cos(a)) * K @ K


def _frames(kappa, theta_b):
    """Body pitched nose up by theta_b, wing frame flapped by kappa about x_B."""
    Ab = _rot([0, 1, 0], -theta_b)
    return Ab @ _rot([1, 0, 0], kappa), Ab


def _section(kappa, tau, chord=0.1, camber_deg=0.0, y=0.1, theta_b=0.0):
    """LE, mid and TE points of a chord at span station y of a wing flapped by kappa about x_B
    on a body pitched by theta_b, twisted by tau (nose up +) about its own span axis y_W; the
    rear half bent down by camber_deg. Returns the points and the frames."""
    Aw, Ab = _frames(kappa, theta_b)
    Rt = _rot([0, 1, 0], -tau)            # nose up about the span axis y_W
    cd = math.radians(camber_deg)
    le = np.array([0.0, y, 0.0])
    mid = le + Rt @ np.array([-chord / 2, 0, 0])
    te = mid + Rt @ (chord / 2 * np.array([-math.cos(cd), 0, -math.sin(cd)]))
    return [Aw @ p for p in (le, mid, te)], Aw, Ab


@pytest.mark.parametrize("kappa_deg", [0.0, 35.0, 45.0, -25.0])
@pytest.mark.parametrize("tau_deg", [-8.0, 3.0, 15.0])
@pytest.mark.parametrize("theta_b_deg", [0.0, 3.21, -6.0])
def test_eq5_is_body_pitch_plus_the_full_signed_twist(kappa_deg, tau_deg, theta_b_deg):
    """With the flapping rotation undone (the paper's aerodynamic surface), the strip pitch is
    theta_b + tau at any flapping angle; on a level body |theta| is the paper's arccos. The
    x-z atan2 of the flapped chord (rejected) gave atan(tan(tau) cos(kappa)) for the
    twist and fails here for kappa != 0."""
    (r2, r3, r4), Aw, Ab = _section(math.radians(kappa_deg), math.radians(tau_deg),
                                    theta_b=math.radians(theta_b_deg))
    z = np.zeros(3)
    th, _ = section_angle((r2 - r3)[None], np.zeros((1, 3)), Aw, z, Ab, z)
    assert math.degrees(th[0]) == pytest.approx(theta_b_deg + tau_deg, abs=1e-9)
    if theta_b_deg == 0.0:
        d = r2 - r3
        assert abs(math.degrees(th[0])) == pytest.approx(
            math.degrees(math.acos(d[0] / np.linalg.norm(d))), abs=1e-9)   # paper's Eq. 5
    if kappa_deg != 0.0 and theta_b_deg == 0.0:
        d = r2 - r3
        old = math.degrees(math.atan2(d[2], d[0]))
        assert abs(old - tau_deg) > 0.05 * abs(tau_deg)     # what the rejected reading gives


def test_section_angle_rate_is_the_derivative():
    rng = np.random.default_rng(1)
    d, dd = rng.normal(size=(5, 3)), rng.normal(size=(5, 3))
    d[:, 0] = 1.0 + np.abs(d[:, 0])
    ow, ob = np.array([0.7, -0.2, 0.1]), np.array([0.05, -0.3, 0.02])
    K = lambda w: np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])  # noqa: E731
    Aw0, Ab0 = _frames(0.4, 0.1)
    h = 1e-6

    def at(s):
        from scipy.linalg import expm

        return (section_angle(d + s * dd, dd, expm(s * K(ow)) @ Aw0, ow, expm(s * K(ob)) @ Ab0,
                              ob))
    a0, rate = at(0.0)
    assert np.allclose(rate, (at(h)[0] - at(-h)[0]) / (2 * h), rtol=1e-6, atol=1e-8)


def test_cambered_static_strip_lifts_more_than_the_flat_one():
    """A trailing-edge-down camber is a positive camber: zero-lift angle alpha0 > 0 and more
    lift at the same incidence (the opposite sign gives alpha0 < 0 here: less lift)."""
    out = {}
    for cam in (0.0, 6.0):
        (r2, r3, r4), Aw, Ab = _section(0.3, math.radians(4.0), camber_deg=cam)
        z, z3 = np.zeros((1, 3)), np.zeros(3)
        kin = strip_kinematics(r2[None], r3[None], r4[None], z, z, 0.0, Aw, z3, Ab, z3)
        th = kin["theta"]
        out[cam] = (kin, section_loads(kin, 0.1, 0.01, 8.0, 0.0, 0.0, th, 0.0, 0.0,
                                       MSTParams(separation=False)))
    kin_c, res_c = out[6.0]
    assert kin_c["alpha0"][0] == pytest.approx(0.818 * math.radians(6.0), rel=1e-6)
    assert out[0.0][0]["alpha0"][0] == pytest.approx(0.0, abs=1e-12)
    assert res_c["L"][0] > 1.2 * out[0.0][1]["L"][0]


@pytest.mark.parametrize("theta_deg,theta_b_deg", [(12.0, 3.0), (-10.0, 5.0), (3.0, 3.0)])
def test_rigid_plunging_strip_is_delaurier_with_a_single_cos_phi(theta_deg, theta_b_deg):
    """A rigid strip at pitch theta plunging down at hdot on a body at theta_b: the normal force
    is DeLaurier's with the plunge hdot cos(phi), phi = theta - theta_b (Eq. 8 once). The first
    release passed hdot cos(phi) to the kernel, which multiplied by cos(phi) again."""
    th, tb, hdot, U, c, dy = math.radians(theta_deg), math.radians(theta_b_deg), 1.5, 6.0, 0.1, 0.01
    le = np.array([0.0, 0.1, 0.0])
    d = np.array([math.cos(th), 0.0, math.sin(th)]) * c / 2
    r2, r3, r4 = le, le - d, le - 2 * d
    v = np.array([0.0, 0.0, -hdot])
    z3 = np.zeros(3)
    Aw, Ab = _frames(0.0, 0.0)   # the points are global: frames that change nothing
    kin = strip_kinematics(r2[None], r3[None], r4[None], v[None], v[None], tb, Aw, z3, Ab, z3)
    assert kin["theta"][0] == pytest.approx(th, abs=1e-12)
    p = MSTParams(separation=False, friction="none", aspect_ratio=math.inf)
    tbar = th  # steady pitch: theta - theta_bar = 0
    got = section_loads(kin, c, dy, U, 0.0, 0.0, tbar, tb, 0.0, p)
    # independent closed form of a quasi-steady plunge (DeLaurier at omega = 0, AR = inf:
    # k = 0, F' = 1, no wake term)
    phi = th - tb
    alpha = hdot * math.cos(phi) / U                      # 3/4-chord angle, theta = theta_bar
    alpha_eff = alpha                                     # F'(0) = 1
    Vx = U * math.cos(th) - hdot * math.sin(phi)
    Vz = U * (alpha_eff + tbar)
    V = math.hypot(Vx, Vz)
    Nc = 0.5 * 1.225 * U * V * 2 * math.pi * (alpha_eff + tbar) * c * dy
    assert got["N"][0] == pytest.approx(Nc, rel=1e-12)
    twice = strip_loads(c, dy, U, kin["hdot_star"], 0.0, kin["theta"], 0.0, 0.0, tbar, tb,
                        0.0, p)
    if abs(phi) > 0.01:
        assert abs(twice["N"][0] - Nc) > 1e-6 * abs(Nc)   # the old double cos differs
