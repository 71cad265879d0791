r"""Tail-wing aerodynamics: lumped bound vortex + finite-wing correction (paper Eqs. 12-14,
Appendix A1-A6). Pure numpy.

Inputs in the paper's conventions: U forward speed, w_B vertical speed **positive down**
(both of the CG in the global frame G: ``tail_loads`` takes w_B as ``w_down__G``; theta then
turns them into the tail chord),
q pitch rate (nose up +), theta body pitch (nose up +), delta_e tail deflection (trailing edge up
+, it lowers the tail incidence: tail chord angle = theta - delta_e), and its rate.

    V_t  = U cos(theta - de) - w_B sin(theta - de)
    V_n  = U sin(theta - de) + w_B cos(theta - de) + w_q(1/4) - c/4 de_dot          (A1)
    w_q(s) = q (l_x + s c cos de) cos de      (pitch-rate velocity at chord fraction s; the paper
                                               prints c and 0.5 c for s = 3/4 and 1/4, we use the
                                               geometric s c)
    alpha* = sin(theta - de) + (w_B/U) cos(theta - de) + w_q(3/4)/U - 3/4 c de_dot / U  (A4)
    V_hat = sqrt(V_t^2 + V_n^2),  alpha_hat = atan2(V_n, V_t)
    L = 1/2 rho U V_hat S C_L*,  C_L* = 2 pi e AR / (2 + e AR) alpha*                   (12)
    D = 1/2 rho V_hat^2 S C_D0 + L^2 / (1/2 rho V_hat^2 S pi e AR)                      (13)

Eq. (13) as printed has 0.5 rho V_hat S in the induced-drag denominator, which is not a force;
the dimensionally correct 0.5 rho V_hat^2 S (C_Di = C_L^2/(pi e AR)) is used here.

Directions: lift is normal, drag parallel to the resultant flow V_hat at the quarter chord, in
the x-z plane. In tail-chord axes (x_t forward along the chord, z_t up) the air moves relative to
the tail along (-cos alpha_hat, +sin alpha_hat)... so
    F__t = L (sin a, cos a) + D (-cos a, sin a)   with a = alpha_hat,
and the tail chord is inclined by (theta - de) nose-up from x_G. The pitching moment about the
CG (Eq. 14) then follows from applying this force at the quarter-chord point of the mean
aerodynamic chord; the lumped vortex has no moment about its own quarter chord (dM_tw = 0).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from orni_exudyn.settings import S, check_fields, declared


@dataclass(frozen=True)
class TailParams:
    rho: float = declared(S(1.225, "kg/m^3", "air density", lo=0, lo_open=True))
    area: float = declared(S(0.0072, "m^2", "tail area S (Table 2: 0.0072)", lo=0,
                             lo_open=True))
    aspect_ratio: float = declared(S(2.0, "-", "tail aspect ratio (Table 2: 2)", lo=0,
                                     lo_open=True))
    chord: float = declared(S(0.08, "m", "mean aerodynamic chord (delta: 2/3 of the root "
                              "chord)", lo=0, lo_open=True))
    oswald: float = declared(S(0.8, "-", "span efficiency e of the lift slope (docs/notes/mst.md §5.3: "
                               "0.8-0.85 for AR 2)", lo=0, hi=1, lo_open=True))
    cd0: float = declared(S(0.02, "-", "profile drag coefficient (flat plate at Re ~ 3e4)",
                            lo=0))
    elastic_flow: bool = declared(S(True, "-", "the lumped vortex sees the tail's elastic "
                                    "incidence and its rate added to delta_e (the tail-wing "
                                    "motion of Eqs. A1-A4, whose angle the paper's Fig. 11 "
                                    "shows oscillating); false: the commanded delta_e alone"))

    def __post_init__(self):   # every field against its declaration (settings.py)
        check_fields(self, "tail_params.")


def tail_loads(U, w_down__G, q, theta, delta_e, delta_e_dot, l_x,
               p: TailParams = TailParams()) -> dict:
    """Tail lift, drag (N), flow angles and the force in global x-z components.

    ``l_x`` is the distance (m) from the CG back to the leading edge of the mean aerodynamic chord.
    """
    if not (U > 0 and math.isfinite(U)):
        raise ValueError(f"tail: forward speed U must be > 0, got {U!r}")
    g = theta - delta_e
    c = p.chord
    cd = math.cos(delta_e)
    wq = lambda s: q * (l_x + s * c * cd) * cd  # noqa: E731
    Vt = U * math.cos(g) - w_down__G * math.sin(g)
    Vn = U * math.sin(g) + w_down__G * math.cos(g) + wq(0.25) - 0.25 * c * delta_e_dot
    a_star = math.sin(g) + (w_down__G / U) * math.cos(g) + wq(0.75) / U - 0.75 * c * delta_e_dot / U
    V = math.hypot(Vt, Vn)
    a_hat = math.atan2(Vn, Vt)
    eAR = p.oswald * p.aspect_ratio
    CL = 2 * math.pi * eAR / (2 + eAR) * a_star
    L = 0.5 * p.rho * U * V * p.area * CL
    qV = 0.5 * p.rho * V * V * p.area
    D = qV * p.cd0 + (L * L / (qV * math.pi * eAR) if qV > 0 else 0.0)
    sa, ca = math.sin(a_hat), math.cos(a_hat)
    fx_t, fz_t = L * sa - D * ca, L * ca + D * sa
    cg, sg = math.cos(g), math.sin(g)
    return {"L": L, "D": D, "CL": CL, "alpha_star": a_star, "alpha_hat": a_hat, "V": V,
            "F_xz": np.array([fx_t * cg - fz_t * sg, fx_t * sg + fz_t * cg])}


def tail_elastic_angle(psi_cp__T, x_cp__T, q_T, qd_T) -> tuple[float, float]:
    """The tail chord's elastic incidence change (rad, trailing edge up +, as delta_e) and its
    rate: the elastic rise z of the tail's load point (the MAC's quarter chord, tail frame T;
    ``psi_cp__T`` its (3, m) mode rows) over its distance behind the hinge, atan2(z, arm). Added
    to delta_e it is the tail-wing motion of Eqs. (A1)-(A4), so that the lumped vortex carries
    the tail's aerodynamic stiffness and damping."""
    arm = abs(float(x_cp__T[0]))
    z = float(np.asarray(psi_cp__T)[2] @ np.asarray(q_T))
    z_dot = float(np.asarray(psi_cp__T)[2] @ np.asarray(qd_T))
    return math.atan2(z, arm), arm * z_dot / (arm * arm + z * z)
