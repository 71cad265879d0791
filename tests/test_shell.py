"""Analytic checks of the flat shell triangle (orni_exudyn.fem.shell).

CST membrane + DKT bending (Batoz, Bathe & Ho 1980) + drilling stabilisation,
6 DOF per node [ux, uy, uz, rx, ry, rz], global frame, node-major.

Reference solutions used below
------------------------------
* Uniaxial tension strip: u_tip = P L / (E t w)  (CST is exact for constant strain).
* Cantilever strip, nu = 0, tip line load: w_tip = P L^3 / (3 E I), I = w t^3 / 12.
* Cantilever (C-F-F-F) square plate, nu = 0.3, frequency parameters
  lambda = omega a^2 sqrt(rho h / D) = 3.492, 8.525, 21.43, 27.33, 31.11
  (A. W. Leissa, "Vibration of Plates", NASA SP-160, 1969, and
  "The free vibration of rectangular plates", J. Sound Vib. 31 (1973) 257-293,
  Ritz/beam-function values 3.4917, 8.5246, 21.429, 27.331, 31.111; the same
  numbers are the reference of the Code_Aster benchmark SDLS01).
* Simply supported square plate, uniform pressure q, nu = 0.3:
  w_centre = 0.00406 q a^4 / D (Timoshenko & Woinowsky-Krieger, Theory of Plates
  and Shells, Table 8; Navier series gives 0.0040624).
"""
from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from orni_exudyn.fem.assembly import SparseAssembler
from orni_exudyn.fem.shell import (
    shell_local_frame,
    shell_tri_matrices,
    shell_tri_matrices_batch,
)

E_AL = 70e9
NU_AL = 0.3
RHO_AL = 2700.0


# --------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------
def _rot(axis, angle):
    """Rotation matrix (Rodrigues)."""
    k = np.asarray(axis, float)
    k = k / np.linalg.norm(k)
    Kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * Kx + (1 - np.cos(angle)) * Kx @ Kx


Q_GENERAL = _rot([0.3, -0.7, 0.64], 1.1) @ _rot([1.0, 0.2, 0.0], -0.4)


def _blockdiag(Q, nblocks):
    return np.kron(np.eye(nblocks), Q)


def rect_mesh(Lx, Ly, nx, ny):
    """Structured mesh of the rectangle [0,Lx]x[0,Ly] in the z = 0 plane.

    Each cell is split into two right triangles; the diagonal direction
    alternates in a checkerboard pattern (no preferred direction).  All
    triangles are counter-clockwise (normal +z).
    Returns nodes (N,3) and triangles (ne,3).
    """
    xs = np.linspace(0.0, Lx, nx + 1)
    ys = np.linspace(0.0, Ly, ny + 1)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    nodes = np.column_stack((X.ravel(), Y.ravel(), np.zeros(X.size)))

    def nid(i, j):
        return i * (ny + 1) + j

    tris = []
    for i in range(nx):
        for j in range(ny):
            a, b, c, d = nid(i, j), nid(i + 1, j), nid(i + 1, j + 1), nid(i, j + 1)
            if (i + j) % 2 == 0:
                tris += [(a, b, c), (a, c, d)]
            else:
                tris += [(a, b, d), (b, c, d)]
    return nodes, np.array(tris, dtype=np.int64)


def assemble(nodes, tris, t, E=E_AL, nu=NU_AL, rho=RHO_AL, **kw):
    """Assemble global K, M (CSR) with the project's SparseAssembler."""
    Ke, Me = shell_tri_matrices_batch(nodes[tris], E, nu, t, rho, **kw)
    ka, ma = SparseAssembler(len(nodes)), SparseAssembler(len(nodes))
    for e, tri in enumerate(tris):
        ka.add(tri, Ke[e])
        ma.add(tri, Me[e])
    return ka.tocsr(), ma.tocsr()


def dofs_of(node_ids, comps):
    node_ids = np.asarray(node_ids, dtype=np.int64)
    return (6 * node_ids[:, None] + np.asarray(comps)[None, :]).ravel()


def solve_static(K, f, fixed):
    """Solve K u = f with homogeneous Dirichlet conditions on `fixed` DOFs."""
    n = K.shape[0]
    free = np.setdiff1d(np.arange(n), fixed)
    u = np.zeros(n)
    Kff = K[free][:, free].tocsc()
    u[free] = spla.spsolve(Kff, f[free])
    return u


