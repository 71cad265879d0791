"""Closed-form tests of the DeLaurier modified strip theory (orni_exudyn.aero.mst).

Test ids follow docs/notes/mst.md §4 (T1-T5, T7) plus dynamic stall, vectorisation,
power consistency and input errors. Tolerances are stated with their reason at each assert.
"""
import functools
import dataclasses
import math
import warnings

import numpy as np
import pytest

from orni_exudyn.aero.mst import (
    ATTACHED,
    DYNAMIC_STALL,
    SEPARATED,
    MSTParams,
    blend_ramp,
    blend_step,
    jones_coefficients,
    modified_theodorsen,
    strip_loads,
    theodorsen_exact,
)

#: the closed forms below are DeLaurier's model with his constant suction efficiency 0.98 (the
#: default fades it with the leading-edge angle, aero/mst.py suction_fade; its own tests set it)
#: and its hard regime switch (the default blends it over narrow bands, regime_blend and
#: ds_ratio_blend; the tests of the blend set their widths): every MSTParams of this file
#: starts from it
MSTParams = functools.partial(MSTParams, eta_s=0.98, suction_fade=0.0, regime_blend=0.0,
                              ds_ratio_blend=0.0)

ARGS = ("c", "dy", "U", "hdot", "hddot", "theta", "theta_dot", "theta_ddot", "theta_bar",
        "theta_a", "omega")

# Note §4 table: k -> (exact F, G), (DeLaurier AR->inf F', G'), (DeLaurier AR = 6 F', G')
TABLE = {
    0.05: ((0.9090, -0.1306), (0.9646, -0.1283), (0.9908, -0.0567)),
    0.10: ((0.8319, -0.1723), (0.8831, -0.2116), (0.9659, -0.1054)),
    0.20: ((0.7276, -0.1886), (0.7251, -0.2488), (0.8939, -0.1643)),
    0.50: ((0.5979, -0.1507), (0.5579, -0.1600), (0.7394, -0.1614)),
    1.00: ((0.5394, -0.1003), (0.5159, -0.0876), (0.6710, -0.1019)),
}
TABLE_TOL = 5e-4  # the table is printed to 4 decimals (rounding <= 5e-5); 5e-4 as briefed


def call(params=MSTParams(), **kw):
    base = dict(c=0.1, dy=0.05, U=10.0, hdot=0.0, hddot=0.0, theta=0.0, theta_dot=0.0,
                theta_ddot=0.0, theta_bar=0.0, theta_a=0.0, omega=0.0)
    base.update(kw)
    return strip_loads(*(base[a] for a in ARGS), params=params)


# ------------------------------------------------------------------------------------------
# T1 function identities
# ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("AR", [2.0, 4.0, 5.58, 6.0, 14.0, math.inf])
def test_t1_identities(AR):
    C1, C2 = jones_coefficients(AR)
    F0, G0, Gk0 = modified_theodorsen(0.0, AR)
    assert F0 == 1.0 and G0 == 0.0                       # exact: k^2 = 0 in the closed form
    assert Gk0 == pytest.approx(-C1 / C2, rel=1e-15)     # finite closed form, no 0/0 guard
    # G'/k of the closed form equals G'(k)/k for small k (limit taken from above)
    _, Gs, Gks = modified_theodorsen(1e-6, AR)
    assert Gs / 1e-6 == pytest.approx(float(Gks), rel=1e-12)
    assert float(Gks) == pytest.approx(-C1 / C2, rel=1e-10)  # O(k^2/C2^2) = 1e-11 deviation
    Finf, Ginf, _ = modified_theodorsen(math.inf, AR)
    assert Finf == pytest.approx(1.0 - C1, rel=1e-15) and Ginf == 0.0
    Fbig, Gbig, _ = modified_theodorsen(1e7, AR)
    assert Fbig == pytest.approx(1.0 - C1, abs=1e-12)  # C1 C2^2/k^2 < 1e-14
    # minimum of G' at k = C2: value -C1/2 and F' = 1 - C1/2 (exact algebra)
    Fm, Gm, _ = modified_theodorsen(C2, AR)
    assert Gm == pytest.approx(-C1 / 2, rel=1e-14)
    assert Fm == pytest.approx(1 - C1 / 2, rel=1e-14)
    ks = np.linspace(0.0, 5.0, 500001)                   # grid step 1e-5
    _, Gg, _ = modified_theodorsen(ks, AR)
    assert abs(ks[np.argmin(Gg)] - C2) <= 1e-5
    assert Gg.min() >= -C1 / 2 - 1e-15
    # C_Jones(0) = AR/(2+AR) (F' + iG') at k = 0
    arf = 1.0 if math.isinf(AR) else AR / (2 + AR)
    assert arf * complex(F0, G0) == pytest.approx(AR / (2 + AR) if not math.isinf(AR) else 1.0)
    if AR == math.inf:
        assert (C1, C2) == (0.5, 0.181)
        assert Finf == 0.5                               # Theodorsen's C(inf) = 1/2


@pytest.mark.parametrize("AR,C1,C2", [(math.inf, .5, .181), (6, .3606, .3097),
                                      (4, .3165, .3740), (2, .2315, .5670)])
def test_t1_coefficient_table(AR, C1, C2):
    c1, c2 = jones_coefficients(AR)
    assert c1 == pytest.approx(C1, abs=5e-5) and c2 == pytest.approx(C2, abs=5e-5)  # 4 decimals


