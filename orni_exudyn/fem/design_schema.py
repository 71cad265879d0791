"""Wing design files: the schema and the validated design (plain data).

A design is one TOML file in ``fem_models/`` (or anywhere, given by path). Every setting is
declared once below with its type, default and description (SHARPy-style); unknown keys,
wrong types and non-physical values raise :class:`~orni_exudyn.errors.DesignError` naming the
field. The code reads nothing else to build a wing. Loading by name or path, and FE exports,
are in ``design.py``.

Coordinates are in the *wing reference frame* (AXES.md): x_W forward (along the flapping
axis), y_W spanwise outward (for a ``symmetric`` planform: to the left), z_W normal, units m.
"""
from __future__ import annotations

import copy
import hashlib
import json
import math
import tomllib
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from orni_exudyn.errors import DesignError
from orni_exudyn.settings import S, Setting, SettingError
from orni_exudyn.fem.planform import Planform

REQUIRED = object()

PLANFORM_FAMILIES = ("quarter_ellipse", "rectangle", "triangle")
SECTION_SHAPES = ("rod", "strip")


#: largest mesh a design may ask for (nodes; a dense Craig-Bampton of 6 DOF per node)
MAX_MESH_NODES = 50_000

_POS = {"lo": 0, "lo_open": True}
_NONNEG = {"lo": 0}

# section: key: Setting (settings.py; default REQUIRED = must be given, None = optional)
SCHEMA: dict[str, dict[str, Setting]] = {
    "design": {
        "name": S(REQUIRED, "-", "design name used in outputs and caches", kind="str"),
        "description": S("", "-", "free text"),
        "role": S("wing", "-", "informative: main_wing, tail_wing or wing",
                  choices=("main_wing", "tail_wing", "wing")),
        "notes": S([], "-", "list of strings: documented modelling choices", kind="list"),
    },
    "planform": {
        "family": S(REQUIRED, "-", "planform family", kind="str", choices=PLANFORM_FAMILIES),
        "span": S(REQUIRED, "m", "root-to-tip length; for a symmetric planform the full "
                  "tip-to-tip span", kind="float", **_POS),
        "root_chord": S(REQUIRED, "m", "chord at the root / centreline", kind="float", **_POS),
        "symmetric": S(False, "-", "true: planform mirrored about y=0 (tail wing); false: y from "
                       "0 to span"),
        "straight_edge": S("leading", "-", "which edge is straight (x = 0 line for 'leading', "
                           "x = -root_chord for 'trailing')", choices=("leading", "trailing")),
    },
    "skin": {
        "material": S(REQUIRED, "-", "material name", kind="str"),
        "thickness": S(REQUIRED, "m", "skin thickness", kind="float", **_POS),
        "nonstructural_mass": S(0.0, "kg/m^2", "areal mass without stiffness: seams, glue, film",
                                **_NONNEG),
        "drill_factor": S(1e-3, "-", "drilling-stabilisation factor of the shell", **_POS),
    },
    "mesh": {
        "size": S(REQUIRED, "m", "target element edge length", kind="float", **_POS),
    },
    "reduction": {
        "n_modes": S(REQUIRED, "-", "fixed-interface normal modes kept", kind="int", lo=1),
        "inertial_shapes": S(0, "-", "static-correction shapes of the inertial load fields of "
                             "the interface's rigid motion (6 accelerations, 6 centrifugal "
                             "fields; fem/reduction.py), appended after the normal modes",
                             kind="int", lo=0, hi=12),
        "strip_shapes": S(0, "-", "static-correction shapes of the strip load patterns (unit "
                          "forces at every strip's load nodes, SVD-compressed; main wings "
                          "only), appended after the inertial shapes", kind="int", lo=0,
                          hi=60),
        "interfaces": S([], "-", "interface sets clamped together as one rigid interface "
                        "(default: all)", kind="list"),
    },
    "aero": {
        "n_strips": S(27, "-", "number of equal aerodynamic strips", lo=1, hi=200),
        "elastic_axis": S([], "-", "stiffener names forming the elastic axis", kind="list"),
    },
}

