# Quickstart, the README's main job: the built-in library's handshake_00 (its first 4 s,
# the reach and the start of the shake) retargeted with Harmanoid, then two H1 robots learn
# to track it with PPO and a shared actor, on 2 cores in under 10 minutes.
# interplay train experiments/quickstart.yaml
#
# The recipe's choices (init_std 0.3, fixed lr 1e-4, no entropy bonus, joint-limit weight -1)
# were measured on the scripted pair; experiments/scripted.yaml explains each one. The rest
# is docs/training.md's sections 1-6, each measured on its own; what each line below does
# is said beside it.
extends: base.yaml
name: quickstart
description: PPO with a shared actor on the retargeted handshake_00; a small budget.
robot:
  joints:
    # Ankles four times HOVER's kp 20: at kp 20 and action scale 0.25 one unit of action
    # is 5 N m, so balancing on the ankles needs actions far outside the policy's noise and
    # the robots learn to lean on each other instead (docs/training.md, section 6).
    left_ankle_joint: {kp: 80.0, kd: 4.0}
    right_ankle_joint: {kp: 80.0, kd: 4.0}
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
  # Residual actions around the reference joints: a zero action already tracks them.
  action: {offset: reference}
  reset:
    # Reference-state initialisation at BeyondMimic's adaptive failure bins, so the end of
    # the clip is trained too (base.yaml's default; `start` left it almost untrained).
    sampling: adaptive
  rewards:
    joint_limits: {weight: -1.0}
    # BeyondMimic's world-frame anchor terms: the torso's orientation and position, so
    # leaning on the partner costs reward before it ends the episode.
    anchor_ori: {fn: motion_global_anchor_ori_exp, weight: 1.0, std: 0.4}
    anchor_pos: {fn: motion_global_anchor_pos_exp, weight: 1.0, std: 0.3}
  terminations:
    # A lean of about 40° from the reference ends the episode (base.yaml's 0.8 allows ~80°).
    anchor_orientation: 0.25
algo:
  learning_rate: 1.0e-4
  lr_schedule: fixed
  entropy_coef: 0.0
  network:
    init_std: 0.3
run:
  iterations: 550
  # 64 envs × 24 steps: the articulated backend affords twice the old batch in the budget.
  n_envs: 64
  eval_episodes: 4
