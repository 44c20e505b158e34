"""Steps/s of the interaction env from Python: interplay.VecEnv (all scenes in one Rust call)
and the per-env PettingZoo path, against the raw Rust env (`interplay bench env`, same scenes).

    python benchmarks/vecenv_bench.py --n-envs 8 --steps 200 --threads 2

Each path steps the same `n_envs` quickstart scenes with zero actions for `--steps` control
steps after `--warmup` steps. "raw" is the same env stepped by a Rust loop with no Python in
between (observations and rewards included); overhead = 1 - path / raw. The
`interplay bench env` figures (the quickstart experiment's env, each physics backend) are
printed for reference.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np


def bench_vecenv(n_envs: int, steps: int, warmup: int) -> float:
    import interplay

    env = interplay.VecEnv(n_envs, "quickstart")
    env.reset(seed=0)
    actions = np.zeros((n_envs, env.n_agents, env.act_dim), np.float32)
    for _ in range(warmup):
        env.step(actions)
    start = time.perf_counter()
    for _ in range(steps):
        env.step(actions)
    return n_envs * steps / (time.perf_counter() - start)


def bench_pettingzoo(n_envs: int, steps: int, warmup: int) -> float:
    """`n_envs` ParallelEnv instances stepped one after another (dicts in and out)."""
    import interplay

    envs = [interplay.parallel_env("quickstart") for _ in range(n_envs)]
    zero = {a: np.zeros(envs[0].action_space(a).shape, np.float32) for a in envs[0].possible_agents}
    for i, e in enumerate(envs):
        e.reset(seed=i)

    def run(n: int) -> None:
        for _ in range(n):
            for i, e in enumerate(envs):
                if not e.agents:
                    e.reset()
                e.step({a: zero[a] for a in e.agents})

    run(warmup)
    start = time.perf_counter()
    run(steps)
    return n_envs * steps / (time.perf_counter() - start)


def bench_raw(n_envs: int, steps: int, warmup: int) -> float:
    """The same scenes stepped by a Rust loop (no Python per step): ``_core.VecEnv.bench_raw``."""
    import interplay

    env = interplay.VecEnv(n_envs, "quickstart")
    env.reset(seed=0)
    env._env.bench_raw(warmup)
    return n_envs * steps / env._env.bench_raw(steps)


def bench_cli(n_envs: int, threads: int) -> list[dict]:
    """``interplay bench env --json`` (the quickstart experiment's env) in a subprocess."""
    cmd = [sys.executable, "-m", "interplay.cli", "bench", "env", "--n-envs", str(n_envs)]
    cmd += ["--seconds", "2", "--threads", str(threads), "--json"]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return [json.loads(line) for line in out.splitlines() if line.startswith("{")]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--n-envs", type=int, default=8)
    p.add_argument("--steps", type=int, default=200)
    p.add_argument("--warmup", type=int, default=20)
    p.add_argument("--threads", type=int, default=0, help="rayon threads (0: every core)")
    args = p.parse_args()
    if args.threads:
        os.environ["RAYON_NUM_THREADS"] = str(args.threads)
    threads = args.threads or os.cpu_count() or 1
    cli = bench_cli(args.n_envs, threads)
    raw = bench_raw(args.n_envs, args.steps, args.warmup)
    vec = bench_vecenv(args.n_envs, args.steps, args.warmup)
    pz = bench_pettingzoo(args.n_envs, args.steps, args.warmup)
    print(f"scenes {args.n_envs}, {args.steps} steps, {threads} threads")
    print(f"{'path':<34}{'steps/s':>10}{'overhead':>10}")
    rows = [("raw Rust env (same scenes)", raw), ("interplay.VecEnv", vec), ("PettingZoo ParallelEnv x n", pz)]
    for name, v in rows:
        print(f"{name:<34}{v:>10.0f}{100 * (1 - v / raw):>9.1f}%")
    for row in cli:
        print(f"interplay bench env ({row['backend']}): {row['env_steps_per_s']:.0f} env steps/s")


if __name__ == "__main__":
    main()