MATERIAL_SCHEMA = {
    "E": S(REQUIRED, "Pa", "Young's modulus", kind="float", **_POS),
    "nu": S(REQUIRED, "-", "Poisson ratio", kind="float", lo=-1, hi=0.5, lo_open=True,
            hi_open=True),
    "rho": S(REQUIRED, "kg/m^3", "mass density", kind="float", **_POS),
    "note": S("", "-", "source of the values"),
}

STIFFENER_SCHEMA = {
    "name": S(REQUIRED, "-", "stiffener name (e.g. LE1)", kind="str"),
    "material": S(REQUIRED, "-", "material name", kind="str"),
    "section": S(REQUIRED, "-", "section shape", kind="str", choices=SECTION_SHAPES),
    "thickness": S(REQUIRED, "m", "rod: diameter; strip: dimension normal to the wing",
                   kind="float", **_POS),
    "width": S(None, "m", "strip: in-plane width", kind="float", **_POS),
    "points": S(REQUIRED, "m", "polyline [[x, y], ...] in the wing reference frame",
                kind="list"),
    "nonstructural_mass": S(0.0, "kg/m", "line mass without stiffness: sleeve, glue, fittings",
                            **_NONNEG),
}

INTERFACE_SCHEMA = {
    "name": S(REQUIRED, "-", "interface name (J1, J2, J3)", kind="str"),
    "point": S(None, "m", "[x, y]: nodes within 'radius' of this point", kind="list"),
    "radius": S(None, "m", "selection radius around 'point'", kind="float", **_POS),
    "segment": S(None, "m", "[[x, y], [x, y]]: nodes within 'tolerance' of the segment",
                 kind="list"),
    "tolerance": S(None, "m", "selection distance from 'segment'", kind="float", **_POS),
}

CALIBRATION_SCHEMA = {
    "field": S(REQUIRED, "-", "dotted path of the calibrated value", kind="str"),
    "target": S(REQUIRED, "-", "what it is chosen to hit", kind="str"),
    "note": S("", "-", "how it was chosen"),
}


def read_toml(path, source: str | None = None, field: str | None = "design") -> dict:
    """A TOML file as a dict; DesignError (naming ``field`` / ``source``) when it cannot be
    read or parsed."""
    try:
        text = open(path, encoding="utf-8").read()
    except (OSError, UnicodeDecodeError) as e:
        raise DesignError(f"cannot read {path}: {e}", field, source) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise DesignError(f"malformed TOML: {e}", None, source or str(path)) from None


def raise_all(errors: list, source: str) -> None:
    """One DesignError for every (field, message) of ``errors`` (none: nothing): the first's
    field, the others listed in its message (a file's errors reported at once)."""
    if not errors:
        return
    (f0, m0), rest = errors[0], errors[1:]
    more = "".join(f"; field '{f}': {m}" for f, m in rest)
    e = DesignError(m0 + (f" (and {len(rest)} more{more})" if rest else ""), f0, source)
    e.pairs = list(errors)
    raise e


def check_section(table: dict, schema: dict, path: str, source: str) -> dict:
    """The table's values checked against ``schema`` (key -> Setting), defaults filled in;
    DesignError naming ``path.key`` with the allowed range (every bad key of the table)."""
    if not isinstance(table, dict):
        raise DesignError("must be a table", path, source)
    out, bad = {}, []
    for key in table:
        if key not in schema:
            bad.append((f"{path}.{key}", f"unknown key (allowed: {', '.join(schema)})"))
    for key, st in schema.items():
        fpath = f"{path}.{key}"
        if key not in table:
            if st.default is REQUIRED:
                bad.append((fpath, f"missing required value ({st.description})"))
                continue
            out[key] = copy.deepcopy(st.default)
            continue
        v = table[key]
        if st.kind in ("float", "int") and (isinstance(v, bool) or not isinstance(v, (int, float))):
            bad.append((fpath, f"expected {st.kind}, got {type(v).__name__} {v!r}"))
            continue
        try:
            out[key] = st.coerce(v, fpath)
        except SettingError as e:
            bad.append((fpath, e.message))
    raise_all(bad, source)
    return out