@pytest.mark.parametrize("k", sorted(TABLE))
def test_t1_table_values(k):
    exact, dl_inf, dl_6 = TABLE[k]
    C = theodorsen_exact(k)
    assert abs(C.real - exact[0]) < TABLE_TOL and abs(C.imag - exact[1]) < TABLE_TOL
    F, G, Gk = modified_theodorsen(k, math.inf)
    assert abs(F - dl_inf[0]) < TABLE_TOL and abs(G - dl_inf[1]) < TABLE_TOL
    assert Gk * k == pytest.approx(float(G), rel=1e-14)
    F, G, _ = modified_theodorsen(k, 6.0)
    assert abs(F - dl_6[0]) < TABLE_TOL and abs(G - dl_6[1]) < TABLE_TOL
    assert np.all(np.isfinite(theodorsen_exact(np.array([k, 10 * k]))))


def test_t1_theodorsen_exact_limits():
    # C(k) -> 1 for k -> 0 (like 1 - (pi/2) k), -> 1/2 for k -> inf
    assert abs(theodorsen_exact(1e-6) - 1.0) < 1e-4
    assert abs(theodorsen_exact(1e4) - 0.5) < 1e-4
    with pytest.raises(ValueError, match="'k'"):
        theodorsen_exact(0.0)


# ------------------------------------------------------------------------------------------
# T2 steady limit
# ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("AR", [6.0, 5.58, 14.0])
@pytest.mark.parametrize("alpha0", [0.0, math.radians(0.5)])
@pytest.mark.parametrize("omega", [0.0, 40.0])
def test_t2_steady(AR, alpha0, omega):
    tb = math.radians(5.0)
    U, c, dy, rho = 10.0, 0.1, 0.05, 1.225
    p = MSTParams(aspect_ratio=AR, alpha0=alpha0, friction="none")
    r = call(p, theta=tb, theta_bar=tb, theta_a=math.radians(3.0), omega=omega, U=U, c=c, dy=dy)
    q = 0.5 * rho * U ** 2
    assert float(r["alpha"]) == 0.0                               # exactly: theta - theta_bar = 0
    ae = -2 * (alpha0 + tb) / (2 + AR)
    assert float(r["alpha_eff"]) == pytest.approx(ae, rel=1e-13)  # independent of k (alpha=0)
    V = U * math.sqrt(math.cos(tb) ** 2 + (ae + tb) ** 2)
    assert float(r["V"]) == pytest.approx(V, rel=1e-13)
    # finite-wing thin airfoil: N_c/(q c dy) = (V/U) 2 pi AR/(AR+2) (alpha0 + theta_bar)
    cl = 2 * math.pi * AR / (AR + 2) * (alpha0 + tb)
    assert float(r["N_c"]) / (q * c * dy) == pytest.approx(V / U * cl, rel=1e-12)
    assert float(r["N_a"]) == 0.0 and float(r["N"]) == float(r["N_c"])
    ratio = float(r["N_c"]) / (q * c * dy) / cl                  # = V/U, 0.9983 at AR 6, 5 deg
    assert 0.99 < ratio < 1.0
    # leading-edge suction (+ camber thrust when alpha0 != 0), no friction
    Ts = 0.98 * 2 * math.pi * (ae + tb) ** 2 * q * (V / U) * c * dy
    Dcam = -2 * math.pi * alpha0 * (ae + tb) * q * (V / U) * c * dy
    assert float(r["Fx"]) == pytest.approx(Ts - Dcam, rel=1e-12)
    assert float(r["regime"]) == ATTACHED
    # no motion: no power
    assert float(r["P"]) == 0.0


@pytest.mark.parametrize("deg", [2.0, 6.0, 10.0, 12.5])
def test_suction_fades_as_a_gaussian_of_the_leading_edge_angle(deg):
    """A static attached plate: with ``suction_fade`` the suction force is the constant-efficiency
    one times exp(-(alpha_le/suction_fade)^2), alpha_le the leading-edge flow angle; the normal
    force is unchanged (no other term sees the fade)."""
    tb = math.radians(deg)
    fade = math.radians(13.5)
    p0 = MSTParams(aspect_ratio=5.58, friction="none")
    kw = dict(theta=tb, theta_bar=tb, theta_a=0.0, omega=0.0, U=10.0, c=0.1, dy=0.05)
    r0 = call(p0, **kw)
    r1 = call(dataclasses.replace(p0, suction_fade=fade), **kw)
    ale = float(r0["alpha_le"])
    assert float(r1["Fx"]) == pytest.approx(float(r0["Fx"]) * math.exp(-(ale / fade) ** 2),
                                            rel=1e-13)
    assert float(r1["N"]) == float(r0["N"])


def test_suction_fade_of_13_5_deg_matches_the_flat_plate_data():
    """The fade's 13.5 deg against the suction a thin flat plate keeps at low Reynolds number:
    Pelletier & Mueller's plate (Re 1.4e5, docs/notes/mst.md §2: C_L, C_D at 10, 15, 20 deg),
    whose chordwise force C_L sin a - C_D cos a + C_D0 over the full-suction C_L^2/(2 pi) gives
    the efficiency kept, 0.58 / 0.29 / 0.09; 0.98 exp(-(a/13.5)^2) gives 0.57 / 0.28 / 0.11
    (within 0.02 each: the table's two digits in C_D are 0.01 of the efficiency at 10 deg and
    0.015 at 20 deg)."""
    a = np.radians([10.0, 15.0, 20.0])
    CL, CD, CD0 = np.array([0.50, 0.70, 0.75]), np.array([0.08, 0.18, 0.28]), 0.015
    kept = (CL * np.sin(a) - CD * np.cos(a) + CD0) / (CL ** 2 / (2 * np.pi))
    from orni_exudyn.aero.mst import SUCTION_FADE_FLAT_PLATE as fade

    assert fade == pytest.approx(math.radians(13.5))
    model = 0.98 * np.exp(-(a / fade) ** 2)
    assert np.abs(model - kept).max() < 0.02


