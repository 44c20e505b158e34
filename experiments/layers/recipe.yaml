# The training recipe the README's main job learns with (docs/training.md, sections 1-6, each
# measured there). It is a layer, not an experiment: presets that train list it after
# base.yaml (`extends: [../base.yaml, ../layers/recipe.yaml]`), so every row of the paper's tables
# trains with the same controller settings and the rows differ only in what the paper's
# rows differ in (retargeting, observations, rewards, curriculum). base.yaml keeps the
# paper's defaults, which the -v0 benchmark tasks are frozen on.
robot:
  joints:
    # Ankles four times HOVER's kp 20: at kp 20 and action scale 0.25 one unit of action
    # is 5 N m, so balancing on the ankles needs actions far outside the policy's noise and
    # the robots learn to lean on each other instead (docs/training.md, section 6).
    left_ankle_joint: {kp: 80.0, kd: 4.0}
    right_ankle_joint: {kp: 80.0, kd: 4.0}
retarget:
  params:
    # Level soles: PHC's toe keypoints otherwise tip H1's feet 25° toes-down and the
    # grounded robot stands on its toe edge (docs/retargeting.md).
    motion_fit: {foot_level: 1.0}
env:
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
learner:
  ppo:
    # Measured on the scripted pair; experiments/scripted.yaml explains each one.
    learning_rate: 1.0e-4
    lr_schedule: fixed
    entropy_coef: 0.0
    network:
      init_std: 0.3
run:
  # 64 envs × 24 steps: the articulated backend affords twice the old batch in the budget.
  n_envs: 64