def _point2(v, fpath, source):
    if (not isinstance(v, list) or len(v) != 2
            or not all(isinstance(c, (int, float)) and not isinstance(c, bool)
                       and math.isfinite(c) for c in v)):
        raise DesignError(f"expected [x, y] of two finite numbers, got {v!r}", fpath, source)
    return [float(v[0]), float(v[1])]


@dataclass
class Design:
    """A validated wing design (plain data; see SCHEMA for the meaning of every value)."""

    source: str
    design: dict
    planform: dict
    materials: dict[str, dict]
    skin: dict
    stiffeners: list[dict]
    interfaces: list[dict]
    mesh: dict
    reduction: dict
    aero: dict
    calibrations: list[dict] = field(default_factory=list)
    # an FE export (fem/exchange.py): its [fe] table, the sets and the files' sha256; the
    # structure comes from those files, not from materials/skin/stiffeners/mesh
    fe: dict = field(default_factory=dict)

    @property
    def name(self) -> str:
        return self.design["name"]

    def to_dict(self) -> dict:
        d = {k: copy.deepcopy(getattr(self, k)) for k in (
            "design", "planform", "materials", "skin", "stiffeners", "interfaces", "mesh",
            "reduction", "aero", "calibrations")}
        if self.fe:   # only then: the built-in designs' content hashes stay as they were
            d["fe"] = copy.deepcopy(self.fe)
        return d

    def content_hash(self) -> str:
        """sha256 of the canonical JSON of the validated content (not of the file text)."""
        blob = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(blob.encode()).hexdigest()

    def with_overrides(self, **sections) -> "Design":
        """A copy with some section values replaced, e.g. ``reduction={'n_modes': 10}``."""
        if self.fe:   # an FE export: only the design/planform/reduction/aero tables
            out = copy.copy(self)
            for sec, vals in sections.items():
                if sec not in ("design", "planform", "reduction", "aero"):
                    raise DesignError("an FE export's structure is fixed by its files", sec,
                                      self.source)
                setattr(out, sec, {**getattr(self, sec), **vals})
            return out
        d = self.to_dict()
        for sec, vals in sections.items():
            d[sec].update(vals)
        return validate(to_raw(d), self.source)


def to_raw(d: dict) -> dict:
    raw = {k: d[k] for k in ("design", "planform", "skin", "mesh", "reduction", "aero")}
    raw["materials"] = d["materials"]
    raw["stiffeners"] = [{k: v for k, v in s.items() if v is not None} for s in d["stiffeners"]]
    raw["interfaces"] = [{k: v for k, v in s.items() if v is not None} for s in d["interfaces"]]
    raw["calibrations"] = d["calibrations"]
    return raw


TOP_KEYS = ("design", "planform", "materials", "skin", "stiffeners", "interfaces", "mesh",
            "reduction", "aero", "calibrations")


def _validate_sections(raw: dict, source: str) -> dict[str, dict]:
    """The top-level keys checked (unknown / missing sections) and every SCHEMA table checked,
    defaults filled in: section name -> table."""
    for key in raw:
        if key not in TOP_KEYS:
            raise DesignError(f"unknown section (allowed: {', '.join(TOP_KEYS)})", key, source)
    for key in ("design", "planform", "materials", "skin", "mesh", "reduction", "interfaces"):
        if key not in raw:
            raise DesignError("missing required section", key, source)
    out, bad = {}, []
    for name in SCHEMA:   # every section checked before one error names them all
        try:
            out[name] = check_section(raw.get(name, {}), SCHEMA[name], name, source)
        except DesignError as e:
            bad += e.pairs
    raise_all(bad, source)
    return out


