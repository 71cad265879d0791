"""One way to declare a setting: type, default, unit, bounds or choices, description.

Every settings table of the package (vehicle, launch, trim, shooting, flight, strip theory,
tail) is a dict ``name -> Setting``, or a dataclass whose fields carry a Setting
(:func:`declared`). The checks state the allowed range in their message; the tables in the
README and ``docs/SETTINGS.md`` are generated from the declarations (:func:`markdown_table`),
and ``tests/test_settings.py`` checks that every setting has a unit and a description.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from orni_exudyn.errors import InputError


class SettingError(InputError, ValueError):
    """A value outside its declared range (an InputError naming the setting; a ValueError
    for the numerical kernels' callers)."""


@dataclass(frozen=True)
class Setting:
    default: Any
    unit: str
    description: str
    lo: float | None = None          # lower bound (inclusive unless lo_open)
    hi: float | None = None          # upper bound (inclusive unless hi_open)
    lo_open: bool = False
    hi_open: bool = False
    choices: tuple | None = None     # allowed values of a str setting
    kind: str = "float"              # float | int | bool | str | vec3 | dict | list
    finite: bool = True              # float: refuse inf (False: inf allowed, e.g. AR = inf)
    nonzero: bool = False
    test: Any = None                 # an extra check (callable), stated by ``rule``
    rule: str = ""

    # ---------------------------------------------------------------- the rule in words
    def allowed(self) -> str:
        if self.rule:
            return self.rule
        if self.choices is not None:
            return "one of " + ", ".join(map(str, self.choices))
        if self.kind == "bool":
            return "true or false"
        if self.kind in ("str", "dict", "list"):
            return {"str": "text", "dict": "a table", "list": "a list"}[self.kind]
        lo = None if self.lo is None else f"{self.lo:g} {'<' if self.lo_open else '<='} "
        hi = None if self.hi is None else f" {'<' if self.hi_open else '<='} {self.hi:g}"
        if lo and hi:
            s = f"{lo}value{hi}"
        elif lo:
            s = f"value {'>' if self.lo_open else '>='} {self.lo:g}"
        elif hi:
            s = f"value{hi}"
        else:
            s = "value"
        if self.kind == "int":
            s += ", an integer"
        if self.nonzero:
            s += ", not 0"
        if self.kind == "vec3":
            s = "3 finite numbers"
        return s if s != "value" else ("a finite number" if self.finite else "a number")

    def coerce(self, v, name: str):
        """``v`` as the setting's type, or SettingError naming ``name`` with the rule."""
        k = self.kind
        unit = "" if self.unit in ("-", "1", "") else f" {self.unit}"
        if k == "bool":
            if not isinstance(v, bool):
                raise SettingError(f"expected true or false, got {v!r}", name)
            return v
        if k == "str":
            if not isinstance(v, str) or (self.choices is not None and v not in self.choices):
                raise SettingError(f"{v!r} is not allowed ({self.allowed()})", name)
            if self.test is not None and not self.test(v):
                raise SettingError(f"{v!r} is not allowed ({self.allowed()})", name)
            return v
        if k in ("dict", "list"):
            if not isinstance(v, dict if k == "dict" else (list, tuple)):
                raise SettingError(f"expected a {k}, got {v!r}", name)
            if self.test is not None and not self.test(v):
                raise SettingError(f"{v!r} is not allowed ({self.allowed()})", name)
            return v
        if k == "vec3":
            if isinstance(v, (str, bytes, dict)):
                raise SettingError(f"expected 3 numbers, got {v!r}", name)
            try:
                t = tuple(float(c) for c in v)
            except (TypeError, ValueError):
                raise SettingError(f"expected 3 numbers, got {v!r}", name) from None
            if len(t) != 3 or not all(math.isfinite(c) for c in t):
                raise SettingError(f"expected 3 finite numbers, got {v!r}", name)
            return t
        if isinstance(v, bool) or not isinstance(v, (int, float)) and not hasattr(v, "__float__"):
            raise SettingError(f"expected a number, got {v!r} ({self.allowed()}{unit})", name)
        x = float(v)
        bad = math.isnan(x) or (self.finite and not math.isfinite(x))
        bad = bad or (self.lo is not None and (x < self.lo or (self.lo_open and x == self.lo)))
        bad = bad or (self.hi is not None and (x > self.hi or (self.hi_open and x == self.hi)))
        bad = bad or (k == "int" and x != int(x)) or (self.nonzero and x == 0)
        bad = bad or (self.test is not None and not self.test(x))
        if bad:
            raise SettingError(f"{v!r}{unit} is out of range (allowed: {self.allowed()}{unit})",
                               name)
        return int(x) if k == "int" else x


def S(default, unit: str, description: str, **rule) -> Setting:
    """Shorthand: ``S(0.5, "N", "hand-launch force", lo=0)``; the kind follows the default
    (bool, int, str, a 3-tuple) unless given."""
    if "kind" not in rule:
        rule["kind"] = ("bool" if isinstance(default, bool) else
                        "int" if isinstance(default, int) else
                        "str" if isinstance(default, str) else
                        "vec3" if isinstance(default, tuple) else "float")
    return Setting(default, unit, description, **rule)


def declared(setting: Setting):
    """A dataclass field whose default and metadata come from ``setting``."""
    if setting.kind == "dict":
        return dataclasses.field(default_factory=dict, metadata={"setting": setting})
    return dataclasses.field(default=setting.default, metadata={"setting": setting})


def field_settings(cls) -> dict:
    """name -> Setting of a dataclass whose fields are :func:`declared`."""
    return {f.name: f.metadata["setting"] for f in dataclasses.fields(cls)
            if "setting" in f.metadata}


def check_fields(obj, prefix: str = "") -> None:
    """Check every declared field of a dataclass instance (SettingError naming prefix.name)."""
    for name, s in field_settings(type(obj)).items():
        s.coerce(getattr(obj, name), f"{prefix}{name}")


def check_table(values: dict, table: dict) -> dict:
    """Merge ``values`` over the defaults of ``table``; unknown names and values outside their
    range raise InputError / SettingError naming the setting and the allowed range."""
    out = {k: s.default for k, s in table.items()}
    for k, v in values.items():
        if k not in table:
            raise InputError(f"unknown setting (allowed: {', '.join(table)})", k)
        out[k] = table[k].coerce(v, k)
    return out


def markdown_table(table: dict, prefix: str = "") -> str:
    """| setting | default | unit | allowed | description | rows of a table of Settings."""
    import json

    rows = ["| setting | default | unit | allowed | description |", "|---|---|---|---|---|"]
    for k, s in table.items():
        d = s.default
        dv = ("required" if type(d) is object else
              json.dumps(list(d) if isinstance(d, tuple) else d, default=str))
        cells = (f"`{prefix}{k}`", dv, s.unit, s.allowed(), s.description)
        rows.append("| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |")
    return "\n".join(rows)
