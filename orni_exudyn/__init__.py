"""orni-exudyn: flight simulation of flapping-wing ornithopters with flexible wings on Exudyn.

Public API (flat). The flight commands of the CLI, with its defaults, each returning the
object the command prints with ``--json``:

- :func:`fly` — free flight from the hand launch
- :func:`tethered` — wind-tunnel run (fuselage held in a uniform inflow)
- :func:`fsi_compare` — FSI on/off phases (the paper's Figs. 5-6)
- :func:`trim` — trimmed level flight at one frequency (shooting + Floquet multipliers)
- :func:`sweep` — trims over a frequency range (Figs. 9-12)
- :func:`study` — trims over frequencies x a grid of vehicle settings (a plan file), on a
  process pool or Dask distributed, resumable
- :func:`load_vehicle` — read and validate a vehicle file (default: the shipped one)

The wing models:

- :func:`load_design` — read and validate a wing design (built-in name or TOML path)
- :func:`build_fe_model` — full 6-DOF beam + shell finite-element model of a design
- :func:`reduce_wing` — Craig-Bampton reduced wing (cached), ready for Exudyn
- :func:`craig_bampton` — the reduction kernel on any (K, M)
- :func:`ffrf_interface`, :func:`clamped_exudyn_frequencies` — bridge to Exudyn FFRF bodies
"""
from orni_exudyn._version import __version__

import os as _os

# numpy's BLAS threads only wait on the small per-step arrays of a flight and take 9-15 % of a
# core each (measured 2.77 vs 3.39 ms per step with one vs two threads): one thread
# unless the user chose otherwise. Effective when orni_exudyn is imported before numpy (the
# CLI, the sweep's and the shooting trim's worker processes).
for _v in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    _os.environ.setdefault(_v, "1")
# numba's compiled-kernel cache (extra [fast]) beside the wing-model cache, not in
# __pycache__ inside the installed package: that folder may be read-only, and files pip does
# not know survive an uninstall there as a bare "orni_exudyn" folder that shadows the next
# (editable) install
_os.environ.setdefault("NUMBA_CACHE_DIR", _os.path.join(
    _os.environ.get("ORNI_EXUDYN_CACHE_DIR") or _os.path.join(_os.path.expanduser("~"),
                                                               ".cache", "orni-exudyn"),
    "numba"))

from orni_exudyn.api import (fly, fsi_compare, load_vehicle, screen, study, sweep,  # noqa: E402
                             tethered, trim)
from orni_exudyn.fem.design import Design, builtin_designs, load_design  # noqa: E402
from orni_exudyn.errors import DesignError, InputError, OrniError  # noqa: E402
from orni_exudyn.fem.model import build_fe_model, mass_properties  # noqa: E402
from orni_exudyn.fem.reduction import craig_bampton  # noqa: E402
from orni_exudyn.multibody.wingmodel import ReducedWing, reduce_wing  # noqa: E402


def __getattr__(name):  # lazy: importing exudyn only when the bridge is used
    if name in ("ffrf_interface", "clamped_exudyn_frequencies", "add_wing_body"):
        from orni_exudyn.multibody import bridge

        return getattr(bridge, name)
    raise AttributeError(name)


__all__ = ["fly", "tethered", "fsi_compare", "trim", "sweep", "study", "screen", "load_vehicle",
           "Design", "DesignError", "InputError", "OrniError", "ReducedWing", "build_fe_model",
           "builtin_designs", "craig_bampton", "load_design", "mass_properties", "reduce_wing",
           "ffrf_interface", "clamped_exudyn_frequencies", "add_wing_body"]
