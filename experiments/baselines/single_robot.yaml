# Shared part of the single-humanoid baselines (paper §4.1): each robot is trained as if
# alone on its own retargeted motion (the two motions of every pair pooled; robot–robot
# collisions off in training), with its own proprioception and reference only (no partner
# or contact terms), tracking rewards only, no curriculum; evaluated as pairs (evaluation
# always simulates robot–robot contact).
extends: [../base.yaml, ../layers/recipe.yaml]
name: single_robot
env:
  sim:
    robot_collision: false
  observations:
    policy:
      - {term: base_ang_vel, noise: 0.2}
      - {term: projected_gravity, noise: 0.05}
      - {term: joint_pos_rel, noise: 0.01}
      - {term: joint_vel, noise: 0.5}
      - last_action
      - ref_joint_pos
      - ref_joint_vel
      - {term: ref_anchor_pos_b, noise: 0.25}
      - {term: ref_anchor_ori_b, noise: 0.05}
      - ref_body_pos_h
      - ref_phase
    critic:
      - base_ang_vel
      - projected_gravity
      - joint_pos_rel
      - joint_vel
      - last_action
      - ref_joint_pos
      - ref_joint_vel
      - ref_anchor_pos_b
      - ref_anchor_ori_b
      - ref_body_pos_h
      - ref_phase
      - base_lin_vel
      - body_pos_b
      - body_ori_b
  rewards:
    interaction: null
    contact: null
    contact_penalty: null
  curriculum:
    enabled: false
run:
  iterations: 2000
  n_envs: 64
