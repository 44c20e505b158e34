"""Parameter-shared PPO (Stable-Baselines3) on the interplay PettingZoo env via SuperSuit.

Install (CPU torch is large, ~5 GB with the default wheels):

    pip install "interplay[pettingzoo]" supersuit==3.11.0 stable-baselines3==2.9.2

Run from the repository root (the preset is found under experiments/):

    python examples/sb3_ppo.py --timesteps 20000

Each robot is one slot of the SB3 VecEnv (IPPO with a shared policy, no centralized critic).
`black_death_v3` keeps a robot that fell in the batch with zero observations until its
partner's episode ends too (SuperSuit requires a fixed agent count). Do not pass `seed=` to
the SB3 model with SuperSuit vec envs (`ConcatVecEnv` has no `seed`); the env is seeded on
reset instead.
"""

import argparse

import supersuit as ss
from stable_baselines3 import PPO

import interplay


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--preset", default="quickstart")
    p.add_argument("--timesteps", type=int, default=20_000)
    p.add_argument("--copies", type=int, default=2, help="env copies concatenated (x2 robots each)")
    p.add_argument("--out", default="runs/sb3_ppo")
    args = p.parse_args()

    env = interplay.parallel_env(args.preset)
    env = ss.black_death_v3(env)
    vec = ss.pettingzoo_env_to_vec_env_v1(env)
    vec = ss.concat_vec_envs_v1(vec, args.copies, num_cpus=0, base_class="stable_baselines3")
    model = PPO("MlpPolicy", vec, n_steps=256, batch_size=256, n_epochs=5, learning_rate=3e-4, verbose=1)
    model.learn(total_timesteps=args.timesteps)
    model.save(args.out)
    print(f"saved {args.out}.zip")


if __name__ == "__main__":
    main()
