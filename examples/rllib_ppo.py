"""Multi-agent PPO (RLlib, new API stack) on the interplay PettingZoo env.

Install (torch is ~5 GB with the default PyPI wheels; ray[rllib] pins gymnasium 1.2.x):

    pip install interplay "ray[rllib]" torch    # or: pip install <checkout>

Run from anywhere:

    python rllib_ppo.py --iterations 5

Both robots map to one shared policy (parameter sharing, like the native learner's shared
actor). ``ParallelPettingZooEnv`` ends an episode when every agent is terminated or every
agent is truncated; interplay's rule gives both robots the same flag in the same step, so an
episode with a fall ends cleanly. The env is created in each Ray env-runner process from the
registered creator (``num_env_runners`` workers). Actions are sent raw and clipped to the
env's Box (``normalize_actions=False``): RLlib's default would rescale the policy's unit-scale
output to the full +-10 Box.
"""

import argparse
import os
import time

os.environ.setdefault("RAY_AUTH_MODE", "disabled")

import ray  # noqa: E402
from ray.rllib.algorithms.ppo import PPOConfig  # noqa: E402
from ray.rllib.core.rl_module.multi_rl_module import MultiRLModuleSpec  # noqa: E402
from ray.rllib.core.rl_module.rl_module import RLModuleSpec  # noqa: E402
from ray.rllib.env.wrappers.pettingzoo_env import ParallelPettingZooEnv  # noqa: E402
from ray.tune.registry import register_env  # noqa: E402

import interplay  # noqa: E402


def make_env(cfg):
    return ParallelPettingZooEnv(interplay.parallel_env(cfg.get("preset", "quickstart")))


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--preset", default="quickstart")
    p.add_argument("--iterations", type=int, default=5)
    p.add_argument("--batch", type=int, default=1000, help="env steps per iteration")
    p.add_argument("--runners", type=int, default=1, help="env-runner processes")
    args = p.parse_args()

    ray.init(num_cpus=max(2, args.runners + 1), include_dashboard=False, log_to_driver=False)
    register_env("interplay", make_env)
    config = (
        PPOConfig()
        # Raw actions clipped to the Box (as SB3 does). RLlib's default, normalize_actions=True,
        # would map the policy's unit-scale output onto the whole +-10 Box: wild PD targets.
        .environment("interplay", env_config={"preset": args.preset}, normalize_actions=False, clip_actions=True)
        # A generous sample timeout: on a busy machine RLlib's default returns no samples.
        .env_runners(num_env_runners=args.runners, sample_timeout_s=600)
        .multi_agent(policies={"shared"}, policy_mapping_fn=lambda agent_id, episode, **kw: "shared")
        .rl_module(rl_module_spec=MultiRLModuleSpec(rl_module_specs={"shared": RLModuleSpec()}))
        .training(train_batch_size_per_learner=args.batch, minibatch_size=250, num_epochs=2, lr=3e-4)
    )
    algo = config.build_algo()
    start = time.time()
    ret = float("nan")
    for i in range(args.iterations):
        result = algo.train()
        runners = result.get("env_runners", {})
        ret = runners.get("episode_return_mean", float("nan"))
        print(
            f"iteration {i}: episode_return_mean {ret:.2f}, episode_len_mean "
            f"{runners.get('episode_len_mean', float('nan')):.1f}, env steps "
            f"{runners.get('num_env_steps_sampled_lifetime', 'n/a')}"
        )
    print(
        f"RESULT rllib: {args.iterations} PPO iterations x {args.batch} env steps in "
        f"{time.time() - start:.0f} s, episode_return_mean {ret:.2f} (sum over both robots)"
    )
    algo.stop()
    ray.shutdown()
    if ret != ret:  # NaN: no episode finished, nothing was learned from
        raise SystemExit("no episode finished (episode_return_mean is NaN)")


if __name__ == "__main__":
    main()
