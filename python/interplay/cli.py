"""The ``interplay`` console script: the Rust command line, run in-process.

Preset names work where the CLI takes an experiment file (``interplay train quickstart``,
``interplay config show Handshake-H1-v0``): a bare name that is not a file is resolved like
:func:`interplay.resolve_experiment` (checkout first, then the bundled presets), and a bundled
preset's runs go to the user data directory (``--set`` given later still wins). ``interplay grid
NAME`` takes a grid name (``table1``) the same way (:func:`interplay.resolve_grid`); a bundled
grid's cells write their runs to the user data directory too.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import List, Optional, Sequence

from interplay import _core
from interplay._paths import location_overrides, resolve_experiment, resolve_grid


def _resolve_grid(args: List[str]) -> List[str]:
    """``grid NAME ...`` → ``grid <file> [--set set=[<the grid's set>, <user locations>]] ...``."""
    if Path(args[1]).exists():
        return args
    try:
        path = resolve_grid(args[1])
    except FileNotFoundError:
        return args  # the CLI reports the missing file
    extra = []
    locations = location_overrides(path)
    if locations:  # bundled: every cell's runs go to user locations (the grid's own set wins)
        own = json.loads(_core.grid_cells(str(path)))["set"]
        extra = ["--set", "set=" + json.dumps(locations + own)]
    return args[:1] + [str(path)] + extra + args[2:]


def _resolve_names(args: List[str]) -> List[str]:
    if len(args) >= 2 and args[0] == "grid" and not args[1].startswith("-"):
        return _resolve_grid(args)
    if len(args) >= 2 and args[0] == "train" and not args[1].startswith("-"):
        i = 1
    elif len(args) >= 3 and args[0] == "config" and args[1] in ("show", "check") and not args[2].startswith("-"):
        i = 2
    else:
        return args
    if Path(args[i]).exists():
        return args
    try:
        path = resolve_experiment(args[i])
    except FileNotFoundError:
        return args  # the CLI reports the missing file
    extra = [x for s in location_overrides(path) for x in ("--set", s)] if args[0] == "train" else []
    return args[:i] + [str(path)] + extra + args[i + 1 :]


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Runs ``interplay <args>`` (``argv`` without the program name; default ``sys.argv[1:]``)."""
    args = list(sys.argv[1:] if argv is None else argv)
    return _core.cli_main(["interplay", *_resolve_names(args)])


if __name__ == "__main__":
    sys.exit(main())
