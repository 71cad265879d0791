"""What every command of the CLI shares: the one-line parser, the option helpers whose help
comes from the declarations, the design and launch options, the exit status."""
from __future__ import annotations

import argparse
import difflib
import os
import re
import sys

from orni_exudyn.errors import InputError


class Parser(argparse.ArgumentParser):
    """argparse's parser with one-line errors, every --help showing the defaults, negative
    numbers in scientific notation as values, and an unknown option named before anything
    else (argparse reports a missing required option first: "--frequncy 12" said that
    --frequency is required)."""

    #: a command's parser names an unknown option; the top-level parser (which sees the
    #: command's options too) does not
    names_unknown = True

    def __init__(self, *a, **kw):
        kw.setdefault("formatter_class", Help)
        self.option_names: set = set()   # before argparse adds --help
        super().__init__(*a, **kw)
        # a value like -1e9 or -.5e-3 is a negative number, not an option (argparse's own
        # pattern knows -1 and -1.5 only: "--launch-force -1e9" said "expected one argument")
        self._negative_number_matcher = re.compile(
            r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|infinity|nan)$", re.IGNORECASE)

    def add_argument(self, *names, **kw):
        self.option_names.update(n for n in names if n.startswith("--"))
        return super().add_argument(*names, **kw)

    def parse_known_args(self, args=None, namespace=None):
        if self.names_unknown:
            for tok in (sys.argv[1:] if args is None else args):
                if tok == "--":
                    break
                name = tok.split("=", 1)[0]
                if name.startswith("--") and not any(o.startswith(name)
                                                     for o in self.option_names):
                    near = difflib.get_close_matches(name, sorted(self.option_names), 1, 0.75)
                    raise InputError(f"unknown option {name!r}"
                                     + (f" (did you mean {near[0]}?)" if near else ""))
        return super().parse_known_args(args, namespace)

    def error(self, message):  # one line, exit 2 (argparse default prints usage too)
        raise InputError(message)


#: the hand-launch options: CLI option -> vehicle.LAUNCH_SETTINGS name (help from the declaration)
LAUNCH_OPTIONS = {"--launch-force": "launch_force", "--launch-angle": "launch_angle_deg",
                  "--launch-time": "launch_time", "--launch-speed": "launch_speed",
                  "--initial-pitch": "initial_pitch_deg"}


#: the CLI option of an API setting, per command (errors name what the user typed)
FLIGHT_OPTIONS = {"frequency_hz": "--frequency", "dt": "--dt", "duration": "--duration",
                   "tail_angle_deg": "--tail-angle",
                   **{name: opt for opt, name in LAUNCH_OPTIONS.items()}}


DESIGN_OPTION_NAMES = {"vehicle": "--vehicle", "main_wing": "--main-wing", "tail_wing": "--tail-wing"}


class Help(argparse.ArgumentDefaultsHelpFormatter):
    """--help shows every default (not the None of an option whose default lives elsewhere,
    e.g. the launch settings, nor of a required option)."""

    def _get_help_string(self, action):
        if action.default is None or action.required:
            return action.help
        return super()._get_help_string(action)


