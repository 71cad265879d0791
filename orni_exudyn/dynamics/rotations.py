r"""Rigid-node kinematics from Exudyn's coordinates (pure numpy, no Exudyn objects).

The coupling shell reads every node's coordinates in one bulk call
(``systemData.GetODE2Coordinates`` and ``_t``) and turns them into poses here, instead of four
``GetNodeOutput`` calls per node. Conventions are Exudyn's (``exudyn.rigidBodyUtilities``):

- Euler parameters ep = [e0, e1, e2, e3] (unit quaternion, e0 scalar):
  A = I + 2 e0 [e]x + 2 [e]x [e]x, e = [e1, e2, e3] (diagonal 1 - 2 (e_j^2 + e_k^2), the
  form Exudyn evaluates: it is exact to rounding even when |ep| differs from 1 by the
  solver tolerance, where (2 e0^2 - 1) I + 2 (e e^T + e0 [e]x) differs by 2 (|ep|^2 - 1));
  global angular velocity omega__G = 2 G ep_t with
  G = [[-e1, e0, -e3, e2], [-e2, e3, e0, -e1], [-e3, -e2, e1, e0]].

- rotation vector rv (Lie-group node ``RigidBodyRotVecLG``): A = exp([rv]x) (Rodrigues);
  its velocity coordinates are the angular velocity in the BODY frame, omega__G = A omega__L.

All are vectorised over a leading axis (several nodes at once). ``tests/test_coupling_kernel``
checks them against Exudyn's own node outputs.
"""
from __future__ import annotations

import numpy as np


def ep_rotation_matrices(ep: np.ndarray) -> np.ndarray:
    """Rotation matrices (k, 3, 3) of Euler parameters ep (k, 4) (need not be exactly unit:
    Exudyn's EP are constrained to unit length by an algebraic equation, to solver tolerance)."""
    ep = np.asarray(ep, float)
    e0, e1, e2, e3 = ep[:, 0], ep[:, 1], ep[:, 2], ep[:, 3]
    A = np.empty((len(ep), 3, 3))
    A[:, 0, 0] = 1.0 - 2.0 * (e2 * e2 + e3 * e3)
    A[:, 0, 1] = 2.0 * (e1 * e2 - e0 * e3)
    A[:, 0, 2] = 2.0 * (e1 * e3 + e0 * e2)
    A[:, 1, 0] = 2.0 * (e1 * e2 + e0 * e3)
    A[:, 1, 1] = 1.0 - 2.0 * (e1 * e1 + e3 * e3)
    A[:, 1, 2] = 2.0 * (e2 * e3 - e0 * e1)
    A[:, 2, 0] = 2.0 * (e1 * e3 - e0 * e2)
    A[:, 2, 1] = 2.0 * (e2 * e3 + e0 * e1)
    A[:, 2, 2] = 1.0 - 2.0 * (e1 * e1 + e2 * e2)
    return A


def ep_angular_velocities(ep: np.ndarray, ep_t: np.ndarray) -> np.ndarray:
    """Global angular velocities (k, 3) from Euler parameters (k, 4) and their rates (k, 4)."""
    ep = np.asarray(ep, float)
    d = np.asarray(ep_t, float)
    e0, e1, e2, e3 = ep[:, 0], ep[:, 1], ep[:, 2], ep[:, 3]
    d0, d1, d2, d3 = d[:, 0], d[:, 1], d[:, 2], d[:, 3]
    om = np.empty((len(ep), 3))
    om[:, 0] = 2.0 * (-e1 * d0 + e0 * d1 - e3 * d2 + e2 * d3)
    om[:, 1] = 2.0 * (-e2 * d0 + e3 * d1 + e0 * d2 - e1 * d3)
    om[:, 2] = 2.0 * (-e3 * d0 - e2 * d1 + e1 * d2 + e0 * d3)
    return om


def rotvec_rotation_matrices(rv: np.ndarray) -> np.ndarray:
    """Rotation matrices (k, 3, 3) of rotation vectors rv (k, 3) (Rodrigues, Exudyn's
    ``RotationVector2RotationMatrix``): A = I + sin(phi)/phi [rv]x
    + (1 - cos(phi))/phi^2 [rv]x^2, phi = |rv| (A = I at phi = 0)."""
    rv = np.asarray(rv, float)
    phi = np.sqrt((rv * rv).sum(1))
    safe = np.where(phi > 0.0, phi, 1.0)
    a = np.where(phi > 0.0, np.sin(phi) / safe, 1.0)
    b = np.where(phi > 0.0, 2.0 * (1.0 - np.cos(phi)) / (safe * safe), 0.0)
    x, y, z = rv[:, 0], rv[:, 1], rv[:, 2]
    K = np.zeros((len(rv), 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -z, y, -x
    K[:, 1, 0], K[:, 2, 0], K[:, 2, 1] = z, -y, x
    return np.eye(3) + a[:, None, None] * K + (0.5 * b)[:, None, None] * (K @ K)


#: rigid-node kinds (FlightConfig.rigid_nodes) and their Exudyn node types
RIGID_NODE_TYPES = {"rotation_vector": "RotationRotationVector",
                    "euler_parameters": "RotationEulerParameters"}