def solve_prescribed(K, u_presc, presc):
    """Solve K u = 0 with u = u_presc on DOFs `presc` (patch test)."""
    n = K.shape[0]
    free = np.setdiff1d(np.arange(n), presc)
    u = np.array(u_presc, dtype=float)
    K = K.tocsr()
    rhs = -K[free][:, presc] @ u_presc[presc]
    u[free] = spla.spsolve(K[free][:, free].tocsc(), rhs)
    return u


def distorted_patch():
    """Irregular patch: 4 corner + 4 edge boundary nodes and 4 interior nodes."""
    nodes = np.array([
        [0.00, 0.00], [0.24, 0.00], [0.50, 0.00], [0.50, 0.18], [0.50, 0.40],
        [0.27, 0.40], [0.00, 0.40], [0.00, 0.22],                            # boundary 0-7
        [0.11, 0.09], [0.37, 0.07], [0.39, 0.29], [0.14, 0.31],               # interior 8-11
    ])
    tris = np.array([
        [0, 1, 8], [1, 9, 8], [1, 2, 9], [2, 3, 9], [3, 10, 9], [3, 4, 10],
        [4, 5, 10], [5, 11, 10], [5, 6, 11], [6, 7, 11], [7, 8, 11], [7, 0, 8],
        [8, 9, 10], [8, 10, 11],
    ])
    boundary = np.arange(8)
    interior = np.arange(8, 12)
    return np.column_stack((nodes, np.zeros(len(nodes)))), tris, boundary, interior


# --------------------------------------------------------------------------
# local frame
# --------------------------------------------------------------------------
def test_local_frame():
    xyz = np.array([[1.0, 2.0, 3.0], [2.0, 2.5, 2.0], [0.5, 3.0, 4.0]])
    R, xy = shell_local_frame(xyz)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-14)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-14)
    e1 = xyz[1] - xyz[0]
    np.testing.assert_allclose(R[0], e1 / np.linalg.norm(e1), atol=1e-14)
    n = np.cross(e1, xyz[2] - xyz[0])
    np.testing.assert_allclose(R[2], n / np.linalg.norm(n), atol=1e-14)
    np.testing.assert_allclose(R[1], np.cross(R[2], R[0]), atol=1e-14)
    # local coordinates reproduce the geometry
    np.testing.assert_allclose(xy[0], 0.0, atol=1e-15)
    assert xy[1, 0] == pytest.approx(np.linalg.norm(e1), rel=1e-14)
    assert xy[1, 1] == pytest.approx(0.0, abs=1e-14)
    assert xy[2, 1] > 0.0
    np.testing.assert_allclose(xy @ R[:2] + xyz[0], xyz, atol=1e-14)


@pytest.mark.parametrize("xyz", [
    [[0, 0, 0], [1, 1, 1], [2, 2, 2]],          # collinear
    [[0, 0, 0], [0, 0, 0], [1, 0, 0]],          # coincident nodes
    [[1, 1, 1], [1, 1, 1], [1, 1, 1]],
])
def test_local_frame_degenerate(xyz):
    with pytest.raises(ValueError, match="degenerate"):
        shell_local_frame(xyz)
    with pytest.raises(ValueError, match="degenerate"):
        shell_tri_matrices(xyz, E_AL, NU_AL, 1e-3, RHO_AL)


# --------------------------------------------------------------------------
# single-element properties
# --------------------------------------------------------------------------
XYZ_3D = np.array([[0.10, -0.20, 0.05], [0.90, 0.15, -0.30], [0.25, 0.70, 0.40]])


def _rigid_vectors(xyz):
    """6 rigid-body modes: u = t + theta x (x - x0), nodal rotations = theta."""
    modes = []
    for k in range(6):
        tr = np.zeros(3)
        th = np.zeros(3)
        (tr if k < 3 else th)[k % 3] = 1.0
        u = np.concatenate([np.r_[tr + np.cross(th, x - xyz[0]), th] for x in xyz])
        modes.append(u)
    return np.array(modes).T


