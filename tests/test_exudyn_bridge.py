"""The Exudyn FFRF body built from the 6-DOF CB model: clamped eigenfrequencies, mass,
centre of mass and inertia, and its weight carried at the clamp like an equivalent rigid body."""
import math

import numpy as np
import pytest

import exudyn as exu
import exudyn.itemInterface as eii
import exudyn.utilities as exuu

from orni_exudyn.multibody.bridge import add_wing_body, clamped_exudyn_frequencies, exudyn_body_mass_properties


@pytest.mark.parametrize("wing", ["main_wing", "tail_wing"])
def test_clamped_eigenfrequencies_equal_cb(wing, request):
    rw = request.getfixturevalue(wing)
    f = clamped_exudyn_frequencies(rw)
    assert len(f) == rw.n_modes
    assert np.allclose(f, rw.frequencies_hz, rtol=1e-8)


@pytest.mark.parametrize("wing", ["main_wing", "tail_wing"])
def test_exudyn_object_has_fe_mass_properties(wing, request):
    rw = request.getfixturevalue(wing)
    mp = exudyn_body_mass_properties(rw)
    assert mp["mass"] == pytest.approx(rw.mass, rel=1e-12)
    assert np.allclose(mp["com"], rw.com, atol=1e-14)
    assert np.allclose(mp["inertia_origin"], rw.inertia_origin, rtol=1e-12, atol=1e-18)
    assert np.allclose(mp["mPhitTPsi"], rw.m_trans_flex, atol=1e-14)
    assert np.allclose(mp["mXRefTildePsi"], -rw.m_rot_flex, atol=1e-14)


def _static_clamp_reaction(add_body):
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    oG = mbs.AddObject(eii.ObjectGround())
    mG = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=oG))
    node = add_body(mbs)
    mW = mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=node))
    j = mbs.AddObject(eii.ObjectJointGeneric(markerNumbers=[mG, mW], constrainedAxes=[1] * 6))
    mbs.Assemble()
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    mbs.SolveStatic(ss)
    F = mbs.GetObjectOutput(j, exu.OutputVariableType.ForceLocal)
    T = mbs.GetObjectOutput(j, exu.OutputVariableType.TorqueLocal)
    return np.asarray(F), np.asarray(T)


@pytest.mark.parametrize("wing", ["main_wing", "tail_wing"])
def test_weight_at_clamp_equals_rigid_body_with_fe_mass_and_com(wing, request):
    """Under gravity the clamp carries the weight m g and the moment of the weight about the
    interface, exactly as a rigid body of the FE mass at the FE centre of mass (the elastic sag
    changes the COM only along the gravity direction, which gives no moment)."""
    rw = request.getfixturevalue(wing)
    g = [0.0, 0.0, -9.81]
    F1, T1 = _static_clamp_reaction(lambda mbs: add_wing_body(mbs, rw, gravity=g)["nRigidBody"])

    def rigid(mbs):
        inertia = exuu.RigidBodyInertia(mass=rw.mass, inertiaTensor=np.eye(3) * 1e-9, inertiaTensorAtCOM=True,
                                                 com=rw.com)
        b = mbs.CreateRigidBody(inertia=inertia, referencePosition=[0, 0, 0], gravity=g)
        return mbs.GetObject(b)["nodeNumber"]

    F2, T2 = _static_clamp_reaction(rigid)
    W = rw.mass * 9.81
    assert abs(F1[2]) == pytest.approx(W, rel=1e-9)
    assert np.allclose(F1, F2, atol=1e-9 * W)
    assert np.allclose(T1, T2, atol=1e-6 * W * 0.3)


def test_skin_air_damping_is_the_plates_normal_pressure_on_what_the_strips_do_not_see(main_wing):
    """skin_air_damping c (pi rho U_ref): the reduced damping matrix handed to Exudyn is
    beta omega_i^2 on the diagonal plus c R^T diag(a) R, R the skin's normal displacement
    relative to each mesh row's P2-P3 chord line (recomputed here from u_z row by row: the flat
    wing's normals are +-z); the lumped areas sum to the skin's planform area; a rigid motion of
    the wing (every row a rigid chord line) is not damped; the matrix is symmetric positive
    semi-definite and not diagonal (one nodal field projected, whatever the columns are called);
    c = 0 leaves Exudyn's own stiffness-proportional matrix; ``scale`` scales it as the mass."""
    from orni_exudyn.fem.model import rigid_body_modes
    from orni_exudyn.multibody.bridge import skin_normal_areas, skin_residual_normal

    rw, beta, c = main_wing, 4e-4, math.pi * 1.225 * 12.0
    a, nrm = skin_normal_areas(rw)
    X, T = np.asarray(rw.mesh.nodes), np.asarray(rw.mesh.triangles)
    area = 0.5 * np.linalg.norm(np.cross(X[T[:, 1]] - X[T[:, 0]], X[T[:, 2]] - X[T[:, 0]]),
                                axis=1).sum()
    assert a.sum() == pytest.approx(area, rel=1e-12)
    used = a > 0
    assert np.allclose(np.abs(nrm[used, 2]), 1.0)

    def damping(cc, scale=1.0):
        SC = exu.SystemContainer()
        mbs = SC.AddSystem()
        b = add_wing_body(mbs, rw, stiffness_damping=beta, skin_air_damping=cc, scale=scale)
        return np.asarray(mbs.GetObject(b["oFFRFreducedOrder"])["dampingMatrixReduced"]
                          .Convert2DenseMatrix())

    om2 = np.asarray(rw.omega2, float)
    D0, D = damping(0.0), damping(c)
    assert np.allclose(D0, np.diag(beta * om2), rtol=1e-12)
    wz = np.asarray(rw.translational_modes())[2::3, :]
    r = np.zeros_like(wz)
    for row in rw.mesh.rows:
        if len(row) >= 3:
            x = X[row, 0]
            p3 = row[int(np.argmin(np.abs(x - 0.5 * (x[0] + x[-1]))))]
            s = (x - x[0]) / (X[p3, 0] - x[0])
            r[row] = wz[row] - wz[row[0]] - s[:, None] * (wz[p3] - wz[row[0]])
    assert np.allclose(D - D0, c * (r.T * a) @ r, rtol=1e-9, atol=1e-12 * np.abs(D).max())
    assert np.allclose(D, D.T, rtol=1e-12) and np.linalg.eigvalsh(D - D0).min() > -1e-12 * D.max()
    assert np.abs(D - np.diag(np.diag(D))).max() > 1e-3 * np.abs(np.diag(D - D0)).max()
    rigid = rigid_body_modes(X).reshape(len(X), 6, 6)[:, :3, :].reshape(3 * len(X), 6)
    assert np.abs(skin_residual_normal(rw, rigid)).max() < 1e-12
    assert np.allclose(damping(c, scale=2.0), 2 * D, rtol=1e-12)