def test_t2_friction():
    U, c, dy, th = 10.0, 0.1, 0.05, math.radians(4.0)
    r0 = call(MSTParams(friction="none"), theta=th, theta_bar=th, U=U, c=c, dy=dy)
    r1 = call(MSTParams(), theta=th, theta_bar=th, U=U, c=c, dy=dy)
    Re = U * c / 1.5e-5
    Df = 0.89 / math.log10(Re) ** 2.58 * 0.5 * 1.225 * (U * math.cos(th)) ** 2 * c * dy
    assert float(r0["Fx"] - r1["Fx"]) == pytest.approx(Df, rel=1e-12)
    assert float(r0["N"]) == float(r1["N"])


def test_t2_laminar_friction_is_blasius_on_both_sides():
    """friction="laminar": the drag of Blasius' flat plate, 1.328/sqrt(Re) per side, on the
    chordwise flow; below the turbulent formula at the wing's Re (8e4: 0.0094 against 0.0147)."""
    U, c, dy, th = 12.0, 0.1, 0.05, math.radians(3.0)
    r0 = call(MSTParams(friction="none"), theta=th, theta_bar=th, U=U, c=c, dy=dy)
    rl = call(MSTParams(friction="laminar"), theta=th, theta_bar=th, U=U, c=c, dy=dy)
    rt = call(MSTParams(), theta=th, theta_bar=th, U=U, c=c, dy=dy)
    Re = U * c / 1.5e-5
    Df = 2.0 * 1.328 / math.sqrt(Re) * 0.5 * 1.225 * (U * math.cos(th)) ** 2 * c * dy
    assert float(r0["Fx"] - rl["Fx"]) == pytest.approx(Df, rel=1e-12)
    assert 0.6 < float(r0["Fx"] - rl["Fx"]) / float(r0["Fx"] - rt["Fx"]) < 0.7
    assert float(rl["N"]) == float(r0["N"])


# ------------------------------------------------------------------------------------------
# T3 Garrick pure plunge, AR -> inf
# ------------------------------------------------------------------------------------------
GARRICK = MSTParams(aspect_ratio=math.inf, eta_s=1.0, alpha0=0.0, friction="none",
                    separation=False)
ETA_MODEL = {0.1: 0.934, 0.2: 0.811, 0.5: 0.604, 1.0: 0.531}   # docs/notes/mst.md §4, DeLaurier AR->inf fit
ETA_EXACT = {0.1: 0.868, 0.2: 0.777, 0.5: 0.636, 1.0: 0.558}   # Garrick with exact C(k)


def garrick_cycle(k, params=GARRICK, n=2000):
    c, U, dy, rho = 0.2, 10.0, 1.0, 1.225
    b = c / 2
    omega = 2 * U * k / c
    h0 = 0.02 * b
    t = np.arange(n) / n * (2 * np.pi / omega)                   # one period, endpoint excluded
    wt = omega * t
    hdot = h0 * omega * np.sin(wt)                               # h = -h0 cos(wt), down +
    hddot = h0 * omega ** 2 * np.cos(wt)
    r = strip_loads(c, dy, U, hdot, hddot, 0.0, 0.0, 0.0, 0.0, 0.0, omega, params=params)
    q = 0.5 * rho * U ** 2
    return r, wt, q * c * dy, U, (h0 / b)


@pytest.mark.parametrize("k", [0.1, 0.2, 0.5, 1.0])
def test_t3_garrick_plunge(k):
    r, wt, qcdy, U, hb = garrick_cycle(k)
    F, G, _ = (float(x) for x in modified_theodorsen(k, math.inf))
    CT = r["T"].mean() / qcdy
    CP = r["P"].mean() / (qcdy * U)
    CT_ref = math.pi * k ** 2 * hb ** 2 * (F ** 2 + G ** 2)
    CP_ref = math.pi * k ** 2 * hb ** 2 * F
    # 1e-3 relative as briefed; the only model deviation from the linear result is the
    # V/U = sqrt(1 + alpha'^2) factor, alpha' <= 0.02 k |C|, i.e. < 1e-4 relative
    assert CT == pytest.approx(CT_ref, rel=1e-3)
    assert CP == pytest.approx(CP_ref, rel=1e-3)
    eta = CT / CP
    assert eta == pytest.approx((F ** 2 + G ** 2) / F, rel=1e-3)
    # model efficiency = note's single-pole values (printed to 3 decimals)
    assert eta == pytest.approx(ETA_MODEL[k], abs=2e-3)
    # instantaneous thrust 2 pi k^2 (h0/b)^2 (F' sin + G' cos)^2, within 2e-4 of its peak
    Tin = 2 * math.pi * k ** 2 * hb ** 2 * (F * np.sin(wt) + G * np.cos(wt)) ** 2
    assert np.max(np.abs(r["T"] / qcdy - Tin)) < 2e-4 * Tin.max()
    # alpha' = Re{C alpha}: (h0 omega/U)(F sin + G cos)
    assert np.max(np.abs(r["alpha_eff"] - k * hb * (F * np.sin(wt) + G * np.cos(wt)))) < 1e-15
    # mean lift vanishes (N is odd in alpha', alpha' a pure sinusoid): round-off only
    assert abs(r["L"].mean()) < 1e-10 * np.abs(r["L"]).max()
    assert np.all(r["regime"] == ATTACHED)


@pytest.mark.parametrize("k", [0.1, 0.2, 0.5, 1.0])
def test_t3_garrick_exact_efficiency(k):
    """Garrick's efficiency with the exact C(k) differs from the model's: single-pole fit error."""
    C = complex(theodorsen_exact(k))
    eta_exact = abs(C) ** 2 / C.real
    assert eta_exact == pytest.approx(ETA_EXACT[k], abs=2e-3)    # note's 3-decimal values
    F, G, _ = (float(x) for x in modified_theodorsen(k, math.inf))
    # the fit error is real and of the size the note reports (0.066, 0.034, -0.032, -0.027)
    assert abs((F ** 2 + G ** 2) / F - eta_exact) > 0.02


