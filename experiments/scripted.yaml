# The quickstart's recipe on the scripted reach-to-handshake pair (robot forward kinematics,
# no human data, no retargeting): the fast preset of the tests and smoke runs.
# interplay train experiments/scripted.yaml
#
# Why the quickstart's settings differ from base.yaml (measured on this pair):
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
# - 32 envs x 300 iterations (230 k env steps): with 8 envs x 200 iterations the return
#   oscillated between ~450 and ~900 without a trend (first / last tenth 727 -> 669).
# - joint_limits weight -1 (base: -10): with HOVER's ankle gains (kp 20) the PD-only stance
#   rests on the ankles' lower limit (-0.87 rad, 0.07 rad past the soft limit), which costs
#   -175 per episode at -10. That gradient pushed early policies off the limit into falls
#   (two 32-env runs at -10 collapsed mid-training, anchor-height terminations 0.1 -> 0.5).
# Measured (2026-12-15, release; two runs sharing 2 cores, 13 min each): the training return
# (curriculum-free, mean of the first / last tenth of the iterations) rises 846 -> 934
# (seed 0) and 883 -> 1039 (seed 1); falls drop from ~27 % to ~4 % of the episodes.
# Deterministic eval before -> after: success 1.0 -> 1.0 (both seeds), E_g-MPJPE 178 -> 185 /
# 179 -> 152 mm, E_MPJPE 78 -> 93 / 77 -> 111 mm, Contact F1 0 -> 0.07 / 0 -> 0: the
# initial near-zero policy already stands in the reference's default pose, so local joint
# error is not where this budget improves.
extends: quickstart.yaml
name: scripted
description: The quickstart's PPO recipe on the scripted handshake-reach pair.
# The quickstart's 2026-12-17 changes (stiffer ankles, anchor terms, the 0.25 lean
# termination, the articulated backend, 64 envs) are undone here: the smoke runs of the
# tests and the measurements above use the recipe as it was, and the scripted pair's legs
# stand in the default pose anyway.
robot: {joints: null}
data:
  source: scripted
  clips: [all]
  max_frames: null
env:
  clips: {clip: reach_hands}
  rewards: {anchor_ori: null, anchor_pos: null}
  terminations: {anchor_orientation: 0.8}
  sim: {backend: rapier}
run:
  iterations: 300
  n_envs: 32
