r"""Modified strip theory (DeLaurier 1993) with the "MST improved" three-regime stall logic.

Pure numpy (``scipy`` is imported lazily, only by :func:`theodorsen_exact`). One call of
:func:`strip_loads` evaluates every strip of a wing at one instant; all arguments broadcast.

Conventions (DeLaurier's, pitch axis at the LEADING EDGE)
----------------------------------------------------------
- ``U`` free-stream speed (> 0). ``h`` plunge of the strip normal to the flapping axis,
  **positive downward**; ``hdot``, ``hddot`` its rate and acceleration.
- ``theta`` chord pitch relative to ``U`` (nose up +), ``theta_bar`` its mean,
  ``theta_a`` the flapping-axis incidence relative to ``U``; ``phi = theta - theta_a``.
- Forces: ``N`` along the chord normal that is "up" for ``theta = 0`` (lift side);
  ``Fx`` along the chord, positive FORWARD (towards the leading edge, thrust side).
- Moment ``M_le`` about the leading edge, **nose-up positive**.  ``dM_a`` of DeLaurier
  (``-[rho pi c^3 theta_dot U/16 + rho pi c^4 theta_ddot/128] dy``) is Theodorsen's
  non-circulatory couple in the nose-up-positive convention, and the power term
  ``-(dM_ac + dM_a) theta_dot`` is consistent with it only in that convention, so ``cmac`` is
  nose-up positive as well (a positively cambered section has ``cmac < 0``; the codes'
  ``+0.025`` would be a nose-up couple here).  Default ``cmac = 0`` (flat membrane).
- ``P`` power absorbed from the wing motion by the air (positive = the actuator works).

Equations (docs/notes/mst.md §1.1-1.7; the § below refer to it)
------------------------------------------
::

    alpha   = [hdot cos phi + 3/4 c theta_dot + U (theta - theta_bar)] / U        (3/4 chord)
    alpha_d = [hddot cos phi - hdot theta_dot sin phi + 3/4 c theta_ddot + U theta_dot] / U
    k = c omega / (2U);  C1 = .5 AR/(2.32+AR), C2 = .181 + .772/AR
    F' = 1 - C1 k^2/(k^2+C2^2),  G'/k = -C1 C2/(k^2+C2^2)          (finite at k = 0)
    alpha'  = AR/(2+AR) [F' alpha + c/(2U) (G'/k) alpha_d] - 2 (alpha0+theta_bar)/(2+AR)
    V_x = U cos theta - hdot sin phi,   V = sqrt(V_x^2 + [U (alpha'+theta_bar) - c theta_dot/2]^2)
    N_c = rho U V/2 * 2 pi (alpha' + alpha0 + theta_bar) c dy                 (at c/4)
    N_a = rho pi c^2/4 (U alpha_d - c theta_ddot/4) dy                         (at c/2)
    T_s = eta_s 2 pi (alpha' + theta_bar - c theta_dot/(4U))^2 rho U V/2 c dy
    D_cam = -2 pi alpha0 (alpha' + theta_bar) rho U V/2 c dy
    D_f = Cdf rho V_x^2/2 c dy,   Cdf = 0.89/(log10 Re)^2.58 (or 2.656/sqrt Re),  Re = U c/nu
    Fx = T_s - D_cam - D_f,   N = N_c + N_a
    M_le = -N_c c/4 - N_a c/2 + M_ac + M_a,   M_ac = cmac rho U V/2 c^2 dy
    P = Fx hdot sin phi + N (hdot cos phi + c theta_dot/4) + N_a c theta_dot/4
        - (M_ac + M_a) theta_dot

Separated (post-stall) flow, §1.6::

    V_n = hdot cos phi + c theta_dot/2 + U sin theta  (mid-chord),  V_hat = sqrt(V_x^2 + V_n^2)
    N = Cdcf rho V_hat V_n/2 c dy + N_a/2,   Fx = 0
    M_le = -N c/2   (both parts act at MID-CHORD; M_ac and M_a are dropped, as in DeLaurier's
                     separated power)
    P = N (hdot cos phi + c theta_dot/2)

In the separated regime the returned ``N_c`` is the cross-flow part ``Cdcf rho V_hat V_n/2 c dy``
and ``N_a`` the kept half of the apparent-mass force, so that ``N = N_c + N_a`` in every regime.

Flow regime (three codes, per strip)
------------------------------------
The flow angle at the leading edge ``alpha_le = alpha' + theta_bar - 3/4 c theta_dot / U``
(§1.5) is compared SYMMETRICALLY (both half strokes) with a limit::

    0 attached       |alpha_le| <= alpha_stall
    1 dynamic stall  alpha_stall < |alpha_le| <= ds_factor alpha_stall and V_res/|hdot| < ds_ratio
                     (attached equations kept; without the leading-edge suction T_s when
                     ds_suction is False)
    2 post-stall     otherwise (separated equations)

With ``ds_limit = "clip"`` a strip that meets the ratio criterion is never post-stall: beyond
``ds_factor alpha_stall`` it keeps the attached equations with its circulatory angle alpha'
lowered by ``alpha_le - sign(alpha_le) ds_factor alpha_stall`` (code 1), so that its
leading-edge flow angle is bounded at the double static stall angle (the paper's "maintains
the aerodynamic characteristics of the attached flow range until the resultant angle of attack
is bounded by the double static stall angle"; docs/MODEL.md, the reading and its evidence).

``V_res`` is the **inflow resultant speed at the section**, ``V_res = sqrt(V_x^2 + V_n^2)``
(= ``V_hat`` of §1.6, the speed the post-stall model uses), and ``|hdot|`` the sectional
flapping (plunge) speed; ``hdot = 0`` gives an infinite ratio, hence no dynamic stall.  The
ratio test, ``ds_ratio = 2`` and ``ds_factor = 2`` are an UNVERIFIED stand-in for Kim, Lee & Han
(AIAA J 49(4), 2011), whose exact criterion was not available (docs/notes/mst.md §2). A strip below
``alpha_stall`` is reported as 0 even when the ratio criterion holds. With
``separation=False`` every strip is attached (code 0).

Blended switch (``regime_blend``, ``ds_ratio_blend`` > 0, the default; both 0: the hard switch
above)::

    s1 = step(|alpha_le| - alpha_stall),  s2 = step(|alpha_le| - ds_factor alpha_stall)
         (width regime_blend),   w_d = step(ds_ratio - V_res/|hdot|)  (width ds_ratio_blend)
    step(x) = 0 below -b/2, 1 above b/2, 6t^5 - 15t^4 + 10t^3 between (t = x/b + 1/2, C2)

and the loads are the weighted sum of the attached (A), dynamic-stall and post-stall (S)
equations: without dynamic stall (1 - s1) A + s1 S; "separate" (1 - w_d)[(1 - s1) A + s1 S]
+ w_d [(1 - s2) A + s2 S]; "clip" (1 - w_d)[(1 - s1) A + s1 S] + w_d A_clip, the clipped
attached equations with the angle lowered by sign(alpha_le) ramp(|alpha_le| - ds_factor
alpha_stall), ramp the integral of the step (a smooth onset of the bound). Without
``ds_suction`` the dynamic-stall share beyond alpha_stall loses its suction. Outside every
band the loads are the hard switch's to the last bit. The code is then 2 where the post-stall
share is > 0, else 1 where a dynamic-stall share beyond alpha_stall or a clip is, else 0 (the
attached equations alone). Why: the hard switch makes the loads, and so the shooting trim's
one-period map, jump when a strip's criterion crosses its threshold at another step; blended,
the map is smooth (``regime_blend``'s docstring has the measurement).
"""
from __future__ import annotations