def test_t3_huge_aspect_ratio_equals_inf():
    rinf, *_ = garrick_cycle(0.5, n=64)
    rbig, *_ = garrick_cycle(0.5, params=MSTParams(aspect_ratio=1e9, eta_s=1.0,
                                                   friction="none", separation=False), n=64)
    for key in ("N", "T", "P", "alpha_eff"):
        scale = np.abs(rinf[key]).max()
        assert np.max(np.abs(rinf[key] - rbig[key])) < 1e-8 * scale   # O(1/AR) = 1e-9


# ------------------------------------------------------------------------------------------
# T4 static separated flat plate
# ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("deg", [30.0, 45.0, -30.0])
def test_t4_static_separated(deg):
    th = math.radians(deg)
    U, c, dy = 10.0, 0.1, 0.05
    q = 0.5 * 1.225 * U ** 2
    r = call(theta=th, theta_bar=th, theta_a=math.radians(7.0), U=U, c=c, dy=dy, omega=30.0)
    assert int(r["regime"]) == SEPARATED
    assert float(r["V_res"]) == pytest.approx(U, rel=1e-15)          # V_hat = U exactly
    s, co = math.sin(th), math.cos(th)
    base = 1.98 * q * c * dy
    assert float(r["N"]) == pytest.approx(base * s, rel=1e-13)
    assert float(r["Fx"]) == 0.0
    assert float(r["L"]) == pytest.approx(base * s * co, rel=1e-13)
    assert -float(r["T"]) == pytest.approx(base * s * s, rel=1e-13)
    assert float(r["M_le"]) == pytest.approx(-base * s * c / 2, rel=1e-13)  # at mid-chord
    assert float(r["P"]) == 0.0


# ------------------------------------------------------------------------------------------
# T5 symmetry
# ------------------------------------------------------------------------------------------
def random_strips(n, seed, scale=1.0):
    rng = np.random.default_rng(seed)
    return dict(
        c=rng.uniform(0.03, 0.15, n), dy=rng.uniform(0.005, 0.02, n), U=rng.uniform(3, 12, n),
        hdot=scale * rng.uniform(-6, 6, n), hddot=scale * rng.uniform(-300, 300, n),
        theta=scale * rng.uniform(-0.5, 0.5, n), theta_dot=scale * rng.uniform(-20, 20, n),
        theta_ddot=scale * rng.uniform(-800, 800, n), theta_bar=scale * rng.uniform(-0.2, 0.2, n),
        theta_a=scale * rng.uniform(-0.2, 0.2, n), omega=rng.uniform(0, 80, n))


ODD = ("hdot", "hddot", "theta", "theta_dot", "theta_ddot", "theta_bar", "theta_a")


@pytest.mark.parametrize("params", [MSTParams(separation=False), MSTParams(),
                                    MSTParams(dynamic_stall=False, cmac=0.0, eta_s=0.9)])
@pytest.mark.parametrize("scale", [0.05, 1.0])
def test_t5_symmetry(params, scale):
    kw = random_strips(200, 1, scale)
    r = strip_loads(*(kw[a] for a in ARGS), params=params)
    kwm = {a: (-v if a in ODD else v) for a, v in kw.items()}
    rm = strip_loads(*(kwm[a] for a in ARGS), params=params)
    if scale == 1.0 and params.separation:
        assert len(set(np.unique(r["regime"]))) >= 2          # the case mixes regimes
    assert np.array_equal(r["regime"], rm["regime"])           # symmetric stall criterion
    for key in ("N", "N_c", "N_a", "L", "M_le", "alpha_eff", "alpha_le", "alpha"):
        np.testing.assert_allclose(rm[key], -r[key], rtol=1e-12,
                                   atol=1e-14 * np.abs(r[key]).max())
    for key in ("Fx", "T", "P", "V", "V_res", "k"):
        np.testing.assert_allclose(rm[key], r[key], rtol=1e-12,
                                   atol=1e-14 * np.abs(r[key]).max())


# ------------------------------------------------------------------------------------------
# T7 the stall test uses the leading-edge angle
# ------------------------------------------------------------------------------------------
def test_t7_leading_edge_angle_stall_test():
    p = MSTParams(dynamic_stall=False)
    U, c = 5.0, 0.1
    arf = p.aspect_ratio / (2 + p.aspect_ratio)
    # A: alpha' = 0 but alpha_le = +3/4 c |theta_dot| / U = 0.45 rad (25.8 deg) -> separated
    td = -30.0
    rA = call(p, U=U, c=c, theta_dot=td, hdot=-0.75 * c * td, hddot=-U * td)
    assert abs(float(rA["alpha_eff"])) < 1e-15                 # alpha = alpha_dot = 0 exactly
    assert float(rA["alpha_le"]) == pytest.approx(0.45, rel=1e-14)
    assert int(rA["regime"]) == SEPARATED
    # ... and its mirror image on the other half stroke (symmetric criterion)
    rAm = call(p, U=U, c=c, theta_dot=-td, hdot=0.75 * c * td, hddot=U * td)
    assert int(rAm["regime"]) == SEPARATED and float(rAm["alpha_le"]) < -p.alpha_stall
    # B: alpha' = 0.3 rad (17 deg) above stall, but alpha_le = 0 -> attached
    td = 20.0
    rB = call(p, U=U, c=c, theta_dot=td, hdot=0.3 / arf * U - 0.75 * c * td, hddot=-U * td)
    assert float(rB["alpha_eff"]) == pytest.approx(0.3, rel=1e-13)
    assert float(rB["alpha_eff"]) > p.alpha_stall
    assert abs(float(rB["alpha_le"])) < 1e-14
    assert int(rB["regime"]) == ATTACHED


