"""``interplay.VecEnv``: every scene stepped in Rust, numpy arrays in and out."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Dict, Mapping, Optional, Sequence, Union

import numpy as np

from interplay import _core
from interplay._paths import PathLike, location_overrides, override_strings, resolve_experiment

#: Default ``action_clip`` (the config key ``env.action.clip``): actions are clipped to
#: ``[-10, 10]`` before they reach the Rust env.
#: With H1's ``action_scale`` 0.25 that is a PD target offset of +-2.5 rad from the default
#: pose, about the full range of every H1 joint; larger actions only push the target past the
#: joint limit.
DEFAULT_ACTION_CLIP = 10.0
#: Default ``obs_clip`` (the config key ``env.observations.clip``): observations are clipped
#: to ``[-100, 100]`` (legged_gym's
#: ``clip_observations``). Raw terms stay far inside it in normal motion (joint velocities in
#: rad/s, contact forces in units of 100 N); it bounds the Box and guards against a diverging
#: scene. The native learner's own clip of *normalized* observations is ``learner.ppo.obs_clip``.
DEFAULT_OBS_CLIP = 100.0

_OBS_KEYS = ("policy_obs", "critic_obs", "state", "final_policy_obs", "final_critic_obs", "final_state")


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

    Flags are the Rust learner's (``interplay_core::env``): when a robot falls it is
    ``terminated`` and its partner ``truncated`` (bootstrapped), and the scene's episode ends.
    The PettingZoo env maps this to its own rule (both ``terminated``; see
    :class:`interplay.pettingzoo_env.InteractionTrackEnv`).

    Actions are clipped to ``+-action_clip`` and every observation array to ``+-obs_clip``:
    the experiment's ``env.action.clip`` and ``env.observations.clip`` (defaults
    :data:`DEFAULT_ACTION_CLIP`, :data:`DEFAULT_OBS_CLIP`), or the constructor arguments
    where given; :meth:`bounds` reports those bounds. ``pickle`` and ``copy.deepcopy`` rebuild the env from its resolved config; reset
    a copy before stepping it.
    """

    def __init__(
        self,
        n_envs: int = 1,
        preset_or_yaml: Optional[PathLike] = None,
        overrides: Union[Mapping[str, Any], Sequence[str], None] = None,
        eval: bool = False,
        action_clip: Optional[float] = None,
        obs_clip: Optional[float] = None,
        **kw_overrides: Any,
    ) -> None:
        self.path = resolve_experiment(preset_or_yaml)
        sets = location_overrides(self.path) + override_strings(overrides, **kw_overrides)
        core = _core.VecEnv(str(self.path), int(n_envs), sets, eval)
        self._setup(core, eval, action_clip, obs_clip)

    def _setup(self, core: Any, eval: bool, action_clip: Optional[float], obs_clip: Optional[float]) -> None:
        # None: the config's env.action.clip / env.observations.clip
        action_clip = float(core.action_clip if action_clip is None else action_clip)
        obs_clip = float(core.obs_clip if obs_clip is None else obs_clip)
        if not (np.isfinite(action_clip) and action_clip > 0 and np.isfinite(obs_clip) and obs_clip > 0):
            raise ValueError(
                f"action_clip ({action_clip}) and obs_clip ({obs_clip}) must be finite and positive"
            )
        self._env = core
        self.eval = bool(eval)
        self.action_clip = action_clip
        self.obs_clip = obs_clip
        self.n_envs: int = core.n_envs
        self.n_agents: int = core.n_agents
        self.agent_names: list = core.agent_names
        # Row widths (the widest agent's) and each agent's own sizes: agents that are different
        # robots (``robots: [h1, g1]``) fill the first ``act_dims[i]`` entries of their row.
        self.act_dim: int = core.act_dim
        self.policy_dim: int = core.policy_dim
        self.critic_dim: int = core.critic_dim
        self.act_dims: list = list(core.act_dims)
        self.policy_dims: list = list(core.policy_dims)
        self.critic_dims: list = list(core.critic_dims)
        self.robots: list = list(core.robots)
        self.state_dim: int = core.state_dim
        self.control_dt: float = core.control_dt
        self.max_episode_steps: int = core.max_episode_steps
        self.reward_terms: list = core.reward_terms
        self._action_shape = (self.n_envs, self.n_agents, self.act_dim)

    # Pickling / deepcopy: the env is rebuilt from its resolved config (relative paths made
    # absolute), scene count, protocol, clips and curriculum state. Episodes in flight are not
    # carried over: reset the copy before stepping it.
    def __getstate__(self) -> Dict[str, Any]:
        return {
            "config": self._env.portable_config(),
            "source": str(self.path),
            "n_envs": self.n_envs,
            "eval": self.eval,
            "action_clip": self.action_clip,
            "obs_clip": self.obs_clip,
            "schedule": list(self._env.schedule_state()),
        }

    def __setstate__(self, state: Dict[str, Any]) -> None:
        core = _core.VecEnv.from_config_yaml(
            state["config"], state["n_envs"], state["eval"], f"pickled config of {state['source']}"
        )
        core.set_schedule_state(state["schedule"])
        self.path = Path(state["source"])
        self._setup(core, state["eval"], state["action_clip"], state["obs_clip"])

    def bounds(self, space: str, agent: Optional[int] = None):
        """``(low, high)`` float32 arrays of ``action`` (``+-action_clip``), ``policy``,
        ``critic`` or ``state`` (``+-obs_clip``): of a whole row, or with ``agent`` (an index)
        of that agent's own space (its own dims only)."""
        low, high = self._env.bounds(space, agent)
        clip = self.action_clip if space == "action" else self.obs_clip
        return np.clip(low, -clip, clip).astype(np.float32), np.clip(high, -clip, clip).astype(np.float32)

    def _clip_outputs(self, out: Dict[str, Any]) -> Dict[str, Any]:
        c = np.float32(self.obs_clip)
        for key in _OBS_KEYS:
            np.clip(out[key], -c, c, out=out[key])
        return out

    def observation_layout(self, agent: int = 0) -> Dict[str, list]:
        """``{"policy": [(term, dim), ...], "critic": [...], "state": [...]}`` of ``agent``, in
        order (agents of different robots have different layouts)."""
        return self._env.observation_layout(agent)

    def reset(self, seed: int = 0) -> Dict[str, Any]:
        """Resets every scene (scene ``e`` seeded from ``(seed, e)``)."""
        return self._clip_outputs(self._env.reset(int(seed)))

    def step(self, actions: np.ndarray) -> Dict[str, Any]:
        """Steps every scene with ``actions`` of shape ``(n_envs, n_agents, act_dim)``, clipped
        to ``+-action_clip`` (a NaN action stays NaN: the Rust env rejects it, naming the env
        and agent)."""
        a = np.array(actions, dtype=np.float32)  # a copy: clipped in place below
        if a.shape != self._action_shape and a.size == int(np.prod(self._action_shape)):
            a = a.reshape(self._action_shape)  # e.g. flat (n_envs * n_agents, act_dim)
        np.clip(a, -self.action_clip, self.action_clip, out=a)
        return self._clip_outputs(self._env.step(np.ascontiguousarray(a)))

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
