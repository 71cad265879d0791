r"""3D two-node Euler-Bernoulli beam element (ANSYS BEAM4-like).

DOF convention (project-wide)
-----------------------------
6 DOF per node, order ``[ux, uy, uz, rx, ry, rz]`` in the global frame, node-major:
the element DOF vector is ``[node1 (6), node2 (6)]``.  Rotations are small,
right-handed rotation-vector components.

Local frame
-----------
``R = beam_local_frame(x1, x2, ref_normal)`` has the local unit axes as ROWS::

    ex = (x2 - x1) / L
    ez = (n - (n.ex) ex) / |n - (n.ex) ex|      (n = ref_normal, e.g. wing normal)
    ey = ez x ex                                 (so ex x ey = ez, right-handed)

Local components of a global vector ``a`` are ``R @ a``.  With
``T = blockdiag(R, R, R, R)`` the element matrices transform as
``K_g = T^T K_l T`` and ``M_g = T^T M_l T``.

Sections (``section_properties``)
---------------------------------
* ``"rod"`` (diameter d = thickness): ``A = pi d^2/4``, ``Iy = Iz = pi d^4/64``,
  ``J = pi d^4/32``, ``Ip = Iy + Iz``.
* ``"strip"`` (t along local z = out of plane, w along local y = in plane):
  ``A = w t``, ``Iy = w t^3/12`` (deflection along z), ``Iz = t w^3/12``
  (deflection along y), ``J = a b^3 [1/3 - 0.21 (b/a)(1 - b^4/(12 a^4))]`` with
  ``a = max(w, t)``, ``b = min(w, t)``, ``Ip = Iy + Iz``.

Local stiffness (G = E / (2 (1 + nu)))
--------------------------------------
* axial   (u1, u2):       ``EA/L  [[1, -1], [-1, 1]]``
* torsion (rx1, rx2):     ``GJ/L  [[1, -1], [-1, 1]]``
* bending in the x-y plane, DOFs (uy1, rz1, uy2, rz2), ``rz = +duy/dx``::

      EIz/L^3 [[ 12,   6L,  -12,   6L ],
               [ 6L,  4L^2, -6L,  2L^2],
               [-12,  -6L,   12,  -6L ],
               [ 6L,  2L^2, -6L,  4L^2]]

* bending in the x-z plane, DOFs (uz1, ry1, uz2, ry2), ``ry = -duz/dx``: the same
  matrix with ``EIy`` and the sign of every translation-rotation coupling term
  (the ``L`` and only the ``L`` terms) flipped::

      EIy/L^3 [[ 12,  -6L,  -12,  -6L ],
               [-6L,  4L^2,  6L,  2L^2],
               [-12,   6L,   12,   6L ],
               [-6L,  2L^2,  6L,  4L^2]]

Consistent mass (Przemieniecki, no rotary inertia of bending, no shear)
----------------------------------------------------------------------
* axial:   ``rho A L  [[1/3, 1/6], [1/6, 1/3]]``
* torsion: ``rho Ip L [[1/3, 1/6], [1/6, 1/3]]`` (``Ip`` defaults to ``Iy + Iz``)
* x-y bending (uy1, rz1, uy2, rz2)::

      rho A L/420 [[ 156,   22L,   54,  -13L ],
                   [ 22L,  4L^2,  13L, -3L^2 ],
                   [  54,   13L,  156,  -22L ],
                   [-13L, -3L^2, -22L,  4L^2 ]]

* x-z bending (uz1, ry1, uz2, ry2): same with the coupling (``L``) terms negated.

Lumped mass (``lumped=True``)
-----------------------------
Diagonal: ``rho A L/2`` on each translational DOF of each node, ``rho Ip L/2`` on
each node's torsional DOF rx, and ``rho A L^3/420`` on each node's bending rotations
ry, rz.  The bending-rotation value is a small artificial inertia (the diagonal
4L^2 term of the consistent matrix scaled by 1/4) that keeps the lumped matrix
positive definite so it can be used directly in generalized eigen-solvers and
explicit integrators; it vanishes as O(L^2) per unit length under refinement.
Translational mass and torsional inertia are exact.

All returned matrices are exactly symmetric (``0.5 (A + A^T)``).
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["section_properties", "beam_local_frame", "beam_matrices", "beam_local_matrices"]


# --------------------------------------------------------------------------- sections
def _positive_length(value, name: str) -> float:
    """``value`` as a positive finite float, or ValueError naming ``name``."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    if not np.isfinite(v) or v <= 0.0:
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")
    return v


