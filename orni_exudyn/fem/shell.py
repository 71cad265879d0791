r"""Three-node flat shell triangle (in the spirit of ANSYS SHELL63).

The element is the superposition, in a local element frame, of

* a **membrane** part: the constant-strain triangle (CST) in plane stress,
* a **plate-bending** part: the Discrete Kirchhoff Triangle (DKT) of
  Batoz, Bathe & Ho (1980),
* a small fictitious **drilling** stiffness on the local in-plane rotation
  ``rz`` so that assemblies of coplanar elements are not singular,

with a consistent translational mass matrix and a lumped rotary inertia.  No
membrane/bending coupling exists in the local frame (flat, symmetric laminate);
curvature of a shell surface is represented by the faceted geometry.

DOF convention
--------------
6 DOF per node, ``[ux, uy, uz, rx, ry, rz]``, all in the GLOBAL frame; the
element DOF vector is node-major: ``[ux0, uy0, uz0, rx0, ry0, rz0, ux1, ...]``
(18 DOF).  Rotations are right-handed rotation-vector components: a small
rotation ``theta`` moves a material point at offset ``r`` from the node by
``theta x r``.

Local frame
-----------
``ex`` along node0 -> node1, ``ez`` the unit normal ``(x1-x0) x (x2-x0)``
(nodes are therefore counter-clockwise when seen from ``+ez``), ``ey = ez x ex``.
``R`` has rows ``ex, ey, ez`` so ``u_local = R @ u_global`` for every 3-vector
(translation or rotation) and the element matrices transform as
``K_g = T^T K_l T`` with ``T = blockdiag(R, R, R, R, R, R)``.

Membrane (CST)
--------------
Linear shape functions ``N_i = L_i`` (area coordinates),
``dN_i/dx = b_i/(2A)``, ``dN_i/dy = c_i/(2A)``, ``b_i = y_j - y_k``,
``c_i = x_k - x_j`` for cyclic ``(i, j, k)``.  Strains
``eps = [u,x, v,y, u,y + v,x]`` (engineering shear), plane-stress
``D_m = E t/(1-nu^2) [[1, nu, 0], [nu, 1, 0], [0, 0, (1-nu)/2]]`` and
``K_m = A B_m^T D_m B_m``.

Bending (DKT)
-------------
Kinematics: ``u = z beta_x(x, y)``, ``v = z beta_y(x, y)``.  With right-handed
rotations the displacement of a point at height ``z`` above the node is
``theta x (0, 0, z) = (z ry, -z rx, 0)``, hence ``beta_x = ry`` and
``beta_y = -rx``.  The Kirchhoff condition ``beta = -grad w`` then gives
``dw/dx = -ry`` and ``dw/dy = +rx`` at the nodes.

Following Batoz, Bathe & Ho (1980), ``beta_x, beta_y`` are interpolated with
the 6-node quadratic triangle (corner functions ``L_i(2L_i-1)``, mid-side
functions ``4 L_i L_j``).  The six mid-side values are eliminated by the
discrete Kirchhoff constraints:

* at the corners: ``beta_i = -grad w_i``, i.e. ``(beta_x, beta_y)_i = (ry_i, -rx_i)``;
* at the mid-side ``k`` of side ``i -> j`` (length ``l``, unit tangent ``s``,
  unit normal ``n``): the tangential component equals ``-dw/ds`` of the cubic
  Hermite interpolation of ``w`` along the side,
  ``beta_s,k = 3/(2l) (w_i - w_j) - (beta_s,i + beta_s,j)/4``,
  and the normal component varies linearly,
  ``beta_n,k = (beta_n,i + beta_n,j)/2``.

This yields ``beta(6 nodes) = T_dkt @ [w_i, rx_i, ry_i]``.  The curvatures
``kappa = [beta_x,x, beta_y,y, beta_x,y + beta_y,x]`` are linear in the element;
``K_b = sum_g w_g A B_b^T D_b B_b`` with the 3-point interior Gauss rule
(points ``(2/3, 1/6, 1/6)`` and permutations, weights 1/3), exact for the
quadratic integrand; ``D_b = E t^3/(12(1-nu^2)) [[1, nu, 0], [nu, 1, 0],
[0, 0, (1-nu)/2]]``.  The DKT matrix is built here from these constraints
(numerically composed per element), which is algebraically identical to the
closed-form ``H_x, H_y`` functions of the paper.

Drilling stabilisation
----------------------
Neither the CST nor the DKT involves the local rotation ``rz``.  A fictitious
stiffness ``k_drill = drill_factor * E * t * A`` (units N m / rad) is added.

* ``drill_mode="coupled"`` (default): penalty on the difference between each
  nodal drilling rotation and the CST in-plane rotation
  ``omega = (v,x - u,y)/2`` (constant in the element)::

      U_drill = 1/2 k_drill * sum_i (rz_i - omega)^2

  A rigid rotation has ``rz_i = omega`` for all nodes, so it is not resisted,
  and a free element has exactly the 6 rigid-body zero modes.
* ``drill_mode="relative"``: ``k_drill * (I - ones/3)`` on the three local ``rz``
  (penalises only differences between the nodal drilling rotations).  It does
  not resist rigid rotations either, but leaves one spurious zero-energy mode
  per free element (in-plane rotation decoupled from ``rz``), and a uniform-
  ``rz`` mode for a free flat assembly.

The coupled form is the default because the relative form leaves the extra
zero mode described above (a free element would have 7 zero eigenvalues).
With the default ``drill_factor = 1e-3`` the coupled term stiffens in-plane
bending of a 40x4 strip by about 0.05 % (the effect scales linearly with
``drill_factor`` and with the strain gradient per element); it has no effect
on out-of-plane bending of a flat plate, and none on constant-strain states.

Mass
----
Consistent translational mass of the linear triangle, the same for each of
the three directions: ``m_e/12 [[2,1,1],[1,2,1],[1,1,2]]`` with
``m_e = (rho t + nonstructural_mass) A`` (``nonstructural_mass`` is an areal
mass in kg/m^2 added to translations only).  Rotary inertia lumped:
``rho t^3/12 * A/3`` on ``rx``, ``ry`` and (tiny, only to keep ``M`` positive
definite) on ``rz`` of each node.  Every 3x3 nodal block of this mass matrix
is a multiple of the identity, so ``R^T (c I) R = c I``: the global mass matrix
equals the local one exactly and no transformation is needed.

Implementation
--------------
:func:`shell_tri_matrices_batch` evaluates stacks of elements with numpy
(chunks of 256 elements); :func:`shell_tri_matrices` is its one-element case.
The local strain-displacement matrices are rotated to the global frame
(``B T``) before forming ``K = sum B^T D B``, which is equivalent to
``T^T K_local T``.  Parameters may be scalars or per-element arrays.

References
----------
* J.-L. Batoz, K.-J. Bathe, L.-W. Ho, "A study of three-node triangular plate
  bending elements", Int. J. Numer. Meth. Eng. 15 (1980) 1771-1812.
* O. C. Zienkiewicz, R. L. Taylor, *The Finite Element Method*, Vol. 1/2
  (CST, patch test, plate elements).
* ANSYS Theory Reference, SHELL63 (elastic shell with membrane + bending and
  drilling stabilisation).
"""
from __future__ import annotations