def _validate_materials(raw_materials, source: str) -> dict[str, dict]:
    """The [materials.NAME] tables checked: name -> material."""
    materials = {}
    if not isinstance(raw_materials, dict) or not raw_materials:
        raise DesignError("needs at least one material table", "materials", source)
    for mname, mt in raw_materials.items():
        materials[mname] = check_section(mt, MATERIAL_SCHEMA, f"materials.{mname}", source)
    return materials


def _check_material(name: str, materials: dict, fpath: str, source: str) -> None:
    if name not in materials:
        raise DesignError(f"unknown material {name!r} (defined: {', '.join(materials)})",
                          fpath, source)


def _check_stiffener(s: dict, p: str, materials: dict, source: str) -> None:
    """One checked [[stiffeners]] table ``s`` (field prefix ``p``): its material, section
    and polyline; the points become [x, y] floats."""
    _check_material(s["material"], materials, p + ".material", source)
    if s["section"] == "strip" and s["width"] is None:
        raise DesignError("a strip section needs 'width'", p + ".width", source)
    if s["section"] == "rod" and s["width"] is not None:
        raise DesignError("a rod section takes no 'width' (thickness = diameter)",
                          p + ".width", source)
    if len(s["points"]) < 2:
        raise DesignError("a polyline needs at least two points", p + ".points", source)
    s["points"] = [_point2(q, f"{p}.points[{j}]", source) for j, q in enumerate(s["points"])]


def _named_tables(raw: list, schema: dict, section: str, what: str, source: str,
                  check) -> list[dict]:
    """An array of tables ``[[section]]`` checked against ``schema``, names unique, then each
    by ``check(table, field_prefix)``."""
    out, names = [], set()
    for i, t in enumerate(raw):
        s = check_section(t, schema, f"{section}[{i}]", source)
        p = f"{section}.{s['name']}"
        if s["name"] in names:
            raise DesignError(f"duplicate {what} name", p + ".name", source)
        names.add(s["name"])
        check(s, p)
        out.append(s)
    return out


def _validate_stiffeners(raw_st, materials: dict, source: str) -> list[dict]:
    """The [[stiffeners]] tables checked, names unique."""
    if not isinstance(raw_st, list):
        raise DesignError("must be an array of tables [[stiffeners]]", "stiffeners", source)
    return _named_tables(raw_st, STIFFENER_SCHEMA, "stiffeners", "stiffener", source,
                         lambda s, p: _check_stiffener(s, p, materials, source))


def _check_interface(s: dict, p: str, source: str) -> None:
    """One checked [[interfaces]] table ``s`` (field prefix ``p``): exactly one of point +
    radius or segment + tolerance; the coordinates become [x, y] floats."""
    if (s["point"] is None) == (s["segment"] is None):
        raise DesignError("give exactly one of 'point' (+ radius) or 'segment' (+ tolerance)",
                          p, source)
    if s["point"] is not None:
        s["point"] = _point2(s["point"], p + ".point", source)
        if s["radius"] is None:
            raise DesignError("'point' needs 'radius'", p + ".radius", source)
    else:
        seg = s["segment"]
        if not isinstance(seg, list) or len(seg) != 2:
            raise DesignError("expected [[x, y], [x, y]]", p + ".segment", source)
        s["segment"] = [_point2(q, f"{p}.segment[{j}]", source) for j, q in enumerate(seg)]
        if s["tolerance"] is None:
            raise DesignError("'segment' needs 'tolerance'", p + ".tolerance", source)


def _validate_interfaces(raw_if, source: str) -> list[dict]:
    """The [[interfaces]] tables checked (at least one), names unique."""
    if not isinstance(raw_if, list) or not raw_if:
        raise DesignError("needs at least one [[interfaces]] table", "interfaces", source)
    interfaces = _named_tables(raw_if, INTERFACE_SCHEMA, "interfaces", "interface", source,
                               lambda s, p: _check_interface(s, p, source))
    return interfaces