import math
from collections import namedtuple
from dataclasses import dataclass

import numpy as np

from orni_exudyn.settings import S, check_fields, declared

__all__ = [
    "MSTParams",
    "theodorsen_exact",
    "jones_coefficients",
    "modified_theodorsen",
    "strip_loads",
    "SUCTION_FADE_FLAT_PLATE",
    "ATTACHED",
    "DYNAMIC_STALL",
    "SEPARATED",
]

ATTACHED = 0
DYNAMIC_STALL = 1
SEPARATED = 2

_TWO_PI = 2.0 * math.pi

#: the suction fade identified from Pelletier & Mueller's thin flat plate at Re 1.4e5
#: (docs/notes/mst.md §2): the chordwise force C_L sin a - C_D cos a + C_D0 over the
#: full-suction C_L^2/(2 pi) is 0.58 / 0.29 / 0.09 at 10 / 15 / 20 deg, and
#: 0.98 exp(-(a/13.5 deg)^2) is its least-squares fit (0.57 / 0.28 / 0.11)
SUCTION_FADE_FLAT_PLATE = math.radians(13.5)

#: the skin-friction laws (``MSTParams.friction``) and their codes in the compiled kernel
FRICTION_CODES = {"none": 0, "turbulent": 1, "laminar": 2}
#: Blasius' laminar flat plate, both sides: Cdf = 2 x 1.328 / sqrt(Re)
LAMINAR_CDF = 2.0 * 1.328


