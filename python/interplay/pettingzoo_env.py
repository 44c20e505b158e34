"""A PettingZoo ``ParallelEnv`` over one interplay scene stepped in Rust.

Observations are float32 arrays of the declared Box, rewards Python floats,
terminations and truncations Python bools; agents that finish are removed from
``agents`` after the step that reports them; spaces are built once and cached.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from interplay import _core


def _box(bounds: tuple[np.ndarray, np.ndarray]) -> spaces.Box:
    low, high = (np.asarray(b, dtype=np.float32) for b in bounds)
    return spaces.Box(low=low, high=high, dtype=np.float32)


class InteractionParallelEnv(ParallelEnv):
    """Two humanoids (``humanoid_0``, ``humanoid_1``) on one interaction clip.

    Args:
        config: an experiment YAML path or a built-in preset name (``quickstart``, ``harmanoid``...).
        render_mode: ``None`` or ``"rgb_array"`` (``render()`` returns an HxWx3 uint8 frame).
        max_cycles: truncate every agent after this many steps (the episode limit of the
            config still applies).
        overrides: ``KEY.PATH=VALUE`` strings, as ``--set`` on the command line.
        **kwargs: more overrides as ``dotted__key=value`` (``env__episode_s=4``).
    """

    metadata = {
        "name": "interplay_interaction_v0",
        "render_modes": ["rgb_array"],
        "render_fps": 50,
        "is_parallelizable": True,
    }

    def __init__(
        self,
        config: str = "quickstart",
        render_mode: str | None = None,
        max_cycles: int | None = None,
        overrides: list[str] | None = None,
        render_size: tuple[int, int] = (320, 240),
        **kwargs: Any,
    ) -> None:
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        sets = list(overrides or []) + [f"{k.replace('__', '.')}={v}" for k, v in kwargs.items()]
        self._core = _core.VecEnv(config, n_envs=1, overrides=sets)
        self.render_mode = render_mode
        self.max_cycles = max_cycles
        self._render_size = render_size
        self.possible_agents = list(self._core.agents)
        spec = self._core.spaces()
        self._obs_space = {a: _box(spec["policy"]) for a in self.possible_agents}
        self._act_space = {a: _box(spec["action"]) for a in self.possible_agents}
        self.state_space = _box(spec["state"])
        self._act_dim = int(self._act_space[self.possible_agents[0]].shape[0])
        self.agents: list[str] = []
        self._state = np.zeros(self.state_space.shape, dtype=np.float32)
        self._cycles = 0

    def observation_space(self, agent: str) -> spaces.Box:
        return self._obs_space[agent]

    def action_space(self, agent: str) -> spaces.Box:
        return self._act_space[agent]

    def reset(self, seed: int | None = None, options: dict | None = None):
        if seed is None:
            seed = int(np.random.SeedSequence().generate_state(1)[0])
        out = self._core.reset(int(seed))
        self.agents = list(self.possible_agents)
        self._cycles = 0
        self._state = out["state"][0].copy()
        obs = {a: out["policy"][0, i].copy() for i, a in enumerate(self.possible_agents)}
        return obs, {a: {} for a in self.agents}

    def step(self, actions: dict[str, np.ndarray]):
        batch = np.zeros((1, len(self.possible_agents), self._act_dim), dtype=np.float32)
        for i, agent in enumerate(self.possible_agents):
            if agent in self.agents and agent in actions and actions[agent] is not None:
                batch[0, i] = np.asarray(actions[agent], dtype=np.float32)
        out = self._core.step(batch)
        self._cycles += 1
        done_env = bool(out["episode_done"][0])
        policy = out["final_policy"] if done_env else out["policy"]
        self._state = (out["final_state"] if done_env else out["state"])[0].copy()
        cut = self.max_cycles is not None and self._cycles >= self.max_cycles
        obs, rewards, terms, truncs, infos = {}, {}, {}, {}, {}
        for i, agent in enumerate(self.possible_agents):
            if agent not in self.agents:
                continue
            terminated = bool(out["terminated"][0, i])
            obs[agent] = (out["final_policy"] if terminated else policy)[0, i].copy()
            rewards[agent] = float(out["rewards"][0, i])
            terms[agent] = terminated
            truncs[agent] = bool(out["truncated"][0, i]) or (cut and not terminated)
            infos[agent] = {}
        self.agents = [a for a in self.agents if not (terms[a] or truncs[a])]
        if done_env and self.agents:
            # The core ended the episode (and auto-reset): every remaining agent is truncated.
            for agent in self.agents:
                truncs[agent] = True
            self.agents = []
        return obs, rewards, terms, truncs, infos

    def state(self) -> np.ndarray:
        return self._state.copy()

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        width, height = self._render_size
        return self._core.render(0, width, height)

    def close(self) -> None:
        self.agents = []


def parallel_env(config: str = "quickstart", **kwargs: Any) -> InteractionParallelEnv:
    """Creates the PettingZoo parallel env (``interplay.parallel_env(preset_or_yaml=...)``)."""
    return InteractionParallelEnv(config, **kwargs)