def test_rigid_body_modes_single_element():
    # thickness comparable to size so that the physical eigenvalues are well
    # separated (> 1e-6 of the largest) from round-off zeros (~1e-16).
    K, _ = shell_tri_matrices(XYZ_3D, E_AL, NU_AL, 0.05, RHO_AL)
    ev = np.linalg.eigvalsh(K)
    rel = ev / ev[-1]
    assert np.all(np.abs(rel[:6]) < 1e-9), rel[:8]
    assert rel[6] > 1e-7, rel[:8]          # exactly six zero modes
    U = _rigid_vectors(XYZ_3D)
    # force from a unit rigid motion relative to a typical stiffness force
    assert np.abs(K @ U).max() < 1e-10 * np.abs(K).max()
    # general rigid motion, different origin
    rng = np.random.default_rng(3)
    tr, th = rng.normal(size=3), rng.normal(size=3)
    u = np.concatenate([np.r_[tr + np.cross(th, x), th] for x in XYZ_3D])
    assert np.abs(K @ u).max() < 1e-10 * np.abs(K).max() * np.abs(u).max()


def test_relative_drilling_mode_has_extra_zero_mode():
    """drill_mode='relative' (k_d (I - 1/3) on rz) leaves in-plane rotation decoupled
    from rz: 7 zero modes for a free element, still no resistance to rigid rotation."""
    K, _ = shell_tri_matrices(XYZ_3D, E_AL, NU_AL, 0.05, RHO_AL, drill_mode="relative")
    ev = np.linalg.eigvalsh(K)
    rel = ev / ev[-1]
    assert np.all(np.abs(rel[:7]) < 1e-9) and rel[7] > 1e-7
    assert np.abs(K @ _rigid_vectors(XYZ_3D)).max() < 1e-10 * np.abs(K).max()


def test_symmetry_and_mass_positive_definite():
    K, M = shell_tri_matrices(XYZ_3D, E_AL, NU_AL, 1e-3, RHO_AL, nonstructural_mass=0.2)
    assert np.array_equal(K, K.T)
    assert np.array_equal(M, M.T)
    assert np.linalg.eigvalsh(M).min() > 0.0


