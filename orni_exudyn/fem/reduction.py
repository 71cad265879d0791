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

Static-correction augmentation (modal truncation augmentation, Dickens & Wilson 1997; the
residual-flexibility idea of MacNeal 1971): the truncated modes' quasi-static share of the
response to the loads the wing carries is added as extra basis vectors, the static responses
``K_ii^-1 F`` of each load family minus their part in the kept modes, compressed by a mass-
weighted SVD and diagonalised by Rayleigh-Ritz, so the reduced mass stays ``I`` and the reduced
stiffness diagonal (``static_correction_shapes``, ``ritz_shapes``). The families of a wing
(its inertial fields and its strip loads) are built in ``multibody/wingmodel.py``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.linalg as sla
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
    # static-correction shapes appended after the normal modes (static_correction_shapes):
    # per load family its count; the basis is [normal modes, Ritz vectors of the shapes]
    n_normal_modes: int = -1
    static_shapes: dict = None
    singular_values: dict = None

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
                  n_modes: int, x_ref=(0.0, 0.0, 0.0),
                  load_families: list | None = None) -> CraigBamptonResult:
    """The Craig-Bampton basis (module docstring); ``load_families`` (list of
    :class:`LoadFamily`) appends each family's static-correction shapes after the normal modes
    as Ritz vectors (M-orthonormal, K-diagonal: ``omega2`` then holds their Ritz values)."""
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
    counts, svals = {}, {}
    if load_families:
        shapes = []
        for fam in load_families:
            if fam.n_keep <= 0:
                continue
            C = None if fam.readout is None else np.asarray(fam.readout)[:, i]
            S, sv = static_correction_shapes(lu.solve, Mii, vecs, np.asarray(fam.loads)[i],
                                             fam.n_keep, C)
            counts[fam.name], svals[fam.name] = S.shape[1], sv
            shapes.append(S)
        if shapes:
            lam, R = ritz_shapes(Kii, Mii, vecs, np.hstack(shapes))
            vals, vecs = np.concatenate([vals, lam]), np.hstack([vecs, R])
    phi = np.zeros((n_dof, vecs.shape[1]))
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
                              x_ref=np.asarray(x_ref, float), n_negative_stiffness=n_neg,
                              n_normal_modes=n_modes, static_shapes=counts,
                              singular_values=svals)


@dataclass
class LoadFamily:
    """Load patterns whose static responses augment the normal modes: ``loads`` (6N, p) nodal
    load vectors on the full FE DOFs, ``n_keep`` compressed shapes kept from them."""
    name: str
    loads: np.ndarray
    n_keep: int
    #: (r, 6N) outputs the compression is to keep: None = the mass norm of the responses
    readout: np.ndarray | None = None


def static_correction_shapes(solve, Mii, phi_i: np.ndarray, loads_i: np.ndarray,
                             n_keep: int, readout_i=None) -> tuple[np.ndarray, np.ndarray]:
    r"""Modal-truncation-augmentation shapes of one load family (Dickens & Wilson 1997):
    the static responses ``X = K_ii^-1 F`` with their part in the kept modes removed
    (``X - Phi Phi^T M X``, the residual flexibility of the truncated modes: M- and
    K-orthogonal to ``Phi`` for exact eigenvectors), each column normalised to unit mass norm,
    then compressed to the ``n_keep`` principal directions of their mass-weighted Gram matrix;
    with ``readout_i`` (r, n_i) instead to the leading right singular vectors of the residual
    static map ``C X`` (the load combinations that move those outputs most: the truncation
    error of an input-output map, inputs the unit loads, outputs C).
    Returns (shapes (n_i, k), singular values (all) of the compressed set)."""
    X = np.column_stack([solve(loads_i[:, k]) for k in range(loads_i.shape[1])])
    X -= phi_i @ (phi_i.T @ (Mii @ X))
    X -= phi_i @ (phi_i.T @ (Mii @ X))          # second pass: Gram-Schmidt's round-off
    if readout_i is not None:
        _, sv, Vt = np.linalg.svd(np.asarray(readout_i @ X), full_matrices=False)
        k = min(int(n_keep), int(np.count_nonzero(sv > 1e-10 * sv[0])))
        S = X @ Vt[:k].T
        return S / np.sqrt(np.einsum("ij,ij->j", S, Mii @ S)), sv
    nrm = np.sqrt(np.einsum("ij,ij->j", X, Mii @ X))
    keep = nrm > 1e-12 * max(nrm.max(), 1e-300)
    X = X[:, keep] / nrm[keep]
    G = X.T @ (Mii @ X)
    s2, V = np.linalg.eigh(0.5 * (G + G.T))
    order = np.argsort(s2)[::-1]
    s2, V = np.maximum(s2[order], 0.0), V[:, order]
    k = min(int(n_keep), int(np.count_nonzero(s2 > 1e-10 * s2[0])))
    S = X @ (V[:, :k] / np.sqrt(s2[:k]))
    return S, np.sqrt(s2)


def ritz_shapes(Kii, Mii, phi_i: np.ndarray, S: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The shapes ``S`` (several families) made M-orthonormal among themselves and against the
    kept modes, then diagonalised on the subspace (Rayleigh-Ritz): returns (Ritz eigenvalues
    ascending, Ritz vectors) with ``R^T M R = I`` and ``R^T K R = diag``, so the augmented
    basis keeps the diagonal reduced matrices of the normal modes."""
    S = S - phi_i @ (phi_i.T @ (Mii @ S))
    S = S / np.sqrt(np.einsum("ij,ij->j", S, Mii @ S))
    G = S.T @ (Mii @ S)
    g, V = np.linalg.eigh(0.5 * (G + G.T))
    ok = g > 1e-10 * g.max()
    B = S @ (V[:, ok] / np.sqrt(g[ok]))
    B -= phi_i @ (phi_i.T @ (Mii @ B))
    Kr = B.T @ (Kii @ B)
    Mr = B.T @ (Mii @ B)
    lam, W = sla.eigh(0.5 * (Kr + Kr.T), 0.5 * (Mr + Mr.T))
    return lam, B @ W
