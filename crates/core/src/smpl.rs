//! SMPL skeleton names shared by the human side (body models, clips) and robot configs
//! (keypoint ↔ SMPL joint correspondences).

/// The 24 SMPL joint names in SMPL order (`SMPL_BONE_ORDER_NAMES` of smpl_sim / PHC).
pub const SMPL_JOINT_NAMES: [&str; 24] = [
    "Pelvis",
    "L_Hip",
    "R_Hip",
    "Torso",
    "L_Knee",
    "R_Knee",
    "Spine",
    "L_Ankle",
    "R_Ankle",
    "Chest",
    "L_Toe",
    "R_Toe",
    "Neck",
    "L_Thorax",
    "R_Thorax",
    "Head",
    "L_Shoulder",
    "R_Shoulder",
    "L_Elbow",
    "R_Elbow",
    "L_Wrist",
    "R_Wrist",
    "L_Hand",
    "R_Hand",
];