@dataclass(frozen=True)
class MSTParams:
    """Parameters of the strip model; every default is stated with its reason."""

    rho: float = declared(S(1.225, "kg/m^3", "air density (ISA sea level)", lo=0, lo_open=True))
    """Air density, kg/m^3: ISA sea level, where the seed paper's ornithopter flies."""
    nu: float = declared(S(1.5e-5, "m^2/s", "kinematic viscosity of air (friction-drag "
                           "Reynolds number)", lo=0, lo_open=True))
    """Kinematic viscosity, m^2/s: air at about 15-20 degC (value of the IsaacLab port)."""
    aspect_ratio: float = declared(S(5.58, "-", "full-span aspect ratio b^2/S of the wing pair "
                                     "(from the main wing's planform)", lo=0, lo_open=True,
                                     finite=False))
    """Full-span AR b^2/S of the wing PAIR (DeLaurier's AR): seed ornithopter, 0.54^2/0.0523."""
    alpha0: float = declared(S(0.0, "rad", "zero-lift angle of the section (0: flat membrane at "
                               "rest)"))
    """Zero-lift angle of the section, rad: 0 for the flat membrane wing at rest."""
    eta_s: float = declared(S(0.98, "-", "leading-edge suction efficiency at small angles "
                              "(DeLaurier 0.98; faded with the angle by suction_fade)", lo=0))
    """Leading-edge suction efficiency at small leading-edge angles: DeLaurier's 0.98. The
    paper's axial force (Eq. 10) "includes the leading-edge suction force of the oscillating
    wing", the MST's partial suction; the thin plate's loss of it at low Reynolds number is
    :attr:`suction_fade` (docs/MODEL.md#propulsion-the-wings-own-thrust-and-the-trend-screen)."""
    suction_fade: float = declared(S(SUCTION_FADE_FLAT_PLATE, "rad", "leading-edge flow angle "
                                     "over which the suction efficiency fades as eta_s "
                                     "exp(-(alpha_le/suction_fade)^2) (13.5 deg: a thin flat "
                                     "plate at Re 1.4e5); 0 = no fade", lo=0, hi=1.0))
    """The leading-edge suction of a thin plate at low Reynolds number is lost progressively as
    the leading-edge separation bubble grows with the angle: ``eta_s exp(-(alpha_le /
    suction_fade)^2)``; 0: no fade (DeLaurier's constant efficiency).
    :data:`SUCTION_FADE_FLAT_PLATE` (13.5 deg) is the value identified from published flat-plate
    data (a fit to measurements, not to the paper: tests/test_mst.py)."""
    cmac: float = declared(S(0.0, "-", "section moment coefficient about the aerodynamic "
                             "centre, nose up +"))
    """Section moment coefficient about the a.c., nose-up positive: 0 for a flat plate."""
    alpha_stall: float = declared(S(math.radians(13.0), "rad", "static stall angle on the "
                                    "leading-edge flow angle (13 deg)", lo=0, lo_open=True))
    """Static stall angle on the leading-edge flow angle, rad: DeLaurier's 13 deg (LPT 110A)."""
    cd_cf: float = declared(S(1.98, "-", "post-stall cross-flow drag coefficient (Hoerner flat "
                              "plate 1.98)", lo=0))
    """Post-stall cross-flow drag coefficient: Hoerner's high-AR flat plate, as DeLaurier."""
    friction: str = declared(S("turbulent", "-", "skin friction on both sides: turbulent Cdf = "
                               "0.89/(log10 Re)^2.58 (DeLaurier), laminar Cdf = 2 x 1.328/sqrt(Re) "
                               "(Blasius), or none", choices=tuple(FRICTION_CODES)))
    """"turbulent": Cdf = 0.89/(log10 Re)^2.58 (both sides, DeLaurier's, for Re ~ 10^6);
    "laminar": Blasius' flat plate, Cdf = 2 x 1.328/sqrt(Re) on both sides (an attached laminar
    boundary layer, the regime of a smooth plate at Re ~ 10^5); "none": no friction."""
    dynamic_stall: bool = declared(S(True, "-", "MST-improved three-regime classification "
                                     "(paper: on)"))
    """MST-improved three-regime classification on (the seed paper uses MST improved)."""
    ds_ratio: float = declared(S(2.0, "-", "dynamic stall when V_res/|hdot| < ds_ratio "
                                 "(unverified stand-in)", lo=0, lo_open=True))
    """Dynamic stall when V_res/|hdot| < ds_ratio: unverified stand-in of docs/notes/mst.md §2."""
    ds_factor: float = declared(S(2.0, "-", "in dynamic stall the attached model holds up to "
                                  "ds_factor * alpha_stall (paper: double)", lo=1))
    """In dynamic stall the attached model holds up to ds_factor*alpha_stall (paper: double)."""
    ds_limit: str = declared(S("clip", "-", "reading of the dynamic-stall range beyond "
                               "ds_factor*alpha_stall: separate (post-stall flow) or clip (the "
                               "attached model with the angle bounded there)",
                               choices=("separate", "clip")))
    """The paper's "maintains the aerodynamic characteristics of the attached flow range until
    the resultant angle of attack is bounded by the double static stall angle" read two ways:
    "separate" -- attached up to ds_factor*alpha_stall, post-stall beyond; "clip" -- while the
    dynamic-stall criterion holds the strip stays attached, its circulatory angle bounded so
    that the leading-edge flow angle does not exceed ds_factor*alpha_stall (default: the
    paper's "bounded", and the secondary note's instantaneous C_L,max up to ~2x static;
    docs/MODEL.md)."""
    ds_suction: bool = declared(S(True, "-", "keep the leading-edge suction in the "
                                  "dynamic-stall range"))
    """In the dynamic-stall range keep the leading-edge suction T_s (True, attached model
    unchanged) or drop it (False: the separated leading edge carries no suction, the
    attached normal force is kept). The paper does not say; see docs/MODEL.md#dynamic-stall-range-the-reading-and-its-evidence."""
    separation: bool = declared(S(True, "-", "false: always attached flow (analytic tests, "
                                  "linear studies)"))
    """False: always attached flow (for the analytic tests and linear studies)."""
    regime_blend: float = declared(S(math.radians(0.5), "rad", "width of the band of the "
                                     "leading-edge flow angle over which the regime switches at "
                                     "alpha_stall and ds_factor*alpha_stall (and the clip's "
                                     "bound) are blended smoothly (0.5 deg, by measurement); 0 = "
                                     "hard switch", lo=0, hi=0.2))
    """Width (rad, on |alpha_le|) of the band centred on each angle threshold over which the
    loads pass smoothly (C2 quintic step) from one regime's equations to the next, and over
    which the clip's bound sets in (its integral, a smooth ramp); 0: the hard switch. 0.5 deg
    by measurement (studies/regime_blend.py): with ``ds_ratio_blend`` 0.05 the one-period map
    of the 12 Hz orbit is smooth to 2e-8 m/s (1e-9 with the two-wing model; the rest steps of
    Exudyn's Newton iterations), the hard switch's to 1.5e-4 m/s in v_x, 2e-3 m/s in v_z (for
    perturbations up to 1e-3 m/s), and the cycle means of a 12 Hz tethered run, a free
    flight and the trimmed orbit stay within 0.2 % of the hard switch's (whose own
    time-step error at 0.5 ms, halving the step, is larger: 0.5 % of the thrust)."""
    ds_ratio_blend: float = declared(S(0.05, "-", "width of the band of V_res/|hdot| over "
                                       "which the dynamic-stall criterion is blended smoothly "
                                       "(by measurement, with regime_blend); 0 = hard switch",
                                       lo=0, hi=2))
    """Width (on the ratio V_res/|hdot|) of the band centred on ``ds_ratio`` over which a strip
    passes smoothly from the dynamic-stall equations to the static ones; 0: the hard switch.
    0.05 by measurement, with ``regime_blend`` (its docstring)."""

    def __post_init__(self):   # every field against its declaration (settings.py)
        check_fields(self, "aero_params.")


