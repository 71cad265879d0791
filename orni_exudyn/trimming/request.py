"""What a trim is asked for, as one object: built once where the request enters (the API, a
study plan) and passed as it is through the sweep, its chains and branches to the trim."""
from __future__ import annotations

from dataclasses import dataclass, field

from orni_exudyn.errors import InputError
from orni_exudyn.trimming import DEFAULT_METHOD, TRIM_METHODS, shooting, time_marching


@dataclass(frozen=True)
class TrimRequest:
    """A trim request: the method, the hand launch, the vehicle settings over the defaults
    (never the tail angle: the trim's unknown), the method's options, the designs and vehicle
    file settings of every flight (FlightConfig fields: ``main_design``, ``vehicle_settings``,
    ...) and whether progress lines are written. Picklable (a worker process receives it)."""

    method: str = DEFAULT_METHOD
    launch: dict = field(default_factory=dict)
    vehicle: dict = field(default_factory=dict)
    options: dict = field(default_factory=dict)
    designs: dict = field(default_factory=dict)
    progress: bool = False

    def __post_init__(self):
        if self.method not in TRIM_METHODS:
            raise InputError(f"unknown trim method {self.method!r} (choose "
                             f"{' or '.join(TRIM_METHODS)})", "method")
        for name in ("launch", "vehicle", "options", "designs"):   # own copies
            object.__setattr__(self, name, dict(getattr(self, name) or {}))

    def run(self, frequency_hz: float, *, launch: dict | None = None,
            initial_tail_deg: float | None = None, initial_state=None, workers: int = 1,
            evaluator=None) -> tuple:
        """One trim of this request at ``frequency_hz``: (summary, FlightResult or None,
        OrbitState or None; None for the time-marching trim). ``launch``: this point's launch
        instead of the request's (a continuation's start)."""
        la = dict(self.launch if launch is None else launch)
        over = self.designs or None
        if self.method == "shooting":   # module attributes: late-bound (tests replace them)
            return shooting.shooting_trim(frequency_hz, launch=la, vehicle=self.vehicle,
                                          options=self.options,
                                          initial_tail_deg=initial_tail_deg,
                                          initial_state=initial_state, workers=workers,
                                          progress=self.progress, config_overrides=over,
                                          evaluator=evaluator)
        s, res = time_marching.trim(frequency_hz, launch=la, vehicle=self.vehicle,
                                    options=self.options, initial_tail_deg=initial_tail_deg,
                                    progress=self.progress, config_overrides=over)
        s["method"] = "time"
        return s, res, None
