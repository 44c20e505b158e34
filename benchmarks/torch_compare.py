#!/usr/bin/env python3
"""PPO mini-batch update: interplay (candle, Rust) vs PyTorch CPU, measured in the same run.

The update (identical in both): batch 4096; actor 200-512-256-128-19 ELU with a state-independent
log-std, critic 200-512-256-128-1 ELU (536,871 parameters); diagonal-Gaussian log-prob and
entropy; clipped surrogate (eps 0.2) + clipped value loss (0.5 * MSE) - 0.01 * entropy; backward;
global grad-norm clip at 1.0; Adam (no weight decay).

Usage: python benchmarks/torch_compare.py [--threads 2] [--reps 20]
Runs `cargo bench -p interplay-algos --bench ppo_update` for the Rust side (build it first, or let
this script build it), times PyTorch before and after it, and prints the ratio candle / torch of
the median and of the best times. Needs `torch` (plain `pip install torch`).
"""

import argparse
import os
import statistics
import subprocess
import sys
import time

B, OBS, ACT = 4096, 200, 19


def torch_update_times(threads: int, reps: int) -> list:
    import torch
    from torch import nn

    torch.set_num_threads(threads)
    torch.manual_seed(0)

    def mlp(out):
        return nn.Sequential(
            nn.Linear(OBS, 512), nn.ELU(), nn.Linear(512, 256), nn.ELU(),
            nn.Linear(256, 128), nn.ELU(), nn.Linear(128, out))

    actor, critic = mlp(ACT), mlp(1)
    log_std = nn.Parameter(torch.zeros(ACT))
    params = list(actor.parameters()) + [log_std] + list(critic.parameters())
    assert sum(p.numel() for p in params) == 536_871
    opt = torch.optim.Adam(params, lr=1e-4, eps=1e-8)
    obs, actions = torch.randn(B, OBS), torch.randn(B, ACT)
    old_lp, adv = torch.randn(B) - 26.0, torch.randn(B)
    old_v, ret = torch.randn(B), torch.randn(B)
    half_log_2pi = 0.9189385332046727

    def update():
        mean = actor(obs)
        z = (actions - mean) / log_std.exp()
        lp = (-0.5 * z * z - log_std - half_log_2pi).sum(1)
        ent = (0.5 + half_log_2pi + log_std).sum()
        v = critic(obs).squeeze(1)
        ratio = (lp - old_lp).exp()
        pol = torch.maximum(-adv * ratio, -adv * ratio.clamp(0.8, 1.2)).mean()
        vc = old_v + (v - old_v).clamp(-0.2, 0.2)
        vl = 0.5 * torch.maximum((v - ret) ** 2, (vc - ret) ** 2).mean()
        loss = pol + vl - 0.01 * ent
        opt.zero_grad(set_to_none=True)
        loss.backward()
        nn.utils.clip_grad_norm_(params, 1.0)
        opt.step()

    for _ in range(3):
        update()
    out = []
    for _ in range(reps):
        t = time.perf_counter()
        update()
        out.append((time.perf_counter() - t) * 1e3)
    return out


def candle_times(threads: int, reps: int) -> dict:
    env = dict(os.environ, BENCH_REPS=str(reps), RAYON_NUM_THREADS=str(threads),
               CANDLE_NUM_THREADS=str(threads))
    cmd = ["cargo", "bench", "-q", "-p", "interplay-algos", "--bench", "ppo_update"]
    res = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
    if res.returncode != 0:
        sys.exit(f"cargo bench failed:\n{res.stderr[-4000:]}")
    rows = {}
    for line in res.stdout.splitlines():
        parts = line.split()
        if len(parts) == 3 and not line.startswith("#"):
            rows[parts[0]] = (float(parts[1]), float(parts[2]))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--reps", type=int, default=20)
    args = ap.parse_args()
    before = torch_update_times(args.threads, args.reps)
    rust = candle_times(args.threads, args.reps)
    after = torch_update_times(args.threads, args.reps)
    t_med = min(statistics.median(before), statistics.median(after))
    t_min = min(before + after)
    print(f"PPO mini-batch update, batch {B}, {args.threads} threads (median / best, ms)")
    print(f"  {'torch_update':36s} {t_med:8.1f} / {t_min:8.1f}")
    for name, (med, best) in rust.items():
        line = f"  {name:36s} {med:8.1f} / {best:8.1f}"
        if name.endswith("_update"):
            line += f"   ratio vs torch: {med / t_med:.2f}x median, {best / t_min:.2f}x best"
        print(line)


if __name__ == "__main__":
    main()
