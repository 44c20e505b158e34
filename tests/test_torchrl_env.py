"""The TorchRL-native batched env (skipped without torchrl; scripts/clients.sh's venv has it)."""

import pytest

torch = pytest.importorskip("torchrl") and pytest.importorskip("torch")

from torchrl.envs.utils import check_env_specs  # noqa: E402

from interplay.torchrl_env import InteractionTrackTorchEnv  # noqa: E402


def test_specs_and_the_episode_end_rule():
    env = InteractionTrackTorchEnv(3, "scripted", env__episode_s=0.5)
    check_env_specs(env)
    assert env.reward_key == ("humanoid", "reward") and env.batch_size == torch.Size([3])
    td = env.rollout(60, break_when_any_done=False)  # random actions in the +-10 Box: falls
    term, trunc = td["next", "terminated"], td["next", "truncated"]
    assert not (term & trunc).any() and term.any()
    group = td["next", "humanoid", "terminated"]  # [3, 60, 2, 1]: one flag for both robots
    assert (group.all(-2) == term).all() and (group.any(-2) == term).all()
    high = env.observation_spec["humanoid", "observation"].space.high.max()
    assert (td["next", "humanoid", "observation"].abs() <= high).all()


def test_same_seed_same_rollout():
    a, b = (InteractionTrackTorchEnv(2, "scripted", seed=4, env__episode_s=0.3) for _ in range(2))
    torch.manual_seed(0)
    ra = a.rollout(20, break_when_any_done=False)
    torch.manual_seed(0)
    rb = b.rollout(20, break_when_any_done=False)
    assert torch.equal(ra["next", "humanoid", "observation"], rb["next", "humanoid", "observation"])
