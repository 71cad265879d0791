"""Assembly of the full 6-DOF finite-element model of a wing design.

Skin: flat shell triangles (``shell.py``); stiffeners: 3D beams (``beam.py``) on the skin
mid-plane, sharing the skin nodes (no offset: the wing is flat and the stiffeners are
modelled as lying in the skin plane, so out-of-plane bending of the wing is the sum of the
members' own bending stiffnesses, as in the paper's BEAM4 + SHELL63 model).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from orni_exudyn.fem.assembly import SparseAssembler
from orni_exudyn.fem.beam import beam_matrices, section_properties
from orni_exudyn.fem.mesh import Mesh, generate_mesh
from orni_exudyn.fem.shell import shell_tri_matrices_batch

WING_NORMAL = np.array([0.0, 0.0, 1.0])  # z_W: beam reference normal


@dataclass
class FEModel:
    design: object
    mesh: Mesh
    K: sp.csr_matrix          # (6N, 6N)
    M: sp.csr_matrix          # (6N, 6N)
    element_mass: dict        # part name -> mass (kg), from geometry (independent of M)

    @property
    def nodes(self) -> np.ndarray:
        return self.mesh.nodes

    @property
    def n_dof(self) -> int:
        return self.K.shape[0]


def stiffener_section(st: dict) -> dict:
    return section_properties(st["section"], st["thickness"], st.get("width"))


def build_fe_model(design) -> FEModel:
    """The FE model the mesher and the element kernels give for a design file (an FE tool's
    export is read by ``exchange.build_imported_fe_model``; ``wingmodel`` takes either)."""
    mesh = generate_mesh(design)
    X = mesh.nodes
    asmK, asmM = SparseAssembler(len(X)), SparseAssembler(len(X))
    element_mass = {}

    tris = mesh.triangles
    skin = design.skin
    mat = design.materials[skin["material"]]
    Ke, Me = shell_tri_matrices_batch(X[tris], mat["E"], mat["nu"], skin["thickness"],
                                      mat["rho"], drill_factor=skin["drill_factor"],
                                      nonstructural_mass=skin["nonstructural_mass"])
    dofs = (6 * tris[:, :, None] + np.arange(6)[None, None, :]).reshape(len(tris), 18)
    r = np.repeat(dofs, 18, axis=1).ravel()
    c = np.tile(dofs, (1, 18)).ravel()
    asmK._rows.append(r); asmK._cols.append(c); asmK._vals.append(Ke.reshape(-1))
    asmM._rows.append(r); asmM._cols.append(c); asmM._vals.append(Me.reshape(-1))
    p0, p1, p2 = X[tris[:, 0]], X[tris[:, 1]], X[tris[:, 2]]
    area = 0.5 * np.linalg.norm(np.cross(p1 - p0, p2 - p0), axis=1).sum()
    element_mass["skin"] = area * (mat["rho"] * skin["thickness"] + skin["nonstructural_mass"])

    for b, (n0, n1) in enumerate(mesh.beams):
        st = design.stiffeners[mesh.beam_stiffener[b]]
        m = design.materials[st["material"]]
        sec = stiffener_section(st)
        # a non-structural line mass mu (kg/m) is carried as a higher effective density of the
        # section (mass and rotary inertia; the stiffness uses the real section)
        rho_eff = m["rho"] + st["nonstructural_mass"] / sec["A"]
        K, _ = beam_matrices(X[n0], X[n1], WING_NORMAL, m["E"], m["nu"], m["rho"], sec["A"],
                             sec["Iy"], sec["Iz"], sec["J"], sec["Ip"])
        _, M = beam_matrices(X[n0], X[n1], WING_NORMAL, m["E"], m["nu"], rho_eff, sec["A"],
                             sec["Iy"], sec["Iz"], sec["J"], sec["Ip"])
        asmK.add((n0, n1), K)
        asmM.add((n0, n1), M)
        L = float(np.linalg.norm(X[n1] - X[n0]))
        element_mass[st["name"]] = element_mass.get(st["name"], 0.0) + rho_eff * sec["A"] * L
    return FEModel(design=design, mesh=mesh, K=asmK.tocsr(), M=asmM.tocsr(),
                   element_mass=element_mass)


def rigid_body_modes(nodes: np.ndarray, origin=(0.0, 0.0, 0.0)) -> np.ndarray:
    """(6N, 6) rigid-body displacement fields: 3 unit translations, then 3 unit rotations
    about ``origin`` (u = theta x (X - origin), nodal rotation = theta)."""
    N = len(nodes)
    R = np.zeros((6 * N, 6))
    r = nodes - np.asarray(origin, float)
    for k in range(3):
        R[k::6, k] = 1.0
        e = np.zeros(3); e[k] = 1.0
        R[0::6, 3 + k] = 0.0
        u = np.cross(e, r)
        R[0::6, 3 + k] = u[:, 0]
        R[1::6, 3 + k] = u[:, 1]
        R[2::6, 3 + k] = u[:, 2]
        R[3 + k::6, 3 + k] = 1.0
    return R


def mass_properties(M: sp.spmatrix, nodes: np.ndarray) -> dict:
    """Mass, centre of mass and inertia tensor (about the frame origin and about the COM)
    of a 6-DOF model, from its mass matrix and exact rigid-body fields."""
    R = rigid_body_modes(nodes)
    MR = M @ R
    Mrr = R.T @ MR
    m = Mrr[0, 0]
    # first moment: S_k = e_k^T M x_field, x_field = nodal positions with zero rotations
    xf = np.zeros(M.shape[0])
    for k in range(3):
        xf[k::6] = nodes[:, k]
    com = (R[:, :3].T @ (M @ xf)) / m
    J0 = Mrr[3:, 3:]
    c = com
    Jc = J0 - m * (np.dot(c, c) * np.eye(3) - np.outer(c, c))
    return {"mass": float(m), "com": com, "inertia_origin": J0, "inertia_com": Jc,
            "rigid_mass_matrix": Mrr}