def test_invariance_rotation_translation():
    """K(Q x + c) = Tq K(x) Tq^T with Tq = blockdiag(Q) (i.e. T^T K T, T = blockdiag(Q^T))."""
    K0, M0 = shell_tri_matrices(XYZ_3D, E_AL, NU_AL, 2e-3, RHO_AL)
    Tq = _blockdiag(Q_GENERAL, 6)
    xyz_r = XYZ_3D @ Q_GENERAL.T + np.array([3.0, -1.0, 2.0])
    K1, M1 = shell_tri_matrices(xyz_r, E_AL, NU_AL, 2e-3, RHO_AL)
    scale = np.abs(K0).max()
    np.testing.assert_allclose(K1, Tq @ K0 @ Tq.T, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(M1, Tq @ M0 @ Tq.T, rtol=0, atol=1e-14 * np.abs(M0).max())


def test_invariance_node_numbering():
    """Cyclic renumbering changes the local frame (ex along another edge); the DKT,
    CST and drilling terms are frame-independent, so K must simply be permuted."""
    K0, M0 = shell_tri_matrices(XYZ_3D, E_AL, NU_AL, 2e-3, RHO_AL)
    perm = [1, 2, 0]
    K1, M1 = shell_tri_matrices(XYZ_3D[perm], E_AL, NU_AL, 2e-3, RHO_AL)
    d = dofs_of(perm, range(6))
    np.testing.assert_allclose(K1, K0[np.ix_(d, d)], rtol=0, atol=1e-12 * np.abs(K0).max())
    np.testing.assert_allclose(M1, M0[np.ix_(d, d)], rtol=0, atol=1e-14 * np.abs(M0).max())


def test_batch_matches_single_and_per_element_parameters():
    rng = np.random.default_rng(7)
    X = rng.normal(size=(300, 3, 3))                   # > one internal chunk (256)
    E = rng.uniform(1e9, 1e11, 300)
    t = rng.uniform(1e-4, 1e-2, 300)
    nsm = rng.uniform(0, 0.5, 300)
    Kb, Mb = shell_tri_matrices_batch(X, E, 0.25, t, 1500.0, nonstructural_mass=nsm)
    for e in (0, 255, 256, 299):
        K, M = shell_tri_matrices(X[e], E[e], 0.25, t[e], 1500.0, nonstructural_mass=nsm[e])
        np.testing.assert_allclose(Kb[e], K, rtol=0, atol=1e-13 * np.abs(K).max())
        np.testing.assert_allclose(Mb[e], M, rtol=0, atol=1e-15 * np.abs(M).max())
    K0, M0 = shell_tri_matrices_batch(np.zeros((0, 3, 3)), E_AL, NU_AL, 1e-3, RHO_AL)
    assert K0.shape == (0, 18, 18) and M0.shape == (0, 18, 18)


# --------------------------------------------------------------------------
# membrane
# --------------------------------------------------------------------------
def _patch_in_3d(nodes):
    """Place the xy patch in a general 3-D orientation."""
    return nodes @ Q_GENERAL.T + np.array([0.3, 0.1, -0.2])


def _assert_patch_solution(u, exact):
    """Interior solution equals the exact field.  The coupled membrane/bending/drilling
    system is ill-conditioned (drilling ~1e-3 E t A, bending ~E t^3 vs membrane E t:
    cond ~ 1e8), so round-off is ~1e-16 * cond: translations are checked to 1e-9 and
    rotations to 1e-7 of their own magnitude."""
    trn = np.arange(u.size) % 6 < 3
    for sel, tol in ((trn, 1e-9), (~trn, 1e-7)):
        np.testing.assert_allclose(u[sel], exact[sel], rtol=0,
                                   atol=tol * np.abs(exact[sel]).max())


def test_membrane_patch_test_3d():
    """Linear in-plane displacement field on a distorted patch in a general
    orientation: the interior solution is exact and interior forces balance
    (round-off level, 1e-9 relative)."""
    nodes2, tris, bnd, inner = distorted_patch()
    nodes = _patch_in_3d(nodes2)
    t = 1e-3
    K, _ = assemble(nodes, tris, t)
    a = np.array([1e-4, -2e-4])
    G = np.array([[3e-4, -1e-4], [2.5e-4, -2e-4]])     # grad u (local), incl. rotation
    omega = 0.5 * (G[1, 0] - G[0, 1])
    exact = np.zeros(6 * len(nodes))
    for k, p in enumerate(nodes2):
        uloc = np.r_[a + G @ p[:2], 0.0]
        rloc = np.array([0.0, 0.0, omega])
        exact[6 * k:6 * k + 3] = Q_GENERAL @ uloc
        exact[6 * k + 3:6 * k + 6] = Q_GENERAL @ rloc
    f = K @ exact
    inner_dofs = dofs_of(inner, range(6))
    assert np.abs(f[inner_dofs]).max() < 1e-9 * np.abs(f).max()
    u = solve_prescribed(K, exact, dofs_of(bnd, range(6)))
    _assert_patch_solution(u, exact)
    # strain energy = A eps^T D_m eps exactly
    eps = np.array([G[0, 0], G[1, 1], G[0, 1] + G[1, 0]])
    Dm = E_AL * t / (1 - NU_AL ** 2) * np.array(
        [[1, NU_AL, 0], [NU_AL, 1, 0], [0, 0, (1 - NU_AL) / 2]])
    area = 0.5 * 0.4
    assert exact @ K @ exact == pytest.approx(area * eps @ Dm @ eps, rel=1e-10)


def test_membrane_tension_strip():
    """Uniaxial tension: u_tip = P L / (E t w) and lateral contraction -nu eps y,
    exact (1e-9) for the CST with consistent edge loads.  The drilling DOFs are left
    free everywhere: the coupled drilling term keeps K non-singular."""
    L, w, t, P = 0.4, 0.05, 1e-3, 100.0
    nx, ny = 16, 4
    nodes, tris = rect_mesh(L, w, nx, ny)
    K, _ = assemble(nodes, tris, t)
    n = len(nodes)
    x, y = nodes[:, 0], nodes[:, 1]
    root = np.flatnonzero(np.isclose(x, 0.0))
    tip = np.flatnonzero(np.isclose(x, L))
    origin = np.flatnonzero(np.isclose(x, 0.0) & np.isclose(y, 0.0))
    fixed = np.concatenate([dofs_of(root, [0]), dofs_of(origin, [1]),
                            dofs_of(np.arange(n), [2, 3, 4])])
    f = np.zeros(6 * n)
    # consistent nodal forces of a uniform edge traction: P/ny per segment, half to each end
    for j in range(ny):
        seg = tip[np.argsort(y[tip])][j:j + 2]
        f[6 * seg] += 0.5 * P / ny
    u = solve_static(K, f, fixed)
    eps = P / (E_AL * t * w)
    err_tip = np.abs(u[6 * tip] / (eps * L) - 1.0).max()
    assert err_tip < 1e-9, err_tip
    np.testing.assert_allclose(u[6 * np.arange(n) + 1], -NU_AL * eps * y, rtol=0,
                               atol=1e-9 * eps * L)


# --------------------------------------------------------------------------
# bending
# --------------------------------------------------------------------------
def test_bending_patch_test_3d():
    """Constant-curvature field w = q(x, y) on a distorted patch (DKT passes the
    patch test): interior solution exact, energy = A kappa^T D_b kappa.
    Rotations from the right-handed convention: rx = dw/dy, ry = -dw/dx."""
    nodes2, tris, bnd, inner = distorted_patch()
    nodes = _patch_in_3d(nodes2)
    t = 2e-3
    K, _ = assemble(nodes, tris, t)
    a, b, c, d, e, g = 0.02, -0.015, 0.03, 1e-3, -2e-3, 5e-4

    def w(p):
        return a * p[0] ** 2 + b * p[0] * p[1] + c * p[1] ** 2 + d * p[0] + e * p[1] + g

    exact = np.zeros(6 * len(nodes))
    for k, p in enumerate(nodes2):
        wx = 2 * a * p[0] + b * p[1] + d
        wy = b * p[0] + 2 * c * p[1] + e
        exact[6 * k:6 * k + 3] = Q_GENERAL @ np.array([0.0, 0.0, w(p)])
        exact[6 * k + 3:6 * k + 6] = Q_GENERAL @ np.array([wy, -wx, 0.0])
    f = K @ exact
    assert np.abs(f[dofs_of(inner, range(6))]).max() < 1e-9 * np.abs(f).max()
    u = solve_prescribed(K, exact, dofs_of(bnd, range(6)))
    _assert_patch_solution(u, exact)
    kappa = np.array([2 * a, 2 * c, 2 * b])             # |w,xx, w,yy, 2 w,xy| (sign irrelevant)
    Db = E_AL * t ** 3 / (12 * (1 - NU_AL ** 2)) * np.array(
        [[1, NU_AL, 0], [NU_AL, 1, 0], [0, 0, (1 - NU_AL) / 2]])
    assert exact @ K @ exact == pytest.approx(0.2 * kappa @ Db @ kappa, rel=1e-10)


@pytest.mark.parametrize("rotated", [False, True])
def test_cantilever_strip_tip_load(rotated):
    """Long narrow strip (L/w = 10), clamped at x = 0, nu = 0, tip line load P:
    w_tip = P L^3 / (3 E I) within 2 %.  Repeated with the whole model rotated into
    a general 3-D orientation (checks the local/global transformation)."""
    L, w, t, P = 0.5, 0.05, 2e-3, 1.0
    nx, ny = 40, 4
    nodes, tris = rect_mesh(L, w, nx, ny)
    Q = Q_GENERAL if rotated else np.eye(3)
    K, _ = assemble(nodes @ Q.T, tris, t, nu=0.0)
    n = len(nodes)
    x, y = nodes[:, 0], nodes[:, 1]
    root = np.flatnonzero(np.isclose(x, 0.0))
    tip = np.flatnonzero(np.isclose(x, L))
    f = np.zeros(6 * n)
    load = Q @ np.array([0.0, 0.0, 1.0])
    for j in range(ny):
        seg = tip[np.argsort(y[tip])][j:j + 2]
        for s_ in seg:
            f[6 * s_:6 * s_ + 3] += 0.5 * P / ny * load
    u = solve_static(K, f, dofs_of(root, range(6)))
    U = u.reshape(n, 6)
    w_tip = (U[tip, :3] @ load).mean()
    ref = P * L ** 3 / (3 * E_AL * (w * t ** 3 / 12))
    err = w_tip / ref - 1.0
    print(f"\ncantilever strip (rotated={rotated}): w_tip/ref - 1 = {err:+.3e}")
    assert abs(err) < 0.02


def _leissa_cantilever(nd):
    a, h = 0.1, 0.5e-3
    nodes, tris = rect_mesh(a, a, nd, nd)
    K, M = assemble(nodes, tris, h)
    root = np.flatnonzero(np.isclose(nodes[:, 0], 0.0))
    free = np.setdiff1d(np.arange(6 * len(nodes)), dofs_of(root, range(6)))
    Kf = K[free][:, free].tocsc()
    Mf = M[free][:, free].tocsc()
    w2 = spla.eigsh(Kf, k=5, M=Mf, sigma=0.0, which="LM", return_eigenvectors=False)
    omega = np.sqrt(np.sort(w2))
    D = E_AL * h ** 3 / (12 * (1 - NU_AL ** 2))
    return omega * a ** 2 * np.sqrt(RHO_AL * h / D)


LEISSA_CFFF = np.array([3.492, 8.525, 21.43, 27.33, 31.11])


def test_leissa_cantilever_plate():
    """C-F-F-F square plate (a = 0.1 m, h = 0.5 mm, aluminium, nu = 0.3), 16x16
    divisions, consistent mass: first five frequency parameters within 3 % of Leissa.
    (The tiny lumped rotary inertia ~ h^2/a^2 = 2.5e-5 is negligible.)

    Measured at 16x16: -0.61, -0.14, -0.39, -0.04, -0.02 %.  Under refinement the
    element converges to 3.4711, 8.508, 21.30, 27.23, 30.99 (32x32), i.e. about
    0.6 % below Leissa's 36-term Ritz values, which are upper bounds; the
    3 % band covers the element's discretisation error plus that reference spread."""
    lam = _leissa_cantilever(16)
    err = lam / LEISSA_CFFF - 1.0
    print("\nLeissa CFFF lambda:", np.round(lam, 4), "rel err:", np.array2string(err, precision=4))
    assert np.all(np.abs(err) < 0.03), err


def test_simply_supported_plate_uniform_pressure():
    """SS square plate (uz = 0 on the boundary, rotations free), uniform q, consistent
    nodal loads q A/3: w_c = 0.00406 q a^4 / D within 3 % (16x16 mesh).
    In-plane DOFs are fixed on the boundary only to remove the membrane rigid modes
    (membrane and bending are uncoupled for a flat plate)."""
    a, h, q = 0.2, 1e-3, 1000.0
    nd = 16
    nodes, tris = rect_mesh(a, a, nd, nd)
    K, _ = assemble(nodes, tris, h)
    x, y = nodes[:, 0], nodes[:, 1]
    edge = np.flatnonzero(np.isclose(x, 0) | np.isclose(x, a) | np.isclose(y, 0) | np.isclose(y, a))
    fixed = dofs_of(edge, [0, 1, 2])
    f = np.zeros(6 * len(nodes))
    p = nodes[tris]
    area = 0.5 * np.abs(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])[:, 2])
    np.add.at(f, 6 * tris + 2, np.repeat(q * area / 3.0, 3).reshape(-1, 3))
    assert f.sum() == pytest.approx(q * a * a, rel=1e-12)
    u = solve_static(K, f, fixed)
    centre = np.flatnonzero(np.isclose(x, a / 2) & np.isclose(y, a / 2))[0]
    D = E_AL * h ** 3 / (12 * (1 - NU_AL ** 2))
    ref = 0.00406 * q * a ** 4 / D
    err = u[6 * centre + 2] / ref - 1.0
    print(f"\nSS plate centre deflection rel err = {err:+.3e}")
    assert abs(err) < 0.03