# ------------------------------------------------------------------------------------------
# Dynamic stall (MST improved stand-in)
# ------------------------------------------------------------------------------------------
def test_dynamic_stall_regimes():
    p = MSTParams(ds_limit="separate")   # the separating reading's three regimes
    a_s = p.alpha_stall
    U, c = 10.0, 0.1
    th = math.radians(-20.0)
    # large plunge velocity: V_res/|hdot| = 1.31 < 2, alpha_le = 19 deg in (13, 26) deg
    kw = dict(U=U, c=c, hdot=8.0, theta=th, theta_bar=th, theta_a=th)
    r1 = call(p, **kw)
    ale = float(r1["alpha_le"])
    assert a_s < ale < 2 * a_s
    assert float(r1["V_res"]) / 8.0 < p.ds_ratio
    assert int(r1["regime"]) == DYNAMIC_STALL
    # dynamic stall keeps the attached equations exactly
    ra = call(MSTParams(separation=False), **kw)
    for key in ("N", "Fx", "M_le", "P", "L", "T"):
        assert float(r1[key]) == float(ra[key])
    # the same case without the dynamic-stall range is post-stall
    assert int(call(MSTParams(dynamic_stall=False), **kw)["regime"]) == SEPARATED
    # same alpha_le with hdot ~ 0 (steady: alpha_le = AR/(2+AR) theta_bar): post stall
    arf = p.aspect_ratio / (2 + p.aspect_ratio)
    tb = ale / arf
    for hd in (0.0, 1e-9):
        r2 = call(p, U=U, c=c, hdot=hd, theta=tb, theta_bar=tb)
        assert float(r2["alpha_le"]) == pytest.approx(ale, rel=1e-6)
        assert int(r2["regime"]) == SEPARATED
    # beyond 2 alpha_stall: separated even at V_res/|hdot| = 1.6
    r3 = call(p, U=U, c=c, hdot=8.0)
    assert float(r3["alpha_le"]) > 2 * a_s and float(r3["V_res"]) / 8.0 < p.ds_ratio
    assert int(r3["regime"]) == SEPARATED
    # below static stall the code is 0 even when the ratio criterion holds
    r4 = call(p, U=U, c=c, hdot=8.0, theta=-0.6, theta_bar=-0.6, theta_a=-0.6)
    assert abs(float(r4["alpha_le"])) <= a_s and int(r4["regime"]) == ATTACHED


def test_regime_definition_random():
    p = MSTParams(ds_limit="separate")   # the separating reading's three regimes
    kw = random_strips(2000, 7)
    r = strip_loads(*(kw[a] for a in ARGS), params=p)
    ale = np.abs(r["alpha_le"])
    dyn = r["V_res"] < p.ds_ratio * np.abs(kw["hdot"])
    expect = np.where(ale <= p.alpha_stall, 0,
                      np.where(dyn & (ale <= p.ds_factor * p.alpha_stall), 1, 2))
    assert np.array_equal(r["regime"], expect)
    assert set(np.unique(expect)) == {0, 1, 2}
    # V_res = sqrt(V_x^2 + V_n^2) of §1.4/§1.6
    phi = kw["theta"] - kw["theta_a"]
    Vx = kw["U"] * np.cos(kw["theta"]) - kw["hdot"] * np.sin(phi)
    Vn = (kw["hdot"] * np.cos(phi) + 0.5 * kw["c"] * kw["theta_dot"]
          + kw["U"] * np.sin(kw["theta"]))
    np.testing.assert_allclose(r["V_res"], np.hypot(Vx, Vn), rtol=1e-13)
    # separated strips: N_sep = Cdcf rho V_hat V_n/2 c dy + N_a/2, Fx = 0, mid-chord moment
    sep = r["regime"] == 2
    ra = strip_loads(*(kw[a] for a in ARGS), params=MSTParams(separation=False))
    Ns = 1.98 * 0.5 * 1.225 * np.hypot(Vx, Vn) * Vn * kw["c"] * kw["dy"] + 0.5 * ra["N_a"]
    np.testing.assert_allclose(r["N"][sep], Ns[sep], rtol=1e-12)
    assert np.all(r["Fx"][sep] == 0.0)
    np.testing.assert_allclose(r["M_le"][sep], -0.5 * kw["c"][sep] * Ns[sep], rtol=1e-12)
    for key in ("N", "Fx", "M_le", "P"):
        assert np.array_equal(r[key][~sep], ra[key][~sep])    # regimes 0 and 1: attached model


# ------------------------------------------------------------------------------------------
# Power = generalized forces x leading-edge velocities; decomposition identities
# ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("params", [MSTParams(), MSTParams(cmac=-0.03, alpha0=0.02)])
def test_power_consistent_with_forces_and_le_moment(params):
    kw = random_strips(500, 3)
    r = strip_loads(*(kw[a] for a in ARGS), params=params)
    phi = kw["theta"] - kw["theta_a"]
    P = (r["Fx"] * kw["hdot"] * np.sin(phi) + r["N"] * kw["hdot"] * np.cos(phi)
         - r["M_le"] * kw["theta_dot"])
    np.testing.assert_allclose(r["P"], P, rtol=1e-10, atol=1e-12 * np.abs(P).max())
    np.testing.assert_allclose(r["N"], r["N_c"] + r["N_a"], rtol=1e-14, atol=0)
    th = kw["theta"]
    np.testing.assert_allclose(r["L"], r["N"] * np.cos(th) + r["Fx"] * np.sin(th), rtol=1e-14)
    np.testing.assert_allclose(r["T"], r["Fx"] * np.cos(th) - r["N"] * np.sin(th), rtol=1e-14)


