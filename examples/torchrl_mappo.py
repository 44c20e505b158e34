"""MAPPO (centralized critic on the global state) with TorchRL on the interplay PettingZoo env.

Install (torch is ~5 GB with the default wheels):

    pip install interplay torchrl==0.14.1    # or: pip install <checkout>

Run from anywhere (presets are bundled with the package):

    python torchrl_mappo.py --iterations 10

TorchRL's `PettingZooWrapper` groups `humanoid_0` and `humanoid_1` into one group `humanoid`
(shared parameters) with per-group reward/done/terminated keys. The critic is MAPPO's
centralized `MultiAgentMLP(centralised=True)` over both robots' observations (`--ippo`: a local
critic); `return_state=True` also exposes `env.state()` as the `state` key. `--native N` uses
`interplay.torchrl_env.InteractionTrackTorchEnv` instead: N scenes batched in one Rust call,
same keys (`("humanoid", "observation")`, ...). The actor's
TanhNormal keeps actions in [-1, 1] (PD target offsets of +-0.25 rad), well inside the
env's +-10 action Box. `check_env_specs` passes: observations are clipped to their Box.
"""

import argparse
import time

import torch
from tensordict.nn import NormalParamExtractor, TensorDictModule
from torch import nn
from torchrl.collectors import Collector
from torchrl.envs import PettingZooWrapper, RewardSum, TransformedEnv
from torchrl.envs.utils import check_env_specs
from torchrl.modules import MultiAgentMLP, ProbabilisticActor, TanhNormal
from torchrl.objectives import ClipPPOLoss, ValueEstimators

import interplay


def make_env(preset: str, native: int = 0) -> TransformedEnv:
    if native:  # every scene in one Rust call (interplay.torchrl_env), batch [native]
        from interplay.torchrl_env import InteractionTrackTorchEnv

        env = InteractionTrackTorchEnv(native, preset, seed=0)
    else:
        env = PettingZooWrapper(env=interplay.parallel_env(preset), return_state=True, use_mask=True, seed=0)
    return TransformedEnv(env, RewardSum(in_keys=[env.reward_key], out_keys=[("humanoid", "episode_reward")]))


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--preset", default="quickstart")
    p.add_argument("--iterations", type=int, default=10)
    p.add_argument("--frames", type=int, default=1000, help="frames per iteration")
    p.add_argument("--ippo", action="store_true", help="local critic (IPPO) instead of MAPPO")
    p.add_argument("--native", type=int, default=0, metavar="N", help="N scenes in interplay's batched TorchRL env instead of PettingZooWrapper")
    p.add_argument("--torch-threads", type=int, default=1, help="torch intra-op threads (see the docstring)")
    args = p.parse_args()
    # torch's OpenMP threads spin-wait between ops on the cores the Rust env steps on: on
    # 2 cores the CleanRL loop ran at 20 scene-steps/s with torch's default, 336 with 1 thread.
    torch.set_num_threads(args.torch_threads)

    env = make_env(args.preset, args.native)
    check_env_specs(env)
    spec = env.full_action_spec["humanoid", "action"]
    n_agents, act_dim = spec.shape[-2], spec.shape[-1]
    obs_dim = env.observation_spec["humanoid", "observation"].shape[-1]

    actor_net = nn.Sequential(
        MultiAgentMLP(obs_dim, 2 * act_dim, n_agents, centralised=False, share_params=True, depth=2, num_cells=256),
        NormalParamExtractor(),
    )
    actor = ProbabilisticActor(
        TensorDictModule(actor_net, in_keys=[("humanoid", "observation")], out_keys=[("humanoid", "loc"), ("humanoid", "scale")]),
        spec=spec,
        in_keys=[("humanoid", "loc"), ("humanoid", "scale")],
        out_keys=[("humanoid", "action")],
        distribution_class=TanhNormal,
        distribution_kwargs={"low": -1.0, "high": 1.0},
        return_log_prob=True,
    )
    critic_net = MultiAgentMLP(obs_dim, 1, n_agents, centralised=not args.ippo, share_params=True, depth=2, num_cells=256)
    critic = TensorDictModule(critic_net, in_keys=[("humanoid", "observation")], out_keys=[("humanoid", "state_value")])

    collector = Collector(env, actor, frames_per_batch=args.frames, total_frames=args.frames * args.iterations)
    loss = ClipPPOLoss(actor_network=actor, critic_network=critic, clip_epsilon=0.2, entropy_coeff=0.01)
    loss.set_keys(
        reward=env.reward_key,
        action=("humanoid", "action"),
        sample_log_prob=("humanoid", "action_log_prob"),
        value=("humanoid", "state_value"),
        done=("humanoid", "done"),
        terminated=("humanoid", "terminated"),
    )
    loss.make_value_estimator(ValueEstimators.GAE, gamma=0.99, lmbda=0.95)
    optim = torch.optim.Adam(loss.parameters(), lr=3e-4)

    start, mean = time.time(), float("nan")
    for i, batch in enumerate(collector):
        with torch.no_grad():
            loss.value_estimator(batch, params=loss.critic_network_params, target_params=loss.target_critic_network_params)
        for _ in range(4):
            out = loss(batch)
            total = out["loss_objective"] + out["loss_critic"] + out["loss_entropy"]
            optim.zero_grad()
            total.backward()
            torch.nn.utils.clip_grad_norm_(loss.parameters(), 1.0)
            optim.step()
        collector.update_policy_weights_()
        ret = batch.get(("next", "humanoid", "episode_reward"))[batch.get(("next", "humanoid", "done"))]
        mean = ret.mean().item() if ret.numel() else float("nan")
        print(f"iteration {i}: mean episode reward {mean:.3f} ({ret.numel()} agent-episodes ended)")
    print(
        f"RESULT torchrl {'ippo' if args.ippo else 'mappo'}{f' (native env, {args.native} scenes)' if args.native else ''}: "
        f"{args.iterations} iterations x {args.frames} frames "
        f"in {time.time() - start:.0f} s, last mean episode reward per robot {mean:.2f}"
    )


if __name__ == "__main__":
    main()