# --------------------------------------------------------------------------
# mass
# --------------------------------------------------------------------------
def test_total_mass():
    """Rigid translation kinetic-energy mass u^T M u equals rho t A (+ nsm A) to
    round-off, for every direction, including a non-planar (folded) mesh."""
    a, b, t, nsm = 0.3, 0.2, 1.5e-3, 0.12
    nodes, tris = rect_mesh(a, b, 6, 4)
    # fold the plate along x = a/2 (non-coplanar elements, same area)
    fold = nodes[:, 0] > a / 2 + 1e-12
    ang = 0.6
    nodes = nodes.copy()
    dx = nodes[fold, 0] - a / 2
    nodes[fold, 0] = a / 2 + dx * np.cos(ang)
    nodes[fold, 2] = dx * np.sin(ang)
    _, M = assemble(nodes, tris, t)
    _, M2 = assemble(nodes, tris, t, nonstructural_mass=nsm)
    n = len(nodes)
    for k in range(3):
        u = np.zeros(6 * n)
        u[k::6] = 1.0
        assert u @ (M @ u) == pytest.approx(RHO_AL * t * a * b, rel=1e-12)
        assert u @ (M2 @ u) == pytest.approx((RHO_AL * t + nsm) * a * b, rel=1e-12)
    # rotary inertia: rho t^3/12 * area per rotation component (nsm not included)
    for k in range(3, 6):
        u = np.zeros(6 * n)
        u[k::6] = 1.0
        assert u @ (M2 @ u) == pytest.approx(RHO_AL * t ** 3 / 12 * a * b, rel=1e-12)
    assert sp.linalg.norm(M - M.T) == 0.0