def test_apparent_mass_and_moment_terms():
    """N_a = rho pi c^2/4 (U alpha_dot - c theta_ddot/4) dy at mid-chord, dM_a about mid-chord."""
    U, c, dy, rho = 8.0, 0.12, 0.02, 1.225
    td, tdd, hdd = 3.0, 50.0, 20.0
    r = call(MSTParams(separation=False, friction="none"), U=U, c=c, dy=dy, theta_dot=td,
             theta_ddot=tdd, hddot=hdd)
    vdot2 = hdd + 0.5 * c * tdd + U * td                 # alpha_dot U - c tdd/4 (theta = 0)
    Na = rho * math.pi * c ** 2 / 4 * vdot2 * dy
    assert float(r["N_a"]) == pytest.approx(Na, rel=1e-13)
    Ma = -(rho * math.pi * c ** 3 * td * U / 16 + rho * math.pi * c ** 4 * tdd / 128) * dy
    M = -float(r["N_c"]) * c / 4 - Na * c / 2 + Ma
    assert float(r["M_le"]) == pytest.approx(M, rel=1e-13)


# ------------------------------------------------------------------------------------------
# Vectorisation
# ------------------------------------------------------------------------------------------
def test_vectorised_equals_scalar_calls():
    kw = random_strips(54, 11)
    p = MSTParams()
    r = strip_loads(*(kw[a] for a in ARGS), params=p)
    assert set(np.unique(r["regime"])) == {0, 1, 2}
    for i in range(54):
        ri = strip_loads(*(float(kw[a][i]) for a in ARGS), params=p)
        for key, v in r.items():
            assert ri[key].shape == ()
            assert ri[key] == pytest.approx(v[i], rel=1e-13, abs=1e-300), (key, i)
    assert r["regime"].dtype == np.int8
    for key, v in r.items():
        assert isinstance(v, np.ndarray) and v.shape == (54,), key


def test_broadcasting_scalars_and_arrays():
    kw = random_strips(54, 5)
    mixed = dict(kw, U=7.0, omega=30.0, theta_bar=0.05, theta_a=np.float64(0.1), dy=0.01)
    full = {a: np.broadcast_to(v, (54,)).copy() for a, v in mixed.items()}
    r1 = strip_loads(*(mixed[a] for a in ARGS))
    r2 = strip_loads(*(full[a] for a in ARGS))
    for key in r1:
        assert r1[key].shape == (54,)
        np.testing.assert_array_equal(r1[key], r2[key])
    # only one array argument still gives full-shape outputs; lists are accepted
    r3 = strip_loads([0.1, 0.2], 0.01, 5.0, 0, 0, 0.1, 0, 0, 0.1, 0, 10.0)
    assert all(v.shape == (2,) for v in r3.values())


# ------------------------------------------------------------------------------------------
# Input errors
# ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("U", [0.0, -1.0, np.array([5.0, 0.0])])
def test_nonpositive_speed_raises(U):
    with pytest.raises(ValueError, match="'U'"):
        call(U=U)


@pytest.mark.parametrize("name,value", [("c", 0.0), ("c", np.array([0.1, -0.1])), ("dy", -0.01),
                                        ("omega", -1.0)])
def test_bad_geometry_raises(name, value):
    with pytest.raises(ValueError, match=f"'{name}'"):
        call(**{name: value})


@pytest.mark.parametrize("name", ARGS)
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, "array"])
def test_nonfinite_raises_naming_argument(name, bad):
    value = np.array([0.1, math.nan, 0.2]) if bad == "array" else bad
    if name in ("U", "c") and bad == -math.inf:
        value = -math.inf          # caught by the sign check, which also names it
    with warnings.catch_warnings():
        warnings.simplefilter("error")                     # no numpy RuntimeWarning leaks
        with pytest.raises(ValueError, match=f"'{name}'"):
            call(**{name: value})
        # also in a separated and in a dynamic-stall configuration
        with pytest.raises(ValueError, match=f"'{name}'"):
            call(**dict({"theta": 0.5, "theta_bar": 0.5}, **{name: value}))
        with pytest.raises(ValueError, match=f"'{name}'"):
            call(**dict({"theta": -0.35, "theta_bar": -0.35, "theta_a": -0.35, "hdot": 8.0},
                        **{name: value}))


def test_alpha0_override_and_errors():
    kw = random_strips(10, 4)
    a0 = np.linspace(-0.02, 0.03, 10)
    r = strip_loads(*(kw[a] for a in ARGS), alpha0=a0)
    for i in (0, 9):
        ri = strip_loads(*(kw[a][i] for a in ARGS), params=MSTParams(alpha0=float(a0[i])))
        assert float(ri["N"]) == pytest.approx(r["N"][i], rel=1e-13)
    with pytest.raises(ValueError, match="'alpha0'"):
        strip_loads(*(kw[a] for a in ARGS), alpha0=np.full(10, np.nan))


@pytest.mark.parametrize("bad", [dict(rho=0.0), dict(nu=-1.0), dict(aspect_ratio=0.0),
                                 dict(aspect_ratio=math.nan), dict(alpha_stall=0.0),
                                 dict(friction="transitional"), dict(ds_factor=0.5),
                                 dict(eta_s=-0.1), dict(alpha0=math.inf), dict(ds_ratio=0.0)])
def test_params_validation(bad):
    with pytest.raises(ValueError, match=next(iter(bad))):
        MSTParams(**bad)


