"""BenchMARL tasks on the interaction env (:class:`interplay.torchrl_env.InteractionTrackTorchEnv`).

Needs ``benchmarl`` (and so torchrl and torch); not imported by ``import interplay``. A task
family in BenchMARL's own style: an enum of tasks (:class:`InterplayTask`) and the class that
builds their envs (:class:`InterplayClass`), so BenchMARL's algorithms (MAPPO, IPPO, MASAC, ...)
run through BenchMARL's ``Experiment``::

    from benchmarl.algorithms import MappoConfig
    from benchmarl.experiment import Experiment, ExperimentConfig
    from benchmarl.models import MlpConfig
    from interplay.benchmarl_task import InterplayTask

    task = InterplayTask.QUICKSTART.get_task()          # or .get_task(config={...})
    Experiment(task=task, algorithm_config=MappoConfig.get_from_yaml(),
               model_config=MlpConfig.get_from_yaml(), critic_model_config=MlpConfig.get_from_yaml(),
               seed=0, config=ExperimentConfig.get_from_yaml()).run()

Each member is an experiment preset or benchmark task of the package (``QUICKSTART`` →
``quickstart``, ``HANDSHAKE_H1_V0`` → ``Handshake-H1-v0``). The env is batched (all of
BenchMARL's ``n_envs_per_worker`` scenes in one Rust call), with one agent group ``humanoid``
(``humanoid_0``, ``humanoid_1``), the env's observation and action Boxes, the global ``state``
for the centralized critics (MAPPO, MASAC), and evaluation rollouts as long as the env's
episodes (``env.episode_s / control_dt`` steps).
"""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Optional

from benchmarl.environments.common import Task, TaskClass
from torchrl.data import Composite
from torchrl.envs import EnvBase

from interplay.torchrl_env import GROUP, InteractionTrackTorchEnv


@dataclass
class TaskConfig:
    """The config of an :class:`InterplayTask` (``task.config``, a dict of these keys)."""

    #: Experiment preset, benchmark task id or YAML path.
    preset: str = "quickstart"
    #: Config overrides, ``{"env.episode_s": 2.0}`` (as :class:`interplay.VecEnv`).
    overrides: Dict[str, Any] = field(default_factory=dict)
    #: The action Box ``+-action_clip``. BenchMARL's continuous policies (tanh-normal in MAPPO,
    #: IPPO, MASAC) spread their actions over the whole Box, so the default is 1 (PD-target
    #: offsets of +-0.25 rad with H1's ``action_scale``), where the other clients' unit-scale
    #: Gaussian policies start; ``None`` takes the experiment's ``env.action.clip`` (10).
    action_clip: Optional[float] = 1.0
    #: The observation Boxes ``+-obs_clip``; ``None``: the experiment's ``env.observations.clip``.
    obs_clip: Optional[float] = None
    #: Steps of an evaluation rollout; ``None``: the env's ``max_episode_steps``.
    max_steps: Optional[int] = None


def _base(env: EnvBase) -> InteractionTrackTorchEnv:
    """The interplay env under BenchMARL's transforms."""
    while not isinstance(env, InteractionTrackTorchEnv):
        env = env.base_env
    return env


class InterplayClass(TaskClass):
    """Builds the env of an :class:`InterplayTask` from its config (see :class:`TaskConfig`)."""

    def get_env_fun(
        self,
        num_envs: int,
        continuous_actions: bool,
        seed: Optional[int],
        device: Any,
    ) -> Callable[[], EnvBase]:
        cfg = TaskConfig(**copy.deepcopy(self.config))
        return lambda: InteractionTrackTorchEnv(
            n_envs=num_envs,
            preset=cfg.preset,
            seed=0 if seed is None else seed,
            device=device,
            overrides=cfg.overrides,
            action_clip=cfg.action_clip,
            obs_clip=cfg.obs_clip,
        )

    def supports_continuous_actions(self) -> bool:
        return True

    def supports_discrete_actions(self) -> bool:
        return False

    def has_render(self, env: EnvBase) -> bool:
        return False

    def max_steps(self, env: EnvBase) -> int:
        steps = self.config.get("max_steps")
        return int(steps) if steps is not None else _base(env).vec.max_episode_steps

    def group_map(self, env: EnvBase) -> Dict[str, List[str]]:
        return {GROUP: list(_base(env).vec.agent_names)}

    def observation_spec(self, env: EnvBase) -> Composite:
        spec = env.full_observation_spec_unbatched.clone()
        del spec["state"]
        return spec

    def state_spec(self, env: EnvBase) -> Optional[Composite]:
        return Composite({"state": env.full_observation_spec_unbatched["state"].clone()})

    def action_spec(self, env: EnvBase) -> Composite:
        return env.full_action_spec_unbatched

    def action_mask_spec(self, env: EnvBase) -> Optional[Composite]:
        return None

    def info_spec(self, env: EnvBase) -> Optional[Composite]:
        return None

    @staticmethod
    def env_name() -> str:
        return "interplay"


class InterplayTask(Task):
    """The interplay tasks for BenchMARL: ``get_task()`` gives the default :class:`TaskConfig`
    with ``preset`` set to the member's experiment, ``get_task(config={...})`` your own
    (missing keys take the defaults)."""

    QUICKSTART = None
    SCRIPTED = None
    INTERACTIONTRACK_H1_V0 = None
    HANDSHAKE_H1_V0 = None
    HANDSHAKE_H1_V1 = None
    HUG_H1_V1 = None

    @staticmethod
    def associated_class():
        return InterplayClass

    def preset(self) -> str:
        """The experiment preset or task id of this member."""
        return _PRESETS[self.name]

    def get_task(self, config: Optional[Dict[str, Any]] = None) -> TaskClass:
        full = dataclasses.asdict(TaskConfig(preset=self.preset()))
        full.update(config or {})
        TaskConfig(**full)  # unknown keys are errors here, not when the env is built
        return InterplayClass(name=self.name, config=full)

    def get_from_yaml(self, path: Optional[str] = None) -> TaskClass:
        """BenchMARL's loader for task YAMLs; without ``path`` the defaults (this family ships
        no YAML inside BenchMARL's package)."""
        if path is None:
            return self.get_task()
        from benchmarl.utils import _read_yaml_config

        return self.get_task(dict(_read_yaml_config(path)))


_PRESETS = {
    "QUICKSTART": "quickstart",
    "SCRIPTED": "scripted",
    "INTERACTIONTRACK_H1_V0": "InteractionTrack-H1-v0",
    "HANDSHAKE_H1_V0": "Handshake-H1-v0",
    "HANDSHAKE_H1_V1": "Handshake-H1-v1",
    "HUG_H1_V1": "Hug-H1-v1",
}