def test_element_mass_values():
    xyz = np.array([[0, 0, 0], [0.2, 0, 0], [0.05, 0.1, 0]], float)
    t, nsm = 1e-3, 0.3
    _, M = shell_tri_matrices(xyz, E_AL, NU_AL, t, RHO_AL, nonstructural_mass=nsm)
    A = 0.5 * 0.2 * 0.1
    me = (RHO_AL * t + nsm) * A
    np.testing.assert_allclose(M[0::6, 0::6], me / 12 * np.array([[2, 1, 1], [1, 2, 1], [1, 1, 2]]),
                               rtol=1e-14)
    np.testing.assert_allclose(np.diag(M)[3::6], RHO_AL * t ** 3 / 12 * A / 3, rtol=1e-14)
    assert M[0, 1] == 0.0 and M[0, 3] == 0.0


# --------------------------------------------------------------------------
# input validation
# --------------------------------------------------------------------------
@pytest.mark.parametrize("kwargs, match", [
    (dict(E=0.0), "E"), (dict(E=-1.0), "E"), (dict(t=0.0), "t"), (dict(t=-1e-3), "t"),
    (dict(rho=0.0), "rho"), (dict(rho=-5.0), "rho"), (dict(nu=0.5), "nu"), (dict(nu=-1.0), "nu"),
    (dict(nu=0.7), "nu"), (dict(E=np.nan), "E"), (dict(drill_factor=-1e-3), "drill_factor"),
    (dict(nonstructural_mass=-0.1), "nonstructural_mass"),
])
def test_bad_inputs(kwargs, match):
    args = dict(E=E_AL, nu=NU_AL, t=1e-3, rho=RHO_AL)
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        shell_tri_matrices(XYZ_3D, **args)


