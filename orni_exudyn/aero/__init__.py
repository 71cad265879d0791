"""Aerodynamic models: DeLaurier/Kim modified strip theory (mst), strips and the tail, and the
per-step coupling kernel (coupling_kernel; compiled twin coupling_kernel_numba)."""
from __future__ import annotations

import importlib.util


def numba_available() -> bool:
    """True when numba can be imported (the optional extra orni-exudyn[fast])."""
    return importlib.util.find_spec("numba") is not None


def coupling_kernel_function(name: str):
    """The per-step kernel for ``FlightConfig.coupling_kernel``: "numpy", "numba" or "auto"
    (numba when installed). Returns (function, the name actually used)."""
    if name == "numba" or (name == "auto" and numba_available()):
        from orni_exudyn.aero.coupling_kernel_numba import coupling_step_numba

        return coupling_step_numba, "numba"
    from orni_exudyn.aero.coupling_kernel import coupling_step

    return coupling_step, "numpy"
