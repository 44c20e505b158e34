"""PettingZoo conformance of the interaction-tracking env on the scripted preset (the quickstart's env without retargeting)."""

import warnings

import numpy as np
import pytest

pettingzoo = pytest.importorskip("pettingzoo")
from pettingzoo.test import (  # noqa: E402
    api_test,
    max_cycles_test,
    parallel_api_test,
    parallel_seed_test,
    render_test,
    state_test,
)
from pettingzoo.utils.conversions import parallel_to_aec  # noqa: E402

import interplay  # noqa: E402
from interplay import pettingzoo_env  # noqa: E402

from conftest import SHORT, make_parallel  # noqa: E402


def test_parallel_api(par_env):
    parallel_api_test(par_env, num_cycles=60)


def test_aec_api(par_env):
    api_test(parallel_to_aec(par_env), num_cycles=60)


def test_parallel_seed():
    parallel_seed_test(make_parallel, num_cycles=30)


def test_max_cycles():
    # The module form: parallel_env(max_cycles=4) must end after exactly 4 steps.
    max_cycles_test(pettingzoo_env)


def test_render():
    frames = []

    def check(frame):
        frames.append(frame)
        return frame.shape == (60, 80, 3) and frame.dtype == np.uint8

    render_test(
        lambda render_mode=None: parallel_to_aec(make_parallel(render_mode=render_mode, render_size=(80, 60))),
        custom_tests={"rgb_array": check},
    )
    # Not a blank image: the robots and the checker ground give many distinct colours.
    assert len(np.unique(frames[0].reshape(-1, 3), axis=0)) > 20


def test_state():
    state_test(parallel_to_aec(make_parallel()), make_parallel(), num_cycles=10)


def test_spaces_and_types(par_env):
    obs, infos = par_env.reset(seed=3)
    assert par_env.agents == ["humanoid_0", "humanoid_1"]
    assert set(infos) == set(par_env.agents)
    for agent, o in obs.items():
        space = par_env.observation_space(agent)
        assert space is par_env.observation_space(agent)
        assert o.dtype == np.float32 and o.shape == space.shape
        assert space.contains(o)
    assert par_env.state().shape == par_env.state_space.shape
    assert par_env.state().dtype == np.float32
    actions = {a: par_env.action_space(a).sample() * 0.1 for a in par_env.agents}
    _, rewards, terms, truncs, _ = par_env.step(actions)
    for agent in actions:
        assert type(rewards[agent]) is float
        assert type(terms[agent]) is bool and type(truncs[agent]) is bool


def _rollout(seed, steps, action_seed=7):
    """Observations, rewards, flags and infos of `steps` steps with seeded random actions
    (resets with seed=None when an episode ends, continuing the seed's sequence)."""
    env = make_parallel()
    rng = np.random.default_rng(action_seed)
    obs, infos = env.reset(seed=seed)
    trace = [("reset", obs, infos)]
    for _ in range(steps):
        if not env.agents:
            obs, infos = env.reset()
            trace.append(("reset", obs, infos))
            continue
        actions = {a: rng.uniform(-0.5, 0.5, env.action_space(a).shape).astype(np.float32) for a in env.agents}
        trace.append(("step",) + env.step(actions) + (env.state(),))
    return trace


