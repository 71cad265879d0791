"""Vehicle parameters (paper Sec. II.B, Fig. 3, Table 2) and the hand launch (Sec. III.A).

Every parameter is declared once in :data:`VEHICLE_SETTINGS` / :data:`LAUNCH_SETTINGS` with
its type, default, unit and description; :func:`check_settings` refuses non-physical values
with one message that names the field.

Geometry assumption (Fig. 3b has no dimensions): the body frame B has its origin at the
**vehicle** centre of gravity (all bodies, undeformed, wings at kappa_mean, tail at the
initial delta_e), x_B forward, z_B up. The joints are placed relative to it:

- J1 (main-wing driving point, root leading edge on the flapping axis) at (+0.050, 0, +0.015) m:
  the wing root sits ahead of and above the CG, as on a high-wing ornithopter whose wing lift
  acts near the CG. **Calibration** (README, Calibrations): x_J1 = 0.05 m was chosen so that
  trimmed level flight exists with |delta_e| < 45 deg over the paper's 6.5-16 Hz; with the
  first guess 0.02 m the wing lift acted so far behind the CG that the 12 Hz trim needed
  delta_e at the 45 deg limit and 8 Hz had none (tethered moments in the README). It is not
  fitted to a paper number;
- J2 follows from the wing design (0.025 m behind J1 on the same axis);
- J3 (tail joint, apex of the delta tail) at (-0.160, 0, 0) m.

The fuselage (71.82 g) is a uniform box of length 0.22 m, width 0.03 m and height 0.04 m
(motor, gearbox, battery and boom lumped); its own centre of mass is placed so that the vehicle
CG is the origin of B. Total mass 71.82 + 2 x 3.84 + 0.42 = 79.92 g (Table 2).
"""
from __future__ import annotations

import math

import numpy as np

from .errors import InputError


def _pos(v):
    return v > 0 and math.isfinite(v)


def _nonneg(v):
    return v >= 0 and math.isfinite(v)


def _finite(v):
    return math.isfinite(v)


def _vec3(v):
    return len(v) == 3 and all(math.isfinite(c) for c in v)


# name: (default, check, unit, description)
VEHICLE_SETTINGS = {
    "fuselage_mass": (0.07182, _pos, "kg", "rigid fuselage mass (Table 2 body mass)"),
    "fuselage_length": (0.22, _pos, "m", "length of the uniform box used for the inertia"),
    "fuselage_width": (0.03, _pos, "m", "width of the box"),
    "fuselage_height": (0.04, _pos, "m", "height of the box"),
    "J1": ((0.050, 0.0, 0.015), _vec3, "m", "left-wing driving point relative to the vehicle "
           "CG, body frame (the right wing's is mirrored); x calibrated: trims exist over "
           "6.5-16 Hz inside |delta_e| < 45 deg"),
    "J3": ((-0.160, 0.0, 0.0), _vec3, "m", "tail joint relative to the vehicle CG, body frame"),
    "fuselage_drag_area_m2": (0.0, _nonneg, "m^2", "parasite drag area C_D S of fuselage, "
                              "boom and fittings: drag 1/2 rho C_D S |v| v at the CG, against "
                              "the CG velocity (0 = none, as in the paper)"),
    "kappa_mean_deg": (10.0, lambda v: -60 <= v <= 60, "deg", "mean flapping angle (Eq. 2)"),
    "kappa_amplitude_deg": (35.0, lambda v: 0 <= v <= 80, "deg", "flapping amplitude (Eq. 2)"),
    "ramp_time": (0.25, _nonneg, "s", "C2 ramp of flapping amplitude and frequency"),
    "tail_angle_deg": (0.0, lambda v: -45 <= v <= 45, "deg",
                       "tail mean deflection delta_e, trailing edge up positive"),
    "tail_ramp_time": (0.05, _nonneg, "s", "C2 ramp when delta_e is changed during a run"),
    "structural_damping": (4e-4, _nonneg, "s",
                           "stiffness-proportional modal damping beta (zeta_n = beta omega_n / 2)"),
    "gravity": (9.81, _nonneg, "m/s^2", "gravitational acceleration (0 = no gravity)"),
}

LAUNCH_SETTINGS = {
    "launch_force": (0.5, _nonneg, "N", "hand-launch force magnitude at the CG"),
    "launch_angle_deg": (10.0, lambda v: -90 <= v <= 90, "deg",
                         "launch force direction above the x_G axis, in the x-z plane"),
    "launch_time": (0.2, lambda v: 0 <= v <= 5.0, "s",
                    "duration of the launch force (a hand launch: at most 5 s)"),
    "launch_speed": (4.0, lambda v: 0 <= v <= 30, "m/s", "initial forward speed (all bodies)"),
    "initial_pitch_deg": (0.0, lambda v: -60 <= v <= 60, "deg", "initial body pitch, nose up"),
    "initial_altitude": (10.0, _finite, "m", "initial altitude of the vehicle CG"),
}


def defaults(table: dict) -> dict:
    return {k: v[0] for k, v in table.items()}


def check_settings(values: dict, table: dict) -> dict:
    """Merge values over the defaults of `table`; refuse unknown or non-physical values."""
    out = defaults(table)
    for k, v in values.items():
        if k not in table:
            raise InputError(f"unknown setting (allowed: {', '.join(table)})", k)
        default, check, unit, _ = table[k]
        if isinstance(default, tuple):
            try:
                v = tuple(float(c) for c in v)
            except (TypeError, ValueError):
                raise InputError(f"expected 3 numbers, got {v!r}", k) from None
        else:
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise InputError(f"expected a number, got {v!r}", k)
            v = float(v)
        if not check(v):
            raise InputError(f"non-physical or out-of-range value {v!r} {unit}", k)
        out[k] = v
    return out


def box_inertia(m: float, a: float, b: float, c: float) -> np.ndarray:
    """Inertia of a uniform box (lengths a, b, c along x, y, z) about its centre."""
    return m / 12.0 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])


def rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def pitch_from_rotation(A: np.ndarray) -> float:
    """Body pitch (rad, nose up positive) from the rotation matrix A_G_B."""
    return math.atan2(A[2, 0], A[0, 0])
