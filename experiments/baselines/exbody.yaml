# Table 1 row 1, ExBody: direct joint-rotation copy retargeting and an ExBody-style tracker
# (interpretation: joint-angle and root tracking, no body-position targets in the
# observation and no VR-keypoint term), trained single-robot and evaluated as pairs.
extends: single_robot.yaml
name: exbody
description: Table 1 ExBody (direct copy retargeting, proprioception only)
retarget:
  method: direct_copy
env:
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
      - ref_phase
  rewards:
    joint_pos: {weight: 4.0}
    vr_keypoints: null
