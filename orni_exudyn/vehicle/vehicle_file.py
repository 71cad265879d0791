"""Vehicle files: the whole ornithopter in one TOML file (wings, fuselage, geometry,
flapping, damping, aerodynamic parameters).

The shipped default is ``fem_models/default.vehicle.toml``; every flight reads its vehicle
from a file (``FlightConfig.vehicle_file``, "" = that default), so the code holds no second
copy of the vehicle. Each key is declared once in :data:`VEHICLE_FILE_SCHEMA` as
``section.key -> (type, default, unit, description, target)``:

- the vehicle settings come from ``vehicle.VEHICLE_SETTINGS`` (settings.Setting);
- the strip-theory parameters from ``aero.mst.MSTParams`` (defaults) with the units and
  descriptions of :data:`MST_KEYS`; the tail's from ``aero.tail.TailParams`` and
  :data:`TAIL_KEYS`;
- ``environment.air_density`` is the one air density of both (``MSTParams.rho`` and
  ``TailParams.rho``); the aspect ratio of the strip theory follows from the main wing's
  planform and is not a vehicle key.

Design paths are relative to the vehicle file. A key the file leaves out takes the declared
default, which is the default vehicle's value (``tests/test_vehicle_file.py`` checks that the
shipped file states every key with exactly that value). Values passed to ``FlightConfig``
(``vehicle=``, ``aero_params=``, ``tail_params=``, ``main_design=``, ``tail_design=``) override
the file's; trims and tethered runs set the tail angle, gravity or flapping amplitude that way.
Bad files raise one :class:`~orni_exudyn.errors.DesignError` line naming the key.

Settings over a file (``--set TABLE.KEY=VALUE``, a study's grid, ``FlightConfig.vehicle_settings``):
:func:`parse_settings` reads and checks them by the same declarations, :func:`load_vehicle`
applies them over the file's table before validating it; the vehicle records them
(``Vehicle.overrides``) and its content hash covers them.
"""
from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from orni_exudyn.errors import DesignError, InputError
from orni_exudyn.aero.mst import MSTParams
from orni_exudyn.aero.tail import TailParams
from orni_exudyn.settings import S, field_settings
from orni_exudyn.vehicle.parameters import VEHICLE_SETTINGS
from orni_exudyn.fem.design import design_dir
from orni_exudyn.fem.design_schema import raise_all, read_toml
from orni_exudyn.fem.design import load_design
from orni_exudyn.settings import markdown_table

DEFAULT_VEHICLE_FILE = "default.vehicle.toml"
VEHICLE_SUFFIX = ".vehicle.toml"

# [mst] / [tail_aero]: every declared field of MSTParams / TailParams except these
NOT_VEHICLE_KEYS = {"mst": ("rho", "aspect_ratio"), "tail_aero": ("rho",)}
# [section] -> VEHICLE_SETTINGS names (file key -> setting)
_VEHICLE_SECTIONS = {
    "fuselage": {"mass": "fuselage_mass", "length": "fuselage_length",
                 "width": "fuselage_width", "height": "fuselage_height",
                 "drag_area": "fuselage_drag_area_m2"},
    "geometry": {"J1": "J1", "J3": "J3"},
    "flapping": {"kappa_mean_deg": "kappa_mean_deg",
                 "kappa_amplitude_deg": "kappa_amplitude_deg", "ramp_time": "ramp_time"},
    "tail": {"tail_angle_deg": "tail_angle_deg", "tail_ramp_time": "tail_ramp_time"},
    "structure": {"structural_damping": "structural_damping",
                  "skin_air_damping_speed": "skin_air_damping_speed"},
    "environment": {"gravity": "gravity"},
}


def _schema() -> dict:
    """"section.key" -> (Setting, target): target (where, name) with where one of vehicle
    (VEHICLE_SETTINGS), air (both densities), aero_params, tail_params; None for [vehicle]."""
    s = {"vehicle.name": (S("", "-", "vehicle name used in outputs (required)"), None),
         "vehicle.description": (S("", "-", "free text"), None),
         "vehicle.main_wing": (S("main_wing", "-", "main-wing design: built-in name, design "
                                 ".toml or FE-export folder (relative to this file)"), None),
         "vehicle.tail_wing": (S("tail_wing", "-", "tail design (as main_wing)"), None)}
    for sec, keys in _VEHICLE_SECTIONS.items():
        for k, name in keys.items():
            s[f"{sec}.{k}"] = (VEHICLE_SETTINGS[name], ("vehicle", name))
    mst = field_settings(MSTParams)
    r = mst["rho"]
    s["environment.air_density"] = (dataclasses.replace(
        r, description="air density of the strip theory and the tail (ISA sea level)"),
        ("air", "rho"))
    for sec, table, where in (("mst", mst, "aero_params"),
                              ("tail_aero", field_settings(TailParams), "tail_params")):
        for k, st in table.items():
            if k not in NOT_VEHICLE_KEYS[sec]:
                s[f"{sec}.{k}"] = (st, (where, k))
    return s


VEHICLE_FILE_SCHEMA = _schema()


