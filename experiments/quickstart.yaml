# Quickstart: two H1 robots learn the scripted reach-to-handshake pair on 2 cores.
# interplay train experiments/quickstart.yaml
#
# Why these settings differ from base.yaml (measured on this pair, 8 envs):
# - init_std 0.3: at 1.0 the exploration noise alone knocks the robots over (episodes
#   of ~30 of 150 steps) and the action-rate penalty (-3.8 per step) outweighs tracking.
# - fixed learning rate 1e-4 with 5 epochs x 4 mini-batches: with `adaptive` and these
#   20 updates per iteration the per-mini-batch KL passes 0.02 even at lr 1e-5, so the rate
#   sits at its 1e-5 floor. This is real policy movement, not a bookkeeping error: the KL of
#   the first mini-batch is exactly 0 and the stored log-probs replay exactly
#   (algos/tests/kl_consistency.rs); the KL grows as (update count)^2 within an iteration
#   (Adam's momentum keeps steps aligned), and sigma 0.3 makes it 11x larger than at 1.0.
#   With 2 epochs x 2 mini-batches `adaptive` does behave (lr 1e-4..5e-4, KL 0.01-0.02),
#   but the deterministic eval got worse (see below), so it is not the default here.
# - entropy 0: the bonus otherwise widens the action distribution again.
# - reset at frame 0: the evaluation protocol; every training episode plays the clip.
# Measured (release, 2 shared cores, 3.3 min): deterministic eval before → after training:
# success 1.0 → 1.0, E_g-MPJPE 178 → 159 mm, E_MPJPE 78 → 79 mm, Contact F1 0 → 0.04.
# Reproduced on 2026-12-14 (3.0 min, same numbers); seed 1: E_g-MPJPE 179 → 170 mm,
# E_MPJPE 77 → 83 mm, success 1.0 → 1.0, Contact F1 0 → 0.02.
# Reproduced on 2026-12-15 (1.7 min; report.md): the same eval numbers (178.4 -> 158.7,
# 77.5 -> 79.4, F1 0 -> 0.038), and the training return over the first / last tenth of the
# iterations 727 -> 669: it oscillates between ~450 and ~900 without a trend (curves.png).
# Not yet a clear win on every metric: falls in about half of the episodes, and 400
# iterations do not do better.
# Alternatives measured (2026-12-14, 200 iterations, two runs sharing 2 cores, 4 eval
# episodes; before = success 1.0, E_g-MPJPE 178 mm, E_MPJPE 78 mm), after = success /
# E_g-MPJPE / E_MPJPE: fixed 3e-4: 0.0 / 205 / 109; adaptive, desired_kl 0.05: 0.0 / 234 /
# 135 (lr at the floor); fixed 1e-4 at 2x2 mini-batch updates: 1.0 / 179 / 78 (unchanged);
# init_std 0.2: 0.0 / 219 / 103; adaptive at 2x2: 0.0 / 240 / 126; adaptive at 2x2,
# desired_kl 0.02: 1.0 / 214 / 103. The initial near-zero policy stands in the default pose
# and already succeeds; the deterministic mean tracks worse once it moves much.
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
