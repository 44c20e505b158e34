"""The PettingZoo ``ParallelEnv``: one two-robot scene, agents ``humanoid_0`` and ``humanoid_1``.

``parallel_env(...)`` and ``env(...)`` (the AEC form) follow PettingZoo's module convention
(``max_cycles_test`` takes this module); the registered id is :data:`ENV_ID`.
"""

from __future__ import annotations

from typing import Any, Dict, Mapping, Optional, Sequence, Union

import gymnasium
import numpy as np
from pettingzoo import ParallelEnv
from pettingzoo.utils.conversions import parallel_to_aec

from interplay._paths import PathLike
from interplay.vec_env import VecEnv

#: The id under which the env is registered with ``pettingzoo.register``.
ENV_ID = "interplay/InteractionTrack-H1-v0"


def _box(low: np.ndarray, high: np.ndarray) -> gymnasium.spaces.Box:
    return gymnasium.spaces.Box(low=low.astype(np.float32), high=high.astype(np.float32), dtype=np.float32)


class InteractionTrackEnv(ParallelEnv):
    """Two H1 robots tracking a two-person interaction (one scene of :class:`interplay.VecEnv`).

    Observations are the ``policy`` group (float32, ``observation_space(agent)``), actions
    one PD target offset per joint (``action_space(agent)``), ``state()`` the global state of
    a centralized critic (``state_space``). An agent that terminates is removed from
    ``agents`` after the step that reports it; the partner goes on until it terminates too
    or the episode is truncated (``env.episode_s``, or ``max_cycles`` steps if given).
    Infos are empty dicts, except on the step an episode ends: ``{"episode": {key: value}}``
    with the agent's return, length and per-term reward sums.
    """

    metadata = {
        "name": "interplay_interaction_track_h1_v0",
        "render_modes": ["rgb_array"],
        "render_fps": 50,
        "is_parallelizable": True,
    }

    def __init__(
        self,
        preset_or_yaml: Optional[PathLike] = None,
        render_mode: Optional[str] = None,
        max_cycles: Optional[int] = None,
        overrides: Union[Mapping[str, Any], Sequence[str], None] = None,
        render_size: Sequence[int] = (320, 240),
        **kw_overrides: Any,
    ) -> None:
        super().__init__()
        self._vec = VecEnv(1, preset_or_yaml, overrides, **kw_overrides)
        self.render_mode = render_mode
        self.max_cycles = max_cycles
        self.render_size = (int(render_size[0]), int(render_size[1]))
        self.possible_agents = list(self._vec.agent_names)
        self.agents: list = []
        self.metadata = dict(self.metadata, render_fps=round(1.0 / self._vec.control_dt))
        self._obs_spaces = {a: _box(*self._vec.bounds("policy")) for a in self.possible_agents}
        self._act_spaces = {a: _box(*self._vec.bounds("action")) for a in self.possible_agents}
        self.state_space = _box(*self._vec.bounds("state"))
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        self._actions = np.zeros((1, len(self.possible_agents), self._vec.act_dim), dtype=np.float32)
        self._state = np.zeros(self._vec.state_dim, dtype=np.float32)
        self._steps = 0
        self._seed: Optional[int] = None
        self._episodes = 0

    def observation_space(self, agent: str) -> gymnasium.spaces.Box:
        return self._obs_spaces[agent]

    def action_space(self, agent: str) -> gymnasium.spaces.Box:
        return self._act_spaces[agent]

    @property
    def vec_env(self) -> VecEnv:
        """The underlying one-scene :class:`interplay.VecEnv`."""
        return self._vec

    def reset(self, seed: Optional[int] = None, options: Optional[dict] = None):
        """Starts an episode. With ``seed=None`` the next episode of the last seed's sequence
        (seed + episode count) is used, so repeated resets differ but stay reproducible."""
        if seed is not None:
            self._seed, self._episodes = int(seed), 0
        elif self._seed is None:
            self._seed = 0
        out = self._vec.reset((self._seed + self._episodes) & 0xFFFFFFFFFFFFFFFF)
        self._episodes += 1
        self._steps = 0
        self.agents = list(self.possible_agents)
        self._state = out["state"][0].copy()
        obs = {a: out["policy_obs"][0, i].copy() for a, i in self._index.items()}
        return obs, {a: {} for a in self.agents}

    def step(self, actions: Dict[str, Any]):
        if not self.agents:
            raise RuntimeError("step() after the episode ended: call reset()")
        self._actions.fill(0.0)
        for agent in self.agents:
            if agent in actions and actions[agent] is not None:
                self._actions[0, self._index[agent]] = actions[agent]
        out = self._vec.step(self._actions)
        self._steps += 1
        cut = self.max_cycles is not None and self._steps >= self.max_cycles
        done_env = bool(out["episode_done"][0])
        obs, rewards, terms, truncs, infos = {}, {}, {}, {}, {}
        for agent in self.agents:
            i = self._index[agent]
            term = bool(out["terminated"][0, i])
            trunc = (bool(out["truncated"][0, i]) or cut) and not term
            finished = term or trunc
            source = out["final_policy_obs"] if (finished and (done_env or term)) else out["policy_obs"]
            obs[agent] = source[0, i].copy()
            rewards[agent] = float(out["rewards"][0, i])
            terms[agent], truncs[agent] = term, trunc
            infos[agent] = {}
        self._state = (out["final_state"] if done_env else out["state"])[0].copy()
        if done_env or cut:
            self._add_episode_infos(out, infos, done_env)
        self.agents = [a for a in self.agents if not (terms[a] or truncs[a])]
        return obs, rewards, terms, truncs, infos

    def _add_episode_infos(self, out: dict, infos: dict, done_env: bool) -> None:
        """Episode statistics (deterministic numbers only) for the agents of a finished scene."""
        if not done_env:
            return
        n = len(self.possible_agents)
        for agent in infos:
            i = self._index[agent]
            infos[agent]["episode"] = {k: float(v[i]) for k, v in out["episode_info"].items() if len(v) == n}

    def state(self) -> np.ndarray:
        """The global state (float32, ``state_space``); after the last step, the final one."""
        return self._state.copy()

    def render(self):
        if self.render_mode != "rgb_array":
            if self.render_mode is not None:
                gymnasium.logger.warn(f"render_mode {self.render_mode!r} is not supported; use 'rgb_array'")
            return None
        width, height = self.render_size
        return self._vec.render(0, width, height)

    def close(self) -> None:
        self.agents = []


