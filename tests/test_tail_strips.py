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
    # the body sinking (w_B > 0, down) and a nose-up pitch rate both raise the tail incidence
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
    the angle the flapped section sees, asin(sin theta_b cos kappa / |e_X x s|) (Eq. 5 as
    decided, see aero/strips.py), its rate is the exact derivative of that angle (checked by a
    finite difference), and the plunge velocity (h down) is -d/dt[y sin(kappa) cos(theta_b)]
    of the leading edge."""
    s = build_strips(main_wing)
    X = main_wing.mesh.nodes
    kap, kd, th, thd = 0.4, 7.0, math.radians(5), 0.3

    def R(k, t):
        cx, sx, cy, sy = math.cos(k), math.sin(k), math.cos(t), math.sin(t)
        Rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
        Ry = np.array([[cy, 0, -sy], [0, 1, 0], [sy, 0, cy]])  # nose up by t
        return Ry @ Rx

    def pos(idx, k, t):
        return X[idx] @ R(k, t).T

    def kin(k, t, kdot, tdot, eps=1e-7):
        r = {n: pos(getattr(s, n), k, t) for n in ("p2", "p3", "p4")}
        v = {n: (pos(getattr(s, n), k + kdot * eps, t + tdot * eps) - r[n]) / eps
             for n in ("p2", "p3")}
        sp = R(k, t)[:, 1]
        spd = (R(k + kdot * eps, t + tdot * eps)[:, 1] - sp) / eps
        return strip_kinematics(r["p2"], r["p3"], r["p4"], v["p2"], v["p3"], t, sp, spd)

    k = kin(kap, th, kd, thd)
    expect = math.asin(math.sin(th) * math.cos(kap)
                       / math.hypot(math.cos(th) * math.sin(kap), math.cos(kap)))
    assert np.allclose(k["theta"], expect, atol=1e-12)
    assert np.allclose(k["alpha0"], 0.0, atol=1e-12)        # flat plate: no camber
    h = 1e-6
    fd = (kin(kap + kd * h, th + thd * h, kd, thd)["theta"]
          - kin(kap - kd * h, th - thd * h, kd, thd)["theta"]) / (2 * h)
    assert np.allclose(k["theta_dot"], fd, rtol=1e-4, atol=1e-6)
    y = X[s.p2, 1]
    hdot = -(y * kd * math.cos(kap) * math.cos(th) - y * math.sin(kap) * math.sin(th) * thd)
    assert np.allclose(k["hdot"], hdot, rtol=1e-5, atol=1e-6)
    assert np.allclose(k["hdot_star"], hdot * np.cos(k["theta"] - th), rtol=1e-5, atol=1e-6)
    # level body: the pitch is zero at any flapping angle
    assert np.allclose(kin(kap, 0.0, kd, 0.0)["theta"], 0.0, atol=1e-12)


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