_DEFAULT = MSTParams()


# --------------------------------------------------------------------------------------------
# Theodorsen functions
# --------------------------------------------------------------------------------------------
def theodorsen_exact(k):
    """Exact Theodorsen function C(k) = H1(k) / (H1(k) + i H0(k)), Hankel functions of 2nd kind.

    ``k = omega b / U = omega c / (2U)`` > 0 (scalar or array); returns a complex array.
    """
    from scipy.special import hankel2

    k = np.asarray(k, dtype=float)
    if not np.all(np.isfinite(k)) or np.any(k <= 0.0):
        raise ValueError("theodorsen_exact: argument 'k' must be finite and > 0")
    h1 = hankel2(1, k)
    h0 = hankel2(0, k)
    return h1 / (h1 + 1j * h0)


def jones_coefficients(AR):
    """Scherer's fit (via DeLaurier) of R.T. Jones' finite-wing function: (C1, C2).

    C1 = 0.5 AR/(2.32 + AR), C2 = 0.181 + 0.772/AR; AR = inf gives (0.5, 0.181).
    """
    AR = float(AR)
    if math.isnan(AR) or AR <= 0.0:
        raise ValueError(f"jones_coefficients: argument 'AR' must be > 0, got {AR!r}")
    if math.isinf(AR):
        return 0.5, 0.181
    return 0.5 * AR / (2.32 + AR), 0.181 + 0.772 / AR


def modified_theodorsen(k, AR):
    """DeLaurier's modified Theodorsen function: (F', G', G'/k) for reduced frequency k >= 0.

    F' = 1 - C1 k^2/(k^2 + C2^2), G' = -C1 C2 k/(k^2 + C2^2); G'/k = -C1 C2/(k^2 + C2^2) is
    evaluated in this closed form, finite at k = 0 (-> -C1/C2). k = inf gives (1 - C1, 0, 0).
    The finite-wing factor AR/(2+AR) is NOT included (C_Jones = AR/(2+AR) (F' + iG')).
    """
    C1, C2 = jones_coefficients(AR)
    k = np.abs(np.asarray(k, dtype=float))
    if np.any(np.isnan(k)):
        raise ValueError("modified_theodorsen: argument 'k' must not be NaN")
    with np.errstate(invalid="ignore", over="ignore"):
        den = 1.0 / (k * k + C2 * C2)
        inf = np.isinf(k)
        F = np.where(inf, 1.0 - C1, 1.0 - C1 * (k * k) * den)
        G = np.where(inf, 0.0, -C1 * C2 * k * den)
    G_over_k = -C1 * C2 * den
    return F, G, G_over_k


