"""BenchMARL's MAPPO (or IPPO, MASAC) on the interplay env, from BenchMARL's own `Experiment`.

Install (torch is ~5 GB with the default wheels; benchmarl 1.5.2 needs torchrl < 0.12):

    pip install interplay benchmarl==1.5.2 torchrl==0.11.1 tensordict==0.11.0

Run from anywhere (presets are bundled with the package):

    python benchmarl_mappo.py --iterations 10
    python benchmarl_mappo.py --algorithm masac

The task is `interplay.benchmarl_task.InterplayTask.QUICKSTART`: interplay's batched TorchRL
env (`--n-envs` scenes in one Rust call), agent group `humanoid` with shared parameters, the
global `state` for MAPPO's and MASAC's centralized critics, evaluation rollouts as long as an
episode. Everything else is BenchMARL's YAML defaults, scaled down to a few small iterations.
"""

import argparse
import csv
import tempfile
import time
from pathlib import Path

import torch
from benchmarl.algorithms import IppoConfig, MappoConfig, MasacConfig
from benchmarl.experiment import Experiment, ExperimentConfig
from benchmarl.models import MlpConfig

from interplay.benchmarl_task import InterplayTask

ALGORITHMS = {"mappo": MappoConfig, "ippo": IppoConfig, "masac": MasacConfig}


def last_value(folder: Path, name: str):
    """The last value of a scalar in BenchMARL's CSV log (`<folder>/**/scalars/<name>.csv`, the
    metric name with `_` for `/`)."""
    for path in folder.rglob(f"scalars/{name}.csv"):
        rows = list(csv.reader(path.open()))
        if rows:
            return float(rows[-1][-1])
    return None


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--algorithm", choices=sorted(ALGORITHMS), default="mappo")
    p.add_argument("--iterations", type=int, default=10)
    p.add_argument("--frames", type=int, default=2000, help="frames (scene steps) per iteration")
    p.add_argument("--n-envs", type=int, default=8, help="scenes per Rust call")
    p.add_argument("--preset", default=None, help="experiment preset or task id (default: the task's)")
    p.add_argument("--torch-threads", type=int, default=1, help="torch intra-op threads (see examples/README.md)")
    args = p.parse_args()
    # torch's OpenMP threads spin-wait on the cores the Rust env steps on.
    torch.set_num_threads(args.torch_threads)

    task = InterplayTask.QUICKSTART.get_task(None if args.preset is None else {"preset": args.preset})
    out = Path(tempfile.mkdtemp(prefix="benchmarl-"))
    config = ExperimentConfig.get_from_yaml()
    config.max_n_iters = args.iterations
    config.max_n_frames = None
    config.on_policy_collected_frames_per_batch = args.frames
    config.on_policy_n_envs_per_worker = args.n_envs
    config.on_policy_n_minibatch_iters = 4
    config.on_policy_minibatch_size = 400
    config.off_policy_collected_frames_per_batch = args.frames
    config.off_policy_n_envs_per_worker = args.n_envs
    config.off_policy_n_optimizer_steps = 32
    config.off_policy_train_batch_size = 256
    config.off_policy_memory_size = 100_000
    config.evaluation = True
    config.evaluation_interval = args.frames * args.iterations  # once, after the last iteration
    config.evaluation_episodes = 2
    config.render = False
    config.loggers = ["csv"]
    config.save_folder = str(out)
    config.checkpoint_at_end = False

    experiment = Experiment(
        task=task,
        algorithm_config=ALGORITHMS[args.algorithm].get_from_yaml(),
        model_config=MlpConfig.get_from_yaml(),
        critic_model_config=MlpConfig.get_from_yaml(),
        seed=0,
        config=config,
    )
    t0 = time.time()
    experiment.run()
    seconds = time.time() - t0
    train = last_value(out, "collection_humanoid_reward_episode_reward_mean")
    evaluation = last_value(out, "eval_humanoid_reward_episode_reward_mean")
    fmt = lambda v: "n/a" if v is None else f"{v:.1f}"  # noqa: E731
    print(
        f"RESULT benchmarl: {args.algorithm} {experiment.n_iters_performed} iterations x {args.frames} frames "
        f"({args.n_envs} scenes per Rust call) in {seconds:.0f} s, last mean episode reward per robot "
        f"{fmt(train)} (training), {fmt(evaluation)} (evaluation)"
    )


if __name__ == "__main__":
    main()