import numpy as np

__all__ = ["shell_local_frame", "shell_tri_matrices", "shell_tri_matrices_batch"]

# --------------------------------------------------------------------------
# constant tables
# --------------------------------------------------------------------------
# 3-point interior Gauss rule (area coordinates), weights 1/3 each; exact for
# quadratic integrands (DKT curvatures are linear).
_GP = np.array([[2.0 / 3.0, 1.0 / 6.0, 1.0 / 6.0],
                [1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0],
                [1.0 / 6.0, 1.0 / 6.0, 2.0 / 3.0]])
_GW = np.full(3, 1.0 / 3.0)
_NG = _GP.shape[0]

# DKT sides: mid-side node 3+m lies on side i -> j = _SIDES[m]
_SIDES = np.array([[0, 1], [1, 2], [2, 0]])
_SI = _SIDES[:, 0]
_SJ = _SIDES[:, 1]
# cyclic permutations (i, j, k) for b_i = y_j - y_k, c_i = x_k - x_j
_CJ = np.array([1, 2, 0])
_CK = np.array([2, 0, 1])


def _quad_dN_dL():
    """dN/dL of the 6-node triangle at the Gauss points: shape (ngp, 6, 3)."""
    d = np.zeros((_NG, 6, 3))
    for i in range(3):
        d[:, i, i] = 4.0 * _GP[:, i] - 1.0
    for m, (i, j) in enumerate(_SIDES):
        d[:, 3 + m, i] = 4.0 * _GP[:, j]
        d[:, 3 + m, j] = 4.0 * _GP[:, i]
    return d


