"""Vehicle parameters (paper Sec. II.B, Fig. 3, Table 2) and the hand launch (Sec. III.A).

Every parameter is declared once in :data:`VEHICLE_SETTINGS` / :data:`LAUNCH_SETTINGS` as a
``settings.Setting`` (default, unit, bounds, description); :func:`check_settings` refuses an
out-of-range value with one message that names the field and the allowed range.

Geometry assumption (Fig. 3b has no dimensions): the body frame B has its origin at the
**vehicle** centre of gravity (all bodies, undeformed, wings at kappa_mean, tail at the
initial delta_e), x_B forward, z_B up. The joints are placed relative to it:

- J1 (main-wing driving point, root leading edge on the flapping axis) at (+0.015, 0, +0.015) m:
  the wing root sits ahead of and above the CG, as on a high-wing ornithopter whose wing lift
  acts near the CG. **Calibration** (docs/MODEL.md#calibrations): x_J1 sets the trim's
  attitude level (Fig. 3b has no dimensions). 0.015 m is fitted to the paper's 12 Hz mean
  attitude of 3.21 deg: its stable 12 Hz orbit flies at 3.24 deg; 0.012 / 0.025 m give
  2.31 / 5.94 deg (docs/MODEL.md#propulsion-the-wings-own-thrust-and-the-trend-screen);
- J2 follows from the wing design (0.025 m behind J1 on the same axis);
- J3 (tail joint, apex of the delta tail) at (-0.160, 0, 0) m.

The fuselage (71.82 g) is a uniform box of length 0.155 m, width 0.03 m and height 0.04 m
(motor, gearbox, battery and boom lumped); its own centre of mass is placed so that the vehicle
CG is the origin of B. Total mass 71.82 + 2 x 3.84 + 0.42 = 79.92 g (Table 2). **Calibration**
(docs/MODEL.md#calibrations): the box's length sets the body's pitch inertia, 1.53e-4 kg m^2
(radius of gyration 46 mm), chosen for the paper's Fig. 12 trend signs over 8-16 Hz (mean speed
up, mean pitch and delta_e down): the body's rocking costs the wings' thrust and shrinks with f,
and with the 0.22 m box (2.99e-4 kg m^2) the trends flattened above 12 Hz; any length of
0.155-0.18 m gives the five signs, 0.155 m with the widest margins. An ornithopter's body mass
sits in its motor, gearbox and battery near the wing root with a light boom to the tail; Fig. 3b
gives no dimensions.
"""
from __future__ import annotations

import math

import numpy as np

from orni_exudyn.settings import S, check_table


# name: Setting (settings.py: default, unit, description, bounds)
VEHICLE_SETTINGS = {
    "fuselage_mass": S(0.07182, "kg", "rigid fuselage mass (Table 2 body mass)", lo=0,
                       lo_open=True),
    "fuselage_length": S(0.155, "m", "length of the uniform box used for the inertia; 0.155 "
                         "calibrated: the body's pitch inertia (1.53e-4 kg m^2, radius of gyration "
                         "46 mm) to the paper's Fig. 12 trend signs over 8-16 Hz (docs/MODEL.md, "
                         "Calibrations)", lo=0, lo_open=True),
    "fuselage_width": S(0.03, "m", "width of the box", lo=0, lo_open=True),
    "fuselage_height": S(0.04, "m", "height of the box", lo=0, lo_open=True),
    "J1": S((0.015, 0.0, 0.015), "m", "left-wing driving point relative to the vehicle "
            "CG, body frame (the right wing's is mirrored); x calibrated to the paper's 12 Hz "
            "mean attitude 3.21 deg (docs/MODEL.md, Calibrations)"),
    "J3": S((-0.160, 0.0, 0.0), "m", "tail joint relative to the vehicle CG, body frame"),
    "fuselage_drag_area_m2": S(0.0, "m^2", "parasite drag area C_D S of fuselage, boom and "
                               "fittings: drag 1/2 rho C_D S |v| v at the CG, against the CG "
                               "velocity (0 = none, as in the paper)", lo=0),
    "kappa_mean_deg": S(10.0, "deg", "mean flapping angle (Eq. 2)", lo=-60, hi=60),
    "kappa_amplitude_deg": S(35.0, "deg", "flapping amplitude (Eq. 2)", lo=0, hi=80),
    "ramp_time": S(0.25, "s", "C2 ramp of flapping amplitude and frequency", lo=0),
    "tail_angle_deg": S(9.5, "deg", "tail mean deflection delta_e, trailing edge up positive "
                        "(9.5: near the default vehicle's 12 Hz orbit, so that a flight with every "
                        "default flies into its neighbourhood)", lo=-45, hi=45),
    "tail_ramp_time": S(0.05, "s", "C2 ramp when delta_e is changed during a run", lo=0),
    "structural_damping": S(4e-4, "s", "stiffness-proportional modal damping beta "
                            "(zeta_n = beta omega_n / 2)", lo=0),
    "skin_air_damping_speed": S(12.0, "m/s", "reference speed U_ref of the skin's "
                                "quasi-steady air damping on the main wings: the pressure "
                                "pi rho U_ref w of a plate moving normal to the flow, on the skin's "
                                "normal velocity w relative to each chordwise row's P2-P3 chord "
                                "line (the section heave and pitch the strip loads carry), "
                                "projected on the whole basis; off in vacuum and with fsi off; "
                                "0 = none (12: the orbits' speed; docs/MODEL.md, the skin "
                                "panels' air damping)", lo=0, hi=30),
    "gravity": S(9.81, "m/s^2", "gravitational acceleration (0 = no gravity)", lo=0),
}

LAUNCH_SETTINGS = {
    "launch_force": S(0.5, "N", "hand-launch force magnitude at the CG", lo=0),
    "launch_angle_deg": S(10.0, "deg", "launch force direction above the x_G axis, in the x-z "
                          "plane", lo=-90, hi=90),
    "launch_time": S(0.2, "s", "duration of the launch force (a hand launch: at most 5 s)",
                     lo=0, hi=5.0),
    "launch_speed": S(4.0, "m/s", "initial forward speed (all bodies)", lo=0, hi=30),
    "initial_pitch_deg": S(0.0, "deg", "initial body pitch, nose up", lo=-60, hi=60),
    "initial_altitude": S(10.0, "m", "initial altitude of the vehicle CG"),
}


def check_settings(values: dict, table: dict) -> dict:
    """Merge values over the defaults of `table`; refuse unknown or out-of-range values with
    the allowed range (settings.check_table)."""
    return check_table(values, table)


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
