"""interplay.VecEnv: numpy layouts, auto-reset, episode statistics, errors."""

import numpy as np
import pytest

import interplay

from conftest import SHORT


@pytest.fixture(scope="module")
def vec():
    return interplay.VecEnv(2, "scripted", overrides=SHORT)


def test_shapes_and_dtypes(vec):
    out = vec.reset(seed=0)
    e, a = vec.n_envs, vec.n_agents
    assert (e, a) == (2, 2)
    assert vec.agent_names == ["humanoid_0", "humanoid_1"]
    want = {
        "policy_obs": ((e, a, vec.policy_dim), np.float32),
        "critic_obs": ((e, a, vec.critic_dim), np.float32),
        "state": ((e, vec.state_dim), np.float32),
        "rewards": ((e, a), np.float32),
        "terminated": ((e, a), np.bool_),
        "truncated": ((e, a), np.bool_),
        "active": ((e, a), np.bool_),
        "episode_done": ((e,), np.bool_),
        "final_policy_obs": ((e, a, vec.policy_dim), np.float32),
        "final_state": ((e, vec.state_dim), np.float32),
    }
    for key, (shape, dtype) in want.items():
        assert out[key].shape == shape, key
        assert out[key].dtype == dtype, key
    assert out["active"].all()
    layout = vec.observation_layout()
    assert sum(d for _, d in layout["policy"]) == vec.policy_dim
    assert sum(d for _, d in layout["critic"]) == vec.critic_dim
    assert 2 * sum(d for _, d in layout["state"]) == vec.state_dim
    low, high = vec.bounds("action")
    assert low.shape == (vec.act_dim,) and low.dtype == np.float32 and (low <= high).all()


def test_scene_seeding_matches_a_single_env(vec):
    # Scene e is seeded from (seed, e): scene 0 of two equals the only scene of one.
    one = interplay.VecEnv(1, "scripted", overrides=SHORT)
    two = vec.reset(seed=5)
    single = one.reset(seed=5)
    np.testing.assert_array_equal(two["policy_obs"][0], single["policy_obs"][0])
    actions = np.full((2, 2, vec.act_dim), 0.1, np.float32)
    np.testing.assert_array_equal(vec.step(actions)["rewards"][0], one.step(actions[:1])["rewards"][0])


def test_auto_reset_and_episode_return(vec):
    out = vec.reset(seed=2)
    returns = np.zeros((2, 2))
    steps = np.zeros(2, int)
    zeros = np.zeros((2, 2, vec.act_dim), np.float32)
    for _ in range(vec.max_episode_steps + 1):
        before = out["policy_obs"]
        out = vec.step(zeros)
        returns += out["rewards"]
        steps += 1
        if out["episode_done"].any():
            break
    done = np.flatnonzero(out["episode_done"])
    assert done.size > 0, "an episode must end within max_episode_steps"
    info = out["episode_info"]
    # One value per agent of each finished scene, env-major.
    expected = returns[done].reshape(-1)
    np.testing.assert_allclose(info["episode/return"], expected, rtol=1e-4, atol=1e-4)
    np.testing.assert_array_equal(info["episode/length"], np.repeat(steps[done], 2))
    e = done[0]
    # The scene was reset: its observation is a fresh start, the final one is kept apart.
    assert out["active"][e].all()
    assert not np.array_equal(out["final_policy_obs"][e], out["policy_obs"][e])
    assert before.shape == out["final_policy_obs"].shape


def test_action_errors_name_the_problem(vec):
    vec.reset(seed=0)
    with pytest.raises(interplay.EnvError, match=r"actions: shape \[2, 2, 3\], expected \[2, 2, 19\]"):
        vec.step(np.zeros((2, 2, 3), np.float32))
    bad = np.zeros((2, 2, vec.act_dim), np.float32)
    bad[1, 0, 4] = np.nan
    with pytest.raises(interplay.EnvError, match="non-finite action in env 1, agent 0"):
        vec.step(bad)
    assert issubclass(interplay.EnvError, interplay.InterplayError)


def test_config_errors_name_key_and_preset():
    with pytest.raises(interplay.ConfigError, match="episode_sss"):
        interplay.VecEnv(1, "scripted", {"env.episode_sss": 1.0})
    with pytest.raises(FileNotFoundError, match="unknown preset 'no_such_preset'"):
        interplay.VecEnv(1, "no_such_preset")


def test_override_strings():
    sets = interplay.override_strings({"env.episode_s": 2.0, "run.seeds": [1, 2]}, learner__ppo__gamma=0.9, x__y=True)
    assert sets == ["env.episode_s=2.0", "run.seeds=[1, 2]", "learner.ppo.gamma=0.9", "x.y=true"]


def test_render_frame(vec):
    vec.reset(seed=0)
    frame = vec.render(1, 64, 48)
    assert frame.shape == (48, 64, 3) and frame.dtype == np.uint8
    with pytest.raises(interplay.RenderError, match="no env 5"):
        vec.render(5, 8, 8)
