# Unitree H1 robot config for interplay, authored from published facts (see h1.urdf).
# Every joint and link name is checked against h1.urdf by name when the config is loaded.
name: h1
urdf: h1.urdf

# Root height at spawn (m). IsaacLab H1_CFG init pos z = 1.05 with the bent-knee default pose;
# the pelvis sits at about 1.044 m with straight legs.
spawn_height: 1.05

# Body whose pose anchors tracking rewards (BeyondMimic / HOVER base_name).
anchor_body: torso_link
# Feet (HOVER `.*_ankle_link`).
feet: [left_ankle_link, right_ankle_link]

# Policy action a -> PD target q_default + action_scale * a (HOVER uses 0.25).
action_scale: 0.25
# Optional simulation extras from MuJoCo Menagerie / HOVER-MJ (reflected rotor inertia, kg m^2;
# viscous joint damping, N m s/rad). Applied to every actuated joint.
armature: 0.1
joint_damping: 1.0

# Per actuated joint: default position (IsaacLab H1_CFG; rad) and PD gains (HOVER;
# kp in N m/rad, kd in N m s/rad). Every actuated joint must appear exactly once.
joints:
  left_hip_yaw_joint: {default_pos: 0.0, kp: 150.0, kd: 5.0}
  left_hip_roll_joint: {default_pos: 0.0, kp: 150.0, kd: 5.0}
  left_hip_pitch_joint: {default_pos: -0.28, kp: 200.0, kd: 5.0}
  left_knee_joint: {default_pos: 0.79, kp: 200.0, kd: 5.0}
  left_ankle_joint: {default_pos: -0.52, kp: 20.0, kd: 4.0}
  right_hip_yaw_joint: {default_pos: 0.0, kp: 150.0, kd: 5.0}
  right_hip_roll_joint: {default_pos: 0.0, kp: 150.0, kd: 5.0}
  right_hip_pitch_joint: {default_pos: -0.28, kp: 200.0, kd: 5.0}
  right_knee_joint: {default_pos: 0.79, kp: 200.0, kd: 5.0}
  right_ankle_joint: {default_pos: -0.52, kp: 20.0, kd: 4.0}
  torso_joint: {default_pos: 0.0, kp: 200.0, kd: 5.0}
  left_shoulder_pitch_joint: {default_pos: 0.28, kp: 40.0, kd: 10.0}
  left_shoulder_roll_joint: {default_pos: 0.0, kp: 40.0, kd: 10.0}
  left_shoulder_yaw_joint: {default_pos: 0.0, kp: 40.0, kd: 10.0}
  left_elbow_joint: {default_pos: 0.52, kp: 40.0, kd: 10.0}
  right_shoulder_pitch_joint: {default_pos: 0.28, kp: 40.0, kd: 10.0}
  right_shoulder_roll_joint: {default_pos: 0.0, kp: 40.0, kd: 10.0}
  right_shoulder_yaw_joint: {default_pos: 0.0, kp: 40.0, kd: 10.0}
  right_elbow_joint: {default_pos: 0.52, kp: 40.0, kd: 10.0}

# HOVER split: joints 0..9 lower body, 10..18 upper body (MJCF order).
lower_body_joints:
  - left_hip_yaw_joint
  - left_hip_roll_joint
  - left_hip_pitch_joint
  - left_knee_joint
  - left_ankle_joint
  - right_hip_yaw_joint
  - right_hip_roll_joint
  - right_hip_pitch_joint
  - right_knee_joint
  - right_ankle_joint
upper_body_joints:
  - torso_joint
  - left_shoulder_pitch_joint
  - left_shoulder_roll_joint
  - left_shoulder_yaw_joint
  - left_elbow_joint
  - right_shoulder_pitch_joint
  - right_shoulder_roll_joint
  - right_shoulder_yaw_joint
  - right_elbow_joint

# Extended keypoints (PHC / HOVER): a point fixed in a parent link's frame (offset in m).
# Head uses HOVER's pelvis + (0, 0, 0.75); PHC's unitree_h1.yaml uses 0.6.
extended_keypoints:
  - {name: left_hand_link, parent: left_elbow_link, offset: [0.3, 0.0, 0.0]}
  - {name: right_hand_link, parent: right_elbow_link, offset: [0.3, 0.0, 0.0]}
  - {name: head_link, parent: pelvis, offset: [0.0, 0.0, 0.75]}
  - {name: left_toe_link, parent: left_ankle_link, offset: [0.08, 0.0, 0.0]}
  - {name: right_toe_link, parent: right_ankle_link, offset: [0.08, 0.0, 0.0]}

