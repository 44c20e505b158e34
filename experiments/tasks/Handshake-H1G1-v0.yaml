# Benchmark task Handshake-H1G1-v0 (frozen). Do not edit: a changed definition needs a new version
# (Handshake-H1G1-v1). `interplay benchmark show Handshake-H1G1-v0` prints the definition and its hash; the test
# split and the evaluation protocol are in the benchmark registry (crates/benchmark).
#
# This file is an experiment on the TRAIN split: `interplay train experiments/tasks/Handshake-H1G1-v0.yaml`.
# Handshake-H1-v1 on a mixed pair: person 0 of every clip becomes a Unitree H1 (19 DoF, with
# the -v1 ankle gains), person 1 a Unitree G1 (29 DoF, its own files' gains). The same clips,
# splits, protocol, retargeting and env; each person is shaped and fitted as its own robot and
# each robot has its own action and observation spaces. It is
# experiments/robots/h1g1-handshake.yaml's env on whole clips.
name: Handshake-H1G1-v0
description: "Hand-to-hand contact: handshakes and high fives, on a mixed pair (an H1 and a G1) with the main job's env. Train split: variants 00-04 of each category; test: 05-06."
robots:
  - name: h1
    joints:
      left_ankle_joint: {kp: 80.0, kd: 4.0}
      right_ankle_joint: {kp: 80.0, kd: 4.0}
  - g1
data:
  source: library
  clips: [handshake_00, handshake_01, handshake_02, handshake_03, handshake_04, high_five_00, high_five_01, high_five_02, high_five_03, high_five_04]
retarget:
  method: harmanoid
  params:
    # PHC's motion fit with level soles (foot_level 1.0).
    motion_fit: {lr: 0.02, iterations: 500, dof_reg: 0.01, smooth_size: 5, smooth_sigma: 0.75, ground: true, foot_level: 1.0}
env:
  action: {offset: reference}
  rewards:
    joint_pos: {fn: track_joint_pos_exp, weight: 2.0, sigma: 0.5}
    joint_vel: {fn: track_joint_vel_exp, weight: 1.0, sigma: 1.0}
    body_lin_vel: {fn: track_body_lin_vel_exp, weight: 0.5, sigma: 10.0}
    body_ang_vel: {fn: track_body_ang_vel_exp, weight: 0.5, sigma: 10.0}
    body_pos: {fn: track_body_pos_extended_exp, weight: 1.875}
    vr_keypoints: {fn: track_vr_keypoints_exp, weight: 3.125, sigma: 0.03}
    interaction: {fn: interaction_exp, weight: 2.0, sigma_iw: 0.1, sigma_int: 2.0, d_min: 0.03}
    contact: {fn: contact_expected, weight: 0.5, f_min: 10.0, f_max: 200.0, kappa: 0.5, r_max: 1.0}
    contact_penalty: {fn: contact_unexpected, weight: -0.5, tau: 15.0, kappa: 0.5}
    anchor_ori: {fn: motion_global_anchor_ori_exp, weight: 1.0, std: 0.4}
    anchor_pos: {fn: motion_global_anchor_pos_exp, weight: 1.0, std: 0.3}
    action_rate: {fn: action_rate_l2, weight: -0.1}
    torques: {fn: joint_torques_l2, weight: -0.00001}
    joint_limits: {fn: joint_pos_limits, weight: -1.0, soft_ratio: 0.9}
    termination: {fn: termination, weight: -15.0}
  terminations:
    anchor_orientation: 0.25
  sim:
    backend: articulated
