"""Elastic axis per strip (orni_exudyn.fem.elastic_axis): physical facts on rectangular test wings,
the sign-change rule, reciprocity, and the `modes --json` output of the default main wing."""
import json

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from orni_exudyn import build_fe_model
from orni_exudyn.cli import main
from orni_exudyn.fem.design import validate
from orni_exudyn.fem.elastic_axis import compute_elastic_axis, first_zero, strip_rows

H = 0.006  # mesh size of the test wings (m), = main_wing's


def _rect(raw, spars, h=H):
    """main_wing turned into a rectangle (same span and chord, same skin) whose only
    stiffeners are 2 mm carbon rods parallel to the span at chordwise positions ``spars``
    (x/c), each clamped at its root point only (the skin root is free)."""
    c = raw["planform"]["root_chord"]
    b = raw["planform"]["span"]
    raw["planform"]["family"] = "rectangle"
    raw["calibrations"] = []
    raw["stiffeners"] = [dict(name=f"S{i}", material="carbon_LE1", section="rod",
                              thickness=2e-3, points=[[-s * c, 0.0], [-s * c, b]])
                         for i, s in enumerate(spars)]
    raw["interfaces"] = [dict(name=f"R{i}", point=[-s * c, 0.0], radius=1e-3)
                         for i, s in enumerate(spars)]
    raw["reduction"]["interfaces"] = [f"R{i}" for i in range(len(spars))]
    raw["aero"]["elastic_axis"] = ["S0"]
    raw["mesh"]["size"] = h
    return validate(raw, "<test rectangle>")


def _ea(design):
    fe = build_fe_model(design)
    return fe, compute_elastic_axis(fe.K, fe.mesh, design)


def _outboard(ea):
    # strips whose row is at least a quarter chord (5 mesh spacings) from the root point
    # clamps: next to a point clamp the section response is local, not beam-like
    # (Saint-Venant), and no elastic axis is defined there
    return np.abs(ea["y_w"]) >= 0.03


@pytest.mark.parametrize("s_spar", [0.3, 0.65])
def test_single_spar_is_the_elastic_axis(raw_design, s_spar):
    # One stiff spar (EI 0.2 N m^2) and a skin whose bending stiffness is D c ~ 7e-5 N m^2:
    # the section bends and twists about the spar, so a load on the spar does not twist it.
    # The spar is a row node, so the zero is found to a fraction of one mesh spacing; the
    # tolerance is one mesh spacing over the chord (0.049).
    d = _rect(raw_design("main_wing"), [s_spar])
    _, ea = _ea(d)
    tol = H / d.planform["root_chord"]
    w = _outboard(ea)
    assert w.sum() >= 23
    np.testing.assert_allclose(ea["stiffener_x_over_c"], s_spar, atol=1e-9)
    for key in ("x_over_c", "chord_line_x_over_c", "tip_torque_zero_x_over_c"):
        np.testing.assert_allclose(ea[key][w], s_spar, atol=tol, err_msg=key)
    # the least-squares line fit of the tip-torque deflection is biased by the skin's
    # chordwise bending (the row is not straight, see the module docstring): measured
    # 0.04-0.11 c off the spar; a loose bound of three mesh spacings (0.146)
    assert np.all(np.abs(ea["tip_torque_x_over_c"][w] - s_spar) < 3 * tol)
    # the wing-frame position is the spar line
    np.testing.assert_allclose(ea["x_w"][w], -s_spar * d.planform["root_chord"],
                               atol=H)
    assert np.all(ea["n_sign_changes"][w] == 1)


def test_two_symmetric_spars_axis_at_mid_chord(raw_design):
    # Rods at 25 % and 75 % chord, a uniform skin, a rectangle: the section is symmetric
    # about mid chord, so a load there bends without twisting the chord line and a tip
    # torque leaves the mid-chord line undeflected. The tolerance (0.01 c = 1.2 mm, a fifth
    # of a mesh spacing) covers the asymmetry of the triangulation (diagonals all one way).
    d = _rect(raw_design("main_wing"), [0.25, 0.75])
    _, ea = _ea(d)
    w = _outboard(ea)
    for key in ("chord_line_x_over_c", "tip_torque_x_over_c", "tip_torque_zero_x_over_c"):
        np.testing.assert_allclose(ea[key][w], 0.5, atol=0.01, err_msg=key)
    # The aerodynamic twist (P2 - P3, Eq. 5) is NOT symmetric: P3 is the skin node at mid
    # chord, halfway between the spars, where a load dents the soft skin. The twist for a
    # load at P3 is therefore nose down and the zero-twist point lies ahead of mid chord.
    assert np.all(ea["twist_per_newton_at_mid_chord"] < 0)
    assert np.all(ea["x_over_c"] < 0.45)


