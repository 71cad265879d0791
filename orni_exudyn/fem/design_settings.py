"""A design's own values set by key, as the vehicle's ``--set`` sets the vehicle's (pure: no FE).

Keys name a value of the design file by its path:

- ``stiffeners.NAME.FIELD`` (``thickness``, ``width``, ``nonstructural_mass``, ``points``),
  where NAME may be a glob over the stiffener names: ``stiffeners.EA*.thickness`` sets EA1 and
  EA2 to one value (a *group*), ``stiffeners.CS[12].width`` CS1 and CS2;
- ``materials.NAME.FIELD`` (``E``, ``nu``, ``rho``), NAME a glob as well;
- ``skin.FIELD``, ``mesh.size``, ``reduction.FIELD``, ``aero.FIELD``, ``planform.FIELD``;
- ``interfaces.NAME.FIELD`` (``point``, ``radius``, ``segment``, ``tolerance``).

Every value is checked by the design schema (its unit and bounds) when the new design is
validated, so an error names the key. :data:`NUMERICAL` are the keys that set the model's
resolution, not the wing: a search over them would exploit their truncation error.

The *mass closure* re-solves one line mass (kg/m) shared by the stiffeners named, so that the
wing keeps a given mass: the mass is affine in that line mass, m = m0 + mu L, with L the named
stiffeners' total length; :func:`close_mass` takes m0 from a mass function (the FE model's,
given by the caller) and refuses a closure that needs a negative line mass.
"""
from __future__ import annotations

import copy
import fnmatch
import math

from orni_exudyn.errors import DesignError
from orni_exudyn.fem.design_schema import (INTERFACE_SCHEMA, MATERIAL_SCHEMA, SCHEMA,
                                           STIFFENER_SCHEMA, Design, to_raw, validate)

#: keys that set the model's resolution, not the wing (no search variable)
NUMERICAL = ("mesh.size", "reduction.n_modes", "reduction.inertial_shapes",
             "reduction.strip_shapes", "aero.n_strips", "skin.drill_factor")

_ARRAYS = {"stiffeners": STIFFENER_SCHEMA, "interfaces": INTERFACE_SCHEMA}
_TABLES = ("skin", "mesh", "reduction", "aero", "planform")
_FIXED = {"name", "material", "section", "note"}    # identities, not values


def _targets(raw: dict, key: str, source: str) -> list[tuple[dict, str]]:
    """The (table, field) pairs a key names in the raw design ``raw``."""
    parts = key.split(".")
    head = parts[0]
    if head in _TABLES and len(parts) == 2:
        if parts[1] not in SCHEMA[head]:
            raise DesignError(f"unknown setting (the {head} table has "
                              f"{', '.join(SCHEMA[head])})", key, source)
        return [(raw[head], parts[1])]
    if head in _ARRAYS and len(parts) == 3:
        pattern, fld = parts[1], parts[2]
        if fld not in _ARRAYS[head] or fld in _FIXED:
            allowed = [f for f in _ARRAYS[head] if f not in _FIXED]
            raise DesignError(f"unknown setting (a {head[:-1]} has {', '.join(allowed)})", key,
                              source)
        hits = [t for t in raw[head] if fnmatch.fnmatchcase(t["name"], pattern)]
        if not hits:
            raise DesignError(f"no {head[:-1]} matches {pattern!r} (defined: "
                              f"{', '.join(t['name'] for t in raw[head])})", key, source)
        return [(t, fld) for t in hits]
    if head == "materials" and len(parts) == 3:
        pattern, fld = parts[1], parts[2]
        if fld not in MATERIAL_SCHEMA or fld == "note":
            raise DesignError("unknown setting (a material has E, nu, rho)", key, source)
        hits = [m for n, m in raw["materials"].items() if fnmatch.fnmatchcase(n, pattern)]
        if not hits:
            raise DesignError(f"no material matches {pattern!r} (defined: "
                              f"{', '.join(raw['materials'])})", key, source)
        return [(m, fld) for m in hits]
    raise DesignError("not a design setting (stiffeners.NAME.FIELD, materials.NAME.FIELD, "
                      "interfaces.NAME.FIELD or skin|mesh|reduction|aero|planform.FIELD)", key,
                      source)


def with_design_settings(design: Design, settings: dict, name: str | None = None) -> Design:
    """A copy of ``design`` with ``settings`` ({key: value}, module docstring) applied and the
    result validated by the schema (a DesignError names the key's field). ``name``: the new
    design's name (default: the base's). An FE export's structure is its files: refused."""
    if design.fe:
        raise DesignError("an FE export's structure is fixed by its files", "design",
                          design.source)
    raw = to_raw(copy.deepcopy(design.to_dict()))
    source = design.source or design.name
    for key, value in settings.items():
        for table, fld in _targets(raw, key, source):
            table[fld] = copy.deepcopy(value)
        try:            # checked key by key, so that an error names the key that caused it
            validate(copy.deepcopy(raw), source)
        except DesignError as e:
            detail = str(e).split(f"{source}: ", 1)[-1]
            raise DesignError(f"{value!r} refused ({detail})", key, source) from None
    if name:
        raw["design"]["name"] = name
    return validate(raw, source)


def polyline_length(points) -> float:
    return float(sum(math.dist(a, b) for a, b in zip(points[:-1], points[1:])))


def close_mass(design: Design, target_kg: float, on: list[str], mass_of) -> Design:
    """The design with one line mass (kg/m) on the stiffeners ``on`` (names or globs) such
    that ``mass_of(design)`` (kg) is ``target_kg``: mass_of is called once, with that line
    mass 0. DesignError (field ``mass_closure``) when the closure needs a negative line mass
    or names no stiffener."""
    names = [s["name"] for s in design.stiffeners
             if any(fnmatch.fnmatchcase(s["name"], p) for p in on)]
    if not names:
        raise DesignError(f"no stiffener matches {on!r}", "mass_closure", design.source)
    keys = {f"stiffeners.{n}.nonstructural_mass": 0.0 for n in names}
    bare = with_design_settings(design, keys)
    m0 = float(mass_of(bare))
    length = sum(polyline_length(s["points"]) for s in bare.stiffeners if s["name"] in names)
    mu = (float(target_kg) - m0) / length
    if mu < 0:
        raise DesignError(f"the wing without line mass on {', '.join(names)} already weighs "
                          f"{1e3 * m0:.4g} g, more than the target {1e3 * target_kg:.4g} g",
                          "mass_closure", design.source)
    return with_design_settings(design, {k: mu for k in keys})
