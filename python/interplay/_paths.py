"""Finding experiment files and choosing where runs and caches go.

A preset is found in a checkout (``$INTERPLAY_ROOT``, the current directory and its parents,
the repository of an editable install) or, without a checkout, in the bundle: the
``experiments/`` YAMLs and ``assets/robots/`` files embedded in the native module at build time,
written out once to ``<cache>/bundle-<version>-<hash>/`` so that ``extends:`` and other relative
paths inside them resolve inside the bundle.

User locations (stdlib only, XDG base directories):

- cache: ``$INTERPLAY_CACHE_DIR``, else ``$XDG_CACHE_HOME/interplay``, else ``~/.cache/interplay``
  (the bundle and the retargeting cache of bundled presets);
- data: ``$INTERPLAY_DATA_DIR``, else ``$XDG_DATA_HOME/interplay``, else
  ``~/.local/share/interplay`` (``runs/`` of bundled presets).

An experiment found in a checkout keeps its own paths (the checkout's ``runs/``).
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path
from typing import Iterable, List, Mapping, Optional, Sequence, Union

PathLike = Union[str, "os.PathLike[str]"]

#: The preset every entry point uses when none is given.
DEFAULT_PRESET = "quickstart"

#: Folders under ``experiments/`` whose files are experiments a name may select
#: (``quickstart``, ``harmanoid``, ``Handshake-H1-v0``; ``ablations/vanilla`` by its sub-path).
_NAME_DIRS = ("", "presets", "tasks")
#: Folders of experiments selected by ``<folder>/<name>``.
_SUB_DIRS = ("ablations", "baselines")


def _user_dir(var: str, xdg: str, fallback: str) -> Path:
    if os.environ.get(var):
        return Path(os.environ[var]).expanduser()
    base = os.environ.get(xdg)
    return (Path(base).expanduser() if base else Path.home() / fallback) / "interplay"


def cache_dir() -> Path:
    """The user cache directory (see the module docstring)."""
    return _user_dir("INTERPLAY_CACHE_DIR", "XDG_CACHE_HOME", ".cache")


def data_dir() -> Path:
    """The user data directory; runs of bundled presets go to ``data_dir() / "runs"``."""
    return _user_dir("INTERPLAY_DATA_DIR", "XDG_DATA_HOME", ".local/share")


def _core():
    from interplay import _core

    return _core


def bundle_root() -> Path:
    """The directory holding the bundled ``experiments/`` and ``assets/`` (written on first use)."""
    core = _core()
    root = cache_dir() / f"bundle-{core.__version__}-{core.bundle_hash()}"
    if (root / ".complete").is_file():
        return root
    try:
        root.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=".bundle-", dir=root.parent))
    except OSError as e:
        raise OSError(
            f"cannot write the bundled presets to {root.parent} ({e}); set INTERPLAY_CACHE_DIR "
            "to a writable directory"
        ) from e
    try:
        for rel, text in core.bundled_files():
            dest = tmp / rel
            dest.parent.mkdir(parents=True, exist_ok=True)
            dest.write_text(text, encoding="utf-8")
        (tmp / ".complete").write_text(core.bundle_hash() + "\n", encoding="utf-8")
        try:
            os.replace(tmp, root)
        except OSError:  # another process finished first (or a stale partial copy is there)
            if not (root / ".complete").is_file():
                shutil.rmtree(root, ignore_errors=True)
                os.replace(tmp, root)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
    return root


def _bundled_names(folder: str) -> List[str]:
    prefix = "experiments/" + (folder + "/" if folder else "")
    out = []
    for rel, _ in _core().bundled_files():
        if rel.startswith(prefix) and rel.endswith(".yaml") and "/" not in rel[len(prefix) :]:
            out.append(rel[len(prefix) : -len(".yaml")])
    return sorted(out)


def presets() -> List[str]:
    """Names of the bundled experiment presets (``interplay.parallel_env(name)``, ``train(name)``):
    the top-level experiments, ``presets/``, and ``ablations/<name>`` / ``baselines/<name>``.
    Benchmark tasks are listed by :func:`tasks`."""
    names = [n for n in _bundled_names("") if n != "base"] + _bundled_names("presets")
    for sub in _SUB_DIRS:
        names += [f"{sub}/{n}" for n in _bundled_names(sub)]
    return names


def tasks() -> List[str]:
    """Ids of the bundled benchmark tasks (``experiments/tasks/<id>.yaml``), e.g.
    ``Handshake-H1-v0``; each is also an experiment name."""
    return _bundled_names("tasks")


def grids() -> List[str]:
    """Names of the bundled experiment grids (``experiments/grids/<name>.yaml``, e.g.
    ``table1``), for :func:`interplay.grid` and ``interplay grid <name>``."""
    return _bundled_names("grids")


def _checkout_roots() -> Iterable[Path]:
    """Directories that may hold an ``experiments/`` folder, in search order:
    ``$INTERPLAY_ROOT``, the current directory and its parents, then the repository of an
    editable install (``<repo>/python/interplay``). An installed package (in site-packages) is
    never taken for a checkout, even when its venv lies inside one."""
    env = os.environ.get("INTERPLAY_ROOT")
    if env:
        yield Path(env)
    cwd = Path.cwd()
    yield cwd
    yield from cwd.parents
    package = Path(__file__).resolve().parent
    if package.parent.name == "python" and (package.parents[1] / "pyproject.toml").is_file():
        yield package.parents[1]


def _candidates(name: str, dirs: Sequence[str]) -> List[Path]:
    rels = [Path("experiments") / d / f"{name}.yaml" for d in dirs]
    if "/" in name:  # ablations/vanilla
        rels.append(Path("experiments") / f"{name}.yaml")
    return rels


def _find(name: str, dirs: Sequence[str], what: str, listed: Optional[List[str]] = None) -> Path:
    rels = _candidates(name, dirs)
    for root in _checkout_roots():
        for rel in rels:
            if (root / rel).is_file():
                return (root / rel).resolve()
    bundle = bundle_root()
    for rel in rels:
        if (bundle / rel).is_file():
            return (bundle / rel).resolve()
    names = ", ".join(presets() + tasks() if listed is None else listed)
    raise FileNotFoundError(
        f"unknown {what} {name!r}: not in the checkout ($INTERPLAY_ROOT, the current directory or "
        f"their parents) nor in the installed package. Bundled {what}s: {names}. "
        "Or pass a path to a YAML file."
    )


def _looks_like_path(target: str) -> bool:
    """A file name rather than a preset name (``NAME`` or ``ablations/NAME``)."""
    t = target.replace(os.sep, "/")
    return t.endswith((".yaml", ".yml")) or t.startswith((".", "/", "~")) or t.count("/") > 1


def resolve_experiment(preset_or_yaml: Optional[PathLike] = None) -> Path:
    """The experiment file for a preset name, a task id or a path.

    A path to an existing file is returned as is. A name ``NAME`` is looked up as
    ``experiments/NAME.yaml``, ``experiments/presets/NAME.yaml`` and
    ``experiments/tasks/NAME.yaml`` (``ablations/NAME`` as ``experiments/ablations/NAME.yaml``)
    in a checkout (``$INTERPLAY_ROOT``, the current directory and its parents, the repository
    of an editable install), then in the files bundled with the package.
    """
    target = DEFAULT_PRESET if preset_or_yaml is None else os.fspath(preset_or_yaml)
    path = Path(target).expanduser()
    if path.is_file():
        return path.resolve()
    if _looks_like_path(target):
        raise FileNotFoundError(f"experiment file not found: {target}")
    return _find(target, _NAME_DIRS, "preset")


def resolve_grid(name_or_yaml: PathLike) -> Path:
    """The grid file for a grid name (``table1``: ``experiments/grids/table1.yaml``, in a
    checkout first, then in the bundle, like :func:`resolve_experiment`) or a path."""
    target = os.fspath(name_or_yaml)
    path = Path(target).expanduser()
    if path.is_file():
        return path.resolve()
    if _looks_like_path(target) or "/" in target.replace(os.sep, "/"):
        raise FileNotFoundError(f"grid file not found: {target}")
    return _find(target, ("grids",), "grid", grids())


def asset_path(rel: str) -> Path:
    """A robot asset file, e.g. ``asset_path("robots/h1/h1.urdf")``: the checkout's
    ``assets/`` if there is one, else the bundled copy."""
    for root in _checkout_roots():
        if (root / "assets" / rel).is_file() and (root / "experiments").is_dir():
            return (root / "assets" / rel).resolve()
    path = bundle_root() / "assets" / rel
    if not path.is_file():
        raise FileNotFoundError(f"no bundled asset {rel!r} (bundled: assets/robots/...)")
    return path


def is_bundled(path: PathLike) -> bool:
    """Whether a file lies in the bundle written out by :func:`bundle_root`."""
    try:
        Path(path).resolve().relative_to(cache_dir().resolve())
    except ValueError:
        return False
    return Path(path).resolve().parts[len(cache_dir().resolve().parts)].startswith("bundle-")


def location_overrides(path: PathLike) -> List[str]:
    """``--set`` strings that move the outputs of a bundled experiment to user locations
    (``run.output_dir`` → ``data_dir()/runs``, ``retarget.cache_dir`` →
    ``cache_dir()/retarget-cache``); empty for a file outside the bundle. Applied before the
    caller's own overrides, which therefore win."""
    if not is_bundled(path):
        return []
    import json

    return [
        f"run.output_dir={json.dumps(str(data_dir() / 'runs'))}",
        f"retarget.cache_dir={json.dumps(str(cache_dir() / 'retarget-cache'))}",
    ]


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
