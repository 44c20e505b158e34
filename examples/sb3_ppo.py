"""Parameter-shared PPO (Stable-Baselines3) on the interplay PettingZoo env via SuperSuit.

Install (torch is large: ~5 GB with the default PyPI wheels):

    pip install interplay supersuit==3.11.0 stable-baselines3==2.9.2    # or: pip install <checkout>

Run from anywhere (presets are bundled with the package):

    python sb3_ppo.py --timesteps 20000

Each robot is one slot of the SB3 VecEnv (IPPO with a shared policy, no centralized critic);
``--copies`` env copies run in ``--cpus`` worker processes (SuperSuit's ``ProcConcatVec``: each
worker gets a pickled copy of the env). Both robots' episode ends in the same step (one flag
for both), so SuperSuit needs no ``black_death`` wrapper. Do not pass ``seed=`` to the SB3
model with SuperSuit vec envs (``ConcatVecEnv`` has no ``seed``); the env is seeded on reset.
"""

import argparse
import time

import numpy as np
import supersuit as ss
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecMonitor

import interplay


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--preset", default="quickstart")
    p.add_argument("--timesteps", type=int, default=20_000)
    p.add_argument("--copies", type=int, default=2, help="env copies concatenated (x2 robots each)")
    p.add_argument("--cpus", type=int, default=2, help="worker processes (0: all in this process)")
    p.add_argument("--n-steps", type=int, default=256)
    p.add_argument("--out", default=None, help="save the model here (.zip)")
    args = p.parse_args()

    env = interplay.parallel_env(args.preset)
    vec = ss.pettingzoo_env_to_vec_env_v1(env)
    vec = ss.concat_vec_envs_v1(vec, args.copies, num_cpus=args.cpus, base_class="stable_baselines3")
    vec = VecMonitor(vec)
    model = PPO("MlpPolicy", vec, n_steps=args.n_steps, batch_size=256, n_epochs=5, learning_rate=3e-4, verbose=0)
    start = time.time()
    model.learn(total_timesteps=args.timesteps)
    returns = [e["r"] for e in model.ep_info_buffer]
    lengths = [e["l"] for e in model.ep_info_buffer]
    sps = model.num_timesteps / (time.time() - start)
    print(
        f"RESULT sb3+supersuit: {model.num_timesteps} agent-steps in {args.copies * 2} slots "
        f"({args.cpus} worker processes), mean episode return {np.mean(returns) if returns else float('nan'):.2f} "
        f"over the last {len(returns)} episodes (length {np.mean(lengths) if lengths else float('nan'):.1f}), "
        f"{sps:.0f} agent-steps/s"
    )
    if args.out:
        model.save(args.out)
        print(f"saved {args.out}")
    vec.close()


if __name__ == "__main__":
    main()