def parallel_env(
    preset_or_yaml: Optional[PathLike] = None,
    render_mode: Optional[str] = None,
    max_cycles: Optional[int] = None,
    **overrides: Any,
) -> InteractionTrackEnv:
    """The PettingZoo ``ParallelEnv`` of an experiment (default preset ``quickstart``).

    ``overrides``: ``env__episode_s=2.0`` (``__`` for ``.``) or ``overrides={"env.episode_s": 2.0}``.
    """
    return InteractionTrackEnv(preset_or_yaml, render_mode=render_mode, max_cycles=max_cycles, **overrides)


def env(**kwargs: Any):
    """The AEC form of :func:`parallel_env` (``parallel_to_aec``)."""
    return parallel_to_aec(parallel_env(**kwargs))


def register() -> bool:
    """Registers :data:`ENV_ID` with ``pettingzoo.register`` (PettingZoo >= 1.26) for both
    ``pettingzoo.make("parallel", ...)`` and ``make("aec", ...)``; returns whether the installed
    PettingZoo has a registry (else use :func:`interplay.make`)."""
    try:
        from pettingzoo import aec_registry, parallel_registry
        from pettingzoo import register as pz_register
    except ImportError:
        return False
    if ENV_ID not in parallel_registry:
        pz_register("parallel", ENV_ID, entry_point="interplay.pettingzoo_env:parallel_env")
    if ENV_ID not in aec_registry:
        pz_register("aec", ENV_ID, entry_point="interplay.pettingzoo_env:env")
    return True
