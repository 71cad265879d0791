"""The settings of one flight (:class:`FlightConfig`), each declared once as a
``settings.Setting``; ``validated()`` checks them and resolves the vehicle file. No Exudyn
here (the CLI builds its options from these declarations without importing Exudyn)."""
from __future__ import annotations

from dataclasses import dataclass

from orni_exudyn.errors import DesignError, InputError
from orni_exudyn.settings import S, check_fields, declared, field_settings
from orni_exudyn.vehicle.parameters import LAUNCH_SETTINGS, VEHICLE_SETTINGS, check_settings
from orni_exudyn.vehicle.vehicle_file import load_vehicle
from orni_exudyn.aero import numba_available

DOF_MODES = ("longitudinal", "6dof", "tethered")
LINEAR_SOLVERS = ("EigenDense", "EXUdense", "EigenSparse")

#: default time step (s): docs/MODEL.md#time-step (studies/timestep_convergence.py)
DEFAULT_DT = 5e-4
#: most steps of one flight (1e7 steps: about 1.5 h of wall time; 1 h of flight at 0.5 ms)
MAX_STEPS = 1e7


#: flapping frequency (Hz) of the orbit whose mean speed is the FSI on/off comparison's default
#: inflow: the paper does not state the speed of that test; it holds the body at its mean 12 Hz
#: trim attitude, 3.21 deg (Sec. II.D), so the vehicle's own 12 Hz orbit speed is used
FSI_ORBIT_FREQUENCY = 12.0
#: the body pitch (deg) of the FSI on/off comparison: the paper's mean 12 Hz trim attitude
FSI_PITCH_DEG = 3.21


#: the slowest inflow of a tethered run [m/s] (the strip theory divides by the speed)
TETHER_MIN_SPEED = 0.1


