# Benchmark task InteractionTrack-H1-v1 (frozen). Do not edit: a changed definition needs a new version
# (InteractionTrack-H1-v2). `interplay benchmark show InteractionTrack-H1-v1` prints the definition and its hash; the test
# split and the evaluation protocol are in the benchmark registry (crates/benchmark).
#
# This file is an experiment on the TRAIN split: `interplay train experiments/tasks/InteractionTrack-H1-v1.yaml`.
# InteractionTrack-H1-v0's clips, splits and protocol on the env of the README's main job
# (experiments/quickstart.yaml, docs/training.md sections 1-6), which a PPO policy learns;
# -v0 keeps the paper's defaults. What differs from -v0, each measured in docs/training.md:
#   - ankle gains kp 80 / kd 4 (HOVER's 20 / 4 leave balance to actions far outside the noise);
#   - level soles in the motion fit (retarget.params.motion_fit.foot_level 1.0);
#   - residual actions around the reference joints (env.action.offset: reference);
#   - BeyondMimic's world-frame anchor terms, joint-limit weight -1, and a lean of about 40°
#     from the reference ends an episode (anchor_orientation 0.25);
#   - the articulated physics backend (the default since -v0 was frozen).
name: InteractionTrack-H1-v1
description: "All eight built-in contact-rich categories, on the main job's env. Train split: variants 00-04 of each category; test: 05-06."
robot:
  name: h1
  joints:
    left_ankle_joint: {kp: 80.0, kd: 4.0}
    right_ankle_joint: {kp: 80.0, kd: 4.0}
data:
  source: library
  clips: [hug_00, hug_01, hug_02, hug_03, hug_04, handshake_00, handshake_01, handshake_02, handshake_03, handshake_04, high_five_00, high_five_01, high_five_02, high_five_03, high_five_04, linked_arms_00, linked_arms_01, linked_arms_02, linked_arms_03, linked_arms_04, shoulder_to_shoulder_00, shoulder_to_shoulder_01, shoulder_to_shoulder_02, shoulder_to_shoulder_03, shoulder_to_shoulder_04, dance_holding_hands_00, dance_holding_hands_01, dance_holding_hands_02, dance_holding_hands_03, dance_holding_hands_04, push_00, push_01, push_02, push_03, push_04, pat_on_back_00, pat_on_back_01, pat_on_back_02, pat_on_back_03, pat_on_back_04]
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