_DN_DL = _quad_dN_dL()
_DN_DL_T = np.ascontiguousarray(np.swapaxes(_DN_DL, 1, 2))   # (ngp, 3, 6)
_M3 = np.arange(3)

# local DOF indices inside the 18-DOF element vector (node-major, 6 per node)
_IDX_MEM = np.array([6 * a + k for a in range(3) for k in (0, 1)])        # u, v
_IDX_BEN = np.array([6 * a + k for a in range(3) for k in (2, 3, 4)])     # w, rx, ry
_IDX_DRL = np.array([6 * a + 5 for a in range(3)])                        # rz

# corner part of the DKT beta interpolation: beta_i = _P @ [w_i, rx_i, ry_i]
#   beta_x = ry, beta_y = -rx   (right-handed rotations, see module docstring)
_P = np.array([[0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
_T_CORNER = np.zeros((6, 9))
for _i in range(3):
    _T_CORNER[2 * _i:2 * _i + 2, 3 * _i:3 * _i + 3] = _P

# plane-stress constitutive pattern: D/(E t) = (_D_ONE + nu _D_NU) / (1 - nu^2)
_D_ONE = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.5]])
_D_NU = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -0.5]])
_SIGN_W = np.array([-1.0, 1.0, 1.0])
_EYE3 = np.eye(3)

# drilling residual rows acting on the local rz DOFs
_B_DRILL_COUPLED = np.zeros((3, 18))          # rz_i (- omega added per element)
_B_DRILL_COUPLED[np.arange(3), _IDX_DRL] = 1.0
_B_DRILL_RELATIVE = np.zeros((3, 18))         # rz_i - mean(rz)
_B_DRILL_RELATIVE[:, _IDX_DRL] = np.eye(3) - np.full((3, 3), 1.0 / 3.0)

# local mass patterns (per unit translational mass / unit rotary inertia)
_M_CONS = np.array([[2.0, 1.0, 1.0], [1.0, 2.0, 1.0], [1.0, 1.0, 2.0]]) / 12.0
_M_TRN = np.kron(_M_CONS, np.diag([1.0, 1.0, 1.0, 0.0, 0.0, 0.0]))
_M_ROT = np.kron(np.eye(3), np.diag([0.0, 0.0, 0.0, 1.0, 1.0, 1.0]))

# elements processed per vectorised chunk (keeps temporaries in cache)
_CHUNK = 256


# --------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------
def _param(name, val, ne, lo, hi, lo_incl, msg):
    """Validate a scalar or per-element parameter; returns float or (ne,) array."""
    if isinstance(val, (int, float)) and not isinstance(val, bool):
        v = float(val)
        ok = np.isfinite(v) and (v >= lo if lo_incl else v > lo) and v < hi
        if not ok:
            raise ValueError(f"{name} {msg}, got {val!r}")
        return v
    a = np.asarray(val, dtype=float)
    if a.ndim == 0:
        return _param(name, float(a), ne, lo, hi, lo_incl, msg)
    if a.ndim != 1 or a.shape[0] != ne:
        raise ValueError(f"{name} must be a scalar or an array of length {ne}, got shape {a.shape}")
    ok = np.isfinite(a) & ((a >= lo) if lo_incl else (a > lo)) & (a < hi)
    if not np.all(ok):
        raise ValueError(f"{name} {msg}, got {a[~ok][0]!r} (element {int(np.flatnonzero(~ok)[0])})")
    return a


def _cross(a, b):
    """Row-wise cross product of (n,3) arrays."""
    return a[:, _CJ] * b[:, _CK] - a[:, _CK] * b[:, _CJ]


