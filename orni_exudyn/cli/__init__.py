"""Command line: a thin layer over the Python API.

    orni-exudyn modes DESIGN [--modes N] [--json] [--plot DIR] [--no-cache]
    orni-exudyn run [--out DIR]          main job: the trimmed 12 Hz flight (Fig. 7) + wing modes
    orni-exudyn designs                  list the built-in designs
    orni-exudyn fly | tethered | fsi-compare | trim | sweep ...   see --help of each
    orni-exudyn study PLAN.toml --out DIR [--workers N] [--scheduler tcp://HOST:PORT]
    --set TABLE.KEY=VALUE (repeatable) on every command with --vehicle: a vehicle setting

Every user error prints one line ``orni-exudyn: error: ...`` and exits with status 2.
The commands live one module each beside their parser (``flight``, ``trim``, ``study``,
``wings``; what they share is ``common``): this module builds the parser from them and
dispatches by a table.
"""
from __future__ import annotations

import argparse
import sys

from orni_exudyn._version import __version__
from orni_exudyn.cli import flight, study, trim, wings
from orni_exudyn.cli.common import (FLOQUET_METHODS, Parser, check_output_paths,  # noqa: F401
                                  quiet_stdout)
from orni_exudyn.errors import InputError, OrniError

__all__ = ["main", "FLOQUET_METHODS"]

#: the command modules, in the order of --help
MODULES = (wings, flight, trim, study)


def build_parser() -> argparse.ArgumentParser:
    """The parser of every command; its ``commands`` attribute: {command: (handler, options)}."""
    p = Parser(prog="orni-exudyn", description="Flexible-wing ornithopter simulator on Exudyn")
    p.names_unknown = False   # the command's parser names them
    p.add_argument("--version", action="version", version=f"orni-exudyn {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=Parser)
    p.commands = {}
    for mod in MODULES:
        p.commands.update(mod.add(sub))
    return p


def main(argv=None) -> int:
    """The command line; returns the exit status (141 = 128 + SIGPIPE when the reader of
    stdout has gone)."""
    try:
        rc = _main(argv)
        sys.stdout.flush()   # now, inside the handler, not at interpreter shutdown
        return rc
    except BrokenPipeError:
        quiet_stdout()
        return 141


def _main(argv=None) -> int:
    from orni_exudyn import api

    args = None
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        check_output_paths(args)
        if getattr(args, "out", None) is not None and args.command not in ("modes", "animate"):
            args.out = api.out_dir(args.out, "--out")
        if getattr(args, "plot", None) is not None:
            args.plot = api.out_dir(args.plot, "--plot")
        return parser.commands[args.command][0](args)
    except OrniError as e:
        if isinstance(e, InputError) and api.settings_key(e.field) is not None:
            e = e.renamed(f"--set {api.settings_key(e.field)}")
        options = parser.commands.get(getattr(args, "command", None), (None, {}))[1]
        if isinstance(e, InputError) and e.field in options:
            e = e.renamed(options[e.field])
        print(f"orni-exudyn: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("orni-exudyn: interrupted", file=sys.stderr)
        return 130