def section_properties(shape: str, thickness: float, width: float | None = None) -> dict:
    """Cross-section properties of a solid rod or a solid rectangular strip.

    Parameters
    ----------
    shape : ``"rod"`` (circular, diameter = ``thickness``) or ``"strip"``
        (rectangle, ``thickness`` along local z / wing normal, ``width`` along local y).
    thickness : float
        Rod diameter or strip thickness [m], > 0.
    width : float, optional
        Strip width [m], > 0; required for ``"strip"``, ignored for ``"rod"``.

    Returns
    -------
    dict with keys ``"A", "Iy", "Iz", "J", "Ip"`` (SI units).
    """
    if not isinstance(shape, str):
        raise ValueError(f"section shape must be a string ('rod' or 'strip'), got {shape!r}")
    key = shape.strip().lower()
    t = _positive_length(thickness, "thickness")

    if key == "rod":
        d = t
        A = math.pi * d**2 / 4.0
        I = math.pi * d**4 / 64.0
        return {"A": A, "Iy": I, "Iz": I, "J": 2.0 * I, "Ip": 2.0 * I}

    if key == "strip":
        if width is None:
            raise ValueError("section shape 'strip' requires a width (dimension along local y)")
        w = _positive_length(width, "width")
        A = w * t
        Iy = w * t**3 / 12.0
        Iz = t * w**3 / 12.0
        a, b = max(w, t), min(w, t)
        r = b / a
        J = a * b**3 * (1.0 / 3.0 - 0.21 * r * (1.0 - r**4 / 12.0))
        return {"A": A, "Iy": Iy, "Iz": Iz, "J": J, "Ip": Iy + Iz}

    raise ValueError(f"unknown section shape {shape!r}; expected 'rod' or 'strip'")


# --------------------------------------------------------------------------- frame
def beam_local_frame(x1, x2, ref_normal) -> np.ndarray:
    """Rotation matrix whose rows are the local axes ex, ey, ez in global coordinates.

    ``ex`` points from node 1 to node 2, ``ez`` is the part of ``ref_normal``
    orthogonal to ``ex`` (normalised) and ``ey = ez x ex``.

    Raises ValueError for a zero-length element, a zero ``ref_normal`` or a
    ``ref_normal`` (numerically) parallel to the element axis.
    """
    x1 = np.asarray(x1, dtype=float).reshape(3)
    x2 = np.asarray(x2, dtype=float).reshape(3)
    n = np.asarray(ref_normal, dtype=float).reshape(3)
    d = x2 - x1
    L = math.sqrt(d @ d)
    scale = max(math.sqrt(x1 @ x1), math.sqrt(x2 @ x2), 1.0)
    if not np.isfinite(L) or L <= 1e-14 * scale:
        raise ValueError(f"beam element has zero length (x1={x1.tolist()}, x2={x2.tolist()})")
    ex = d / L
    nn = math.sqrt(n @ n)
    if not np.isfinite(nn) or nn == 0.0:
        raise ValueError(f"ref_normal must be a non-zero finite vector, got {n.tolist()}")
    ez = n - (n @ ex) * ex
    nz = math.sqrt(ez @ ez)
    if nz <= 1e-8 * nn:
        raise ValueError(
            "ref_normal is parallel to the beam axis; cannot define the local z axis "
            f"(axis={ex.tolist()}, ref_normal={n.tolist()}). Pass a ref_normal that is "
            "not parallel to the element."
        )
    ez = ez / nz
    ey = np.cross(ez, ex)
    return np.vstack((ex, ey, ez))


# --------------------------------------------------------------------------- matrices
# index maps into the 12-DOF local vector
_AX = (0, 6)          # u1, u2
_TOR = (3, 9)         # rx1, rx2
_BXY = (1, 5, 7, 11)  # uy1, rz1, uy2, rz2   (rz = +duy/dx)
_BXZ = (2, 4, 8, 10)  # uz1, ry1, uz2, ry2   (ry = -duz/dx)
# sign pattern that flips the translation-rotation coupling terms for the x-z plane
_S_XZ = np.array([1.0, -1.0, 1.0, -1.0])
_FLIP = np.outer(_S_XZ, _S_XZ)


def _bending_stiffness(L: float) -> np.ndarray:
    L2 = L * L
    return np.array(
        [
            [12.0, 6.0 * L, -12.0, 6.0 * L],
            [6.0 * L, 4.0 * L2, -6.0 * L, 2.0 * L2],
            [-12.0, -6.0 * L, 12.0, -6.0 * L],
            [6.0 * L, 2.0 * L2, -6.0 * L, 4.0 * L2],
        ]
    ) / (L2 * L)


