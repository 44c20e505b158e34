"""A CleanRL-style single-file PPO (shared actor and critic for both robots) on
``interplay.VecEnv``: every scene stepped in one Rust call, numpy in and out.

Install (torch is ~5 GB with the default PyPI wheels):

    pip install interplay torch    # or: pip install <checkout>

Run from anywhere:

    python cleanrl_ppo.py --iterations 10

Each (scene, robot) pair is one row of the batch. Flags follow the VecEnv (the Rust
learner's convention): a robot that fell is ``terminated`` (no bootstrap) and its partner
``truncated`` (bootstrapped from ``final_policy_obs``, the scene's pre-reset observation);
scenes reset themselves. Metric names are CleanRL's (``charts/episodic_return``, ...).
"""

import argparse
import time

import numpy as np
import torch
from torch import nn
from torch.distributions import Normal

import interplay


def layer(i, o, std=np.sqrt(2)):
    lin = nn.Linear(i, o)
    nn.init.orthogonal_(lin.weight, std)
    nn.init.zeros_(lin.bias)
    return lin


class Agent(nn.Module):
    def __init__(self, obs_dim, act_dim, hidden=256, init_std=0.3):
        super().__init__()
        self.critic = nn.Sequential(layer(obs_dim, hidden), nn.Tanh(), layer(hidden, hidden), nn.Tanh(), layer(hidden, 1, 1.0))
        self.actor = nn.Sequential(layer(obs_dim, hidden), nn.Tanh(), layer(hidden, hidden), nn.Tanh(), layer(hidden, act_dim, 0.01))
        self.log_std = nn.Parameter(torch.full((act_dim,), float(np.log(init_std))))

    def value(self, x):
        return self.critic(x).squeeze(-1)

    def act(self, x, action=None):
        dist = Normal(self.actor(x), self.log_std.exp())
        if action is None:
            action = dist.sample()
        return action, dist.log_prob(action).sum(-1), dist.entropy().sum(-1), self.value(x)


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--preset", default="quickstart")
    p.add_argument("--n-envs", type=int, default=8)
    p.add_argument("--n-steps", type=int, default=64)
    p.add_argument("--iterations", type=int, default=10)
    p.add_argument("--lr", type=float, default=1e-4)
    p.add_argument("--epochs", type=int, default=5)
    p.add_argument("--minibatches", type=int, default=4)
    p.add_argument("--gamma", type=float, default=0.99)
    p.add_argument("--lam", type=float, default=0.95)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--torch-threads", type=int, default=1, help="torch intra-op threads (see the docstring)")
    args = p.parse_args()
    # torch's OpenMP threads spin-wait between ops on the cores the Rust env steps on: on
    # 2 cores the CleanRL loop ran at 20 scene-steps/s with torch's default, 336 with 1 thread.
    torch.set_num_threads(args.torch_threads)
    torch.manual_seed(args.seed)

    env = interplay.VecEnv(args.n_envs, args.preset)
    rows = env.n_envs * env.n_agents
    agent = Agent(env.policy_dim, env.act_dim)
    opt = torch.optim.Adam(agent.parameters(), lr=args.lr, eps=1e-5)
    T = args.n_steps
    obs_buf = torch.zeros(T, rows, env.policy_dim)
    act_buf = torch.zeros(T, rows, env.act_dim)
    logp_buf, rew_buf, val_buf = torch.zeros(T, rows), torch.zeros(T, rows), torch.zeros(T, rows)
    cut_buf, next_val_buf = torch.zeros(T, rows), torch.zeros(T, rows)

    out = env.reset(args.seed)
    obs = torch.as_tensor(out["policy_obs"]).reshape(rows, -1)
    ep_ret, ep_len = np.zeros(rows), np.zeros(rows)
    finished, start, steps = [], time.time(), 0
    for it in range(args.iterations):
        for t in range(T):
            with torch.no_grad():
                action, logp, _, value = agent.act(obs)
            out = env.step(action.numpy().reshape(env.n_envs, env.n_agents, env.act_dim))
            steps += env.n_envs
            rew = torch.as_tensor(out["rewards"]).reshape(rows)
            term = torch.as_tensor(out["terminated"]).reshape(rows).float()
            done_env = np.repeat(out["episode_done"], env.n_agents)
            nxt = torch.as_tensor(out["policy_obs"]).reshape(rows, -1)
            final = torch.as_tensor(out["final_policy_obs"]).reshape(rows, -1)
            with torch.no_grad():
                # Bootstrap from the next observation, or the pre-reset one where a scene ended.
                boot = agent.value(torch.where(torch.as_tensor(done_env)[:, None], final, nxt))
            obs_buf[t], act_buf[t], logp_buf[t], val_buf[t] = obs, action, logp, value
            rew_buf[t], next_val_buf[t] = rew, boot * (1.0 - term)  # no bootstrap after a fall
            ep_ret += rew.numpy()
            ep_len += 1
            for r in np.flatnonzero(done_env):
                finished.append((ep_ret[r], ep_len[r]))
                ep_ret[r], ep_len[r] = 0.0, 0
            cut_buf[t] = torch.as_tensor(done_env, dtype=torch.float32)  # the episode stops here
            obs = nxt
        # GAE over the rollout; a scene's episode boundary cuts the recursion.
        adv = torch.zeros(T, rows)
        last = torch.zeros(rows)
        for t in reversed(range(T)):
            delta = rew_buf[t] + args.gamma * next_val_buf[t] - val_buf[t]
            last = delta + args.gamma * args.lam * (1.0 - cut_buf[t]) * last
            adv[t] = last
        ret = adv + val_buf
        b_obs, b_act = obs_buf.reshape(-1, env.policy_dim), act_buf.reshape(-1, env.act_dim)
        b_logp, b_adv, b_ret = logp_buf.reshape(-1), adv.reshape(-1), ret.reshape(-1)
        n = b_obs.shape[0]
        mb = n // args.minibatches
        for _ in range(args.epochs):
            perm = torch.randperm(n)
            for k in range(args.minibatches):
                idx = perm[k * mb : (k + 1) * mb]
                _, logp, ent, v = agent.act(b_obs[idx], b_act[idx])
                ratio = (logp - b_logp[idx]).exp()
                a = b_adv[idx]
                a = (a - a.mean()) / (a.std() + 1e-8)
                pg = torch.max(-a * ratio, -a * ratio.clamp(0.8, 1.2)).mean()
                v_loss = 0.5 * (v - b_ret[idx]).pow(2).mean()
                loss = pg + 0.5 * v_loss
                opt.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(agent.parameters(), 1.0)
                opt.step()
        recent = finished[-50:]
        mean_ret = float(np.mean([r for r, _ in recent])) if recent else float("nan")
        sps = steps / (time.time() - start)
        print(f"iteration {it}: charts/episodic_return {mean_ret:.2f}, losses/value_loss {v_loss.item():.3f}, charts/SPS {sps:.0f}")
    print(
        f"RESULT cleanrl-style ppo: {args.iterations} iterations x {args.n_envs} scenes x {T} steps, "
        f"charts/episodic_return {mean_ret:.2f} per robot (last {len(finished[-50:])} episodes), "
        f"{steps / (time.time() - start):.0f} scene-steps/s"
    )


if __name__ == "__main__":
    main()
