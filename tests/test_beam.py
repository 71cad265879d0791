"""Analytic checks of the 3D Euler-Bernoulli beam element (orni_exudyn.fem.beam)."""
from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg as sla

from orni_exudyn.fem.assembly import SparseAssembler
from orni_exudyn.fem.beam import beam_local_frame, beam_matrices, section_properties

# carbon-like rod used throughout
L_TOT = 0.3
E = 250e9
NU = 0.3
RHO = 1800.0
D = 2e-3
G = E / (2 * (1 + NU))
BETA_L = np.array([1.875104, 4.694091, 7.854757])


def _unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def _build(n_el, axis, ref_normal, sec, origin=(0.1, -0.2, 0.05), lumped=False, L=L_TOT):
    """Straight beam of n_el elements; returns nodes, dense K, dense M."""
    axis = _unit(axis)
    s = np.linspace(0.0, L, n_el + 1)
    nodes = np.asarray(origin, float)[None, :] + s[:, None] * axis[None, :]
    ka, ma = SparseAssembler(n_el + 1), SparseAssembler(n_el + 1)
    for e in range(n_el):
        Ke, Me = beam_matrices(nodes[e], nodes[e + 1], ref_normal, E, NU, RHO,
                               sec["A"], sec["Iy"], sec["Iz"], sec["J"], Ip=sec["Ip"],
                               lumped=lumped)
        ka.add([e, e + 1], Ke)
        ma.add([e, e + 1], Me)
    return nodes, ka.tocsr().toarray(), ma.tocsr().toarray()


def _free_dofs(n_nodes):
    return np.arange(6, 6 * n_nodes)  # node 0 clamped


def _modes(K, M, n_nodes, n_modes=40):
    free = _free_dofs(n_nodes)
    w2, phi = sla.eigh(K[np.ix_(free, free)], M[np.ix_(free, free)],
                       subset_by_index=[0, n_modes - 1])
    full = np.zeros((6 * n_nodes, phi.shape[1]))
    full[free] = phi
    return np.sqrt(np.abs(w2)) / (2 * np.pi), full


def _energy_fractions(phi, R, sec):
    """Approximate kinetic-energy split of a mode in the local frame.

    Returns fractions (axial u, local-y v, local-z w, twist rx) using lumped weights
    rho*A for translations and rho*Ip for the twist.  Bending rotations are ignored
    (no rotary inertia in the element)."""
    nodal = phi.reshape(-1, 6)
    tl = nodal[:, :3] @ R.T            # local translations
    rl = nodal[:, 3:] @ R.T            # local rotations
    e = np.array([sec["A"] * np.sum(tl[:, 0] ** 2),
                  sec["A"] * np.sum(tl[:, 1] ** 2),
                  sec["A"] * np.sum(tl[:, 2] ** 2),
                  sec["Ip"] * np.sum(rl[:, 0] ** 2)])
    return e / e.sum()


def _f_bending(EI, A, L=L_TOT):
    return BETA_L**2 * np.sqrt(EI / (RHO * A * L**4)) / (2 * np.pi)


# --------------------------------------------------------------------------- sections
def test_section_properties_rod():
    s = section_properties("rod", 2e-3)
    assert set(s) == {"A", "Iy", "Iz", "J", "Ip"}
    assert s["A"] == pytest.approx(math.pi * 1e-6, rel=1e-14)
    assert s["Iy"] == pytest.approx(math.pi * 16e-12 / 64, rel=1e-14)
    assert s["Iz"] == s["Iy"]
    assert s["J"] == pytest.approx(math.pi * 16e-12 / 32, rel=1e-14)
    assert s["Ip"] == pytest.approx(s["Iy"] + s["Iz"], rel=1e-14)