@dataclass
class Vehicle:
    """A validated vehicle file (plain data)."""

    name: str
    source: str
    description: str
    main_wing: str            # built-in name or absolute path
    tail_wing: str
    settings: dict            # VEHICLE_SETTINGS names -> values (all of them)
    aero_params: dict         # MSTParams overrides (rho included)
    tail_params: dict         # TailParams overrides (rho included)
    overrides: dict = field(default_factory=dict)   # TABLE.KEY -> value applied over the file

    def to_dict(self) -> dict:
        return {"name": self.name, "settings": copy.deepcopy(self.settings),
                "aero_params": dict(self.aero_params), "tail_params": dict(self.tail_params)}

    def content_hash(self) -> str:
        """sha256 of the resolved content and of the two designs' content hashes (not of the
        file text, its path or the vehicle's name): the same vehicle anywhere has the same
        hash."""
        d = self.to_dict()
        d.pop("name")   # a label: the same vehicle under another name is the same vehicle
        d["designs"] = [load_design(self.main_wing).content_hash(),
                        load_design(self.tail_wing).content_hash()]
        blob = json.dumps(d, sort_keys=True, separators=(",", ":"), default=list)
        return hashlib.sha256(blob.encode()).hexdigest()

    def record(self) -> dict:
        out = {"name": self.name, "source": self.source, "content_hash": self.content_hash()}
        if self.overrides:
            out["settings"] = dict(self.overrides)
        return out

    def resolved(self) -> dict:
        """Every key of the schema with its value (``vehicle show``)."""
        out = {"vehicle": {"name": self.name, "description": self.description,
                           "main_wing": self.main_wing, "tail_wing": self.tail_wing}}
        for key, (_st, target) in VEHICLE_FILE_SCHEMA.items():
            sec, k = key.split(".")
            if target is None:
                continue
            where, name = target
            v = (self.settings[name] if where == "vehicle" else
                 self.aero_params["rho"] if where == "air" else
                 getattr(self, where)[name])
            out.setdefault(sec, {})[k] = list(v) if isinstance(v, tuple) else v
        return out


def default_vehicle_path() -> Path:
    return design_dir() / DEFAULT_VEHICLE_FILE


_CACHE: dict = {}


def load_vehicle(path: str | Path | None = None, settings=None) -> Vehicle:
    """Load and validate a vehicle file (None or "": the shipped default), with ``settings``
    (TABLE.KEY=VALUE strings or a dict, :func:`parse_settings`) over the file's values."""
    p = Path(path) if path else default_vehicle_path()
    if not p.is_file():
        raise DesignError(f"file not found: {p}", "vehicle", None)
    over = parse_settings(settings)
    try:
        st = p.stat()
        key = (str(p.resolve()), st.st_mtime_ns, st.st_size,
               json.dumps(over, sort_keys=True, default=list))
    except OSError as e:
        raise DesignError(f"cannot read {p}: {e}", "vehicle") from None
    if key in _CACHE:
        return copy.deepcopy(_CACHE[key])
    src = key[0]   # the absolute path: results record where the vehicle came from
    v = validate_vehicle(apply_settings(read_toml(p, src, None), over), src, p.parent)
    v.overrides = over
    _CACHE[key] = copy.deepcopy(v)
    return v


#: the vehicle keys that name a design (a relative path in a setting is relative to the folder
#: where it was given, the current one for ``--set``)
DESIGN_KEYS = ("vehicle.main_wing", "vehicle.tail_wing")


def _setting_value(text: str, st):
    """VALUE of TABLE.KEY=VALUE as a TOML value (0.5, true, [0.03, 0, 0.015], "text"); a bare
    word is text."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        if st.kind == "str":
            return text
        raise InputError(f"cannot read {text!r} as a value (a number, true/false, a list "
                         "such as [0.03, 0, 0.015] or a quoted text)", None) from None


def parse_settings(items=None, base: str | Path | None = None,
                   where: str = "--set {key}") -> dict:
    """Vehicle settings by their file keys, checked by the declarations of
    :data:`VEHICLE_FILE_SCHEMA`: ``items`` a dict {"mst.eta_s": 0.0, ...} or a list of
    "TABLE.KEY=VALUE" strings (VALUE in TOML: ``geometry.J1=[0.03,0,0.015]``). Returns
    {TABLE.KEY: value} (vectors as lists; design paths relative to ``base``, default the current
    folder, made absolute). A bad key or value raises one InputError whose field is ``where``
    with the key (``--set fuselage.drag_area``)."""
    if not items:
        return {}
    if isinstance(items, (str, bytes)):
        items = [items]
    if isinstance(items, dict):
        pairs = list(items.items())
    else:
        pairs = []
        for it in items:
            if not isinstance(it, str) or "=" not in it:
                raise InputError(f"expected TABLE.KEY=VALUE (e.g. mst.eta_s=0), got {it!r}",
                                 where.format(key="").strip())
            k, text = it.split("=", 1)
            pairs.append((k.strip(), text.strip()))
    out = {}
    for k, v in pairs:
        name = where.format(key=k)
        if not isinstance(k, str) or k not in VEHICLE_FILE_SCHEMA:
            sec = str(k).split(".")[0]
            keys = [q for q in VEHICLE_FILE_SCHEMA if q.startswith(sec + ".")]
            hint = (f"keys of [{sec}]: {', '.join(q.split('.')[1] for q in keys)}" if keys else
                    "tables: " + ", ".join(sorted({q.split('.')[0] for q in VEHICLE_FILE_SCHEMA})))
            raise InputError(f"unknown vehicle setting ({hint}; `orni-exudyn vehicle show` "
                             "lists them)", name)
        st = VEHICLE_FILE_SCHEMA[k][0]
        try:
            val = st.coerce(_setting_value(v, st) if isinstance(v, str) and not isinstance(
                items, dict) else v, name)
        except InputError as e:
            raise e.renamed(name) from None
        if k in DESIGN_KEYS:
            cand = Path(base or Path.cwd()) / val
            val = str(cand.resolve()) if (cand.is_file() or cand.is_dir()) else val
            try:
                load_design(val)
            except DesignError as e:
                raise InputError(str(e), name) from None
        out[k] = list(val) if isinstance(val, tuple) else val
    return out


def apply_settings(raw: dict, settings: dict) -> dict:
    """A copy of a vehicle file's table with ``settings`` (TABLE.KEY -> value) set."""
    raw = copy.deepcopy(raw)
    for k, v in settings.items():
        sec, key = k.split(".", 1)
        tab = raw.setdefault(sec, {})
        if isinstance(tab, dict):
            tab[key] = v
    return raw


