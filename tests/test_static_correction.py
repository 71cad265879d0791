"""Static-correction (modal-truncation-augmentation) shapes of the Craig-Bampton basis
(fem/reduction.py): the facts that make the augmented basis a drop-in for the normal modes."""
import numpy as np
import pytest
import scipy.sparse.linalg as spla

from orni_exudyn import build_fe_model, craig_bampton, load_design
from orni_exudyn.fem.reduction import LoadFamily
from orni_exudyn.multibody.wingmodel import inertial_load_fields


@pytest.fixture(scope="module")
def tail():
    fe = build_fe_model(load_design("tail_wing"))
    b = fe.mesh.node_sets["J3"]
    bd = (6 * np.asarray(b)[:, None] + np.arange(6)).ravel()
    free = np.setdiff1d(np.arange(fe.n_dof), bd)
    return fe, b, free


def _static(fe, free, F):
    """The full FE static response (interface clamped)."""
    K = fe.K.tocsr()[free][:, free].tocsc()
    u = np.zeros(fe.n_dof)
    u[free] = spla.spsolve(K, F[free])
    return u


def test_augmented_basis_keeps_modes_and_diagonal_matrices(tail):
    """The kept normal modes are unchanged (bit for bit up to the sign convention's
    round-off), the augmented basis is M-orthonormal and K-diagonal (Rayleigh-Ritz) to round-off
    of the ill-conditioned shell stiffness (condition ~1e11: 1e-8 relative)."""
    fe, b, _ = tail
    plain = craig_bampton(fe.K, fe.M, fe.nodes, b, 4)
    fam = [LoadFamily("inertial", inertial_load_fields(fe.M, fe.nodes), 6)]
    aug = craig_bampton(fe.K, fe.M, fe.nodes, b, 4, load_families=fam)
    assert aug.phi.shape[1] == 10 and aug.static_shapes == {"inertial": 6}
    assert np.allclose(aug.phi[:, :4], plain.phi, atol=1e-12)
    assert np.allclose(aug.omega2[:4], plain.omega2, rtol=1e-12)
    Mr = aug.phi.T @ (fe.M @ aug.phi)
    Kr = aug.phi.T @ (fe.K @ aug.phi)
    assert np.allclose(Mr, np.eye(10), atol=1e-9)
    off = Kr - np.diag(np.diag(Kr))
    assert np.abs(off).max() < 1e-8 * np.abs(np.diag(Kr)).max()
    assert np.allclose(np.diag(Kr), aug.omega2, rtol=1e-8)
    assert np.all(aug.omega2[4:] > aug.omega2[3])   # the shapes lie above the kept band


def test_static_response_to_a_family_load_is_exact(tail):
    """Uncompressed (n_keep = the family's rank) the basis reproduces the full FE static
    response to every load of the family: here the flapping acceleration field (rotation
    about x) with 2 normal modes, against a direct sparse solve (1e-6 relative: the shell's
    conditioning), where the 2 modes alone miss it by more than 1e-3."""
    fe, b, free = tail
    F = inertial_load_fields(fe.M, fe.nodes)
    aug = craig_bampton(fe.K, fe.M, fe.nodes, b, 2,
                        load_families=[LoadFamily("inertial", F, 12)])
    plain = craig_bampton(fe.K, fe.M, fe.nodes, b, 2)
    for col in (2, 3, 4):      # z acceleration, rotations about x and y
        ref = _static(fe, free, F[:, col])
        for cb, ok in ((aug, True), (plain, False)):
            u = cb.phi @ ((cb.phi.T @ F[:, col]) / cb.omega2)
            err = np.linalg.norm(u - ref) / np.linalg.norm(ref)
            assert (err < 1e-6) if ok else (err > 1e-3), (col, ok, err)


def test_readout_compression_targets_the_outputs(tail):
    """With a readout matrix, k shapes keep the k largest singular directions of the residual
    static map: the error of the outputs under the family's loads is at most the (k+1)-th
    singular value (Eckart-Young), 1e-6 relative round-off aside."""
    fe, b, free = tail
    F = inertial_load_fields(fe.M, fe.nodes)[:, :6]
    C = np.zeros((8, fe.n_dof))
    rng = np.random.default_rng(0)
    C[:, 6 * np.arange(len(fe.nodes)) + 2] = rng.standard_normal((8, len(fe.nodes)))
    k = 3
    aug = craig_bampton(fe.K, fe.M, fe.nodes, b, 2,
                        load_families=[LoadFamily("i", F, k, readout=C)])
    sv = aug.singular_values["i"]
    ref = np.column_stack([_static(fe, free, F[:, j]) for j in range(6)])
    red = aug.phi @ ((aug.phi.T @ F) / aug.omega2[:, None])
    err = np.linalg.norm(C @ (red - ref), 2)
    assert err <= sv[k] * (1 + 1e-6) + 1e-6 * sv[0]
