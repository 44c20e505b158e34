"""A TorchRL-native batched env: every scene of an :class:`interplay.VecEnv` in one Rust call.

Needs ``torchrl`` (and torch); not imported by ``import interplay``::

    from interplay.torchrl_env import InteractionTrackTorchEnv
    env = InteractionTrackTorchEnv(n_envs=8, preset="quickstart")   # batch_size [8]
    td = env.rollout(100)

Keys (batch ``[n_envs]``; one agent group ``humanoid`` of 2 agents, as TorchRL and BenchMARL
group ``humanoid_0``, ``humanoid_1``):

- ``("humanoid", "observation")`` ``[n_envs, 2, policy_dim]`` (Box ``+-obs_clip``),
  ``("humanoid", "action")`` ``[n_envs, 2, act_dim]`` (Box ``+-action_clip``),
  ``("humanoid", "reward")`` ``[n_envs, 2, 1]``;
- ``"state"`` ``[n_envs, state_dim]``, the global state of a centralized critic;
- ``done`` / ``terminated`` / ``truncated`` at the root ``[n_envs, 1]`` and per agent
  ``("humanoid", ...)`` ``[n_envs, 2, 1]``, with the PettingZoo env's episode-end rule: both
  robots end in the same step, both ``terminated`` after a fall, both ``truncated`` at the
  time limit or clip end.

The Rust env resets a finished scene itself; ``step`` reports the scene's final observation
and the partial ``reset`` that TorchRL's collectors then call returns the scene's first
observation of the next episode without another Rust call. A full ``reset()`` (no
``"_reset"`` mask) reseeds every scene from ``seed + number of full resets``.
"""

from __future__ import annotations

from typing import Any, Optional

import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

from interplay.vec_env import VecEnv

GROUP = "humanoid"


class InteractionTrackTorchEnv(EnvBase):
    """``n_envs`` two-robot scenes as one batched TorchRL env (see the module docstring).
    ``preset`` and ``**vec_kwargs`` (``overrides``, ``action_clip``, ``obs_clip``, keyword
    overrides like ``env__episode_s=2.0``) go to :class:`interplay.VecEnv`."""

    def __init__(self, n_envs: int = 8, preset: Optional[str] = None, seed: int = 0, device: Any = "cpu", **vec_kwargs: Any):
        vec = VecEnv(n_envs, preset, **vec_kwargs)
        super().__init__(device=device, batch_size=torch.Size([vec.n_envs]))
        self.vec = vec
        n, a = vec.n_envs, vec.n_agents
        self._seed, self._full_resets, self._next_obs = int(seed), 0, None

        def box(space: str, shape):
            low, high = vec.bounds(space)
            low = torch.as_tensor(low).expand(shape).clone()
            high = torch.as_tensor(high).expand(shape).clone()
            return Bounded(low=low, high=high, shape=torch.Size(shape), dtype=torch.float32, device=self.device)

        def flags(shape):
            return Composite(
                {k: Categorical(n=2, shape=torch.Size(shape), dtype=torch.bool, device=self.device) for k in ("done", "terminated", "truncated")},
                shape=torch.Size(shape[:-1]),
            )

        self.observation_spec = Composite(
            {
                GROUP: Composite({"observation": box("policy", (n, a, vec.policy_dim))}, shape=torch.Size((n, a))),
                "state": box("state", (n, vec.state_dim)),
            },
            shape=torch.Size((n,)),
        )
        self.action_spec = Composite(
            {GROUP: Composite({"action": box("action", (n, a, vec.act_dim))}, shape=torch.Size((n, a)))},
            shape=torch.Size((n,)),
        )
        self.reward_spec = Composite(
            {GROUP: Composite({"reward": Unbounded(shape=torch.Size((n, a, 1)), device=self.device)}, shape=torch.Size((n, a)))},
            shape=torch.Size((n,)),
        )
        done = flags((n, 1))
        done[GROUP] = flags((n, a, 1))
        self.done_spec = done

    def _obs_td(self, policy: np.ndarray, state: np.ndarray) -> dict:
        n, a = self.vec.n_envs, self.vec.n_agents
        return {
            GROUP: TensorDict({"observation": torch.as_tensor(policy, device=self.device)}, batch_size=(n, a)),
            "state": torch.as_tensor(state, device=self.device),
        }

    def _flags(self, term: np.ndarray, trunc: np.ndarray) -> dict:
        n, a = self.vec.n_envs, self.vec.n_agents
        t = torch.as_tensor(term, device=self.device).reshape(n, 1)
        u = torch.as_tensor(trunc, device=self.device).reshape(n, 1)
        group = TensorDict(
            {"done": (t | u).unsqueeze(1).expand(n, a, 1).clone(), "terminated": t.unsqueeze(1).expand(n, a, 1).clone(), "truncated": u.unsqueeze(1).expand(n, a, 1).clone()},
            batch_size=(n, a),
        )
        return {"done": t | u, "terminated": t, "truncated": u, "group": group}

    def _reset(self, tensordict: Optional[TensorDictBase] = None, **kwargs: Any) -> TensorDictBase:
        n = self.vec.n_envs
        partial = tensordict is not None and self._next_obs is not None and (
            "_reset" in tensordict.keys() or (GROUP, "_reset") in tensordict.keys(True)
        )
        if partial:  # the Rust env already reset the finished scenes
            policy, state = self._next_obs
        else:
            out = self.vec.reset((self._seed + self._full_resets) & 0xFFFFFFFFFFFFFFFF)
            self._full_resets += 1
            policy, state = out["policy_obs"], out["state"]
        self._next_obs = (policy, state)
        f = self._flags(np.zeros(n, bool), np.zeros(n, bool))
        td = TensorDict({**self._obs_td(policy, state), "done": f["done"], "terminated": f["terminated"], "truncated": f["truncated"]}, batch_size=(n,), device=self.device)
        for k in ("done", "terminated", "truncated"):
            td[GROUP, k] = f["group"][k]
        return td

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        n = self.vec.n_envs
        actions = tensordict[GROUP, "action"].detach().cpu().numpy()
        out = self.vec.step(actions)
        ended = out["episode_done"]
        fell = out["terminated"].any(axis=1)
        term, trunc = ended & fell, ended & ~fell
        done_rows = ended[:, None, None]
        policy = np.where(done_rows, out["final_policy_obs"], out["policy_obs"])
        state = np.where(ended[:, None], out["final_state"], out["state"])
        self._next_obs = (out["policy_obs"], out["state"])
        f = self._flags(term, trunc)
        td = TensorDict({**self._obs_td(policy, state), "done": f["done"], "terminated": f["terminated"], "truncated": f["truncated"]}, batch_size=(n,), device=self.device)
        td[GROUP, "reward"] = torch.as_tensor(out["rewards"], device=self.device).unsqueeze(-1)
        for k in ("done", "terminated", "truncated"):
            td[GROUP, k] = f["group"][k]
        return td

    def _set_seed(self, seed: Optional[int]) -> None:
        self._seed, self._full_resets, self._next_obs = int(seed or 0), 0, None