def validate_vehicle(raw: dict, source: str, base: Path) -> Vehicle:
    sections = sorted({k.split(".")[0] for k in VEHICLE_FILE_SCHEMA})
    vals, bad = {}, []   # every error of the file, reported at once
    for sec, table in raw.items():
        if sec not in sections:
            bad.append((sec, f"unknown section (allowed: {', '.join(sections)})"))
            continue
        if not isinstance(table, dict):
            bad.append((sec, "must be a table"))
            continue
        for k, v in table.items():
            key = f"{sec}.{k}"
            if key not in VEHICLE_FILE_SCHEMA:
                allowed = [q.split(".")[1] for q in VEHICLE_FILE_SCHEMA if q.startswith(sec + ".")]
                bad.append((key, f"unknown key (allowed: {', '.join(allowed)})"))
                continue
            st = VEHICLE_FILE_SCHEMA[key][0]
            try:
                vals[key] = st.coerce(v, key)
            except InputError as e:
                bad.append((key, e.message))
    if not bad and not vals.get("vehicle.name", "").strip():
        bad.append(("vehicle.name", "missing required value (vehicle name)"))
    raise_all(bad, source)
    get = lambda k: vals.get(k, VEHICLE_FILE_SCHEMA[k][0].default)  # noqa: E731
    settings, aero, tail = {}, {}, {}
    for key, (_st, target) in VEHICLE_FILE_SCHEMA.items():
        if target is None:
            continue
        where, name = target
        v = get(key)
        if where == "air":
            aero["rho"] = tail["rho"] = v
        else:
            {"vehicle": settings, "aero_params": aero, "tail_params": tail}[where][name] = v
    designs = {}
    for k in ("main_wing", "tail_wing"):
        s = get(f"vehicle.{k}")
        cand = base / s
        name = str(cand.resolve()) if (cand.is_file() or cand.is_dir()) else s
        try:
            load_design(name)
        except DesignError as e:
            raise DesignError(str(e), f"vehicle.{k}", source) from None
        designs[k] = name
    return Vehicle(name=vals["vehicle.name"], source=source,
                   description=get("vehicle.description"), main_wing=designs["main_wing"],
                   tail_wing=designs["tail_wing"], settings=settings, aero_params=aero,
                   tail_params=tail)


def settings_table_markdown() -> str:
    """The schema as a Markdown table (docs/USER_GUIDE.md#vehicle-file)."""
    return markdown_table({k: st for k, (st, _t) in VEHICLE_FILE_SCHEMA.items()})


def write_vehicle_file(path, name: str = "default", description: str = "") -> Path:
    """Write a vehicle file with every key at its declared default (the default vehicle)."""
    lines = ["# orni-exudyn vehicle file (schema: orni_exudyn/vehicle/vehicle_file.py; docs/USER_GUIDE.md#vehicle-file).",
             "# Lengths m, masses kg, angles deg unless the key says rad; design paths relative",
             "# to this file.", ""]
    cur = None
    for key, (st, _t) in VEHICLE_FILE_SCHEMA.items():
        d, unit, desc = st.default, st.unit, st.description
        sec, k = key.split(".")
        if sec != cur:
            lines += ([""] if cur else []) + [f"[{sec}]"]
            cur = sec
        if key == "vehicle.name":
            d = name
        if key == "vehicle.description":
            d = description
        val = json.dumps(list(d) if isinstance(d, tuple) else d)
        lines.append(f"{k} = {val}".ljust(34) + f"  # {unit}: {desc}"[:400])
    p = Path(path)
    p.write_text("\n".join(lines) + "\n")
    return p