# --------------------------------------------------------------------------------------------
# Strip loads
# --------------------------------------------------------------------------------------------
_ARG_NAMES = ("c", "dy", "U", "hdot", "hddot", "theta", "theta_dot", "theta_ddot",
              "theta_bar", "theta_a", "omega")


def _as_float(x):
    """Python float for scalars (fast arithmetic), float64 array otherwise."""
    if type(x) is float:
        return x
    if isinstance(x, np.ndarray):
        if x.ndim > 0:
            return x if x.dtype == np.float64 else x.astype(float)
        return float(x)
    try:
        return float(x)
    except TypeError:
        a = np.asarray(x, dtype=float)
        return float(a) if a.ndim == 0 else a


def _min(x):
    return x if type(x) is float else float(x.min())


def _raise_nonfinite(values):
    """Name the first argument that holds a NaN or inf (called only when a result is not finite)."""
    for name, v in values.items():
        if not np.isfinite(v).all():
            raise ValueError(f"strip_loads: argument '{name}' contains non-finite values (NaN/inf)")
    raise ValueError("strip_loads: the inputs are finite but the loads overflowed (non-finite "
                     "result); check the magnitudes of the arguments")


def strip_loads(c, dy, U, hdot, hddot, theta, theta_dot, theta_ddot, theta_bar, theta_a, omega,
                params: MSTParams = _DEFAULT, *, alpha0=None) -> dict:
    """Sectional MST loads of one or many strips (vectorised, see the module docstring).

    Parameters (scalars or arrays of one broadcastable shape, SI units, rad):
        c chord (> 0), dy strip width (>= 0), U free stream (> 0), hdot/hddot plunge rate and
        acceleration (h positive DOWN), theta/theta_dot/theta_ddot chord pitch relative to U and
        its derivatives (nose up +), theta_bar mean chord pitch relative to U, theta_a
        flapping-axis incidence relative to U, omega = 2 pi f (>= 0; k = c omega/(2U) per strip).
        params: :class:`MSTParams`.
        alpha0: optional per-strip zero-lift angle (rad) overriding ``params.alpha0``
            (e.g. from the local camber).

    Returns a dict of float arrays of the broadcast shape (``regime`` int8):
        N, N_c, N_a (normal force, N), Fx (chordwise, + forward), M_le (about the LE, nose up +),
        P (power absorbed, W), L, T (lift and thrust relative to U), alpha (3/4-chord angle),
        alpha_eff (alpha'), alpha_le (LE flow angle), regime (0/1/2), k, V (1/4-chord speed),
        V_res (inflow resultant sqrt(V_x^2 + V_n^2) used by the dynamic-stall ratio).

    Raises ValueError naming the argument for U <= 0, c <= 0, dy < 0, omega < 0 or any NaN/inf
    (non-finite values are detected from the results, which every argument reaches, and then
    attributed to the argument; numpy floating-point warnings are silenced inside).
    """
    c = _as_float(c)
    dy = _as_float(dy)
    U = _as_float(U)
    omega = _as_float(omega)
    for name, v, strict, what in (("U", U, True, "free-stream speed"), ("c", c, True, "chord"),
                                  ("dy", dy, False, "strip width"),
                                  ("omega", omega, False, "flapping circular frequency")):
        m = _min(v)
        if (m <= 0.0) if strict else (m < 0.0):
            raise ValueError(f"strip_loads: argument '{name}' ({what}) must be "
                             f"{'> 0' if strict else '>= 0'}, got {m!r}")
    if not isinstance(params, MSTParams):
        raise ValueError("strip_loads: argument 'params' must be an MSTParams")
    a0 = params.alpha0 if alpha0 is None else _as_float(alpha0)
    args = (c, dy, U, _as_float(hdot), _as_float(hddot), _as_float(theta), _as_float(theta_dot),
            _as_float(theta_ddot), _as_float(theta_bar), _as_float(theta_a), omega)
    with np.errstate(all="ignore"):
        out = _loads(*args, params, a0)
        ok = np.isfinite(out["N"] + out["alpha_eff"]).all()
    if not ok:
        values = dict(zip(_ARG_NAMES, args))
        values["alpha0"] = a0
        _raise_nonfinite(values)
    return out


#: The kinematics and attached-flow terms of a strip, as :func:`attached_flow` returns them:
#: 1/U, sin phi, hdot cos phi, c theta_dot, alpha (3/4 chord), alpha_dot, reduced frequency k,
#: alpha0 + theta_bar, alpha' (effective), alpha' + theta_bar, cos theta, sin theta, V_x, V,
#: rho/2 c dy, rho U V/2 c dy, the circulatory and apparent-mass normal forces N_c, N_a and the
#: leading-edge suction T_s. A named tuple: read by name here, unpacked as it is by the
#: compiled kernel.
AttachedFlow = namedtuple("AttachedFlow", "inv_U sphi hn ctd alpha alpha_dot k sb alpha_eff a_qc "
                          "cth sth Vx V qcd qUV Nc Na Ts")