def test_section_properties_strip():
    t, w = 0.4e-3, 3e-3
    s = section_properties("strip", t, w)
    assert s["A"] == pytest.approx(w * t, rel=1e-14)
    assert s["Iy"] == pytest.approx(w * t**3 / 12, rel=1e-14)
    assert s["Iz"] == pytest.approx(t * w**3 / 12, rel=1e-14)
    r = t / w
    assert s["J"] == pytest.approx(w * t**3 * (1 / 3 - 0.21 * r * (1 - r**4 / 12)), rel=1e-14)
    assert s["Ip"] == pytest.approx(s["Iy"] + s["Iz"], rel=1e-14)
    # J symmetric in (w, t); for a square J = 0.1406 a^4 (tabulated value 0.141 a^4)
    s2 = section_properties("strip", w, t)
    assert s2["J"] == pytest.approx(s["J"], rel=1e-14)
    sq = section_properties("strip", 1.0, 1.0)
    assert sq["J"] == pytest.approx(0.1406, abs=5e-4)
    # thin-strip limit J -> w t^3 / 3
    thin = section_properties("strip", 1e-4, 1.0)
    assert thin["J"] == pytest.approx(1e-12 / 3, rel=1e-3)


@pytest.mark.parametrize(
    "args",
    [("rod", 0.0), ("rod", -1e-3), ("strip", 1e-3), ("strip", 1e-3, 0.0),
     ("strip", -1e-3, 1e-3), ("tube", 1e-3), ("rod", float("nan"))],
)
def test_section_properties_bad_input(args):
    with pytest.raises(ValueError):
        section_properties(*args)


# --------------------------------------------------------------------------- frame
def test_local_frame_orthonormal_right_handed():
    x1, x2 = np.array([0.1, 0.2, -0.3]), np.array([1.1, 2.2, 0.2])
    n = np.array([0.3, -0.2, 1.0])
    R = beam_local_frame(x1, x2, n)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-14)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-14)
    np.testing.assert_allclose(R[0], _unit(x2 - x1), atol=1e-15)
    np.testing.assert_allclose(np.cross(R[0], R[1]), R[2], atol=1e-15)
    assert R[2] @ n > 0  # ez on the side of ref_normal
    with pytest.raises(ValueError):
        beam_local_frame(x1, x1, n)
    with pytest.raises(ValueError, match="parallel"):
        beam_local_frame(x1, x2, 3.0 * (x2 - x1))


# --------------------------------------------------------------------------- element
def _random_element():
    x1 = np.array([0.01, -0.02, 0.03])
    x2 = x1 + 0.05 * _unit([1.0, 2.0, 0.5])
    n = np.array([0.2, -0.4, 1.0])
    return x1, x2, n


@pytest.mark.parametrize("lumped", [False, True])
def test_rigid_body_modes(lumped):
    x1, x2, n = _random_element()
    K, M = beam_matrices(x1, x2, n, E, NU, RHO, 3e-6, 1e-12, 4e-12, 2e-12, lumped=lumped)
    assert np.array_equal(K, K.T) and np.array_equal(M, M.T)
    ev = np.linalg.eigvalsh(K)
    # exactly 6 zero eigenvalues (relative to the stiffest mode; round-off ~1e-16)
    n_zero = np.sum(np.abs(ev) < 1e-10 * ev.max())
    assert n_zero == 6
    assert np.all(ev[np.abs(ev) >= 1e-10 * ev.max()] > 0)
    rng = np.random.default_rng(0)
    for _ in range(5):
        t, th = rng.normal(size=3), rng.normal(size=3)
        u = np.concatenate([t + np.cross(th, x1), th, t + np.cross(th, x2), th])
        f = K @ u
        assert np.linalg.norm(f) < 1e-10 * np.linalg.norm(K, 2) * np.linalg.norm(u)
    # mass matrix positive definite (both variants)
    assert np.linalg.eigvalsh(M).min() > 0


