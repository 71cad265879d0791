r"""Craig-Bampton reduction of a 6-DOF finite-element model (pure numpy/scipy).

Partition the DOFs into boundary b (all 6 DOFs of every interface node) and interior i.
The interface is *rigid* (RBE2): its boundary DOFs follow the 6 motions ``w`` of one reference
point ``x_ref`` (the wing-frame origin, i.e. the joint J1 / J3):

    u_b = T_b w,    T_b rows of node n: [I, -skew(x_n - x_ref); 0, I]

Craig-Bampton basis (Craig & Bampton 1968)::

    u = [T_b          0   ] [w]
        [-K_ii^-1 K_ib T_b  Phi_i] [q]

* fixed-interface normal modes ``Phi_i``: ``K_ii phi = omega^2 M_ii phi`` (all boundary DOFs
  clamped), M-orthonormal (``Phi^T M Phi = I``), ascending frequency;
* constraint modes ``Psi_c = [T_b; -K_ii^-1 K_ib T_b]``. For ONE rigid interface these are
  exactly the 6 rigid-body motions of the wing (tested), i.e. the floating frame of the FFRF
  body, so the elastic coordinates of the flexible body are the normal-mode amplitudes q.

Mode-sign convention (deterministic): each normal mode is scaled so that its
largest-magnitude *translational* entry (after rounding to 1e-9 of the maximum; ties broken
by the lowest DOF index) is positive. ARPACK is started from a fixed vector.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from orni_exudyn.errors import DesignError, InputError

#: the free-DOF count must be at least this multiple of the requested modes
MIN_DOF_PER_MODE = 10


@dataclass
class CraigBamptonResult:
    omega2: np.ndarray            # (m,) fixed-interface eigenvalues (rad/s)^2
    phi: np.ndarray               # (6N, m) normal modes, zero on the boundary DOFs
    psi_c: np.ndarray             # (6N, 6) constraint modes of the rigid interface
    boundary_nodes: np.ndarray    # interface node indices
    x_ref: np.ndarray             # (3,) interface reference point
    # negative eigenvalues of the clamped stiffness K_ii (Sylvester's inertia of its LDL^T
    # pivots); -1 when the factorization pivoted off the diagonal and the count is unknown
    n_negative_stiffness: int = 0

    @property
    def frequencies_hz(self) -> np.ndarray:
        return np.sqrt(np.maximum(self.omega2, 0.0)) / (2.0 * np.pi)

    def reduced_matrices(self, K, M):
        """Full CB reduced matrices for the coordinates [w (6), q (m)]."""
        T = np.hstack([self.psi_c, self.phi])
        return T.T @ (K @ T), T.T @ (M @ T)


def skew(v) -> np.ndarray:
    """Cross-product matrix: skew(a) @ b = a x b."""
    x, y, z = v
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def rigid_interface_map(nodes: np.ndarray, boundary_nodes, x_ref) -> np.ndarray:
    """T_b: (6 nb, 6) map from reference-point motion (t, theta) to boundary DOFs."""
    nb = len(boundary_nodes)
    T = np.zeros((6 * nb, 6))
    r = nodes[boundary_nodes] - np.asarray(x_ref, float)
    for j in range(nb):
        blk = slice(6 * j, 6 * j + 6)
        T[blk][0:3, 0:3] = np.eye(3)
        T[blk][0:3, 3:6] = -skew(r[j])  # u = theta x r = -skew(r) theta
        T[blk][3:6, 3:6] = np.eye(3)
    return T


def fix_mode_signs(phi: np.ndarray) -> np.ndarray:
    """Scale each column so that its largest translational entry is positive."""
    phi = phi.copy()
    trans = np.zeros(phi.shape[0], bool)
    for k in range(3):
        trans[k::6] = True
    for j in range(phi.shape[1]):
        v = phi[trans, j]
        a = np.abs(v)
        amax = a.max()
        if amax == 0:
            continue
        a_r = np.round(a / amax, 9)
        idx = int(np.argmax(a_r))  # first index among (rounded) ties
        if v[idx] < 0:
            phi[:, j] *= -1.0
    return phi


def craig_bampton(K: sp.spmatrix, M: sp.spmatrix, nodes: np.ndarray, boundary_nodes,
                  n_modes: int, x_ref=(0.0, 0.0, 0.0)) -> CraigBamptonResult:
    n_dof = K.shape[0]
    boundary_nodes = np.unique(np.asarray(boundary_nodes, dtype=np.int64))
    if len(boundary_nodes) == 0:
        raise DesignError("the interface set is empty", "reduction.interfaces")
    b = (6 * boundary_nodes[:, None] + np.arange(6)).ravel()
    mask = np.ones(n_dof, bool)
    mask[b] = False
    i = np.where(mask)[0]
    n_i = len(i)
    if not isinstance(n_modes, (int, np.integer)) or n_modes <= 0:
        raise InputError(f"number of modes must be a positive integer, got {n_modes!r}",
                         "modes")
    if n_modes >= n_i - 1:
        raise InputError(f"{n_modes} modes requested but the model has only {n_i} free DOFs",
                         "modes")
    if n_i < MIN_DOF_PER_MODE * n_modes:
        raise DesignError(
            f"mesh too coarse for {n_modes} modes: {n_i} free DOFs < {MIN_DOF_PER_MODE} per mode;"
            " reduce mesh.size or the number of modes", "mesh.size")
    K = K.tocsr()
    M = M.tocsr()
    Kii = K[i][:, i].tocsc()
    Mii = M[i][:, i].tocsc()
    Kib = K[i][:, b]
    v0 = np.ones(n_i) / np.sqrt(n_i)
    try:
        # symmetric mode, diagonal pivots: U's diagonal holds the pivots of P K_ii P^T = L D L^T,
        # whose signs count K_ii's negative eigenvalues (Sylvester's law of inertia)
        lu = spla.splu(Kii, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                       options={"SymmetricMode": True})
    except RuntimeError as e:
        raise DesignError(f"the clamped stiffness matrix is singular ({e}): part of the "
                          "wing is not connected to the interface", "interfaces") from None
    # shift-invert about sigma = 0 (Kii is positive definite once the interface is clamped)
    vals, vecs = spla.eigsh(Kii, k=n_modes, M=Mii, sigma=0.0, which="LM", v0=v0)
    order = np.argsort(vals)
    vals, vecs = vals[order], vecs[:, order]
    # M-orthonormalise (guards against ARPACK scaling)
    g = np.einsum("ij,ij->j", vecs, Mii @ vecs)
    vecs = vecs / np.sqrt(g)
    phi = np.zeros((n_dof, n_modes))
    phi[i] = vecs
    phi = fix_mode_signs(phi)
    Tb = rigid_interface_map(nodes, boundary_nodes, x_ref)
    psi = np.zeros((n_dof, 6))
    psi[b] = Tb
    rhs = -(Kib @ Tb)
    psi[i] = np.column_stack([lu.solve(rhs[:, k]) for k in range(6)])
    n_neg = (int(np.count_nonzero(lu.U.diagonal() < 0))
             if np.array_equal(lu.perm_r, lu.perm_c) else -1)
    return CraigBamptonResult(omega2=vals, phi=phi, psi_c=psi, boundary_nodes=boundary_nodes,
                              x_ref=np.asarray(x_ref, float), n_negative_stiffness=n_neg)
