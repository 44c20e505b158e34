"""The Ray Tune grid backend (``pip install interplay[ray]``): one trial per grid cell.

Each trial runs in its own Ray worker process with ``cpus_per_trial`` CPUs; it sets
``RAYON_NUM_THREADS`` / ``CANDLE_NUM_THREADS`` / ``OMP_NUM_THREADS`` to that share before the
first Rust call (Ray sets only ``OMP_NUM_THREADS``), trains one iteration per
:meth:`interplay._core.Trainer.train_iteration` (the GIL is released), reports the
iteration's metrics to Tune, and every ``checkpoint_every`` iterations (and at the end) a
checkpoint that resumes the run exactly. The last report adds the final evaluation as
``eval/<metric>``. ``resume=True`` continues an interrupted sweep with ``Tuner.restore``.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any, Dict, List, Optional

from interplay._paths import PathLike

CHECKPOINT_FILE = "trainer.safetensors"


def _set_threads(threads: int) -> None:
    for var in ("RAYON_NUM_THREADS", "CANDLE_NUM_THREADS", "OMP_NUM_THREADS"):
        os.environ[var] = str(threads)


def _flat_eval(report: Dict[str, Any]) -> Dict[str, float]:
    return {f"eval/{k}": float(v) for k, v in report.get("all", {}).items() if isinstance(v, (int, float))}


def cell_trainable(config: Dict[str, Any], cells: Dict[str, Dict[str, Any]], threads: int, checkpoint_every: int):
    """The Tune function trainable of one cell (``config["cell"]`` is the cell id)."""
    from ray import tune

    _set_threads(threads)
    from interplay import _core  # imported inside the trial's own process

    cell = cells[config["cell"]]
    checkpoint = tune.get_checkpoint()
    if checkpoint is not None:
        with checkpoint.as_directory() as d:
            trainer = _core.Trainer(cell["experiment"], cell["overrides"], threads, os.path.join(d, CHECKPOINT_FILE))
    else:
        trainer = _core.Trainer(cell["experiment"], cell["overrides"], threads, None)
    total = trainer.iterations
    while trainer.iteration < total:
        metrics = dict(trainer.train_iteration())
        it = trainer.iteration
        metrics.update({"iteration": it, "env_steps": trainer.env_steps, "seed": cell["seed"]})
        last = it >= total
        if last:
            metrics.update(_flat_eval(json.loads(trainer.evaluate())))
        if last or (checkpoint_every > 0 and it % checkpoint_every == 0):
            with tempfile.TemporaryDirectory() as d:
                trainer.save(os.path.join(d, CHECKPOINT_FILE))
                tune.report(metrics, checkpoint=tune.Checkpoint.from_directory(d))
        else:
            tune.report(metrics)


def run_grid(
    spec: Dict[str, Any],
    cpus_per_trial: int = 1,
    storage_path: Optional[PathLike] = None,
    name: Optional[str] = None,
    checkpoint_every: int = 1,
    max_failures: int = 0,
    resume: bool = False,
    metric: Optional[str] = None,
    mode: Optional[str] = None,
    ray_init: Optional[Dict[str, Any]] = None,
) -> List[Dict[str, Any]]:
    """Runs every cell of an expanded grid (``spec``, what :func:`interplay.grid_cells` returns)
    as a Ray Tune trial; returns one dict per trial
    (``id``, ``status``, ``metrics``, ``path``, ``error``). ``storage_path`` defaults to
    ``runs/ray`` (made absolute); ``resume=True`` restores the sweep ``<storage>/<name>``.
    ``metric``/``mode`` (e.g. ``"eval/success_rate"``, ``"max"``) go to ``TuneConfig``; Tune
    then requires the metric in every report, and ``charts/episodic_return`` is only present
    in iterations where an episode ended, so it is not the default."""
    import ray
    from ray import tune

    cells = {c["id"]: c for c in spec["cells"]}
    name = name or spec["name"]
    storage = str(Path(storage_path or "runs/ray").resolve())
    if not ray.is_initialized():
        ray.init(**(ray_init or {}))
    trainable = tune.with_resources(
        tune.with_parameters(cell_trainable, cells=cells, threads=int(cpus_per_trial), checkpoint_every=int(checkpoint_every)),
        {"cpu": cpus_per_trial},
    )
    exp_dir = os.path.join(storage, name)
    if resume and tune.Tuner.can_restore(exp_dir):
        tuner = tune.Tuner.restore(exp_dir, trainable, resume_unfinished=True, resume_errored=True)
    else:
        tuner = tune.Tuner(
            trainable,
            param_space={"cell": tune.grid_search(list(cells))},
            tune_config=tune.TuneConfig(metric=metric, mode=mode, num_samples=1),
            run_config=tune.RunConfig(
                name=name,
                storage_path=storage,
                failure_config=tune.FailureConfig(max_failures=max_failures),
                checkpoint_config=tune.CheckpointConfig(num_to_keep=2),
            ),
        )
    results = tuner.fit()
    out = []
    for r in results:
        out.append(
            {
                "id": r.config.get("cell") if r.config else None,
                "status": "failed" if r.error else "completed",
                "metrics": dict(r.metrics or {}),
                "path": r.path,
                "error": None if r.error is None else str(r.error),
            }
        )
    return out
