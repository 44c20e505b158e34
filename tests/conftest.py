"""Shared fixtures: small episodes so the suite stays fast on 2 cores."""

import pytest

import interplay

#: Short episodes (25 control steps at 50 Hz) for the API tests.
SHORT = {"env.episode_s": 0.5}

#: The smallest learner that still runs every part of PPO.
TINY_TRAIN = [
    "run.iterations=2",
    "run.n_envs=1",
    "run.eval_episodes=1",
    "run.threads=1",
    "env.episode_s=0.3",
    "learner.ppo.n_steps=8",
    "learner.ppo.n_epochs=1",
    "learner.ppo.n_minibatches=1",
    "learner.ppo.network.actor_hidden=[16]",
    "learner.ppo.network.critic_hidden=[16]",
]


def make_parallel(render_mode=None, max_cycles=None, **kw):
    """The scripted-pair PettingZoo env with short episodes."""
    return interplay.parallel_env("scripted", render_mode=render_mode, max_cycles=max_cycles, overrides=SHORT, **kw)


@pytest.fixture
def par_env():
    env = make_parallel()
    yield env
    env.close()