def test_reciprocity_matches_direct_loads(raw_design):
    # x_over_c uses G t_k (one solve per strip) instead of one solve per loaded node:
    # check theta_k(j) against direct solves with a unit z load at a few nodes of strip k.
    d = _rect(raw_design("main_wing"), [0.3], h=0.012)
    fe = build_fe_model(d)
    m, X = fe.mesh, fe.mesh.nodes
    sr = strip_rows(m, d)
    k = 13
    row, p2, p3 = sr["rows"][k], sr["p2"][k], sr["p3"][k]
    N = len(X)
    fixed = np.zeros(6 * N, bool)
    for i in range(6):
        fixed[6 * m.node_sets["R0"] + i] = True
    free = np.flatnonzero(~fixed)
    Kff = sp.csc_matrix(fe.K)[free][:, free]
    lu = splu(Kff)
    t = np.zeros(6 * N)  # the "twist-meter" load of strip k
    t[6 * p2 + 2], t[6 * p3 + 2] = 1.0, -1.0
    t /= X[p2, 0] - X[p3, 0]
    g = np.zeros(6 * N)
    g[free] = lu.solve(t[free])
    theta = []
    for j in row:
        f = np.zeros(6 * N)
        f[6 * j + 2] = 1.0
        u = np.zeros(6 * N)
        u[free] = lu.solve(f[free])
        theta.append(t @ u)
    theta = np.asarray(theta)
    np.testing.assert_allclose(g[6 * row + 2], theta, rtol=1e-8, atol=1e-10 * abs(theta).max())
    assert theta[0] > 0 > theta[-1]  # a load at the LE pitches nose up, at the TE nose down
    s = (X[row[0], 0] - X[row, 0]) / (X[row[0], 0] - X[row[-1], 0])
    ea = compute_elastic_axis(fe.K, m, d)
    assert ea["x_over_c"][k] == pytest.approx(first_zero(s, theta)[0], abs=1e-9)


def test_first_zero_rule():
    s = np.linspace(0, 1, 5)
    assert first_zero(s, [2, 1, -1, -2, -3]) == (pytest.approx(0.375), 1)
    # several sign changes: the one nearest the leading edge
    z, n = first_zero(s, [1, -1, 1, -1, -1])
    assert z == pytest.approx(0.125) and n == 3
    # an exact zero at a node is the zero
    assert first_zero(s, [1, 0.5, 0.0, -1, -2])[0] == pytest.approx(0.5)
    # no sign change: the zero lies outside the chord -> NaN
    z, n = first_zero(s, [3, 2, 1, 0.5, 0.1])
    assert np.isnan(z) and n == 0


def test_modes_json_main_wing_elastic_axis(capsys, main_wing):
    assert main(["modes", "main_wing", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    keys = ("elastic_axis_x_over_c", "elastic_axis_tip_torque_x_over_c",
            "ea_stiffener_x_over_c")
    for k in keys:
        assert len(s[k]) == 27, k
    st = [v for v in s["ea_stiffener_x_over_c"] if v is not None]
    assert len(st) >= 20
    # EA1-EA2 sit near 20-25 % chord (main_wing.toml); EA2 ends at y = 0.25 m, so the two
    # outermost strips have no crossing (null)
    assert all(0.15 <= v <= 0.3 for v in st)
    assert s["ea_stiffener_x_over_c"][-1] is None
    # the stored (cached) arrays are the ones of a fresh computation
    fe = build_fe_model(main_wing.design)
    ea = compute_elastic_axis(fe.K, fe.mesh, main_wing.design)
    np.testing.assert_allclose(main_wing.elastic_axis["x_over_c"], ea["x_over_c"])


MAIN_WINGS = ("main_wing", "main_wing_flat_strips", "main_wing_edge_carbon")


@pytest.mark.parametrize("name", MAIN_WINGS)
def test_every_builtin_main_wing_reports_its_axis(name):
    from orni_exudyn import reduce_wing

    s = reduce_wing(name).summary()
    for k in ("elastic_axis_x_over_c", "ea_stiffener_x_over_c"):
        assert len(s[k]) == 27, (name, k)


def test_readings_of_table_1_put_the_axis_where_the_paper_says_or_not():
    """Reading B (default, strips on edge): the computed axis is on EA1-2 within 0.03 c over
    strips 3-25 (the paper: "EA1 and EA2 ... are the elastic axis"; the strip height is
    calibrated for it, main_wing.toml). Reading A (flat strips): the axis lies on the
    leading-edge rod (x/c < 0.13), 0.08-0.19 c ahead of EA1-2, because the 2 mm LE1 rod is
    ~70x stiffer in bending than a flat 0.4 x 3 mm strip."""
    from orni_exudyn import reduce_wing

    b = reduce_wing("main_wing").elastic_axis
    dev = np.abs(b["x_over_c"] - b["stiffener_x_over_c"])[2:25]
    assert dev.max() <= 0.03
    a = reduce_wing("main_wing_flat_strips").elastic_axis
    assert np.all(a["x_over_c"][2:25] < 0.13)
    assert np.all((a["stiffener_x_over_c"] - a["x_over_c"])[2:25] > 0.07)


def test_tail_wing_has_no_elastic_axis(capsys):
    assert main(["modes", "tail_wing", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["elastic_axis_x_over_c"] is None and s["ea_stiffener_x_over_c"] is None


def test_strip_rows_is_build_strips_rule(main_wing):
    # strip_rows must pick the same row nodes as the aerodynamics (aero/strips.py)
    from orni_exudyn.aero.strips import build_strips

    st = build_strips(main_wing)
    sr = strip_rows(main_wing.mesh, main_wing.design)
    for k in ("p2", "p3", "p4", "chord", "width", "y_center"):
        np.testing.assert_array_equal(sr[k], getattr(st, k), err_msg=k)
