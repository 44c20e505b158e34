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
    """Two robots tracking a two-person interaction (one scene of :class:`interplay.VecEnv`):
    two H1s by default, or a mixed pair (``robots: [h1, g1]``), whose agents then have spaces
    of different sizes.

    Observations are the ``policy`` group (float32, ``observation_space(agent)``, clipped to
    ``+-obs_clip``), actions one PD target offset per joint (``action_space(agent)``,
    ``+-action_clip``; the config keys ``env.action.clip`` and ``env.observations.clip``, defaults
    :data:`interplay.vec_env.DEFAULT_ACTION_CLIP` and :data:`~interplay.vec_env.DEFAULT_OBS_CLIP`;
    the constructor arguments override them), ``state()`` the global state of a
    centralized critic (``state_space``).

    **Episode-end rule.** The two robots' episode always ends in the same step, with the same
    flag for both, and ``agents`` becomes ``[]`` on that step:

    - a robot falls (a termination of either robot, or a failed physics health check): both
      are ``terminated``. The task is the *interaction*; once one partner is down it cannot go
      on, and the standing robot's return ends there too, which is the cooperative signal a
      shared-reward pair should learn from (it keeps its partner up);
    - the time limit (``env.episode_s``), the clip's end, or ``max_cycles`` steps: both are
      ``truncated``.

    So ``all(terminations.values()) or all(truncations.values())`` holds whenever ``agents``
    becomes empty, which is how RLlib's ``ParallelPettingZooEnv`` ends an episode; SuperSuit,
    SB3 and TorchRL see a fixed agent count. ``infos[agent]["fell"]`` says which robot(s)
    actually fell. (The Rust :class:`~interplay.VecEnv` and native learner keep their own
    flags: the partner of a fallen robot is ``truncated`` there and bootstrapped.)

    Infos are dicts; on the step an episode ends they hold ``"fell"`` and ``"episode"``
    (``{key: value}``: the agent's return, length and per-term reward sums).

    ``pickle.dumps(env)`` / ``copy.deepcopy(env)`` rebuild the env from its resolved config,
    with the same seed and episode counter: a copy's next ``reset()`` starts the episode the
    original's next ``reset()`` would (episodes in flight are not carried over).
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
        action_clip: Optional[float] = None,
        obs_clip: Optional[float] = None,
        **kw_overrides: Any,
    ) -> None:
        super().__init__()
        vec = VecEnv(1, preset_or_yaml, overrides, action_clip=action_clip, obs_clip=obs_clip, **kw_overrides)
        self._setup(vec, render_mode, max_cycles, render_size)

    def _setup(self, vec: VecEnv, render_mode, max_cycles, render_size) -> None:
        self._vec = vec
        self.render_mode = render_mode
        self.max_cycles = max_cycles
        self.render_size = (int(render_size[0]), int(render_size[1]))
        self.possible_agents = list(self._vec.agent_names)
        self.agents: list = []
        self.metadata = dict(type(self).metadata, render_fps=round(1.0 / self._vec.control_dt))
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        # Each agent's own spaces: a mixed pair's robots have different joint counts.
        self._obs_spaces = {a: _box(*self._vec.bounds("policy", i)) for a, i in self._index.items()}
        self._act_spaces = {a: _box(*self._vec.bounds("action", i)) for a, i in self._index.items()}
        self._obs_dims = list(self._vec.policy_dims)
        self._act_dims = list(self._vec.act_dims)
        self.state_space = _box(*self._vec.bounds("state"))
        self._actions = np.zeros((1, len(self.possible_agents), self._vec.act_dim), dtype=np.float32)
        self._state = np.zeros(self._vec.state_dim, dtype=np.float32)
        self._steps = 0
        self._seed: Optional[int] = None
        self._episodes = 0

    def __getstate__(self) -> Dict[str, Any]:
        return {
            "vec": self._vec,
            "render_mode": self.render_mode,
            "max_cycles": self.max_cycles,
            "render_size": self.render_size,
            "seed": self._seed,
            "episodes": self._episodes,
        }

    def __setstate__(self, state: Dict[str, Any]) -> None:
        self._setup(state["vec"], state["render_mode"], state["max_cycles"], state["render_size"])
        self._seed, self._episodes = state["seed"], state["episodes"]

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
        obs = {a: self._own_obs(out["policy_obs"], i) for a, i in self._index.items()}
        return obs, {a: {} for a in self.agents}

    def _own_obs(self, rows: np.ndarray, i: int) -> np.ndarray:
        """Agent ``i``'s observation: its own dims of its (padded) row."""
        return rows[0, i, : self._obs_dims[i]].copy()

    def step(self, actions: Dict[str, Any]):
        if not self.agents:
            raise RuntimeError("step() after the episode ended: call reset()")
        self._actions.fill(0.0)
        for agent in self.agents:
            if agent in actions and actions[agent] is not None:
                i = self._index[agent]
                self._actions[0, i, : self._act_dims[i]] = actions[agent]
        out = self._vec.step(self._actions)
        self._steps += 1
        cut = self.max_cycles is not None and self._steps >= self.max_cycles
        done_env = bool(out["episode_done"][0])
        fell = [bool(out["terminated"][0, i]) for i in range(len(self.possible_agents))]
        # The episode-end rule (class docstring): both robots end together, with one flag.
        term = done_env and any(fell)
        trunc = (done_env or cut) and not term
        source = out["final_policy_obs"] if done_env else out["policy_obs"]
        obs, rewards, terms, truncs, infos = {}, {}, {}, {}, {}
        for agent in self.agents:
            i = self._index[agent]
            obs[agent] = self._own_obs(source, i)
            rewards[agent] = float(out["rewards"][0, i])
            terms[agent], truncs[agent] = term, trunc
            infos[agent] = {"fell": fell[i]} if (term or trunc) else {}
        self._state = (out["final_state"] if done_env else out["state"])[0].copy()
        if done_env:
            self._add_episode_infos(out, infos, done_env)
        self.agents = [] if (term or trunc) else list(self.agents)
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