@dataclass
class FlightConfig:
    """The settings of one flight, each declared once (settings.Setting: default, unit,
    bounds or choices, description); ``validated()`` checks them all and resolves the vehicle
    file. ``docs/SETTINGS.md`` lists them (generated)."""

    frequency_hz: float = declared(S(12.0, "Hz", "flapping frequency f", lo=0, hi=40))
    duration: float = declared(S(2.0, "s", "simulated time", lo=0, hi=3600, lo_open=True))
    dt: float = declared(S(DEFAULT_DT, "s", "time step (0.5 ms: the largest within 1 % of "
                           "0.25 ms, docs/MODEL.md#time-step)", lo=1e-6, hi=0.05))
    dof: str = declared(S("longitudinal", "-", "degrees of freedom: longitudinal free flight, "
                          "6dof, or tethered (fuselage held in a uniform inflow)",
                          choices=DOF_MODES))
    vehicle: dict = declared(S({}, "-", "vehicle-setting overrides (vehicle.VEHICLE_SETTINGS) "
                               "over the vehicle file's", kind="dict"))
    launch: dict = declared(S({}, "-", "hand-launch overrides (vehicle.LAUNCH_SETTINGS)",
                              kind="dict"))
    half_vehicle: bool = declared(S(True, "-", "longitudinal and tethered flights (mirror-"
                                    "symmetric): one main-wing body carries the pair (mass, "
                                    "stiffness, damping and air loads doubled; the records count "
                                    "both wings); false: both wings as bodies. 6dof always flies "
                                    "both"))
    aero: bool = declared(S(True, "-", "air loads computed (false: vacuum)"))
    tether_pitch_deg: float = declared(S(0.0, "deg", "tethered: body pitch, nose up", lo=-60,
                                         hi=60))
    tether_speed: float = declared(S(0.0, "m/s", "tethered: inflow speed", lo=0, hi=30,
                                     rule=f"with air loads {TETHER_MIN_SPEED:g} <= value <= "
                                          f"30 (the strip theory divides by the speed), "
                                          f"without 0 <= value <= 30"))
    floor_altitude: float = declared(S(0.0, "m", "the flight stops below this CG altitude",
                                       lo=-1e4, hi=1e4))
    progress: bool = declared(S(False, "-", "print progress lines on stderr"))
    vehicle_file: str = declared(S("", "-", "vehicle TOML (vehicle_file.py); empty: "
                                   "fem_models/default.vehicle.toml"))
    vehicle_settings: dict = declared(S({}, "-", "vehicle-file settings over the file's, by "
                                        "their keys ({\"mst.eta_s\": 0.0}: `--set TABLE.KEY=VALUE`"
                                        ", vehicle_file.parse_settings)", kind="dict"))
    main_design: str = declared(S("", "-", "main wing: built-in name, design .toml or FE-export "
                                  "folder; empty: the vehicle's"))
    tail_design: str = declared(S("", "-", "tail wing, as main_design"))
    spectral_radius: float = declared(S(0.8, "-", "generalized-alpha spectral radius at "
                                        "infinity (0.95 and 1 diverge at 1 ms)", lo=0, hi=1))
    aero_params: dict = declared(S({}, "-", "MSTParams overrides over the vehicle file's",
                                   kind="dict"))
    tail_params: dict = declared(S({}, "-", "TailParams overrides over the vehicle file's",
                                   kind="dict"))
    load_path: str = declared(S("fast", "-", "air loads as resultants on the floating frame + "
                                "modal loads (fast), or per node (nodal, the reference)",
                                choices=("fast", "nodal")))
    fsi: bool = declared(S(True, "-", "apply the air loads (false: computed and recorded, not "
                           "applied)"))
    rigid: bool = declared(S(False, "-", "freeze the elastic modes of the wings named by "
                             "rigid_wings"))
    rigid_wings: str = declared(S("all", "-", "with rigid: the wings frozen: all, main (the "
                                  "main wings alone, the tail flexible) or tail (the tail "
                                  "alone): one flexibility switched off at a time",
                                  choices=("all", "main", "tail")))
    record_nodal_forces: bool = declared(S(False, "-", "keep every step's nodal air forces "
                                           "(Fig. 5; memory)"))
    strip_couple: bool = declared(S(True, "-", "apply each strip's pitching moment about the "
                                    "elastic axis (paper Sec. II.C.1); false: the strip force "
                                    "alone, at the EA"))
    strip_camber: bool = declared(S(True, "-", "each strip's zero-lift angle from its deformed "
                                    "camber (P2-P3-P4); false: the MST's alpha0 for every strip"))
    coupling_order: int = declared(S(2, "-", "loose coupling: 2 = loads extrapolated to the "
                                     "step end and BDF2 accelerations (docs/MODEL.md#time-step), "
                                     "1 = the start-of-step loads held over the step",
                                     lo=1, hi=2))
    newton_tolerance: float = declared(S(1e-8, "-", "Newton's relative tolerance (absolute 100x "
                                         "smaller): 1e-8, the step converged (1e-5 stopped "
                                         "1e-5..5e-4 short of it: a 1 s flight's mean pitch "
                                         "1.6e-3 off; docs/PERFORMANCE.md)",
                                         lo=1e-12, hi=1e-3))
    linear_solver: str = declared(S("EigenDense", "-", "Exudyn's LinearSolverType (EigenDense: "
                                    "4 % faster than EXUdense, docs/PERFORMANCE.md)",
                                    choices=LINEAR_SOLVERS))
    rigid_nodes: str = declared(S("rotation_vector", "-", "rigid nodes of fuselage and wing "
                                  "frames (rotation_vector: Lie group, the default by "
                                  "measurement; euler_parameters: unit quaternions)",
                                  choices=("rotation_vector", "euler_parameters")))
    solution_file: str = declared(S("", "-", "Exudyn solution file for its SolutionViewer "
                                    "(empty: none)"))
    solution_write_period: float = declared(S(1e-3, "s", "time between the solution file's "
                                              "records", lo=1e-6, hi=10.0))
    coupling_kernel: str = declared(S("auto", "-", "per-step coupling kernel: numpy (the "
                                      "reference), numba (extra [fast], same loads to 1e-10), "
                                      "auto = numba if installed",
                                      choices=("auto", "numpy", "numba")))

    def validated(self) -> "FlightConfig":
        check_fields(self)
        if self.dof == "tethered" and self.aero and self.tether_speed < TETHER_MIN_SPEED:
            raise InputError(f"{self.tether_speed!r} m/s is out of range (allowed: "
                             f"{field_settings(FlightConfig)['tether_speed'].allowed()})",
                             "tether_speed")
        if self.dt > self.duration:
            raise InputError("the time step is longer than the duration", "dt")
        if self.duration / self.dt > MAX_STEPS:
            raise InputError(f"{self.duration:g} s at {self.dt:g} s are "
                             f"{self.duration / self.dt:.3g} steps (at most {MAX_STEPS:.0e})",
                             "dt")
        if self.coupling_kernel == "numba":
            if not numba_available():
                raise InputError("numba is not installed (pip install 'orni-exudyn[fast]', or "
                                 "choose the numpy kernel)", "coupling_kernel")
        try:
            veh = load_vehicle(self.vehicle_file or None, self.vehicle_settings)
        except DesignError as e:
            raise InputError(str(e), "vehicle_file") from None
        self.vehicle = check_settings({**veh.settings, **self.vehicle}, VEHICLE_SETTINGS)
        self.aero_params = {**veh.aero_params, **self.aero_params}
        self.tail_params = {**veh.tail_params, **self.tail_params}
        self.main_design = self.main_design or veh.main_wing
        self.tail_design = self.tail_design or veh.tail_wing
        self.vehicle_record = veh.record()
        self.vehicle_settings = veh.overrides   # checked, as recorded
        self.launch = check_settings(self.launch, LAUNCH_SETTINGS)
        return self


