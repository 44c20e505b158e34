# Quickstart, the README's main job: the built-in library's handshake_00 (its first 4 s,
# the reach and the start of the shake) retargeted with Harmanoid, then two H1 robots learn
# to track it with PPO and a shared actor, on 2 cores in about 9 minutes.
# interplay train experiments/quickstart.yaml
#
# The recipe's choices (init_std 0.3, fixed lr 1e-4, no entropy bonus, joint-limit weight -1,
# 32 envs) were measured on the scripted pair; experiments/scripted.yaml explains each one
# and is the same recipe without retargeting (at 300 iterations).
# Measured (2026-12-15, release, 2 cores, 9.3 min): the training return (curriculum-free,
# mean of the first / last tenth of the iterations) rises 437 -> 742, the mean episode from
# 64 to 114 of 200 steps (at 300 iterations: 465 -> 599, 69 -> 89 steps, 5.0 min). One
# robot of the pair still falls before the clip ends: the deterministic eval's success stays
# 0.0 (robot success 0.5; E_g-MPJPE 214 -> 192 mm, E_MPJPE 71 -> 82 mm), because holding a
# human pose on HOVER's weak ankles (kp 20) takes active balance that this budget does not
# fully teach.
extends: base.yaml
name: quickstart
description: PPO with a shared actor on the retargeted handshake_00; a small budget.
data:
  source: library
  clips: [handshake_00]
  max_frames: 120
retarget:
  params:
    # Level soles: PHC's toe keypoints otherwise tip H1's feet 25° toes-down and the
    # grounded robot stands on its toe edge (docs/retargeting.md).
    motion_fit: {foot_level: 1.0}
env:
  episode_s: 4.0
  # rapier, not the default articulated backend: with this recipe on the articulated backend
  # the robots track better (E_MPJPE 36-55 mm) but one is pushed over at the handshake
  # (2.7-3.1 s) on most seeds; on rapier both stand through the clip on seeds 0-2
  # (docs/training.md, section 5).
  sim: {backend: rapier}
  # Residual actions around the reference joints: a zero action already tracks them.
  action: {offset: reference}
  reset:
    # Reference-state initialisation at BeyondMimic's adaptive failure bins, so the end of
    # the clip is trained too (base.yaml's default; `start` left it almost untrained).
    sampling: adaptive
  rewards:
    joint_limits: {weight: -1.0}
algo:
  learning_rate: 1.0e-4
  lr_schedule: fixed
  entropy_coef: 0.0
  network:
    init_std: 0.3
run:
  iterations: 550
  n_envs: 32
  eval_episodes: 4
