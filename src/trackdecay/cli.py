"""Command-line interface: ``trackdecay <command> ...`` (layer 3, thin).

Every module in :mod:`trackdecay.commands` is a subcommand: it defines ``NAME``, ``HELP``,
``register(parser)`` and ``run(args) -> int``. User errors raise :class:`UserError` (one line
on stderr, exit status 2); computation failures exit with status 1.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import signal
import sys
import threading
from collections.abc import Sequence
from types import ModuleType

from trackdecay import commands
from trackdecay._version import __version__
from trackdecay.errors import UserError


def _command_names() -> list[str]:
    """The subcommands: the public modules of :mod:`trackdecay.commands` (not imported)."""
    return [m.name for m in pkgutil.iter_modules(commands.__path__) if not m.name.startswith("_")]


def _command_modules(only: str | None = None) -> list[ModuleType]:
    names = [only] if only in _command_names() else _command_names()
    found = [importlib.import_module(f"{commands.__name__}.{name}") for name in names]
    return sorted(found, key=lambda m: getattr(m, "ORDER", 50))


class _Parser(argparse.ArgumentParser):
    """argparse with usage errors mapped to :class:`UserError` (exit 2, one line)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise UserError(f"{self.prog}: {message}")


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser of the command line; with ``command`` (a subcommand's name) only that
    subcommand's module is imported and registered, so that running one command imports
    none of the others (unknown names give the whole parser, and its error message)."""
    parser = _Parser(
        prog="trackdecay",
        description="Railway track vibration: receptance, bending waves and track decay rate "
        "of a Timoshenko rail on discrete supports with rail dampers. SI units "
        "unless an option says otherwise.",
    )
    parser.add_argument("--version", action="version", version=f"trackdecay {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for module in _command_modules(command):
        p = sub.add_parser(
            module.NAME,
            help=module.HELP,
            description=module.__doc__,
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        module.register(p)
        p.set_defaults(_run=module.run)
    return parser


class Terminated(BaseException):
    """SIGTERM, raised in the main thread so that temporary files are cleaned up."""


def _terminate(signum: int, frame: object) -> None:
    raise Terminated


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit status (0 ok, 1 computation failure, 2 user error)."""
    previous = None
    if threading.current_thread() is threading.main_thread():
        previous = signal.signal(signal.SIGTERM, _terminate)
    try:
        return _main(argv)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _main(argv: Sequence[str] | None) -> int:
    given = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser(given[0] if given else None)
    try:
        args = parser.parse_args(given)
        if args.command is None:
            parser.print_help()
            return 2
        return int(args._run(args))
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except Terminated:
        print("terminated", file=sys.stderr)
        return 143
    except Exception as exc:  # computation failure: one line, no traceback
        print(f"trackdecay failed: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
