"""``interplay.VecEnv``: every scene stepped in Rust, numpy arrays in and out."""

from __future__ import annotations

from typing import Any, Dict, Mapping, Optional, Sequence, Union

import numpy as np

from interplay import _core
from interplay._paths import PathLike, override_strings, resolve_experiment


class VecEnv:
    """``n_envs`` independent two-robot scenes of one experiment, stepped together in Rust.

    Arrays (all C-contiguous copies the caller may keep):

    ====================== ===================================== =========
    key                    shape                                 dtype
    ====================== ===================================== =========
    ``policy_obs``         ``(n_envs, n_agents, policy_dim)``    float32
    ``critic_obs``         ``(n_envs, n_agents, critic_dim)``    float32
    ``state``              ``(n_envs, state_dim)``               float32
    ``rewards``            ``(n_envs, n_agents)``                float32
    ``terminated``         ``(n_envs, n_agents)``                bool
    ``truncated``          ``(n_envs, n_agents)``                bool
    ``active``             ``(n_envs, n_agents)``                bool
    ``episode_done``       ``(n_envs,)``                         bool
    ``final_policy_obs``   like ``policy_obs`` (pre-reset)       float32
    ``final_critic_obs``   like ``critic_obs``                   float32
    ``final_state``        like ``state``                        float32
    ``episode_info``       ``{key: (n_finished_envs*n_agents,)}`` float32
    ====================== ===================================== =========

    A scene whose episode ended (``episode_done``) is reset automatically: its ``policy_obs``
    row is the first observation of the next episode and ``final_*`` hold the last one.
    """

    def __init__(
        self,
        n_envs: int = 1,
        preset_or_yaml: Optional[PathLike] = None,
        overrides: Union[Mapping[str, Any], Sequence[str], None] = None,
        eval: bool = False,
        **kw_overrides: Any,
    ) -> None:
        self.path = resolve_experiment(preset_or_yaml)
        self._env = _core.VecEnv(str(self.path), int(n_envs), override_strings(overrides, **kw_overrides), eval)
        self.n_envs: int = self._env.n_envs
        self.n_agents: int = self._env.n_agents
        self.agent_names: list = self._env.agent_names
        self.act_dim: int = self._env.act_dim
        self.policy_dim: int = self._env.policy_dim
        self.critic_dim: int = self._env.critic_dim
        self.state_dim: int = self._env.state_dim
        self.control_dt: float = self._env.control_dt
        self.max_episode_steps: int = self._env.max_episode_steps
        self.reward_terms: list = self._env.reward_terms
        self._action_shape = (self.n_envs, self.n_agents, self.act_dim)

    def bounds(self, space: str):
        """``(low, high)`` float32 arrays of ``action``, ``policy``, ``critic`` or ``state``."""
        return self._env.bounds(space)

    def observation_layout(self) -> Dict[str, list]:
        """``{"policy": [(term, dim), ...], "critic": [...], "state": [...]}`` in order."""
        return self._env.observation_layout()

    def reset(self, seed: int = 0) -> Dict[str, Any]:
        """Resets every scene (scene ``e`` seeded from ``(seed, e)``)."""
        return self._env.reset(int(seed))

    def step(self, actions: np.ndarray) -> Dict[str, Any]:
        """Steps every scene with ``actions`` of shape ``(n_envs, n_agents, act_dim)``."""
        a = np.ascontiguousarray(actions, dtype=np.float32)
        if a.shape != self._action_shape and a.size == int(np.prod(self._action_shape)):
            a = a.reshape(self._action_shape)  # e.g. flat (n_envs * n_agents, act_dim)
        return self._env.step(a)

    def render(self, env: int = 0, width: int = 320, height: int = 240) -> np.ndarray:
        """An RGB ``uint8`` frame ``(height, width, 3)`` of scene ``env``."""
        return self._env.render(env, width, height)

    def end_iteration(self) -> list:
        """Advances the curriculum as a learner does after each iteration."""
        return self._env.end_iteration()

    def config_yaml(self) -> str:
        """The resolved experiment config."""
        return self._env.config_yaml()

    def close(self) -> None:
        """Nothing to release (kept for API symmetry)."""

    def __repr__(self) -> str:
        return repr(self._env)
