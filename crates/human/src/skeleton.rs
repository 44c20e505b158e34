//! The SMPL 24-joint skeleton: names, order and parents (shared by SMPL, SMPL-X's body
//! subset and the built-in body).

/// Number of SMPL joints.
pub const NUM_JOINTS: usize = 24;
/// Number of body joints driven by a motion clip besides the root (joints 1..=21).
pub const NUM_BODY_JOINTS: usize = 21;
/// Joints driven by motion data: root + 21 body joints (SMPL's 22, 23 are padded with zeros).
pub const NUM_POSED_JOINTS: usize = NUM_BODY_JOINTS + 1;

/// SMPL joint names in order (`SMPL_BONE_ORDER_NAMES`).
pub const JOINT_NAMES: [&str; NUM_JOINTS] = interplay_core::smpl::SMPL_JOINT_NAMES;

/// Parent of each joint (−1 for the root).
pub const PARENTS: [i32; NUM_JOINTS] = [
    -1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19, 20, 21,
];

/// Left/right joint pairs (left, right).
pub const LEFT_RIGHT: [(usize, usize); 9] = [
    (1, 2),
    (4, 5),
    (7, 8),
    (10, 11),
    (13, 14),
    (16, 17),
    (18, 19),
    (20, 21),
    (22, 23),
];

/// The joint mirrored left↔right (itself for the spine, neck and head).
pub fn mirror_joint(j: usize) -> usize {
    for &(l, r) in &LEFT_RIGHT {
        if j == l {
            return r;
        }
        if j == r {
            return l;
        }
    }
    j
}

/// Index of a joint by its name (case-insensitive), if any.
pub fn joint_index(name: &str) -> Option<usize> {
    JOINT_NAMES
        .iter()
        .position(|n| n.eq_ignore_ascii_case(name))
}

/// Coarse body parts used to summarise contacts: name and member joints.
pub const PART_GROUPS: [(&str, &[u8]); 11] = [
    ("head", &[12, 15]),
    ("torso", &[0, 3, 6, 9, 13, 14]),
    ("left_upper_arm", &[16]),
    ("right_upper_arm", &[17]),
    ("left_forearm", &[18]),
    ("right_forearm", &[19]),
    ("left_hand", &[20, 22]),
    ("right_hand", &[21, 23]),
    ("left_leg", &[1, 4]),
    ("right_leg", &[2, 5]),
    ("feet", &[7, 8, 10, 11]),
];

/// The coarse part a joint belongs to.
pub fn part_of(joint: u8) -> &'static str {
    PART_GROUPS
        .iter()
        .find(|(_, js)| js.contains(&joint))
        .map_or("unknown", |(n, _)| n)
}

/// Member joints of a coarse part (empty for an unknown name).
pub fn part_joints(name: &str) -> &'static [u8] {
    PART_GROUPS
        .iter()
        .find(|(n, _)| *n == name)
        .map_or(&[], |(_, js)| js)
}
