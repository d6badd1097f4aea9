"""Write a commented example study file that reproduces the reference study.

Edit it to describe your own track (rail, pads, sleeper, ballast, bay, dampers), then run it
with ``trackdecay run``. An existing file is not overwritten unless --force is given. Example:

    trackdecay init mytrack.toml
    trackdecay run mytrack.toml -o mytrack
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from trackdecay.errors import UserError

NAME = "init"
HELP = "write a commented example study file (the reference study) to edit"
ORDER = 2


def register(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "file",
        nargs="?",
        default="study.toml",
        metavar="FILE",
        help="the study file to write (default: study.toml); '-' for standard output",
    )
    parser.add_argument("--force", action="store_true", help="overwrite an existing FILE")


def run(args: argparse.Namespace) -> int:
    from trackdecay import config
    from trackdecay.io import atomic_open, check_output_file

    if args.file == "-":
        sys.stdout.write(config.example_config("study.toml"))
        return 0
    path = Path(args.file)
    if path.suffix.lower() != ".toml":
        raise UserError(f"FILE {args.file!r} must end in .toml")
    check_output_file(path, "FILE", args.force)
    text = config.example_config(path.name)
    config.loads(text, path.name)  # the example must itself be valid
    with atomic_open(path) as handle:
        handle.write(text)
    print(f"wrote {path}; edit it, then: trackdecay run {path}", file=sys.stderr)
    return 0