def _bending_mass(L: float) -> np.ndarray:
    L2 = L * L
    return np.array(
        [
            [156.0, 22.0 * L, 54.0, -13.0 * L],
            [22.0 * L, 4.0 * L2, 13.0 * L, -3.0 * L2],
            [54.0, 13.0 * L, 156.0, -22.0 * L],
            [-13.0 * L, -3.0 * L2, -22.0 * L, 4.0 * L2],
        ]
    ) * (L / 420.0)


def _check_pos(name, val, allow_zero=False):
    v = float(val)
    if not np.isfinite(v) or v < 0.0 or (v == 0.0 and not allow_zero):
        req = "non-negative" if allow_zero else "positive"
        raise ValueError(f"{name} must be {req} and finite, got {val!r}")
    return v


def beam_local_matrices(L, E, nu, rho, A, Iy, Iz, J, Ip=None, lumped=False):
    """Local-frame (12, 12) stiffness and mass matrices of the beam (see module doc)."""
    L = _check_pos("L", L)
    E = _check_pos("E", E)
    nu = float(nu)
    if not (-1.0 < nu <= 0.5):
        raise ValueError(f"Poisson ratio nu must satisfy -1 < nu <= 0.5, got {nu!r}")
    rho = _check_pos("rho", rho, allow_zero=True)
    A = _check_pos("A", A)
    Iy = _check_pos("Iy", Iy)
    Iz = _check_pos("Iz", Iz)
    J = _check_pos("J", J)
    Ip = Iy + Iz if Ip is None else _check_pos("Ip", Ip, allow_zero=True)
    G = E / (2.0 * (1.0 + nu))

    K = np.zeros((12, 12))
    bar = np.array([[1.0, -1.0], [-1.0, 1.0]])
    K[np.ix_(_AX, _AX)] = (E * A / L) * bar
    K[np.ix_(_TOR, _TOR)] = (G * J / L) * bar
    kb = _bending_stiffness(L)
    K[np.ix_(_BXY, _BXY)] = (E * Iz) * kb
    K[np.ix_(_BXZ, _BXZ)] = (E * Iy) * (kb * _FLIP)

    M = np.zeros((12, 12))
    if lumped:
        mt = 0.5 * rho * A * L
        d = np.empty(12)
        d[[0, 1, 2, 6, 7, 8]] = mt
        d[[3, 9]] = 0.5 * rho * Ip * L
        d[[4, 5, 10, 11]] = rho * A * L**3 / 420.0
        M[np.diag_indices(12)] = d
    else:
        cbar = np.array([[1.0 / 3.0, 1.0 / 6.0], [1.0 / 6.0, 1.0 / 3.0]]) * L
        M[np.ix_(_AX, _AX)] = (rho * A) * cbar
        M[np.ix_(_TOR, _TOR)] = (rho * Ip) * cbar
        mb = (rho * A) * _bending_mass(L)
        M[np.ix_(_BXY, _BXY)] = mb
        M[np.ix_(_BXZ, _BXZ)] = mb * _FLIP
    return K, M


def beam_matrices(x1, x2, ref_normal, E, nu, rho, A, Iy, Iz, J, Ip=None, lumped=False):
    """Global-frame (12, 12) stiffness ``K`` and mass ``M`` of a 3D Euler-Bernoulli beam.

    Parameters
    ----------
    x1, x2 : (3,) node coordinates [m].
    ref_normal : (3,) vector defining local z (its part orthogonal to the axis).
    E, nu, rho : Young's modulus [Pa], Poisson ratio, density [kg/m^3].
    A, Iy, Iz, J : area, second moments about local y / z (bending with deflection
        along local z / y), Saint-Venant torsion constant.
    Ip : polar second moment for torsional rotary inertia (default ``Iy + Iz``).
    lumped : diagonal lumped mass instead of consistent mass (see module doc).

    Returns
    -------
    (K, M) : exactly symmetric (12, 12) ndarrays in the global frame, DOF order
    ``[ux, uy, uz, rx, ry, rz]`` per node, node-major.
    """
    R = beam_local_frame(x1, x2, ref_normal)
    L = float(np.linalg.norm(np.asarray(x2, float) - np.asarray(x1, float)))
    Kl, Ml = beam_local_matrices(L, E, nu, rho, A, Iy, Iz, J, Ip=Ip, lumped=lumped)
    T = np.kron(np.eye(4), R)
    K = T.T @ Kl @ T
    M = T.T @ Ml @ T
    K = 0.5 * (K + K.T)
    M = 0.5 * (M + M.T)
    return K, M