def attached_flow(c, dy, U, hdot, hddot, theta, theta_dot, theta_ddot, theta_bar, theta_a,
                  omega, a0, C1, C2, arf, w0f, rho, eta_s, eta_inv2, d_alpha=0.0):
    """The kinematics and attached-flow terms of a strip (§1.1-1.4), for float64 arrays (this
    module) or floats (compiled as it is by ``coupling_kernel_numba``: one source for both).

    Returns an :data:`AttachedFlow` (its fields named there)."""
    inv_U = 1.0 / U
    phi = theta - theta_a
    cphi = np.cos(phi)
    sphi = np.sin(phi)
    hn = hdot * cphi                                     # plunge velocity normal to the chord
    ctd = c * theta_dot
    # 3/4-chord angle of attack and its rate (§1.1)
    alpha = (hn + 0.75 * ctd + U * (theta - theta_bar)) * inv_U
    alpha_dot = (hddot * cphi - hdot * theta_dot * sphi + 0.75 * c * theta_ddot
                 + U * theta_dot) * inv_U
    # modified Theodorsen function (§1.2), closed form G'/k
    k = (0.5 * omega) * c * inv_U
    den = 1.0 / (k * k + C2 * C2)
    Fp = 1.0 - C1 * (k * k) * den
    Gk = (-C1 * C2) * den
    sb = a0 + theta_bar
    # effective angle at 3/4 chord (§1.3)
    alpha_eff = arf * (Fp * alpha + (0.5 * c * inv_U) * Gk * alpha_dot) - w0f * sb - d_alpha
    a_qc = alpha_eff + theta_bar
    # attached flow (§1.4)
    cth = np.cos(theta)
    sth = np.sin(theta)
    Vx = U * cth - hdot * sphi
    Vz = U * a_qc - 0.5 * ctd
    V = np.sqrt(Vx * Vx + Vz * Vz)
    qcd = (0.5 * rho) * c * dy                           # rho/2 c dy
    qUV = qcd * U * V                                    # rho U V/2 c dy
    Nc = (_TWO_PI * (alpha_eff + sb)) * qUV
    Na = (0.25 * math.pi * rho) * (c * c) * dy * (U * alpha_dot - 0.25 * c * theta_ddot)
    ts_ang = a_qc - 0.25 * ctd * inv_U
    a_le = a_qc - 0.75 * ctd * inv_U                     # leading-edge flow angle (§1.5)
    eta = eta_s * np.exp(-(a_le * a_le) * eta_inv2)      # suction fading with it
    Ts = (eta * _TWO_PI) * (ts_ang * ts_ang) * qUV       # leading-edge suction
    return AttachedFlow(inv_U, sphi, hn, ctd, alpha, alpha_dot, k, sb, alpha_eff, a_qc, cth, sth,
                        Vx, V, qcd, qUV, Nc, Na, Ts)


def suction_inv2(p: MSTParams) -> float:
    """1/suction_fade^2 of the suction's Gaussian fade (0: no fade), as attached_flow takes it."""
    return 0.0 if p.suction_fade == 0.0 else 1.0 / (p.suction_fade * p.suction_fade)


def blend_step(x, b: float):
    """The regime weight of a criterion x (> 0: beyond the threshold) blended over the band
    |x| < b/2: 0 below, 1 above, the C2 quintic step 6t^5 - 15t^4 + 10t^3 (t = x/b + 1/2)
    between; b = 0: the hard switch x > 0."""
    if b == 0.0:
        return (np.asarray(x) > 0.0).astype(float)
    t = np.clip(x / b + 0.5, 0.0, 1.0)
    return t * t * t * (t * (6.0 * t - 15.0) + 10.0)


def blend_ramp(x, b: float):
    """The integral of :func:`blend_step`: max(x, 0) outside the band |x| < b/2,
    b t^4 (t^2 - 3t + 5/2) inside (C3, >= max(x, 0) by at most 5 b/64 at x = 0)."""
    if b == 0.0:
        return np.maximum(x, 0.0)
    t = np.clip(x / b + 0.5, 0.0, 1.0)
    return np.where(x >= 0.5 * b, x, b * (t * t) * (t * t) * (t * (t - 3.0) + 2.5))


def _attached_loads(fl, c, dy, U, hdot, theta_dot, theta_ddot, p, a0):
    """(F_x, N, M_le, P) of the attached equations (§1.4) from ``attached_flow``'s output."""
    (inv_U, sphi, hn, ctd, alpha, alpha_dot, k, sb, alpha_eff, a_qc, cth, sth, Vx, V, qcd,
     qUV, Nc, Na, Ts) = fl
    Fx = Ts
    if (a0 != 0.0) if type(a0) is float else np.any(a0 != 0.0):
        Fx = Fx + (_TWO_PI * a0) * a_qc * qUV           # -D_cam
    if p.friction != "none":
        Re = np.maximum(U * c / p.nu, 10.0)              # floor keeps log10(Re) >= 1
        Cdf = (0.89 / np.log10(Re) ** 2.58 if p.friction == "turbulent"
               else LAMINAR_CDF / np.sqrt(Re))
        Fx = Fx - Cdf * qcd * (Vx * Vx)
    N = Nc + Na
    Ma = -(math.pi * p.rho / 16.0) * dy * (c * c * c) * (theta_dot * U + c * theta_ddot / 8.0)
    if p.cmac != 0.0:
        Ma = Ma + p.cmac * qUV * c                       # + M_ac (free couple)
    M_le = -0.25 * c * Nc - 0.5 * c * Na + Ma
    P = Fx * hdot * sphi + N * (hn + 0.25 * ctd) + Na * (0.25 * ctd) - Ma * theta_dot
    return Fx, N, M_le, P