@pytest.mark.parametrize("lumped", [False, True])
def test_total_mass_and_rotary_inertia(lumped):
    x1, x2, n = _random_element()
    A, Iy, Iz, J = 3e-6, 1e-12, 4e-12, 2e-12
    L = np.linalg.norm(x2 - x1)
    K, M = beam_matrices(x1, x2, n, E, NU, RHO, A, Iy, Iz, J, lumped=lumped)
    for k in range(3):
        u = np.zeros(12)
        u[k] = u[6 + k] = 1.0
        assert u @ M @ u == pytest.approx(RHO * A * L, rel=1e-12)
    # rigid rotation about the beam axis: inertia rho * Ip * L with Ip = Iy + Iz
    R = beam_local_frame(x1, x2, n)
    u = np.concatenate([np.zeros(3), R[0], np.zeros(3), R[0]])
    assert u @ M @ u == pytest.approx(RHO * (Iy + Iz) * L, rel=1e-12)
    if not lumped:
        # rigid rotation about local y through the midpoint: consistent (cubic Hermite)
        # mass integrates the linear field exactly -> rho A L^3 / 12
        xm = 0.5 * (x1 + x2)
        th = R[1]
        u = np.concatenate([np.cross(th, x1 - xm), th, np.cross(th, x2 - xm), th])
        assert u @ M @ u == pytest.approx(RHO * A * L**3 / 12, rel=1e-12)


def test_bending_sign_convention_single_element():
    """Local, axis-aligned element: imposed end rotation must produce the moment
    consistent with rz = +duy/dx and ry = -duz/dx (pure bending shape check)."""
    L, EI = 0.1, 2.0
    K, _ = beam_matrices([0, 0, 0], [L, 0, 0], [0, 0, 1], 1.0, 0.3, 1.0,
                         1.0, EI, EI, 1.0)
    # uy = c x^2 (rz = 2 c x), uz = c x^2 (ry = -2 c x): constant curvature, zero shear
    c = 0.7
    u = np.zeros(12)
    u[7], u[11] = c * L**2, 2 * c * L
    u[8], u[10] = c * L**2, -2 * c * L
    f = K @ u
    # no transverse end forces for a pure-bending state
    np.testing.assert_allclose(f[[1, 2, 7, 8]], 0.0, atol=1e-9)
    # end moments M = EI * curvature = 2 c EI
    assert f[11] == pytest.approx(2 * c * EI, rel=1e-12)   # Mz at node 2
    assert f[10] == pytest.approx(-2 * c * EI, rel=1e-12)  # My at node 2


# --------------------------------------------------------------------------- statics
def _solve_tip(K, n_nodes, f_tip6):
    free = _free_dofs(n_nodes)
    F = np.zeros(6 * n_nodes)
    F[-6:] = f_tip6
    u = np.zeros(6 * n_nodes)
    u[free] = np.linalg.solve(K[np.ix_(free, free)], F[free])
    return u[-6:]


def test_static_tip_load_rotated():
    """Hermite elements are exact for tip loads: PL^3/(3EI), PL^2/(2EI) to round-off."""
    sec = section_properties("strip", 0.4e-3, 3e-3)  # Iy != Iz distinguishes planes
    axis = _unit([1.0, 2.0, 0.5])
    nref = np.array([0.3, -0.5, 1.0])
    nodes, K, _ = _build(6, axis, nref, sec)
    R = beam_local_frame(nodes[0], nodes[1], nref)
    ex, ey, ez = R
    P = 0.37
    # load along local z: deflection w = PL^3/(3 E Iy), rotation ry = -PL^2/(2 E Iy)
    tip = _solve_tip(K, len(nodes), np.concatenate([P * ez, np.zeros(3)]))
    w_exact = P * L_TOT**3 / (3 * E * sec["Iy"])
    np.testing.assert_allclose(tip[:3] @ ez, w_exact, rtol=1e-6)
    np.testing.assert_allclose(tip[3:] @ ey, -P * L_TOT**2 / (2 * E * sec["Iy"]), rtol=1e-6)
    assert abs(tip[:3] @ ey) < 1e-6 * w_exact and abs(tip[:3] @ ex) < 1e-6 * w_exact
    # load along local y: deflection v = PL^3/(3 E Iz), rotation rz = +PL^2/(2 E Iz)
    tip = _solve_tip(K, len(nodes), np.concatenate([P * ey, np.zeros(3)]))
    v_exact = P * L_TOT**3 / (3 * E * sec["Iz"])
    np.testing.assert_allclose(tip[:3] @ ey, v_exact, rtol=1e-6)
    np.testing.assert_allclose(tip[3:] @ ez, P * L_TOT**2 / (2 * E * sec["Iz"]), rtol=1e-6)
    assert abs(tip[:3] @ ez) < 1e-6 * v_exact
    # axial: PL/(EA)
    tip = _solve_tip(K, len(nodes), np.concatenate([P * ex, np.zeros(3)]))
    np.testing.assert_allclose(tip[:3] @ ex, P * L_TOT / (E * sec["A"]), rtol=1e-9)
    # torsion: TL/(GJ)
    T = 1e-3
    tip = _solve_tip(K, len(nodes), np.concatenate([np.zeros(3), T * ex]))
    np.testing.assert_allclose(tip[3:] @ ex, T * L_TOT / (G * sec["J"]), rtol=1e-9)


