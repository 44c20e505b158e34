"""Finding experiment files: a path, or a preset name looked up in the repository."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Iterable, Mapping, Optional, Sequence, Union

PathLike = Union[str, "os.PathLike[str]"]

#: The preset every entry point uses when none is given.
DEFAULT_PRESET = "quickstart"


def _roots() -> Iterable[Path]:
    """Directories that may hold an ``experiments/`` folder, in search order."""
    env = os.environ.get("INTERPLAY_ROOT")
    if env:
        yield Path(env)
    for start in (Path.cwd(), Path(__file__).resolve().parent):
        yield start
        yield from start.parents


def resolve_experiment(preset_or_yaml: Optional[PathLike] = None) -> Path:
    """The experiment file for a preset name or a path.

    A path to an existing file is returned as is. A name ``NAME`` is looked up as
    ``experiments/NAME.yaml`` and ``experiments/presets/NAME.yaml`` under ``$INTERPLAY_ROOT``,
    the current directory and its parents, then the package's own location and its parents
    (which finds the repository of an editable install).
    """
    target = DEFAULT_PRESET if preset_or_yaml is None else os.fspath(preset_or_yaml)
    path = Path(target)
    if path.is_file():
        return path.resolve()
    if path.suffix in (".yaml", ".yml") or os.sep in target:
        raise FileNotFoundError(f"experiment file not found: {target}")
    tried = []
    for root in _roots():
        for rel in (Path("experiments") / f"{target}.yaml", Path("experiments/presets") / f"{target}.yaml"):
            candidate = root / rel
            if candidate.is_file():
                return candidate.resolve()
            tried.append(candidate)
    raise FileNotFoundError(
        f"unknown preset {target!r}: no experiments/{target}.yaml or experiments/presets/{target}.yaml "
        "under $INTERPLAY_ROOT, the current directory or their parents; pass a path to a YAML file "
        "or set INTERPLAY_ROOT to the repository root"
    )


def _format_value(value: object) -> str:
    """A Python value as the YAML text that ``--set`` parses."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, (int, float, str)):
        return str(value)
    import json

    return json.dumps(value)  # lists and dicts: JSON is YAML


def override_strings(
    overrides: Union[Mapping[str, object], Sequence[str], None] = None, **kwargs: object
) -> list:
    """``--set`` strings from a mapping ``{"env.episode_s": 2.0}``, a list of ``"k=v"`` strings,
    and keyword arguments where ``__`` stands for ``.`` (``env__episode_s=2.0``)."""
    out = []
    if isinstance(overrides, Mapping):
        out += [f"{k}={_format_value(v)}" for k, v in overrides.items()]
    elif overrides is not None:
        if isinstance(overrides, str):
            raise TypeError("overrides: give a dict or a list of 'key.path=value' strings, not a str")
        out += [str(s) for s in overrides]
    out += [f"{k.replace('__', '.')}={_format_value(v)}" for k, v in kwargs.items()]
    return out
