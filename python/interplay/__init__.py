"""interplay: multi-agent reinforcement learning for interacting humanoid robots.

The heavy lifting happens in the Rust native module ``interplay._core``; this package adds
the PettingZoo env, the numpy ``VecEnv``, and the training / grid entry points.

- :class:`VecEnv`: ``n_envs`` scenes stepped in Rust, numpy arrays in and out;
- :func:`parallel_env` / :func:`env` / :func:`make`: the PettingZoo env (registered as
  ``interplay/InteractionTrack-H1-v0`` for ``pettingzoo.make``);
- :func:`train`, :func:`eval`, :func:`grid`: runs, evaluation, grids (local or Ray Tune);
- :func:`presets`, :func:`tasks`, :func:`grids`: the experiment presets, benchmark tasks and
  grids bundled with the package (usable by name without a checkout); :func:`asset_path`, :func:`cache_dir`,
  :func:`data_dir`: bundled robot files and the user locations of caches and runs;
- errors: :class:`InterplayError` and its subclasses :class:`ConfigError`,
  :class:`EnvError`, :class:`TrainError`, :class:`RenderError`.
"""

from interplay._core import (
    ConfigError,
    EnvError,
    InterplayError,
    RenderError,
    TrainError,
    __version__,
    cli_main,
    version,
)
from interplay._paths import (
    DEFAULT_PRESET,
    asset_path,
    cache_dir,
    data_dir,
    grids,
    override_strings,
    presets,
    resolve_experiment,
    resolve_grid,
    tasks,
)
from interplay.benchmark import evaluate
from interplay.training import eval, grid, grid_cells, train
from interplay.vec_env import VecEnv

#: The PettingZoo id of the interaction-tracking env.
ENV_ID = "interplay/InteractionTrack-H1-v0"


def parallel_env(preset_or_yaml=None, render_mode=None, **overrides):
    """The PettingZoo ``ParallelEnv`` (needs ``pettingzoo``; ``pip install interplay[test]``).
    See :func:`interplay.pettingzoo_env.parallel_env`."""
    from interplay import pettingzoo_env

    return pettingzoo_env.parallel_env(preset_or_yaml, render_mode=render_mode, **overrides)


def env(**kwargs):
    """The AEC form of :func:`parallel_env`."""
    from interplay import pettingzoo_env

    return pettingzoo_env.env(**kwargs)


def make(env_id: str = ENV_ID, parallel: bool = True, **kwargs):
    """Builds a registered env by id without PettingZoo's registry (same arguments)."""
    if env_id != ENV_ID:
        raise ValueError(f"unknown env id {env_id!r}; known: {ENV_ID!r}")
    return parallel_env(**kwargs) if parallel else env(**kwargs)


def _register_with_pettingzoo() -> bool:
    try:
        from interplay import pettingzoo_env
    except ImportError:  # pettingzoo / gymnasium not installed
        return False
    return pettingzoo_env.register()


_register_with_pettingzoo()

__all__ = [
    "ConfigError",
    "DEFAULT_PRESET",
    "ENV_ID",
    "EnvError",
    "InterplayError",
    "RenderError",
    "TrainError",
    "VecEnv",
    "__version__",
    "asset_path",
    "cache_dir",
    "data_dir",
    "cli_main",
    "env",
    "eval",
    "evaluate",
    "grid",
    "grid_cells",
    "grids",
    "make",
    "override_strings",
    "parallel_env",
    "presets",
    "resolve_experiment",
    "resolve_grid",
    "tasks",
    "train",
    "version",
]