# --------------------------------------------------------------------------- dynamics
def test_cantilever_rod_frequencies_rotated():
    sec = section_properties("rod", D)
    axis = _unit([1.0, 2.0, 0.5])
    nref = np.array([0.3, -0.5, 1.0])
    n_el = 20
    nodes, K, M = _build(n_el, axis, nref, sec)
    f, phi = _modes(K, M, len(nodes), n_modes=40)
    R = beam_local_frame(nodes[0], nodes[1], nref)
    frac = np.array([_energy_fractions(phi[:, i], R, sec) for i in range(phi.shape[1])])
    bending = (frac[:, 1] + frac[:, 2]) > 0.99
    fb = f[bending]
    assert fb.size >= 6
    f_exact = _f_bending(E * sec["Iy"], sec["A"])
    # each frequency appears twice (round rod, two planes)
    for n in range(3):
        pair = fb[2 * n: 2 * n + 2]
        np.testing.assert_allclose(pair, f_exact[n], rtol=1e-2)
        assert abs(pair[1] - pair[0]) < 1e-6 * f_exact[n]
    # first torsion mode: f = 1/(4L) sqrt(G/rho) for Ip = J (round rod)
    torsion = frac[:, 3] > 0.99
    f_t = 1 / (4 * L_TOT) * math.sqrt(G * sec["J"] / (RHO * sec["Ip"]))
    np.testing.assert_allclose(f[torsion][0], f_t, rtol=1e-2)
    # first axial mode: f = 1/(4L) sqrt(E/rho)
    axial = frac[:, 0] > 0.99
    np.testing.assert_allclose(f[axial][0], math.sqrt(E / RHO) / (4 * L_TOT), rtol=1e-2)


# consistent mass: Hermite error ~1e-7 at 20 elements -> 1 % is generous; lumped mass
# error is O(h^2) (measured ~0.1 % at 20 elements) -> 0.5 %
@pytest.mark.parametrize("lumped,tol", [(False, 1e-2), (True, 5e-3)])
def test_cantilever_strip_in_and_out_of_plane(lumped, tol):
    t, w = 0.4e-3, 3e-3
    sec = section_properties("strip", t, w)
    axis = np.array([math.cos(0.5), math.sin(0.5), 0.0])  # in global x-y plane
    nodes, K, M = _build(20, axis, [0, 0, 1], sec, origin=(0.02, 0.01, 0.0), lumped=lumped)
    f, phi = _modes(K, M, len(nodes), n_modes=8)
    nodal = [phi[:, i].reshape(-1, 6)[:, :3] for i in range(phi.shape[1])]
    # out-of-plane (global z, Iy) and in-plane (perpendicular to axis in x-y, Iz)
    ey = np.cross([0, 0, 1.0], axis)
    zfrac = np.array([np.sum(u[:, 2] ** 2) / np.sum(u**2) for u in nodal])
    yfrac = np.array([np.sum((u @ ey) ** 2) / np.sum(u**2) for u in nodal])
    f_out = f[zfrac > 0.99][0]
    f_in = f[yfrac > 0.99][0]
    np.testing.assert_allclose(f_out, _f_bending(E * sec["Iy"], sec["A"])[0], rtol=tol)
    np.testing.assert_allclose(f_in, _f_bending(E * sec["Iz"], sec["A"])[0], rtol=tol)
    # ratio w/t between in- and out-of-plane frequencies
    assert f_in / f_out == pytest.approx(w / t, rel=tol)