def _frames(xyz, offset=0):
    """Batch local frames. xyz (ne,3,3) -> R (ne,3,3), xy (ne,3,2), area (ne,)."""
    rel = xyz - xyz[:, :1, :]
    e1 = rel[:, 1, :]
    e2 = rel[:, 2, :]
    n = _cross(e1, e2)
    two_a = np.sqrt(np.einsum("ni,ni->n", n, n))
    l1sq = np.einsum("ni,ni->n", e1, e1)
    l2sq = np.einsum("ni,ni->n", e2, e2)
    # |e3|^2 <= 2(|e1|^2 + |e2|^2): relative area test, scale-free
    bad = ~(two_a > 1e-12 * (l1sq + l2sq))
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise ValueError(f"degenerate (zero-area) triangle at element {k + offset}: "
                         f"nodes {xyz[k].tolist()}")
    R = np.empty((xyz.shape[0], 3, 3))
    R[:, 0] = e1 / np.sqrt(l1sq)[:, None]
    R[:, 2] = n / two_a[:, None]
    R[:, 1] = _cross(R[:, 2], R[:, 0])
    xy = rel @ np.swapaxes(R[:, :2, :], 1, 2)
    return R, xy, 0.5 * two_a


def shell_local_frame(xyz):
    """Local element frame of a 3-node triangle.

    Parameters
    ----------
    xyz : (3, 3) array_like
        Node coordinates (rows).

    Returns
    -------
    R : (3, 3) ndarray
        Rows ``ex, ey, ez``: ``ex`` along node0->node1, ``ez`` the unit normal
        ``(x1-x0) x (x2-x0)``, ``ey = ez x ex``.  ``v_local = R @ v_global``.
    xy_local : (3, 2) ndarray
        In-plane local coordinates of the nodes relative to node 0
        (``xy_local[0] = 0``, ``xy_local[1] = (|x1-x0|, 0)``, ``xy_local[2, 1] > 0``).

    Raises
    ------
    ValueError
        For a degenerate (zero-area) triangle, non-finite input or wrong shape.
    """
    xyz = np.asarray(xyz, dtype=float)
    if xyz.shape != (3, 3):
        raise ValueError(f"xyz must have shape (3, 3), got {xyz.shape}")
    if not np.all(np.isfinite(xyz)):
        raise ValueError("xyz contains non-finite coordinates")
    R, xy, _ = _frames(xyz[None])
    return R[0], xy[0]


# --------------------------------------------------------------------------
# element matrices
# --------------------------------------------------------------------------
def shell_tri_matrices_batch(xyz, E, nu, t, rho, drill_factor=1e-3, nonstructural_mass=0.0,
                             *, drill_mode="coupled"):
    """Stiffness and mass matrices of a stack of shell triangles (global frame).

    Parameters
    ----------
    xyz : (ne, 3, 3) array_like
        Node coordinates of each element (rows = nodes).
    E, nu, t, rho : float or (ne,) array_like
        Young's modulus (> 0), Poisson ratio (-1 < nu < 0.5), thickness (> 0)
        and density (> 0).
    drill_factor : float or (ne,), >= 0
        ``k_drill = drill_factor * E * t * A``.
    nonstructural_mass : float or (ne,), >= 0
        Areal mass [kg/m^2] added to the translational mass only.
    drill_mode : {"coupled", "relative"}, keyword only
        Drilling stabilisation form, see the module docstring.

    Returns
    -------
    K, M : (ne, 18, 18) ndarrays
        Symmetric element matrices in the global frame, DOF order
        ``[ux, uy, uz, rx, ry, rz]`` per node, node-major.
    """
    xyz = np.asarray(xyz, dtype=float)
    if xyz.ndim != 3 or xyz.shape[1:] != (3, 3):
        raise ValueError(f"xyz must have shape (ne, 3, 3), got {xyz.shape}")
    if not np.isfinite(xyz).all():
        raise ValueError("xyz contains non-finite coordinates")
    if drill_mode not in ("coupled", "relative"):
        raise ValueError(f"drill_mode must be 'coupled' or 'relative', got {drill_mode!r}")
    ne = xyz.shape[0]
    inf = np.inf
    E = _param("E", E, ne, 0.0, inf, False, "(Young's modulus) must be finite and > 0")
    nu = _param("nu", nu, ne, -1.0, 0.5, False, "(Poisson ratio) must satisfy -1 < nu < 0.5")
    t = _param("t", t, ne, 0.0, inf, False, "(thickness) must be finite and > 0")
    rho = _param("rho", rho, ne, 0.0, inf, False, "(density) must be finite and > 0")
    kdf = _param("drill_factor", drill_factor, ne, 0.0, inf, True, "must be finite and >= 0")
    nsm = _param("nonstructural_mass", nonstructural_mass, ne, 0.0, inf, True,
                 "(areal mass, kg/m^2) must be finite and >= 0")
    coupled = drill_mode == "coupled"
    if ne == 0:
        return np.zeros((0, 18, 18)), np.zeros((0, 18, 18))
    if ne <= _CHUNK:
        return _kernel(xyz, E, nu, t, rho, kdf, nsm, coupled)
    K = np.empty((ne, 18, 18))
    M = np.empty((ne, 18, 18))
    for k0 in range(0, ne, _CHUNK):
        sl = slice(k0, min(k0 + _CHUNK, ne))
        K[sl], M[sl] = _kernel(xyz[sl], *(v[sl] if isinstance(v, np.ndarray) else v
                                          for v in (E, nu, t, rho, kdf, nsm)), coupled, k0)
    return K, M