def positive_int(s: str) -> int:
    try:
        v = int(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {s!r}") from None
    if v <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {v}")
    return v


def num(s: str) -> float:
    try:
        v = float(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {s!r}") from None
    if v != v or v in (float("inf"), float("-inf")):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {s!r}")
    return v


def exit_status(status: dict, what: str) -> int:
    """0 for a completed run; otherwise one line with the cause on stderr and status 3."""
    if status["ok"]:
        return 0
    print(f"orni-exudyn: {what} stopped: {status['reason']}", file=sys.stderr)
    return 3


def launch_args(args) -> dict:
    """LAUNCH_SETTINGS overrides from the launch options given."""
    vals = {name: getattr(args, opt[2:].replace("-", "_"), None)
            for opt, name in LAUNCH_OPTIONS.items()}
    return {k: v for k, v in vals.items() if v is not None}


#: the vehicle and wing options of every flight command: (option, metavar, help)
DESIGN_OPTIONS = (
    ("--vehicle", "FILE", "vehicle file (.vehicle.toml; default: fem_models/default.vehicle."
     "toml; see `orni-exudyn vehicle show`)"),
    ("--main-wing", "DESIGN", "main-wing design: a built-in name, a design .toml file or an "
     "FE-export folder (default: the vehicle's, main_wing)"),
    ("--tail-wing", "DESIGN", "tail design, as --main-wing (default: the vehicle's, "
     "tail_wing)"))


def add_design_options(sp) -> None:
    for opt, metavar, text in DESIGN_OPTIONS:
        sp.add_argument(opt, metavar=metavar, default=None, help=text)
    add_set_option(sp)


def add_set_option(sp) -> None:
    sp.add_argument("--set", metavar="TABLE.KEY=VALUE", action="append", dest="settings",
                    default=None, help="a vehicle setting over the vehicle file's, repeatable "
                    "(e.g. mst.eta_s=0, 'geometry.J1=[0.03,0,0.015]': quote the brackets; "
                    "the keys: `orni-exudyn vehicle show`)")


def design_args(args) -> dict:
    """The API's vehicle / main_wing / tail_wing / settings from --vehicle / --main-wing /
    --tail-wing / --set."""
    return {k: getattr(args, k, None) for k in ("vehicle", "main_wing", "tail_wing", "settings")
            if getattr(args, k, None) is not None}


def flight_option(sp, opt: str, name: str, note: str = "", **kw) -> None:
    """A numeric option whose help (unit, allowed range) comes from the declaration of
    ``name``: a FlightConfig field, or a vehicle setting as ``vehicle.NAME``; ``kw`` goes to
    add_argument (default None: the declared default applies)."""
    from orni_exudyn.vehicle.config import FlightConfig
    from orni_exudyn.settings import field_settings
    from orni_exudyn.vehicle.parameters import VEHICLE_SETTINGS

    table, _, key = name.partition(".")
    st = (VEHICLE_SETTINGS[key] if table == "vehicle" else field_settings(FlightConfig)[name])
    kw.setdefault("default", None)
    text = f"{st.description} ({st.unit}, {st.allowed()}{'; ' + note if note else ''})"
    sp.add_argument(opt, type=num, help=text.replace("%", "%%"), **kw)


def add_launch_options(sp) -> None:
    """The hand-launch options, generated from vehicle.LAUNCH_SETTINGS (unit, range, default)."""
    from orni_exudyn.vehicle.parameters import LAUNCH_SETTINGS

    for opt, name in LAUNCH_OPTIONS.items():
        st = LAUNCH_SETTINGS[name]
        sp.add_argument(opt, type=num, default=None,
                        help=f"{st.description} ({st.unit}, {st.allowed()}; default "
                        f"{st.default:g})")


#: the shooting trim's Floquet methods (trimming.shooting, floquet_method)
FLOQUET_METHODS = ("subspace", "fit", "monodromy")


FLOQUET_HELP = ("Floquet multipliers of the shooting trim: subspace (8 central-difference "
                "flights of 5 periods, the declared default; the largest |mu| within 0.006 of "
                "the fit at 8, 12 and 16 Hz), "
                "fit (8 flights of 16 periods) or monodromy (one-period monodromy: the largest "
                "|mu| up to 0.04 low)")


def quiet_stdout() -> None:
    """The reader of stdout has gone (`orni-exudyn ... | head -1`): point the stdout file
    descriptor at os.devnull, so that the interpreter's flush at shutdown (of what is still
    buffered) cannot fail a second time (exit 120 with "Exception ignored ...")."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):
        pass


#: the options that name a file or folder to write: attribute -> (option, what it names)
OUTPUT_PATHS = {"out": ("--out", "folder"), "plot": ("--plot", "folder"),
                 "animate": ("--animate", "file"), "solution_file": ("--solution-file", "file")}


def check_output_paths(args) -> None:
    """An output path starting with '-' is a mistyped option (`--out --help` once wrote a
    folder named --help): one line naming the option, before anything is written."""
    for attr, (opt, what) in OUTPUT_PATHS.items():
        v = getattr(args, attr, None)
        if isinstance(v, str) and v.startswith("-"):
            if args.command == "animate" and attr == "out":
                what = "file"
            raise InputError(f"{v!r} starts with '-': an option, not a {what} name (for such "
                             f"a name write ./{v})", opt)
