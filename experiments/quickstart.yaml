# Quickstart: two H1 robots learn the scripted reach-to-handshake pair on 2 cores.
# interplay train experiments/quickstart.yaml
#
# Why these settings differ from base.yaml (measured on this pair, 8 envs):
# - init_std 0.3: at 1.0 the exploration noise alone knocks the robots over (episodes
#   of ~30 of 150 steps) and the action-rate penalty (-3.8 per step) outweighs tracking.
# - fixed learning rate 1e-4: with `adaptive` the per-mini-batch KL stays above 0.01
#   even at lr 1e-5, so the rate sits at its 1e-5 floor from the first iteration and
#   the policy barely moves.
# - entropy 0: the bonus otherwise widens the action distribution again.
# - reset at frame 0: the evaluation protocol; every training episode plays the clip.
# Measured (release, 2 shared cores, 3.3 min): deterministic eval before → after training:
# success 1.0 → 1.0, E_g-MPJPE 178 → 159 mm, E_MPJPE 78 → 79 mm, Contact F1 0 → 0.04.
# Not yet a clear win on every metric: the training return plateaus (~700 of ~1000) with
# falls in about half of the episodes, and 400 iterations do not do better.
extends: base.yaml
name: quickstart
description: PPO with a shared actor on the scripted handshake-reach pair; a small budget.
data:
  source: scripted
env:
  clips: {clip: reach_hands}
  episode_s: 4.0
  reset:
    sampling: start
algo:
  learning_rate: 1.0e-4
  lr_schedule: fixed
  entropy_coef: 0.0
  network:
    init_std: 0.3
run:
  iterations: 200
  n_envs: 8
  eval_episodes: 4