def _equal(a, b):
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_equal(a[k], b[k]) for k in a)
    if isinstance(a, (tuple, list)):
        return len(a) == len(b) and all(_equal(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray):
        return a.dtype == b.dtype and np.array_equal(a, b)
    return type(a) is type(b) and a == b


def test_same_seed_gives_identical_100_steps():
    # PettingZoo 1.27.0's parallel_seed_test compares a single step; this rolls out 100
    # steps (several 25-step episodes, auto-reset included) and compares everything exactly.
    a, b = _rollout(11, 100), _rollout(11, 100)
    assert len(a) == len(b) > 100
    assert sum(1 for t in a if t[0] == "reset") >= 2, "expected several episodes"
    for i, (x, y) in enumerate(zip(a, b)):
        assert _equal(x, y), f"rollouts differ at entry {i}"
    assert any("episode" in info for t in a if t[0] == "step" for info in t[5].values())
    # The check can fail: another seed gives other observations.
    c = _rollout(12, 5)
    assert not _equal(a[0][1], c[0][1])


def test_pettingzoo_registry():
    env = pettingzoo.make("parallel", interplay.ENV_ID, overrides=SHORT)
    assert isinstance(env, pettingzoo.ParallelEnv)
    assert isinstance(env, pettingzoo_env.InteractionTrackEnv)
    aec = pettingzoo.make("aec", interplay.ENV_ID, max_cycles=3, overrides=SHORT)
    assert isinstance(aec, pettingzoo.AECEnv)
    assert isinstance(interplay.make(), pettingzoo.ParallelEnv)


def test_overrides_as_keywords():
    env = interplay.parallel_env("scripted", env__episode_s=0.1)
    env.reset(seed=0)
    steps = 0
    while env.agents:
        env.step({a: np.zeros(env.action_space(a).shape, np.float32) for a in env.agents})
        steps += 1
    assert steps <= round(0.1 / env.vec_env.control_dt)


def test_episode_info_return_is_the_sum_of_rewards(par_env):
    par_env.reset(seed=1)
    total = {a: 0.0 for a in par_env.agents}
    last_info = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        while par_env.agents:
            _, rewards, _, _, infos = par_env.step({a: np.zeros(19, np.float32) for a in par_env.agents})
            for a, r in rewards.items():
                total[a] += r
            last_info.update({a: i for a, i in infos.items() if "episode" in i})
    for agent, info in last_info.items():
        assert info["episode"]["episode/return"] == pytest.approx(total[agent], rel=1e-5, abs=1e-5)


def test_a_g1_pair_from_its_preset():
    """The G1 preset by name, on scripted references: 29-dim actions (the G1's joints), the
    PettingZoo API holds, and a step moves the simulation."""
    env = interplay.parallel_env("robots/g1-handshake", overrides={**SHORT, "data.source": "scripted"})
    obs, _ = env.reset(seed=0)
    for agent in env.agents:
        assert env.action_space(agent).shape == (29,)
        assert env.observation_space(agent).contains(obs[agent])
    parallel_api_test(env, num_cycles=10)
    env.close()


#: A mixed pair on the scripted clips: person 0 an H1 (19 joints), person 1 a G1 (29).
MIXED = {**SHORT, "robot.joints": None, "robots": ["h1", "g1"]}


def test_a_mixed_pair_gives_each_agent_its_robots_spaces():
    env = interplay.parallel_env("scripted", overrides=MIXED)
    vec = env.vec_env
    assert vec.robots == ["h1", "g1"]
    assert vec.act_dims == [19, 29] and vec.act_dim == 29
    assert env.action_space("humanoid_0").shape == (19,)
    assert env.action_space("humanoid_1").shape == (29,)
    dims = [env.observation_space(a).shape[0] for a in env.possible_agents]
    assert dims == vec.policy_dims and dims[0] < dims[1]
    joints = [dict(vec.observation_layout(i)["policy"])["joint_pos_rel"] for i in range(2)]
    assert joints == [19, 29]
    obs, _ = env.reset(seed=3)
    for agent in env.possible_agents:
        assert env.observation_space(agent).contains(obs[agent]), agent
    # Each agent acts with its own action size; the H1 sees no padding.
    actions = {a: np.zeros(env.action_space(a).shape, np.float32) for a in env.agents}
    obs, rewards, terms, truncs, _ = env.step(actions)
    assert all(np.isfinite(r) for r in rewards.values())
    assert [o.shape[0] for o in obs.values()] == dims
    parallel_api_test(interplay.parallel_env("scripted", overrides=MIXED), num_cycles=20)
