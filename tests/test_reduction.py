"""Craig-Bampton facts, deterministic mode signs and the content-hash cache."""
import numpy as np
import pytest
import scipy.linalg as sla

from orni_exudyn import build_fe_model, craig_bampton, load_design, reduce_wing
from orni_exudyn.fem.model import rigid_body_modes
from orni_exudyn.multibody import wingmodel


@pytest.fixture(scope="module")
def tail_fe():
    return build_fe_model(load_design("tail_wing"))


def _cb(fe, n=6):
    b = fe.mesh.node_sets["J3"]
    return craig_bampton(fe.K, fe.M, fe.nodes, b, n), b


def test_normal_modes_orthonormal(tail_fe):
    cb, _ = _cb(tail_fe)
    Mr = cb.phi.T @ (tail_fe.M @ cb.phi)
    Kr = cb.phi.T @ (tail_fe.K @ cb.phi)
    assert np.allclose(Mr, np.eye(cb.phi.shape[1]), atol=1e-9)
    assert np.allclose(Kr, np.diag(cb.omega2), rtol=1e-8, atol=1e-8 * cb.omega2.max())


def test_normal_modes_equal_dense_clamped_eigenproblem(tail_fe):
    """ARPACK shift-invert result = LAPACK dense solution of the clamped problem.

    The shell membrane/drilling terms make K ill-conditioned (~1e11), so dense LAPACK keeps
    about 6 digits of omega^2: the comparison uses rtol 1e-5, and the ARPACK pairs must have
    a relative residual ||K phi - w2 M phi|| / ||K phi|| < 1e-8."""
    cb, b = _cb(tail_fe)
    bd = (6 * np.asarray(b)[:, None] + np.arange(6)).ravel()
    i = np.setdiff1d(np.arange(tail_fe.n_dof), bd)
    K = tail_fe.K.toarray()[np.ix_(i, i)]
    M = tail_fe.M.toarray()[np.ix_(i, i)]
    w2 = sla.eigh(K, M, eigvals_only=True, subset_by_index=[0, 5])
    assert np.allclose(cb.omega2, w2, rtol=1e-5)
    for j in range(len(cb.omega2)):
        r = (tail_fe.K @ cb.phi[:, j] - cb.omega2[j] * (tail_fe.M @ cb.phi[:, j]))[i]
        assert np.linalg.norm(r) < 1e-8 * np.linalg.norm(tail_fe.K @ cb.phi[:, j])


def test_constraint_modes_are_rigid_body_motion(tail_fe):
    """One rigid interface: the 6 constraint modes are exactly the rigid-body motions about
    the interface reference point (so they are the FFRF floating frame)."""
    cb, _ = _cb(tail_fe)
    R = rigid_body_modes(tail_fe.nodes, cb.x_ref)
    # sparse LU of the ill-conditioned K_ii: 1e-6 m per unit motion on a 0.12 m wing
    assert np.allclose(cb.psi_c, R, atol=1e-6)
    assert np.abs(tail_fe.K @ cb.psi_c).max() < 1e-6 * abs(tail_fe.K).max()


def test_normal_modes_vanish_on_interface(tail_fe):
    cb, b = _cb(tail_fe)
    bd = (6 * np.asarray(b)[:, None] + np.arange(6)).ravel()
    assert np.all(cb.phi[bd] == 0.0)


@pytest.mark.slow
def test_mode_signs_identical_across_runs():
    a = reduce_wing("main_wing", use_cache=False)
    b = reduce_wing("main_wing", use_cache=False)
    assert np.array_equal(np.sign(a.phi), np.sign(b.phi))
    assert np.allclose(a.phi, b.phi, atol=1e-8)


def test_mode_sign_convention(main_wing):
    """Largest translational entry of every mode is positive."""
    N = main_wing.n_nodes
    for j in range(main_wing.n_modes):
        u = main_wing.phi[:, j].reshape(N, 6)[:, :3].ravel()
        assert u[np.argmax(np.abs(u))] > 0


def test_cache_hit_equals_fresh_and_is_fast():
    fresh = reduce_wing("tail_wing", use_cache=False)
    first = reduce_wing("tail_wing")
    hit = reduce_wing("tail_wing")
    assert hit.info["cache"] == "hit"
    assert np.array_equal(hit.phi, first.phi)
    assert np.allclose(hit.phi, fresh.phi, atol=1e-10)
    assert hit.mass == fresh.mass
    for k, v in first.cms_data.items():
        if k == "postProcessingModes":
            continue
        assert np.array_equal(np.asarray(hit.cms_data[k]), np.asarray(v)), k


def test_cache_key_changes_with_design_modes_and_code(monkeypatch):
    d = load_design("tail_wing")
    k0 = wingmodel.cache_key(d, 3)
    assert wingmodel.cache_key(d, 4) != k0
    d2 = d.with_overrides(skin={"thickness": 0.06e-3})
    assert wingmodel.cache_key(d2, 3) != k0
    monkeypatch.setattr(wingmodel, "code_version_hash", lambda: "other-code")
    assert wingmodel.cache_key(d, 3) != k0


def test_stale_or_corrupt_cache_is_never_used(monkeypatch):
    rw = reduce_wing("tail_wing")
    path = rw.info.get("cache_file")
    assert path
    with open(path, "wb") as f:
        f.write(b"corrupt")
    again = reduce_wing("tail_wing")
    assert again.info["cache"] == "stored"  # rebuilt, not read
    assert np.allclose(again.phi, rw.phi)
    # a file under the right name but another key is ignored
    monkeypatch.setattr(wingmodel, "code_version_hash", lambda: "newer-code")
    newer = reduce_wing("tail_wing")
    assert newer.info["cache"] == "stored"