def _kernel(xyz, E, nu, t, rho, kdf, nsm, coupled, offset=0):
    """Element matrices of a validated chunk of elements.

    The stiffness is written as K = sum_groups B_g^T D_g B_g with five groups of
    three generalised strains (local B, 18 local DOF columns):

    0: membrane strains (CST, constant)          D = D_m A
    1: drilling residuals (constant)             D = k_drill I
    2-4: DKT curvatures at the 3 Gauss points    D = D_b A / 3

    B is rotated to the global frame (B_glob = B T, T = blockdiag(R)) before the
    product, which is cheaper than rotating the 18x18 matrix.
    """
    ne = xyz.shape[0]
    R, xy, A = _frames(xyz, offset)
    x = xy[:, :, 0]
    y = xy[:, :, 1]
    # dL_i/dx = b_i/2A, dL_i/dy = c_i/2A with b_i = y_j - y_k, c_i = x_k - x_j
    inv2a = (0.5 / A)[:, None]
    dLdx = (y[:, _CJ] - y[:, _CK]) * inv2a
    dLdy = (x[:, _CK] - x[:, _CJ]) * inv2a

    B = np.zeros((ne, 5, 3, 18))
    # ---- group 0: membrane, eps = [u,x, v,y, u,y + v,x]
    B[:, 0, 0, 0::6] = dLdx
    B[:, 0, 1, 1::6] = dLdy
    B[:, 0, 2, 0::6] = dLdy
    B[:, 0, 2, 1::6] = dLdx
    # ---- group 1: drilling
    if coupled:
        # r_i = rz_i - omega,  omega = (v,x - u,y)/2 = 0.5 sum_a (dLdx_a v_a - dLdy_a u_a)
        B[:, 1] = _B_DRILL_COUPLED
        B[:, 1, :, 0::6] = (0.5 * dLdy)[:, None, :]
        B[:, 1, :, 1::6] = (-0.5 * dLdx)[:, None, :]
    else:
        B[:, 1] = _B_DRILL_RELATIVE
    # ---- groups 2-4: DKT curvatures kappa = [bx,x, by,y, bx,y + by,x]
    xe = x[:, _SJ] - x[:, _SI]                           # side vectors (ne,3)
    ye = y[:, _SJ] - y[:, _SI]
    inv_l = 1.0 / np.sqrt(xe * xe + ye * ye)
    cs = xe * inv_l                                      # tangent s = (cs, sn)
    sn = ye * inv_l                                      # normal  n = (sn, -cs)
    # G = n n^T / 2 - s s^T / 4
    Gxx = 0.5 * sn * sn - 0.25 * cs * cs
    Gyy = 0.5 * cs * cs - 0.25 * sn * sn
    Gxy = -0.75 * sn * cs
    # mid-side beta_k = 1.5/l s (w_i - w_j) + G (beta_i + beta_j), beta = (ry, -rx):
    # per side m, coefficient rows (bx, by) x dofs (w, rx, ry): C+ for node i, C- for node j
    Cw = 1.5 * inv_l
    Cp = (np.stack((Cw * cs, -Gxy, Gxx, Cw * sn, -Gyy, Gxy))  # (comp*dof, ne, side)
          .reshape(2, 3, ne, 3).transpose(3, 2, 0, 1))      # (side, ne, comp, dof)
    Cs = Cp * _SIGN_W                                       # node j: w-term negated
    # T12: beta (6 quadratic nodes x (bx, by)) from the 9 DKT DOFs [w, rx, ry] x 3 corners
    T12 = np.zeros((ne, 12, 9))
    T12[:, :6] = _T_CORNER
    Tv = T12[:, 6:].reshape(ne, 3, 2, 3, 3)              # (side, comp, node, dof) view
    Tv[:, _M3, :, _SI, :] = Cp
    Tv[:, _M3, :, _SJ, :] = Cs
    dNdx = dLdx[:, None, None, :] @ _DN_DL_T             # (ne,ng,1,6)
    dNdy = dLdy[:, None, None, :] @ _DN_DL_T
    Tx = T12[:, None, 0::2]                              # beta_x rows (ne,1,6,9)
    Ty = T12[:, None, 1::2]                              # beta_y rows
    bx_x = dNdx @ Tx                                     # d beta_x/dx (ne,ng,1,9)
    by_y = dNdy @ Ty
    kxy = dNdy @ Tx + dNdx @ Ty
    Bb = B[:, 2:5]
    Bb[:, :, 0:1, _IDX_BEN] = bx_x
    Bb[:, :, 1:2, _IDX_BEN] = by_y
    Bb[:, :, 2:3, _IDX_BEN] = kxy

    # ---- rotate B to the global frame: columns grouped in 3-vectors, B_g = B_l T
    Bg = np.matmul(B.reshape(ne, 90, 3), R).reshape(ne, 15, 18)

    # ---- generalised D (ne,5,3,3)
    if isinstance(nu, np.ndarray):
        nu = nu[:, None, None]
    D0 = (_D_ONE + nu * _D_NU) * (1.0 / (1.0 - nu * nu))  # plane-stress D / (E t)
    Dg = np.empty((ne, 5, 3, 3))
    Dg[:, 0] = D0 * (E * t * A)[:, None, None]
    Dg[:, 1] = (kdf * E * t * A)[:, None, None] * _EYE3
    Dg[:, 2:5] = (D0 * (E * t ** 3 / 12.0 * A)[:, None, None])[:, None] * _GW[None, :, None, None]
    DB = (Dg @ Bg.reshape(ne, 5, 3, 18)).reshape(ne, 15, 18)
    K = np.swapaxes(Bg, 1, 2) @ DB
    K = 0.5 * (K + np.swapaxes(K, 1, 2))                 # exact symmetry

    # ---- mass
    # Every 3x3 nodal block of the local mass matrix is a multiple of the identity
    # (isotropic translational mass, equal rx/ry/rz inertia), hence R^T (c I) R = c I:
    # the global mass matrix equals the local one exactly.
    me = (rho * t + nsm) * A                             # (ne,)
    jr = rho * t ** 3 / 12.0 * A / 3.0
    M = me[:, None, None] * _M_TRN + jr[:, None, None] * _M_ROT
    return K, M


