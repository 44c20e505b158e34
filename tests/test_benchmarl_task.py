"""The BenchMARL task (skipped without benchmarl; scripts/clients.sh's .venv-benchmarl has it)."""

import pytest

pytest.importorskip("benchmarl")

from benchmarl.algorithms import MappoConfig  # noqa: E402
from benchmarl.experiment import Experiment, ExperimentConfig  # noqa: E402
from benchmarl.models import MlpConfig  # noqa: E402

from interplay.benchmarl_task import InterplayTask  # noqa: E402


def test_task_specs_come_from_the_env():
    task = InterplayTask.SCRIPTED.get_task({"overrides": {"env.episode_s": 0.5}, "action_clip": 2.0})
    env = task.get_env_fun(num_envs=2, continuous_actions=True, seed=0, device="cpu")()
    vec = env.vec
    assert task.group_map(env) == {"humanoid": ["humanoid_0", "humanoid_1"]}
    assert task.max_steps(env) == vec.max_episode_steps == 25
    obs = task.observation_spec(env)
    assert obs["humanoid", "observation"].shape == (2, vec.policy_dim) and "state" not in obs.keys()
    assert task.state_spec(env)["state"].shape == (vec.state_dim,)
    act = task.action_spec(env)["humanoid", "action"]
    assert act.shape == (2, vec.act_dim) and act.space.high.max() == 2.0
    with pytest.raises(TypeError):
        InterplayTask.SCRIPTED.get_task({"no_such_key": 1})


def test_mappo_runs_from_benchmarls_experiment(tmp_path):
    task = InterplayTask.SCRIPTED.get_task({"overrides": {"env.episode_s": 0.3}})
    config = ExperimentConfig.get_from_yaml()
    config.max_n_iters, config.max_n_frames = 1, None
    config.on_policy_collected_frames_per_batch, config.on_policy_n_envs_per_worker = 60, 2
    config.on_policy_n_minibatch_iters, config.on_policy_minibatch_size = 1, 30
    config.evaluation, config.render, config.loggers = False, False, []
    config.save_folder, config.checkpoint_at_end = str(tmp_path), False
    experiment = Experiment(
        task=task,
        algorithm_config=MappoConfig.get_from_yaml(),
        model_config=MlpConfig.get_from_yaml(),
        critic_model_config=MlpConfig.get_from_yaml(),
        seed=0,
        config=config,
    )
    experiment.run()
    assert experiment.n_iters_performed == 1 and experiment.total_frames == 60