def test_ds_suction_off_drops_only_the_suction_of_dynamic_stall_strips():
    """ds_suction=False: strips in the dynamic-stall range lose exactly their leading-edge
    suction eta_s 2 pi (alpha' + theta_bar - c theta_dot/4U)^2 rho U V/2 c dy (and its power);
    attached and separated strips are unchanged."""
    kw = dict(c=0.1, dy=0.01, U=5.0, hdot=np.linspace(-6, 6, 25), hddot=0.0, theta=0.3,
              theta_dot=0.0, theta_ddot=0.0, theta_bar=0.05, theta_a=0.05, omega=75.0)
    on = strip_loads(**kw, params=MSTParams())
    off = strip_loads(**kw, params=MSTParams(ds_suction=False))
    ds = on["regime"] == 1
    assert ds.any() and (~ds).any()
    a = on["alpha_eff"] + 0.05
    Ts = 0.98 * 2 * math.pi * a ** 2 * 0.5 * 1.225 * 5.0 * on["V"] * 0.1 * 0.01
    assert np.allclose((on["Fx"] - off["Fx"])[ds], Ts[ds], rtol=1e-12)
    assert np.array_equal(on["Fx"][~ds], off["Fx"][~ds])
    assert np.array_equal(on["N"], off["N"])


# ------------------------------------------------------------------------------------------
# The dynamic-stall range read as a bound (ds_limit = "clip")
# ------------------------------------------------------------------------------------------
def test_clipped_dynamic_stall_strip_is_attached_at_the_bounded_angle():
    """A strip that meets the ratio criterion (a fast plunge) beyond ds_factor*alpha_stall:
    "separate" makes it post-stall; "clip" keeps the attached equations with the leading-edge
    angle bounded, so that with no pitch rate and no camber its circulatory normal force is
    2 pi lim rho U V/2 c dy and its suction eta_s 2 pi lim^2 rho U V/2 c dy, V the 1/4-chord
    speed of the bounded angle (closed forms of docs/notes/mst.md §1.4 at alpha_le = lim)."""
    U, c, dy, rho = 4.0, 0.1, 0.01, 1.225
    base = dict(c=c, dy=dy, U=U, hdot=6.0, hddot=0.0, theta=0.0, theta_dot=0.0,
                theta_ddot=0.0, theta_bar=0.0, theta_a=0.0, omega=2 * math.pi * 12)
    sep = strip_loads(**base, params=MSTParams(ds_limit="separate", friction="none",
                                               eta_s=0.98))
    p = MSTParams(ds_limit="clip", friction="none", eta_s=0.98)
    clip = strip_loads(**base, params=p)
    lim = p.ds_factor * p.alpha_stall
    assert abs(float(sep["alpha_le"])) > lim and int(sep["regime"]) == SEPARATED
    assert int(clip["regime"]) == DYNAMIC_STALL
    # the reported flow angle is the unbounded one; the loads are those of the bound
    assert float(clip["alpha_le"]) == pytest.approx(float(sep["alpha_le"]), rel=1e-12)
    V = math.hypot(U, U * lim)            # V_x = U (theta = phi = 0), V_z = U lim
    assert float(clip["N_c"]) == pytest.approx(2 * math.pi * lim * rho * U * V / 2 * c * dy,
                                               rel=1e-12)
    assert float(clip["Fx"]) == pytest.approx(p.eta_s * 2 * math.pi * lim ** 2 * rho * U * V
                                              / 2 * c * dy, rel=1e-12)


def test_clip_changes_nothing_below_the_bound_or_outside_the_criterion():
    """Below ds_factor*alpha_stall, or when the criterion fails (slow plunge), both readings
    give the same loads."""
    kw = random_strips(200, 5)
    a = strip_loads(**kw, params=MSTParams(ds_limit="separate"))
    b = strip_loads(**kw, params=MSTParams(ds_limit="clip"))
    p = MSTParams()
    same = ~((a["V_res"] < p.ds_ratio * np.abs(kw["hdot"]))
             & (np.abs(a["alpha_le"]) > p.ds_factor * p.alpha_stall))
    assert same.any() and (~same).any()
    for k in ("N", "Fx", "M_le", "P"):
        np.testing.assert_array_equal(a[k][same], b[k][same])
    assert np.all(b["regime"][~same] == DYNAMIC_STALL)


# ------------------------------------------------------------------------------------------
# The blended regime switch (regime_blend, ds_ratio_blend)
# ------------------------------------------------------------------------------------------
def test_blend_step_and_ramp_are_the_c2_step_and_its_integral():
    """blend_step: 0 below the band, 1 above, 1/2 at its centre, first and second derivatives
    zero at both edges (C2); blend_ramp: its integral, max(x, 0) outside the band."""
    b = 0.04
    x = np.linspace(-0.05, 0.05, 100001)
    s, r = blend_step(x, b), blend_ramp(x, b)
    assert np.all(s[x <= -b / 2] == 0.0) and np.all(s[x >= b / 2] == 1.0)
    assert float(blend_step(0.0, b)) == 0.5
    assert np.all(np.diff(s) >= 0.0)
    h = x[1] - x[0]
    ds, d2s = np.gradient(s, h), np.gradient(np.gradient(s, h), h)
    # at the edges the slope and curvature vanish: the largest within h of an edge is
    # O(h/b^2) and O(h/b^3) of the step's own scales 1/b and 1/b^2 (the central differences
    # straddle the edge)
    edge = np.abs(np.abs(x) - b / 2) < 1.5 * h
    assert np.abs(ds[edge]).max() < 1e-3 / b and np.abs(d2s[edge]).max() < 1e-2 / b ** 2
    out = np.abs(x) >= b / 2
    np.testing.assert_array_equal(r[out], np.maximum(x[out], 0.0))
    # the ramp's slope is the step (central differences: O(h^2) error)
    np.testing.assert_allclose(np.gradient(r, h)[1:-1], s[1:-1], atol=1e-6)
    assert float(blend_ramp(0.0, b)) == pytest.approx(5 * b / 64, rel=1e-14)
    # width 0: the hard switch
    np.testing.assert_array_equal(blend_step(x, 0.0), (x > 0).astype(float))
    np.testing.assert_array_equal(blend_ramp(x, 0.0), np.maximum(x, 0.0))