def test_bad_inputs_shapes():
    with pytest.raises(ValueError):
        shell_tri_matrices(np.zeros((4, 3)), E_AL, NU_AL, 1e-3, RHO_AL)
    with pytest.raises(ValueError):
        shell_tri_matrices(np.full((3, 3), np.nan), E_AL, NU_AL, 1e-3, RHO_AL)
    with pytest.raises(ValueError):
        shell_tri_matrices_batch(np.zeros((3, 3)), E_AL, NU_AL, 1e-3, RHO_AL)
    X = np.stack([XYZ_3D] * 3)
    with pytest.raises(ValueError, match="length 3"):
        shell_tri_matrices_batch(X, [E_AL, E_AL], NU_AL, 1e-3, RHO_AL)
    with pytest.raises(ValueError, match="t"):
        shell_tri_matrices_batch(X, E_AL, NU_AL, [1e-3, 0.0, 1e-3], RHO_AL)
    X[2, 2] = X[2, 1]
    with pytest.raises(ValueError, match="element 2"):
        shell_tri_matrices_batch(X, E_AL, NU_AL, 1e-3, RHO_AL)
    with pytest.raises(ValueError, match="drill_mode"):
        shell_tri_matrices(XYZ_3D, E_AL, NU_AL, 1e-3, RHO_AL, drill_mode="bogus")