def _separated_loads(fl, Vn, V_res, c, p):
    """(N_c, N_a, N, M_le, P) of the post-stall equations (§1.6); F_x = 0."""
    hn, ctd, qcd, Na = fl.hn, fl.ctd, fl.qcd, fl.Na
    Nc_s = p.cd_cf * qcd * V_res * Vn
    Na_s = 0.5 * Na
    N_s = Nc_s + Na_s
    return Nc_s, Na_s, N_s, -0.5 * c * N_s, N_s * (hn + 0.5 * ctd)


def _switched_loads(flow, fl, alpha_le, V_res, Vn, hdot, att, p, a0):
    """The loads with the hard regime switch: (N, N_c, N_a, F_x, M_le, P, alpha', V, regime).
    ``att``: (c, dy, U, hdot, theta_dot, theta_ddot) of :func:`_attached_loads`."""
    regime = np.zeros(np.shape(fl.Nc + fl.Na), dtype=np.int8)
    if p.separation:
        ale = np.abs(alpha_le)
        if p.dynamic_stall:
            dyn = V_res < p.ds_ratio * np.abs(hdot)      # V_res/|hdot| < ds_ratio, hdot=0 -> False
            lim = np.where(dyn, p.ds_factor * p.alpha_stall, p.alpha_stall)
            # ds_factor >= 1, so lim >= alpha_stall: 0 + 0, 1 + 0 or 1 + 1
            regime = (ale > p.alpha_stall).astype(np.int8) + (ale > lim)
            if p.ds_limit == "clip":
                clip = dyn & (ale > lim)
                if np.any(clip):   # attached, the circulatory angle bounded at +-lim
                    d_alpha = np.where(clip, alpha_le - np.copysign(lim, alpha_le), 0.0)
                    fl = attached_flow(*flow, d_alpha)
                    regime = np.where(clip, np.int8(DYNAMIC_STALL), regime).astype(np.int8)
        else:
            regime = 2 * (ale > p.alpha_stall).astype(np.int8)
    Fx, N, M_le, P = _attached_loads(fl, *att, p, a0)
    sphi, Nc, Na, Ts = fl.sphi, fl.Nc, fl.Na, fl.Ts
    if p.separation:
        if not p.ds_suction:
            Fx = np.where(regime == DYNAMIC_STALL, Fx - Ts, Fx)
            P = np.where(regime == DYNAMIC_STALL, P - Ts * hdot * sphi, P)
        sep = regime == SEPARATED
        if np.any(sep):
            Nc_s, Na_s, N_s, M_s, P_s = _separated_loads(fl, Vn, V_res, att[0], p)
            Nc = np.where(sep, Nc_s, Nc)
            Na = np.where(sep, Na_s, Na)
            N = np.where(sep, N_s, N)
            Fx = np.where(sep, 0.0, Fx)
            M_le = np.where(sep, M_s, M_le)
            P = np.where(sep, P_s, P)
    return N, Nc, Na, Fx, M_le, P, fl.alpha_eff, fl.V, regime