# Robot keypoint (link or extended point) <-> SMPL joint: PHC unitree_h1_fitting.yaml (16 pairs).
smpl_correspondence:
  - [pelvis, Pelvis]
  - [left_hip_yaw_link, L_Hip]
  - [left_knee_link, L_Knee]
  - [left_ankle_link, L_Ankle]
  - [right_hip_yaw_link, R_Hip]
  - [right_knee_link, R_Knee]
  - [right_ankle_link, R_Ankle]
  - [left_shoulder_roll_link, L_Shoulder]
  - [left_elbow_link, L_Elbow]
  - [left_hand_link, L_Hand]
  - [right_shoulder_roll_link, R_Shoulder]
  - [right_elbow_link, R_Elbow]
  - [right_hand_link, R_Hand]
  - [head_link, Head]
  - [left_toe_link, L_Toe]
  - [right_toe_link, R_Toe]

# Link pairs that never collide with each other (menagerie contact excludes).
collision_excludes:
  - [torso_link, left_shoulder_roll_link]
  - [torso_link, right_shoulder_roll_link]

# SMPL body part -> the H1 link that carries it, for contact-aware retargeting's per-link
# contact masks (paper §2.4). A mesh face's part is its dominant skinning joint, so a joint
# stands for the segment after it: L_Hip the thigh, L_Knee the shin, L_Ankle/L_Toe the foot,
# L_Shoulder the upper arm, L_Elbow..L_Hand the forearm and hand (H1 has no hand link). The
# torso link carries H1's torso box, head capsule and helmet.
smpl_part_links:
  Pelvis: pelvis
  L_Hip: left_hip_pitch_link
  R_Hip: right_hip_pitch_link
  Torso: torso_link
  L_Knee: left_knee_link
  R_Knee: right_knee_link
  Spine: torso_link
  L_Ankle: left_ankle_link
  R_Ankle: right_ankle_link
  Chest: torso_link
  L_Toe: left_ankle_link
  R_Toe: right_ankle_link
  Neck: torso_link
  L_Thorax: torso_link
  R_Thorax: torso_link
  Head: torso_link
  L_Shoulder: left_shoulder_yaw_link
  R_Shoulder: right_shoulder_yaw_link
  L_Elbow: left_elbow_link
  R_Elbow: right_elbow_link
  L_Wrist: left_elbow_link
  R_Wrist: right_elbow_link
  L_Hand: left_elbow_link
  R_Hand: right_elbow_link

# (robot link, SMPL joint) pairs of direct-copy retargeting (ExBody, humanoid_anchors.md §6.1):
# the link whose world rotation copies the SMPL joint's, i.e. the last link of the robot chain
# that joint drives (hip yaw-roll-pitch ends at the pitch link). Order is kept.
direct_copy_pairs:
  - [left_hip_pitch_link, L_Hip]
  - [left_knee_link, L_Knee]
  - [left_ankle_link, L_Ankle]
  - [right_hip_pitch_link, R_Hip]
  - [right_knee_link, R_Knee]
  - [right_ankle_link, R_Ankle]
  - [torso_link, Chest]
  - [left_shoulder_yaw_link, L_Shoulder]
  - [left_elbow_link, L_Elbow]
  - [right_shoulder_yaw_link, R_Shoulder]
  - [right_elbow_link, R_Elbow]

# The env's default keypoint sets (`env.bodies` overrides any of them). HOVER's 23 extended
# bodies are tracked; its first 11 (pelvis and legs) are the lower body; hands and head are the
# VR points; the interaction set is the upper body the paper's r_int compares.
body_sets:
  tracked:
    - pelvis
    - left_hip_yaw_link
    - left_hip_roll_link
    - left_hip_pitch_link
    - left_knee_link
    - left_ankle_link
    - right_hip_yaw_link
    - right_hip_roll_link
    - right_hip_pitch_link
    - right_knee_link
    - right_ankle_link
    - torso_link
    - left_shoulder_pitch_link
    - left_shoulder_roll_link
    - left_shoulder_yaw_link
    - left_elbow_link
    - right_shoulder_pitch_link
    - right_shoulder_roll_link
    - right_shoulder_yaw_link
    - right_elbow_link
    - left_hand_link
    - right_hand_link
    - head_link
  lower:
    - pelvis
    - left_hip_yaw_link
    - left_hip_roll_link
    - left_hip_pitch_link
    - left_knee_link
    - left_ankle_link
    - right_hip_yaw_link
    - right_hip_roll_link
    - right_hip_pitch_link
    - right_knee_link
    - right_ankle_link
  vr: [left_hand_link, right_hand_link, head_link]
  interaction:
    - torso_link
    - left_shoulder_roll_link
    - right_shoulder_roll_link
    - left_elbow_link
    - right_elbow_link
    - left_hand_link
    - right_hand_link
    - head_link
