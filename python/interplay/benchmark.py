"""The benchmark protocol for Python policies (see ``docs/benchmark.md``).

:func:`evaluate` runs a task's official evaluation protocol — every test clip from its first
frame, two episodes per clip, no noise, env seed 0 — on any callable from observations to
actions, and returns the same metrics the Rust evaluation (``interplay benchmark eval``)
returns for the same actions.
"""

import json
from typing import Callable, Dict, List, Mapping, Sequence, Tuple, Union

import numpy as np

from interplay import _core
from interplay._paths import override_strings

#: A policy: ``[n_agents, policy_dim]`` float32 observations (agents in the order of
#: ``humanoid_0``, ``humanoid_1``) → ``[n_agents, act_dim]`` actions, or a dict ``{agent: obs}`` →
#: ``{agent: action}`` when ``dict_io=True``.
PolicyFn = Callable[..., object]


def tasks() -> List[Tuple[str, str]]:
    """``(task id, summary)`` of every registered task."""
    return list(_core.benchmark_tasks())


def evaluate(
    policy_fn: PolicyFn,
    task_id: str = "InteractionTrack-H1-v0",
    overrides: Union[Mapping[str, object], Sequence[str], None] = None,
    policy_name: str = "python",
    dict_io: bool = False,
) -> Dict[str, object]:
    """Runs the protocol of ``task_id`` with ``policy_fn``; returns the metrics dict
    (``task``, ``definition_hash``, ``policy``, ``steps``, ``report`` with ``all`` and
    ``per_category``)."""
    run = _core.ProtocolRun(task_id, override_strings(overrides))
    agents = run.agent_names()
    n_agents, _, act_dim = run.dims()
    while not run.done():
        obs = run.observations()
        if dict_io:
            out = policy_fn({a: obs[i] for i, a in enumerate(agents)})
            actions = np.stack([np.asarray(out[a], dtype=np.float32) for a in agents])
        else:
            actions = np.asarray(policy_fn(obs), dtype=np.float32)
        if actions.size != n_agents * act_dim:
            raise _core.EnvError(
                f"{policy_name}: the policy returned actions of shape {actions.shape}, "
                f"expected ({n_agents}, {act_dim}) (agents {agents})"
            )
        actions = np.ascontiguousarray(actions.reshape(n_agents, act_dim))
        run.step(actions)
    return json.loads(run.finish(policy_name))