def shell_tri_matrices(xyz, E, nu, t, rho, drill_factor=1e-3, nonstructural_mass=0.0,
                       *, drill_mode="coupled"):
    """Stiffness and mass matrix (18x18, global frame) of one shell triangle.

    See :func:`shell_tri_matrices_batch` and the module docstring for the
    formulation; this is the ``ne = 1`` case.

    Parameters
    ----------
    xyz : (3, 3) array_like
        Node coordinates (rows).
    E, nu, t, rho : float
        Young's modulus (> 0), Poisson ratio (-1 < nu < 0.5), thickness (> 0),
        density (> 0).
    drill_factor : float
        Drilling stiffness factor, ``k_drill = drill_factor * E * t * A``.
    nonstructural_mass : float
        Areal non-structural mass [kg/m^2] (translational mass only).

    Returns
    -------
    K, M : (18, 18) ndarrays
    """
    xyz = np.asarray(xyz, dtype=float)
    if xyz.shape != (3, 3):
        raise ValueError(f"xyz must have shape (3, 3), got {xyz.shape}")
    for name, v in (("E", E), ("nu", nu), ("t", t), ("rho", rho),
                    ("drill_factor", drill_factor), ("nonstructural_mass", nonstructural_mass)):
        if np.ndim(v) != 0:
            raise ValueError(f"{name} must be a scalar for shell_tri_matrices, got {v!r}")
    K, M = shell_tri_matrices_batch(xyz[None], E, nu, t, rho, drill_factor, nonstructural_mass,
                                    drill_mode=drill_mode)
    return K[0], M[0]
