"""Write a commented example study file: the reference study, or a 60E1 track.

Edit it to describe your own track (rail, pads, sleeper, ballast, bay, dampers), then run it
with ``trackdecay run``. ``--example 60e1`` writes a 60E1 track whose rail pad is read from a
stiffness table, and that table beside the file (an illustrative table, not a measurement);
its comments show every kind of component (library rails, CNOSSOS-EU pad classes, Zener and
viscous pads, beam sleepers, receptance tables). Existing files are not overwritten unless
--force is given. Examples:

    trackdecay init mytrack.toml
    trackdecay init --example 60e1 my60e1.toml
    trackdecay run mytrack.toml -o mytrack
"""

from __future__ import annotations

import argparse
import sys
from importlib.resources import as_file, files
from pathlib import Path

from trackdecay.config.example import EXAMPLES, PAD_TABLE, example_files
from trackdecay.errors import UserError

NAME = "init"
HELP = "write a commented example study file (the reference study, or a 60E1 track) to edit"
ORDER = 2


def register(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "file",
        nargs="?",
        default="study.toml",
        metavar="FILE",
        help="the study file to write (default: study.toml); '-' for standard output",
    )
    parser.add_argument(
        "--example",
        choices=EXAMPLES,
        default="reference",
        help="which example: the reference study (default), or a 60E1 track with a "
        "tabulated rail pad (its illustrative table is written beside FILE)",
    )
    parser.add_argument("--force", action="store_true", help="overwrite existing files")


def run(args: argparse.Namespace) -> int:
    from trackdecay import config
    from trackdecay.io import atomic_open, check_output_file

    extra = example_files(args.example)
    if args.file == "-":
        with as_file(files("trackdecay").joinpath("data", PAD_TABLE)) as shipped:
            # no folder to write the table into: point at the package's copy
            text = config.example_config("study.toml", example=args.example, pad_table=str(shipped))
        sys.stdout.write(text)
        return 0
    path = Path(args.file)
    if path.suffix.lower() != ".toml":
        raise UserError(f"FILE {args.file!r} must end in .toml")
    targets = [path, *(path.parent / name for name in extra)]
    for target in targets:
        check_output_file(target, "FILE", args.force)
    text = config.example_config(path.name, example=args.example)
    with as_file(files("trackdecay").joinpath("data")) as data:
        config.loads(text, path.name, base=data)  # the example must itself be valid
    for name, content in extra.items():
        with atomic_open(path.parent / name) as handle:
            handle.write(content)
    with atomic_open(path) as handle:
        handle.write(text)
    also = "".join(f" and {path.parent / name}" for name in extra)
    print(f"wrote {path}{also}; edit it, then: trackdecay run {path}", file=sys.stderr)
    return 0