BLENDS = [dict(ds_limit="clip"), dict(ds_limit="separate"), dict(dynamic_stall=False),
          dict(ds_limit="clip", ds_suction=False), dict(ds_limit="separate", ds_suction=False)]


@pytest.mark.parametrize("kw", BLENDS)
def test_blend_changes_nothing_outside_its_bands(kw):
    """A strip whose leading-edge angle is farther than regime_blend/2 from alpha_stall and
    ds_factor*alpha_stall and whose V_res/|hdot| is farther than ds_ratio_blend/2 from
    ds_ratio has exactly the hard switch's loads (the clip's smooth onset is within the band
    too); within a band the loads differ."""
    b, br = 0.03, 0.3
    args = random_strips(4000, 11)
    hard = strip_loads(**args, params=MSTParams(**kw))
    soft = strip_loads(**args, params=MSTParams(**kw, regime_blend=b, ds_ratio_blend=br))
    p = MSTParams(**kw)
    ale = np.abs(hard["alpha_le"])
    ratio = hard["V_res"] / np.abs(args["hdot"])
    far = ((np.abs(ale - p.alpha_stall) > b / 2)
           & (np.abs(ale - p.ds_factor * p.alpha_stall) > b / 2))
    if p.dynamic_stall:
        far &= np.abs(ratio - p.ds_ratio) > br / 2
    assert far.sum() > 1000 and (~far).sum() > 100
    for k in ("N", "N_c", "N_a", "Fx", "M_le", "P", "alpha_eff", "V"):
        # 1 * x + 0 * y: equal to the last bit
        np.testing.assert_array_equal(soft[k][far], hard[k][far])
    assert np.array_equal(soft["regime"][far], hard["regime"][far])
    assert np.abs(soft["N"] - hard["N"])[~far].max() > 1e-3 * np.abs(hard["N"]).max()


DEFAULT_WIDTHS = tuple(getattr(MSTParams.func(), k) for k in ("regime_blend", "ds_ratio_blend"))


@pytest.mark.parametrize("widths", [(0.02, 0.2), DEFAULT_WIDTHS], ids=["wide", "default"])
@pytest.mark.parametrize("kw", BLENDS)
def test_blended_loads_are_continuous_across_every_switch(kw, widths):
    """Along a path of states that crosses the regime switches (the plunge rate swept at a
    high pitch: the leading-edge angle passes alpha_stall and 2 alpha_stall, V_res/|hdot|
    passes ds_ratio), the hard switch jumps and the blended loads do not: their largest
    change between neighbouring samples halves when the spacing halves (Lipschitz), while
    the hard switch's stays; for wide bands and for the default's."""
    assert min(DEFAULT_WIDTHS) > 0.0             # the default blends
    base = dict(c=0.1, dy=0.01, U=5.0, hddot=0.0, theta=0.35, theta_dot=0.0,
                theta_ddot=0.0, theta_bar=0.05, theta_a=0.05, omega=75.0)
    soft_p = MSTParams(**kw, regime_blend=widths[0], ds_ratio_blend=widths[1])
    jumps = {}
    for n in (4001, 8001):
        hd = np.linspace(-8.0, 8.0, n)
        for name, p in (("hard", MSTParams(**kw)), ("soft", soft_p)):
            r = strip_loads(**base, hdot=hd, params=p)
            jumps[name, n] = max(np.abs(np.diff(r[k])).max() / np.abs(r[k]).max()
                                 for k in ("N", "Fx", "M_le", "P"))
        if n == 4001:
            assert len(set(np.unique(r["regime"]))) >= 2     # the path crosses switches
    assert jumps["hard", 8001] > 0.5 * jumps["hard", 4001] > 1e-2   # a jump: O(1) of the load
    # halving the spacing halves the change (within 10 %: the slope varies over one sample)
    assert jumps["soft", 8001] < 0.55 * jumps["soft", 4001]
    assert jumps["soft", 4001] < 0.1 * jumps["hard", 4001]


def test_blended_static_switch_is_a_convex_combination_of_the_two_regimes():
    """Without the dynamic-stall range, a strip within the band around alpha_stall carries
    (1 - w) of the attached and w of the post-stall loads, w = blend_step(|alpha_le| -
    alpha_stall): the weight rises monotonically with the angle, 1/2 at alpha_stall."""
    p = MSTParams(dynamic_stall=False, regime_blend=0.04)
    args = random_strips(3000, 3)
    soft = strip_loads(**args, params=p)
    att = strip_loads(**args, params=MSTParams(separation=False))
    sep = strip_loads(**args, params=MSTParams(dynamic_stall=False, alpha_stall=1e-9))
    assert np.all(sep["regime"][np.abs(sep["alpha_le"]) > 1e-9] == SEPARATED)
    w = blend_step(np.abs(soft["alpha_le"]) - p.alpha_stall, p.regime_blend)
    band = (w > 0) & (w < 1)
    assert band.sum() > 20
    for k in ("N", "N_c", "N_a", "Fx", "M_le", "P"):
        np.testing.assert_allclose(soft[k], (1 - w) * att[k] + w * sep[k], rtol=1e-12,
                                   atol=1e-13 * np.abs(att[k]).max())
    assert np.all(soft["regime"][band] == SEPARATED)      # a post-stall share: code 2