def _blended_loads(flow, fl, alpha_le, V_res, Vn, hdot, att, p, a0):
    """The loads with the regime switches blended (``regime_blend``, ``ds_ratio_blend``): the
    weighted sum of the attached, the dynamic-stall and the post-stall equations, the weights
    products of :func:`blend_step` of each criterion; the clip's bound set in by
    :func:`blend_ramp`. Returns what :func:`_switched_loads` returns; ``regime`` is 2 where
    the post-stall share is > 0, else 1 where a dynamic-stall share beyond alpha_stall (or
    the clip) is, else 0 (pure attached equations)."""
    b = p.regime_blend
    ale = np.abs(alpha_le)
    s1 = blend_step(ale - p.alpha_stall, b)
    Fx0, N0, M0, P0 = _attached_loads(fl, *att, p, a0)
    sphi, Nc0, Na0, Ts0 = fl.sphi, fl.Nc, fl.Na, fl.Ts
    Ncs, Nas, Ns, Ms, Ps = _separated_loads(fl, Vn, V_res, att[0], p)
    fld, d_alpha, drop = fl, 0.0, 0.0
    if p.dynamic_stall:
        with np.errstate(divide="ignore"):
            ratio = V_res / np.abs(hdot)                 # hdot = 0: inf, no dynamic stall
        wd = blend_step(p.ds_ratio - ratio, p.ds_ratio_blend)
        lim = p.ds_factor * p.alpha_stall
        if p.ds_limit == "clip":    # dynamic stall: attached, the angle bounded at +-lim
            d_alpha = np.copysign(blend_ramp(ale - lim, b), alpha_le)
            ws = (1.0 - wd) * s1
            # where the bound is not reached the dynamic-stall loads are the attached ones
            # (one share: a strip without post-stall or clipped share is exactly attached)
            wa = np.where(d_alpha != 0.0, wd, 0.0)
            if np.any(d_alpha != 0.0):
                fld = attached_flow(*flow, d_alpha)
            Fxa, Na_, Ma_, Pa = _attached_loads(fld, *att, p, a0) if fld is not fl else (
                Fx0, N0, M0, P0)
            drop = wd * s1 * fld.Ts
        else:                       # dynamic stall: attached up to lim, post-stall beyond
            s2 = blend_step(ale - lim, b)
            ws, wa = (1.0 - wd) * s1 + wd * s2, 0.0
            Fxa, Na_, Ma_, Pa = Fx0, N0, M0, P0
            drop = wd * (1.0 - s2) * s1 * Ts0
    else:
        wd, wa, ws = 0.0, 0.0, s1
        Fxa, Na_, Ma_, Pa = Fx0, N0, M0, P0
    w0 = 1.0 - ws - wa
    N = w0 * N0 + wa * Na_ + ws * Ns
    Nc = w0 * Nc0 + wa * fld.Nc + ws * Ncs
    Na = w0 * Na0 + wa * fld.Na + ws * Nas
    Fx = w0 * Fx0 + wa * Fxa
    M_le = w0 * M0 + wa * Ma_ + ws * Ms
    P = w0 * P0 + wa * Pa + ws * Ps
    if not p.ds_suction:            # the dynamic-stall share beyond alpha_stall: no suction
        Fx = Fx - drop
        P = P - drop * hdot * sphi
    alpha_eff = np.where(d_alpha != 0.0, (1.0 - wd) * fl.alpha_eff + wd * fld.alpha_eff,
                         fl.alpha_eff)
    V = np.where(d_alpha != 0.0, (1.0 - wd) * fl.V + wd * fld.V, fl.V)
    dyn = (wd > 0.0) & ((s1 > 0.0) | (d_alpha != 0.0))
    regime = np.where(ws > 0.0, np.int8(SEPARATED),
                      np.where(dyn, np.int8(DYNAMIC_STALL), np.int8(ATTACHED))).astype(np.int8)
    return N, Nc, Na, Fx, M_le, P, alpha_eff, V, regime


def _loads(c, dy, U, hdot, hddot, theta, theta_dot, theta_ddot, theta_bar, theta_a, omega, p, a0):
    """Computation of :func:`strip_loads` on validated inputs (floats or float64 arrays)."""
    # finite-wing constants
    AR = float(p.aspect_ratio)
    C1, C2 = jones_coefficients(AR)
    if math.isinf(AR):
        arf, w0f = 1.0, 0.0
    else:
        arf, w0f = AR / (2.0 + AR), 2.0 / (2.0 + AR)
    rho = p.rho

    flow = (c, dy, U, hdot, hddot, theta, theta_dot, theta_ddot, theta_bar, theta_a, omega, a0,
            C1, C2, arf, w0f, rho, p.eta_s, suction_inv2(p))
    fl = attached_flow(*flow)
    (inv_U, sphi, hn, ctd, alpha, alpha_dot, k, sb, alpha_eff, a_qc, cth, sth, Vx, V, qcd,
     qUV, Nc, Na, Ts) = fl

    # flow regime (§1.5, §2 stand-in); the inflow of the ratio test and of the post-stall model
    alpha_le = a_qc - 0.75 * ctd * inv_U
    Vn = hn + 0.5 * ctd + U * sth                        # mid-chord normal velocity (§1.6)
    V_res = np.sqrt(Vx * Vx + Vn * Vn)
    att = (c, dy, U, hdot, theta_dot, theta_ddot)
    blended = p.separation and (p.regime_blend > 0.0 or p.ds_ratio_blend > 0.0)
    N, Nc, Na, Fx, M_le, P, alpha_eff, V, regime = (_blended_loads if blended else
                                                    _switched_loads)(flow, fl, alpha_le, V_res,
                                                                     Vn, hdot, att, p, a0)
    L = N * cth + Fx * sth
    T = Fx * cth - N * sth

    out = {"N": N, "N_c": Nc, "N_a": Na, "Fx": Fx, "M_le": M_le, "P": P, "L": L, "T": T,
           "alpha": alpha, "alpha_eff": alpha_eff, "alpha_le": alpha_le, "regime": regime,
           "k": k, "V": V, "V_res": V_res}
    shape = np.shape(N)          # N depends on every argument: the broadcast shape
    for key, v in out.items():
        if type(v) is not np.ndarray or v.shape != shape:
            out[key] = np.array(np.broadcast_to(v, shape), dtype=np.int8 if key == "regime"
                                else float)
    return out
