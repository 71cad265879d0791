r"""Bridge from a 6-DOF Craig-Bampton wing to an Exudyn ``ObjectFFRFreducedOrder`` body.

Exudyn's FFRF reduced-order path takes 3 translational DOFs per node only
(docs/notes/exudyn.md §2). We therefore give ``FEMinterface``:

- ``nodes['Position']``: the FE nodes (all are skin nodes; the stiffeners share them);
- ``modeBasis``: the translational rows of the 6-DOF normal modes, ``Psi_t`` (3N x m);
- ``massMatrix``: the translational block ``M_tt`` of the 6-DOF mass matrix (used by Exudyn
  only for the second-order inertia terms);

and then overwrite, on the ``ObjectFFRFreducedOrderInterface``, every term for which the
translational points are not exact with the exact 6-DOF value:

- ``massMatrixReduced = Phi^T M Phi = I`` and ``stiffnessMatrixReduced = diag(omega^2)``;
- ``totalMass``, ``Mtt``, ``chiU`` (centre of mass), ``inertiaLocal`` (about the frame origin,
  including the rotary inertia of the stiffener sections);
- the first-order couplings ``mPhitTPsi = T_t^T M Phi`` and
  ``mXRefTildePsi = -(T_r^T M Phi)`` (Exudyn's sign: ``xRefTilde^T M Psi``).

``mPhitTPsiTilde`` is set to ``[skew(S_1) ... skew(S_m)]`` with the exact first moments
``S_j`` (consistent with ``mPhitTPsi``; otherwise the centre of mass of the discrete model drifts
from free fall by 5e-4 of the elastic first moment). The other second-order terms
(``mPsiTildePsi``, ``mPsiTildePsiTilde``, ``mXRefTildePsiTilde``) stay as Exudyn computes them
from ``M_tt``: they omit the small rotary inertia of the beam sections and shells.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

import exudyn as exu
import exudyn.itemInterface as eii
from exudyn.FEM import FEMinterface, ObjectFFRFreducedOrderInterface

from orni_exudyn.fem.elastic_axis import mid_chord_node
from orni_exudyn.fem.mesh import nodal_areas_normals
from orni_exudyn.fem.reduction import skew
from orni_exudyn.dynamics.rotations import RIGID_NODE_TYPES


def ffrf_interface_data(rw) -> dict:
    """Build the ObjectFFRFreducedOrderInterface of a ReducedWing and return its dictionary
    (``GetDictionary()``, plain numpy arrays; cached with the reduced wing)."""
    fem = FEMinterface()
    X = np.asarray(rw.mesh.nodes, float)
    fem.nodes = {"Position": X}
    n3 = 3 * len(X)
    fem.massMatrix = sp.csr_matrix(rw.M_tt)
    fem.stiffnessMatrix = sp.csr_matrix((n3, n3))
    psi_t = rw.translational_modes()
    fem.modeBasis = {"matrix": psi_t, "type": "HCBmodes"}
    fem.eigenValues = np.asarray(rw.omega2, float)
    fem.surface = [{"Name": "skin", "Trigs": np.asarray(rw.mesh.triangles, dtype=int)}]
    fem.nodeSets = []
    for name in rw.design.reduction["interfaces"]:
        ns = np.asarray(rw.mesh.node_sets[name], dtype=int)
        fem.nodeSets.append({"Name": name, "NodeNumbers": ns,
                             "NodeWeights": np.ones(len(ns)) / len(ns), "type": "boundary"})
    cms = ObjectFFRFreducedOrderInterface(fem)
    m = rw.n_modes
    cms.massMatrixReduced = np.eye(m)
    cms.stiffnessMatrixReduced = np.diag(np.asarray(rw.omega2, float))
    cms.totalMass = float(rw.mass)
    cms.Mtt = rw.mass * np.eye(3)
    cms.chiU = np.asarray(rw.com, float).copy()
    cms.chiUtilde = skew(cms.chiU)
    cms.inertiaLocal = np.asarray(rw.inertia_origin, float).copy()
    cms.mPhitTPsi = np.asarray(rw.m_trans_flex, float).copy()
    cms.mXRefTildePsi = -np.asarray(rw.m_rot_flex, float).copy()
    # keep the second-order translational term consistent with the exact first moment:
    # Phit^T M PsiTilde = [skew(S_1), ..., skew(S_m)] for a direction-isotropic mass; using the
    # exact S here makes the discrete model's centre of mass obey m a_com = sum F exactly.
    cms.mPhitTPsiTilde = np.hstack([skew(cms.mPhitTPsi[:, j]) for j in range(m)])
    nr = cms.nODE2rigid
    cms.massMatrixFFRFreduced[0:3, 0:3] = cms.Mtt
    cms.massMatrixFFRFreduced[nr:, nr:] = cms.massMatrixReduced
    return cms.GetDictionary()


def ffrf_interface(rw) -> ObjectFFRFreducedOrderInterface:
    """An ObjectFFRFreducedOrderInterface of the reduced wing (from its cached data)."""
    cms = ObjectFFRFreducedOrderInterface()
    data = dict(rw.cms_data or ffrf_interface_data(rw))
    data.setdefault("postProcessingModes", {})
    cms.SetWithDictionary(data)
    return cms


#: the ObjectFFRFreducedOrderInterface terms AddObjectFFRFreducedOrder passes on that are
#: linear in the mass or the stiffness (the centre of mass chiU, the mode basis and the
#: reference positions are not)
SCALED_TERMS = ("massMatrixReduced", "stiffnessMatrixReduced", "totalMass", "inertiaLocal",
                "mPsiTildePsi", "mPsiTildePsiTilde", "mPhitTPsi", "mPhitTPsiTilde",
                "mXRefTildePsi", "mXRefTildePsiTilde")


def add_wing_body(mbs, rw, position=(0, 0, 0), rotation=np.eye(3), velocity=(0, 0, 0),
                  angular_velocity=(0, 0, 0), gravity=(0, 0, 0),
                  stiffness_damping: float = 1e-4, name: str = "",
                  rigid_nodes: str = "euler_parameters", scale: float = 1.0,
                  skin_air_damping: float = 0.0):
    """Add the wing as an ObjectFFRFreducedOrder body; returns Exudyn's dict with
    ``nRigidBody``, ``nGenericODE2``, ``oFFRFreducedOrder`` (+ ``loadGravity``). ``rigid_nodes``
    is the reference node's kind (``rotations.RIGID_NODE_TYPES``). ``scale`` multiplies every
    mass and stiffness term (and so the stiffness-proportional damping and the gravity load,
    which follows the mass): 2 makes one body carry a mirror-symmetric pair.
    ``skin_air_damping`` c > 0 (N s/m^3, pi rho U_ref) adds the skin's quasi-steady air
    damping on the motion the strips do not see (:func:`modal_damping_matrix`)."""
    cms = ffrf_interface(rw)
    if scale != 1.0:
        for k in SCALED_TERMS:
            v = getattr(cms, k)
            setattr(cms, k, scale * (float(v) if k == "totalMass" else np.asarray(v, float)))
    cms.rigidBodyNodeType = getattr(exu.NodeType, RIGID_NODE_TYPES[rigid_nodes])
    body = cms.AddObjectFFRFreducedOrder(
        mbs, positionRef=list(position), initialVelocity=list(velocity),
        rotationMatrixRef=np.asarray(rotation, float), initialAngularVelocity=list(angular_velocity),
        gravity=list(gravity), stiffnessProportionalDamping=stiffness_damping, name=name)
    if skin_air_damping > 0:
        mbs.SetObjectParameter(body["oFFRFreducedOrder"], "dampingMatrixReduced",
                               modal_damping_matrix(rw, stiffness_damping, skin_air_damping,
                                                    scale))
    return body


def skin_normal_areas(rw) -> tuple[np.ndarray, np.ndarray]:
    """Per FE node, the lumped skin area a_n (a third of each adjacent triangle) and the unit
    normal n_n (the area-weighted triangle normals), wing frame."""
    return nodal_areas_normals(rw.mesh.nodes, rw.mesh.triangles)


def skin_residual_normal(rw, u: np.ndarray, normals: np.ndarray | None = None) -> np.ndarray:
    """The skin's normal displacement the strips do not see, per node and column of ``u``
    ((3N, m) translational fields, node-major xyz, wing frame): on every mesh row (LE -> TE)
    the row's rigid section motion -- the line through its leading-edge node P2 and its
    mid-chord node P3, whose heave and pitch the strip theory reads (Eqs. 5 and 7, strips.py)
    and loads with its own air forces -- is subtracted, and the rest is taken along the skin
    normal n_n (``normals``, default :func:`skin_normal_areas`). Returns (N, m). A field that moves every row as a
    rigid chord line (a rigid flapping, bending or twist) has none; the camber and the panels'
    bulging keep theirs."""
    X = np.asarray(rw.mesh.nodes, float)
    nrm = skin_normal_areas(rw)[1] if normals is None else normals
    u = np.asarray(u, float).reshape(len(X), 3, -1)
    r = np.zeros((len(X), u.shape[2]))
    for row in rw.mesh.rows:
        row = np.asarray(row, int)
        if len(row) < 3:        # a collapsed tip row has no chord: nothing the strips miss
            continue
        x = X[row, 0]
        p2, p3 = row[0], mid_chord_node(row, X)
        s = (x - X[p2, 0]) / (X[p3, 0] - X[p2, 0])
        line = u[p2][None] + s[:, None, None] * (u[p3] - u[p2])[None]
        r[row] = np.einsum("nkm,nk->nm", u[row] - line, nrm[row])
    return r


def modal_damping_matrix(rw, beta: float, skin_air_damping: float,
                         scale: float = 1.0) -> np.ndarray:
    """The reduced damping matrix: stiffness-proportional beta K plus the skin's quasi-steady
    air damping, pressure c w with c = pi rho U_ref on the normal velocity w the strips do not
    see (:func:`skin_residual_normal`: each row's motion relative to its P2-P3 chord line):
    D_air = c R^T diag(a) R, R the residual normal displacement of the basis' columns and a the
    nodes' skin areas -- the projection of one nodal damping field, so it converges with the
    basis instead of depending on which columns are called skin modes (a full matrix; the
    reduced mass is the identity, so D_ii / (2 omega_i) is the mode's damping ratio), times
    ``scale`` as the other mass and stiffness terms."""
    D = np.diag(beta * np.asarray(rw.omega2, float))
    if skin_air_damping > 0:
        a, nrm = skin_normal_areas(rw)
        R = skin_residual_normal(rw, rw.translational_modes(), nrm)
        D = D + skin_air_damping * (R.T * a) @ R
    return scale * D


def clamped_exudyn_model(rw):
    """An Exudyn system with the wing clamped to ground at its interface (the reference node,
    which for one rigid interface is the interface motion). Returns (SC, mbs, body dict)."""
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    oGround = mbs.AddObject(eii.ObjectGround())
    mGround = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=oGround, localPosition=[0, 0, 0]))
    body = add_wing_body(mbs, rw, stiffness_damping=0.0)
    mWing = mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=body["nRigidBody"]))
    mbs.AddObject(eii.ObjectJointGeneric(markerNumbers=[mGround, mWing],
                                         constrainedAxes=[1] * 6))
    mbs.Assemble()
    return SC, mbs, body


def clamped_exudyn_frequencies(rw, n: int | None = None) -> np.ndarray:
    """Eigenfrequencies (Hz) of the Exudyn FFRF body clamped at its interface, from
    ``mbs.ComputeODE2Eigenvalues`` (constraints eliminated by Exudyn)."""
    SC, mbs, _ = clamped_exudyn_model(rw)
    n = rw.n_modes if n is None else n
    ss = exu.SimulationSettings()
    vals, _ = mbs.ComputeODE2Eigenvalues(ss, useSparseSolver=False,
                                         numberOfEigenvalues=0, convert2Frequencies=True)
    vals = np.sort(np.asarray(vals, float))
    vals = vals[vals > 1e-3 * max(vals.max(), 1.0) * 1e-6]  # drop constrained (zero) values
    return vals[:n]


def exudyn_body_mass_properties(rw) -> dict:
    """Mass, COM and inertia as stored in the Exudyn object (what the simulation uses)."""
    SC, mbs, body = clamped_exudyn_model(rw)
    o = mbs.GetObject(body["oFFRFreducedOrder"])
    return {"mass": float(o["mass"]), "com": np.asarray(o["centerOfMass"]),
            "inertia_origin": np.asarray(o["inertia"]),
            "mPhitTPsi": np.asarray(o["mPhitTPsi"]), "mXRefTildePsi": np.asarray(o["mXRefTildePsi"])}
