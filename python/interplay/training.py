"""``interplay.train``, ``interplay.eval`` and ``interplay.grid``: whole runs in Rust."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Union

from interplay import _core
from interplay._paths import PathLike, location_overrides, override_strings, resolve_experiment, resolve_grid

Overrides = Union[Mapping[str, Any], Sequence[str], None]


def train(
    config: Optional[PathLike] = None,
    overrides: Overrides = None,
    run_id: Optional[str] = None,
    resume: bool = False,
    force: bool = False,
    **kw_overrides: Any,
) -> Dict[str, Any]:
    """Trains an experiment (preset name, task id or YAML path) into
    ``<run.output_dir>/<name>/<run_id>`` (default ``seed<first seed>``; a bundled preset's
    ``run.output_dir`` is ``interplay.data_dir() / "runs"``), evaluates the final
    policy, and returns ``{"run_dir": Path, "summary": {...}}``. The GIL is released while
    training; ``run.threads`` sizes the thread pool. The run directory also gets a TensorBoard
    event file (``out["tensorboard"]``, see :mod:`interplay.tensorboard`).

    The run-directory rules of ``interplay train`` apply (``docs/reliability.md``): a
    directory that already holds a run raises :class:`interplay.TrainError` unless
    ``resume=True`` (continue it from its newest checkpoint) or ``force=True`` (replace it;
    with ``resume``, continue it although its config changed)."""
    path = resolve_experiment(config)
    sets = location_overrides(path) + override_strings(overrides, **kw_overrides)
    out = json.loads(_core.train(str(path), sets, run_id, bool(resume), bool(force)))
    out["run_dir"] = Path(out["run_dir"])
    from interplay import tensorboard

    # TensorBoard event file beside metrics.jsonl (`tensorboard --logdir <output_dir>`).
    out["tensorboard"] = tensorboard.write_events(out["run_dir"])
    return out


def eval(
    run: PathLike,
    episodes: Optional[int] = None,
    checkpoint: Optional[PathLike] = None,
    overrides: Overrides = None,
) -> Dict[str, Any]:
    """Evaluates the deterministic policy of a run directory (its newest checkpoint unless
    ``checkpoint`` is given) on the evaluation protocol; returns the report (success rate,
    E_g-MPJPE, E_MPJPE, E_acc, E_vel, contact F1, overall and per category)."""
    ckpt = None if checkpoint is None else str(checkpoint)
    return json.loads(_core.evaluate_run(str(run), episodes, ckpt, override_strings(overrides)))


def grid(
    grid_yaml: PathLike,
    backend: str = "local",
    overrides: Overrides = None,
    workers: int = 1,
    threads: int = 0,
    force: bool = False,
    **ray_options: Any,
) -> List[Dict[str, Any]]:
    """Runs every cell of a grid: a grid file or the name of a bundled grid (``"table1"``,
    :func:`interplay.grids`; found in a checkout first, like a preset). The runs of a bundled
    grid go to ``interplay.data_dir() / "runs"`` like a bundled preset's.

    ``backend="local"``: the Rust scheduler (``workers`` cells at a time sharing ``threads``
    threads, 0 = every core; completed cells with an unchanged config are skipped unless
    ``force``). ``backend="ray"``: one Ray Tune trial per cell (see
    :func:`interplay.ray_backend.run_grid`; ``ray_options`` go there). Returns one dict per
    cell (``id``, ``status``, ``detail``/metrics, ...).
    """
    path = resolve_grid(grid_yaml)
    sets = override_strings(overrides)
    if backend == "local":
        if ray_options:
            raise TypeError(f"unexpected options for the local backend: {sorted(ray_options)}")
        cell_sets = location_overrides(path)
        return json.loads(_core.grid_local(str(path), sets, int(workers), int(threads), bool(force), cell_sets))
    if backend == "ray":
        from interplay import ray_backend

        return ray_backend.run_grid(grid_cells(path, sets), **ray_options)
    raise ValueError(f"unknown grid backend {backend!r}: expected 'local' or 'ray'")


def grid_cells(grid_yaml: PathLike, overrides: Overrides = None) -> Dict[str, Any]:
    """The expanded cells of a grid file or bundled grid name: ``{"name", "set", "cells": [{id,
    experiment, overrides, seed, axis_values}]}`` (a bundled grid's cells start with the
    user-location overrides of :func:`interplay.train`)."""
    path = resolve_grid(grid_yaml)
    return json.loads(_core.grid_cells(str(path), override_strings(overrides), location_overrides(path)))
