"""The ``interplay`` console script: the Rust command line, run in-process."""

from __future__ import annotations

import sys
from typing import Optional, Sequence

from interplay import _core


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Runs ``interplay <args>`` (``argv`` without the program name; default ``sys.argv[1:]``)."""
    args = list(sys.argv[1:] if argv is None else argv)
    return _core.cli_main(["interplay", *args])


if __name__ == "__main__":
    sys.exit(main())