def _validate_references(sec: dict, stiffeners: list, interfaces: list, source: str) -> None:
    """reduction.interfaces (default: all) and aero.elastic_axis name defined interfaces /
    stiffeners; fills in the reduction default."""
    names = {s["name"] for s in stiffeners}
    inames = {s["name"] for s in interfaces}
    red = sec["reduction"]
    if not red["interfaces"]:
        red["interfaces"] = [s["name"] for s in interfaces]
    for n in red["interfaces"]:
        if n not in inames:
            raise DesignError(f"unknown interface {n!r} (defined: {', '.join(sorted(inames))})",
                              "reduction.interfaces", source)
    for n in sec["aero"]["elastic_axis"]:
        if n not in names:
            raise DesignError(f"unknown stiffener {n!r}", "aero.elastic_axis", source)


def _validate_geometry(d: Design, pf, source: str) -> None:
    """The checks that need the planform ``pf``: the mesh's node count, and the stiffeners'
    and interfaces' geometry (length, inside the planform)."""
    # node count of the mesh before building it: about one node per sqrt(3)/2 size^2 of area
    n_est = pf.area() / (0.866 * d.mesh["size"] ** 2)
    if n_est > MAX_MESH_NODES:
        raise DesignError(f"a {d.mesh['size']:g} m mesh of this {pf.area():.3g} m^2 planform "
                          f"has about {n_est:.2g} nodes (at most {MAX_MESH_NODES}; the "
                          "default wing: 958)", "mesh.size", source)
    for s in d.stiffeners:
        pts = np.asarray(s["points"], float)
        if float(np.hypot(*np.diff(pts, axis=0).T).sum()) <= 1e-9:
            raise DesignError("the stiffener has zero length", f"stiffeners.{s['name']}.points",
                              source)
    for s in d.stiffeners:
        for j, (x, y) in enumerate(s["points"]):
            if not pf.contains(x, y, tol=1e-6):
                raise DesignError(f"point ({x:g}, {y:g}) lies outside the planform",
                                  f"stiffeners.{s['name']}.points[{j}]", source)
    for it in d.interfaces:
        pts = [it["point"]] if it["point"] is not None else it["segment"]
        for x, y in pts:
            if not pf.contains(x, y, tol=max(it["radius"] or 0, it["tolerance"] or 0)):
                raise DesignError(f"({x:g}, {y:g}) lies outside the planform",
                                  f"interfaces.{it['name']}", source)


def validate(raw: dict, source: str = "<design>") -> Design:
    """Validate a raw (parsed TOML) design; raise DesignError naming the field."""
    sec = _validate_sections(raw, source)
    materials = _validate_materials(raw["materials"], source)
    _check_material(sec["skin"]["material"], materials, "skin.material", source)
    stiffeners = _validate_stiffeners(raw.get("stiffeners", []), materials, source)
    interfaces = _validate_interfaces(raw["interfaces"], source)
    _validate_references(sec, stiffeners, interfaces, source)
    calibrations = [check_section(c, CALIBRATION_SCHEMA, f"calibrations[{i}]", source)
                    for i, c in enumerate(raw.get("calibrations", []))]

    d = Design(source=source, design=sec["design"], planform=sec["planform"],
               materials=materials, skin=sec["skin"], stiffeners=stiffeners,
               interfaces=interfaces, mesh=sec["mesh"], reduction=sec["reduction"],
               aero=sec["aero"], calibrations=calibrations)
    # geometric checks need the planform
    pf = Planform.from_design(d)
    if not d.design["name"].strip():
        raise DesignError("must not be empty", "design.name", source)
    _validate_geometry(d, pf, source)
    for c in calibrations:
        resolve_field(d, c["field"], source)
    return d


def resolve_field(d: Design, dotted: str, source: str):
    """Return the value at a dotted path like 'skin.nonstructural_mass' or
    'stiffeners.STIF1.width'; raise DesignError if it does not exist."""
    parts = dotted.split(".")
    obj: Any = d.to_dict()
    try:
        for p in parts:
            if isinstance(obj, list):
                obj = next(s for s in obj if s.get("name") == p)
            else:
                obj = obj[p]
    except (KeyError, StopIteration, TypeError):
        raise DesignError(f"calibrated field {dotted!r} does not exist", "calibrations.field",
                          source) from None
    return obj


