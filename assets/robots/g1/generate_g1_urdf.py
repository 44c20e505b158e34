#!/usr/bin/env python3
"""Author `g1.urdf` (Unitree G1, 29 DoF) from published numbers.

The tables below restate published facts about the Unitree G1 29-DoF (rev 1.0) as given by
MuJoCo Menagerie's `unitree_g1` description (BSD-3-Clause, Unitree Robotics): kinematic
offsets and axes (body `pos`/`quat`, joint `axis`), joint ranges, actuator force ranges,
inertials, and the primitive collision set of its MJX variant. Velocity limits are Unitree's
(as used by BeyondMimic's `robots/g1.py`); the MJCF has none. Reflected rotor inertias
(armature) are the MJX variant's per-class values (BeyondMimic uses the same numbers).
This script converts them to URDF conventions:

- joint origins: an MJCF body `pos` + `quat` (w, x, y, z) becomes the URDF joint origin
  `xyz` + `rpy` (fixed-axis x-y-z, i.e. R = Rz(yaw) Ry(pitch) Rx(roll)); quaternions are
  normalised first, as MuJoCo does.
- inertia: MJCF gives a principal inertia `diag` in a frame rotated by `quat`; URDF wants the
  full tensor in the link frame about the COM: I = R diag(d) R^T (inertial rpy = 0).
- capsules: MJCF gives `fromto` (segment end points) and a radius; URDF capsules lie along
  the local z axis with `length` = segment length, so the origin is the midpoint and the
  rotation (roll, pitch, yaw = 0) maps +z onto the segment direction.
- spheres: origin = MJCF `pos`; boxes: `size` = 2 * MJCF half-extents.

The joints are listed in MJCF depth-first order (left leg, right leg, waist, left arm,
right arm), so the URDF link order equals the MJCF body order.

Usage:
  python3 generate_g1_urdf.py > g1.urdf
  python3 generate_g1_urdf.py --yaml-joints   # the `joints:` block of g1.yaml (gains)
"""

import math
import sys

# (joint, parent link, child link, MJCF body pos, MJCF body quat (w x y z), axis), MJCF
# depth-first order. The floating base is `pelvis` (MJCF freejoint).
JOINTS = [
    ("left_hip_pitch_joint", "pelvis", "left_hip_pitch_link", (0, 0.064452, -0.1027), (1, 0, 0, 0), (0, 1, 0)),
    ("left_hip_roll_joint", "left_hip_pitch_link", "left_hip_roll_link", (0, 0.052, -0.030465), (0.996179, 0, -0.0873386, 0), (1, 0, 0)),
    ("left_hip_yaw_joint", "left_hip_roll_link", "left_hip_yaw_link", (0.025001, 0, -0.12412), (1, 0, 0, 0), (0, 0, 1)),
    ("left_knee_joint", "left_hip_yaw_link", "left_knee_link", (-0.078273, 0.0021489, -0.17734), (0.996179, 0, 0.0873386, 0), (0, 1, 0)),
    ("left_ankle_pitch_joint", "left_knee_link", "left_ankle_pitch_link", (0, -9.4445e-05, -0.30001), (1, 0, 0, 0), (0, 1, 0)),
    ("left_ankle_roll_joint", "left_ankle_pitch_link", "left_ankle_roll_link", (0, 0, -0.017558), (1, 0, 0, 0), (1, 0, 0)),
    ("right_hip_pitch_joint", "pelvis", "right_hip_pitch_link", (0, -0.064452, -0.1027), (1, 0, 0, 0), (0, 1, 0)),
    ("right_hip_roll_joint", "right_hip_pitch_link", "right_hip_roll_link", (0, -0.052, -0.030465), (0.996179, 0, -0.0873386, 0), (1, 0, 0)),
    ("right_hip_yaw_joint", "right_hip_roll_link", "right_hip_yaw_link", (0.025001, 0, -0.12412), (1, 0, 0, 0), (0, 0, 1)),
    ("right_knee_joint", "right_hip_yaw_link", "right_knee_link", (-0.078273, -0.0021489, -0.17734), (0.996179, 0, 0.0873386, 0), (0, 1, 0)),
    ("right_ankle_pitch_joint", "right_knee_link", "right_ankle_pitch_link", (0, 9.4445e-05, -0.30001), (1, 0, 0, 0), (0, 1, 0)),
    ("right_ankle_roll_joint", "right_ankle_pitch_link", "right_ankle_roll_link", (0, 0, -0.017558), (1, 0, 0, 0), (1, 0, 0)),
    ("waist_yaw_joint", "pelvis", "waist_yaw_link", (0, 0, 0), (1, 0, 0, 0), (0, 0, 1)),
    ("waist_roll_joint", "waist_yaw_link", "waist_roll_link", (-0.0039635, 0, 0.044), (1, 0, 0, 0), (1, 0, 0)),
    ("waist_pitch_joint", "waist_roll_link", "torso_link", (0, 0, 0), (1, 0, 0, 0), (0, 1, 0)),
    ("left_shoulder_pitch_joint", "torso_link", "left_shoulder_pitch_link", (0.0039563, 0.10022, 0.24778), (0.990264, 0.139201, 1.38722e-05, -9.86868e-05), (0, 1, 0)),
    ("left_shoulder_roll_joint", "left_shoulder_pitch_link", "left_shoulder_roll_link", (0, 0.038, -0.013831), (0.990268, -0.139172, 0, 0), (1, 0, 0)),
    ("left_shoulder_yaw_joint", "left_shoulder_roll_link", "left_shoulder_yaw_link", (0, 0.00624, -0.1032), (1, 0, 0, 0), (0, 0, 1)),
    ("left_elbow_joint", "left_shoulder_yaw_link", "left_elbow_link", (0.015783, 0, -0.080518), (1, 0, 0, 0), (0, 1, 0)),
    ("left_wrist_roll_joint", "left_elbow_link", "left_wrist_roll_link", (0.1, 0.00188791, -0.01), (1, 0, 0, 0), (1, 0, 0)),
    ("left_wrist_pitch_joint", "left_wrist_roll_link", "left_wrist_pitch_link", (0.038, 0, 0), (1, 0, 0, 0), (0, 1, 0)),
    ("left_wrist_yaw_joint", "left_wrist_pitch_link", "left_wrist_yaw_link", (0.046, 0, 0), (1, 0, 0, 0), (0, 0, 1)),
    ("right_shoulder_pitch_joint", "torso_link", "right_shoulder_pitch_link", (0.0039563, -0.10021, 0.24778), (0.990264, -0.139201, 1.38722e-05, 9.86868e-05), (0, 1, 0)),
    ("right_shoulder_roll_joint", "right_shoulder_pitch_link", "right_shoulder_roll_link", (0, -0.038, -0.013831), (0.990268, 0.139172, 0, 0), (1, 0, 0)),
    ("right_shoulder_yaw_joint", "right_shoulder_roll_link", "right_shoulder_yaw_link", (0, -0.00624, -0.1032), (1, 0, 0, 0), (0, 0, 1)),
    ("right_elbow_joint", "right_shoulder_yaw_link", "right_elbow_link", (0.015783, 0, -0.080518), (1, 0, 0, 0), (0, 1, 0)),
    ("right_wrist_roll_joint", "right_elbow_link", "right_wrist_roll_link", (0.1, -0.00188791, -0.01), (1, 0, 0, 0), (1, 0, 0)),
    ("right_wrist_pitch_joint", "right_wrist_roll_link", "right_wrist_pitch_link", (0.038, 0, 0), (1, 0, 0, 0), (0, 1, 0)),
    ("right_wrist_yaw_joint", "right_wrist_pitch_link", "right_wrist_yaw_link", (0.046, 0, 0), (1, 0, 0, 0), (0, 0, 1)),
]

# MJCF joint `range` (rad) and `actuatorfrcrange` (N m, symmetric).
LIMITS = {
    "left_hip_pitch_joint": (-2.5307, 2.8798, 88),
    "left_hip_roll_joint": (-0.5236, 2.9671, 139),
    "left_hip_yaw_joint": (-2.7576, 2.7576, 88),
    "left_knee_joint": (-0.087267, 2.8798, 139),
    "left_ankle_pitch_joint": (-0.87267, 0.5236, 50),
    "left_ankle_roll_joint": (-0.2618, 0.2618, 50),
    "right_hip_pitch_joint": (-2.5307, 2.8798, 88),
    "right_hip_roll_joint": (-2.9671, 0.5236, 139),
    "right_hip_yaw_joint": (-2.7576, 2.7576, 88),
    "right_knee_joint": (-0.087267, 2.8798, 139),
    "right_ankle_pitch_joint": (-0.87267, 0.5236, 50),
    "right_ankle_roll_joint": (-0.2618, 0.2618, 50),
    "waist_yaw_joint": (-2.618, 2.618, 88),
    "waist_roll_joint": (-0.52, 0.52, 50),
    "waist_pitch_joint": (-0.52, 0.52, 50),
    "left_shoulder_pitch_joint": (-3.0892, 2.6704, 25),
    "left_shoulder_roll_joint": (-1.5882, 2.2515, 25),
    "left_shoulder_yaw_joint": (-2.618, 2.618, 25),
    "left_elbow_joint": (-1.0472, 2.0944, 25),
    "left_wrist_roll_joint": (-1.97222, 1.97222, 25),
    "left_wrist_pitch_joint": (-1.61443, 1.61443, 5),
    "left_wrist_yaw_joint": (-1.61443, 1.61443, 5),
    "right_shoulder_pitch_joint": (-3.0892, 2.6704, 25),
    "right_shoulder_roll_joint": (-2.2515, 1.5882, 25),
    "right_shoulder_yaw_joint": (-2.618, 2.618, 25),
    "right_elbow_joint": (-1.0472, 2.0944, 25),
    "right_wrist_roll_joint": (-1.97222, 1.97222, 25),
    "right_wrist_pitch_joint": (-1.61443, 1.61443, 5),
    "right_wrist_yaw_joint": (-1.61443, 1.61443, 5),
}

# Joint kind (the joint name without side prefix and `_joint`) -> (velocity limit (rad/s),
# armature (kg m^2)). Velocities: Unitree's G1 values (BeyondMimic `velocity_limit_sim`).
# Armature: the MJX variant's default classes (7520-14 motor 0.01017752004, 7520-22
# 0.025101925, 5020 0.003609725, two 5020 through the ankle/waist linkage 0.00721945,
# 4010 0.00425).
KINDS = {
    "hip_pitch": (32, 0.01017752004),
    "hip_roll": (20, 0.025101925),
    "hip_yaw": (32, 0.01017752004),
    "knee": (20, 0.025101925),
    "ankle_pitch": (37, 0.00721945),
    "ankle_roll": (37, 0.00721945),
    "waist_yaw": (32, 0.01017752004),
    "waist_roll": (37, 0.00721945),
    "waist_pitch": (37, 0.00721945),
    "shoulder_pitch": (37, 0.003609725),
    "shoulder_roll": (37, 0.003609725),
    "shoulder_yaw": (37, 0.003609725),
    "elbow": (37, 0.003609725),
    "wrist_roll": (37, 0.003609725),
    "wrist_pitch": (22, 0.00425),
    "wrist_yaw": (22, 0.00425),
}

# body: mass (kg), COM (m), inertia-frame quat (w x y z), principal inertia (kg m^2).
# Total 33.341142 kg.
INERTIALS = {
    "pelvis": (3.813, (0, 0, -0.07605), (1, 0, -0.000399148, 0), (0.010549, 0.0093089, 0.0079184)),
    "left_hip_pitch_link": (1.35, (0.002741, 0.047791, -0.02606), (0.954862, 0.293964, 0.0302556, 0.030122), (0.00181517, 0.00153422, 0.00116212)),
    "left_hip_roll_link": (1.52, (0.029812, -0.001045, -0.087934), (0.977808, -1.97119e-05, 0.205576, -0.0403793), (0.00254986, 0.00241169, 0.00148755)),
    "left_hip_yaw_link": (1.702, (-0.057709, -0.010981, -0.15078), (0.600598, 0.15832, 0.223482, 0.751181), (0.00776166, 0.00717575, 0.00160139)),
    "left_knee_link": (1.932, (0.005457, 0.003964, -0.12074), (0.923418, -0.0327699, 0.0158246, 0.382067), (0.0113804, 0.0112778, 0.00146458)),
    "left_ankle_pitch_link": (0.074, (-0.007269, 0, 0.011137), (0.603053, 0.369225, 0.369225, 0.603053), (1.89e-05, 1.40805e-05, 6.9195e-06)),
    "left_ankle_roll_link": (0.608, (0.026505, 0, -0.016425), (-0.000481092, 0.728482, -0.000618967, 0.685065), (0.00167218, 0.0016161, 0.000217621)),
    "right_hip_pitch_link": (1.35, (0.002741, -0.047791, -0.02606), (0.954862, -0.293964, 0.0302556, -0.030122), (0.00181517, 0.00153422, 0.00116212)),
    "right_hip_roll_link": (1.52, (0.029812, 0.001045, -0.087934), (0.977808, 1.97119e-05, 0.205576, 0.0403793), (0.00254986, 0.00241169, 0.00148755)),
    "right_hip_yaw_link": (1.702, (-0.057709, 0.010981, -0.15078), (0.751181, 0.223482, 0.15832, 0.600598), (0.00776166, 0.00717575, 0.00160139)),
    "right_knee_link": (1.932, (0.005457, -0.003964, -0.12074), (0.923439, 0.0345276, 0.0116333, -0.382012), (0.011374, 0.0112843, 0.00146452)),
    "right_ankle_pitch_link": (0.074, (-0.007269, 0, 0.011137), (0.603053, 0.369225, 0.369225, 0.603053), (1.89e-05, 1.40805e-05, 6.9195e-06)),
    "right_ankle_roll_link": (0.608, (0.026505, 0, -0.016425), (0.000481092, 0.728482, 0.000618967, 0.685065), (0.00167218, 0.0016161, 0.000217621)),
    "waist_yaw_link": (0.214, (0.003494, 0.000233, 0.018034), (0.289697, 0.591001, -0.337795, 0.672821), (0.000163531, 0.000107714, 0.000102205)),
    "waist_roll_link": (0.086, (0, 2.3e-05, 0), (0.5, 0.5, -0.5, 0.5), (8.245e-06, 7.079e-06, 6.339e-06)),
    "torso_link": (7.818, (0.00203158, 0.000339683, 0.184568), (0.999803, -6.03319e-05, 0.0198256, 0.00131986), (0.121847, 0.109825, 0.0273735)),
    "left_shoulder_pitch_link": (0.718, (0, 0.035892, -0.011628), (0.654152, 0.0130458, -0.326267, 0.68225), (0.000465864, 0.000432842, 0.000406394)),
    "left_shoulder_roll_link": (0.643, (-0.000227, 0.00727, -0.063243), (0.701256, -0.0196223, -0.00710317, 0.712604), (0.000691311, 0.000618011, 0.000388977)),
    "left_shoulder_yaw_link": (0.734, (0.010773, -0.002949, -0.072009), (0.716879, -0.0964829, -0.0679942, 0.687134), (0.00106187, 0.00103217, 0.000400661)),
    "left_elbow_link": (0.6, (0.064956, 0.004454, -0.010062), (0.541765, 0.636132, 0.388821, 0.388129), (0.000443035, 0.000421612, 0.000259353)),
    "left_wrist_roll_link": (0.085445, (0.0171394, 0.000537591, 4.8864e-07), (0.575338, 0.411667, -0.574906, 0.411094), (5.48211e-05, 4.96646e-05, 3.57798e-05)),
    "left_wrist_pitch_link": (0.48405, (0.0229999, -0.00111685, -0.00111658), (0.249998, 0.661363, 0.293036, 0.643608), (0.000430353, 0.000429873, 0.000164648)),
    "left_wrist_yaw_link": (0.254576, (0.0708244, 0.000191745, 0.00161742), (0.510571, 0.526295, 0.468078, 0.493188), (0.000646113, 0.000559993, 0.000147566)),
    "right_shoulder_pitch_link": (0.718, (0, -0.035892, -0.011628), (0.68225, -0.326267, 0.0130458, 0.654152), (0.000465864, 0.000432842, 0.000406394)),
    "right_shoulder_roll_link": (0.643, (-0.000227, -0.00727, -0.063243), (0.712604, -0.00710317, -0.0196223, 0.701256), (0.000691311, 0.000618011, 0.000388977)),
    "right_shoulder_yaw_link": (0.734, (0.010773, 0.002949, -0.072009), (0.687134, -0.0679942, -0.0964829, 0.716879), (0.00106187, 0.00103217, 0.000400661)),
    "right_elbow_link": (0.6, (0.064956, -0.004454, -0.010062), (0.388129, 0.388821, 0.636132, 0.541765), (0.000443035, 0.000421612, 0.000259353)),
    "right_wrist_roll_link": (0.085445, (0.0171394, -0.000537591, 4.8864e-07), (0.411667, 0.575338, -0.411094, 0.574906), (5.48211e-05, 4.96646e-05, 3.57798e-05)),
    "right_wrist_pitch_link": (0.48405, (0.0229999, 0.00111685, -0.00111658), (0.643608, 0.293036, 0.661363, 0.249998), (0.000430353, 0.000429873, 0.000164648)),
    "right_wrist_yaw_link": (0.254576, (0.0708244, -0.000191745, 0.00161742), (0.493188, 0.468078, 0.526295, 0.510571), (0.000646113, 0.000559993, 0.000147566)),
}

# MJX primitive collision geoms per link, in MJCF conventions and file order:
# ("capsule", radius, from, to) | ("sphere", radius, pos) | ("box", half-extents, pos).
# Links not listed have none (the MJX variant gives the hip pitch, ankle pitch, waist,
# shoulder pitch/roll and wrist roll links no collision geometry).
GEOMS = {
    "pelvis": [("sphere", 0.07, (0, 0, -0.08))],
    "left_hip_roll_link": [("capsule", 0.06, (0.02, 0, 0), (0.02, 0, -0.08))],
    "left_hip_yaw_link": [("capsule", 0.055, (0, 0, -0.03), (-0.06, 0, -0.17))],
    "left_knee_link": [
        ("capsule", 0.045, (0.01, 0, 0), (0.01, 0, -0.15)),
        ("capsule", 0.03, (0.01, 0, -0.2), (0.01, 0, -0.28)),
    ],
    "left_ankle_roll_link": [
        ("box", (0.09, 0.03, 0.008), (0.04, 0, -0.029)),
        ("capsule", 0.01, (0.1, -0.026, -0.025), (0.05, -0.027, -0.025)),
        ("capsule", 0.02, (-0.045, 0, -0.015), (0.12, 0, -0.015)),
        ("capsule", 0.01, (0.1, 0.026, -0.025), (0.05, 0.026, -0.025)),
    ],
    "right_hip_roll_link": [("capsule", 0.06, (0.02, 0, 0), (0.02, 0, -0.08))],
    "right_hip_yaw_link": [("capsule", 0.055, (0, 0, -0.03), (-0.06, 0, -0.17))],
    "right_knee_link": [
        ("capsule", 0.045, (0.01, 0, 0), (0.01, 0, -0.15)),
        ("capsule", 0.03, (0.01, 0, -0.2), (0.01, 0, -0.28)),
    ],
    "right_ankle_roll_link": [
        ("box", (0.09, 0.03, 0.008), (0.04, 0, -0.029)),
        ("capsule", 0.01, (0.1, -0.026, -0.025), (0.05, -0.026, -0.025)),
        ("capsule", 0.02, (-0.045, 0, -0.015), (0.12, 0, -0.015)),
        ("capsule", 0.01, (0.1, 0.026, -0.025), (0.05, 0.026, -0.025)),
    ],
    "torso_link": [
        ("capsule", 0.09, (0.01, 0, 0.08), (0.01, 0, 0.2)),
        ("sphere", 0.06, (0, 0, 0.43)),
    ],
    "left_shoulder_yaw_link": [("capsule", 0.035, (0, 0, -0.08), (0, 0, 0.05))],
    "left_elbow_link": [("capsule", 0.035, (-0.01, 0, -0.01), (0.08, 0, -0.01))],
    "left_wrist_pitch_link": [("capsule", 0.035, (-0.01, 0, 0), (0.06, 0, 0))],
    "left_wrist_yaw_link": [("capsule", 0.035, (0.07, 0, 0), (0.15, -0.02, 0))],
    "right_shoulder_yaw_link": [("capsule", 0.035, (0, 0, -0.08), (0, 0, 0.05))],
    "right_elbow_link": [("capsule", 0.035, (-0.01, 0, -0.01), (0.08, 0, -0.01))],
    "right_wrist_pitch_link": [("capsule", 0.035, (-0.01, 0, 0), (0.06, 0, 0))],
    "right_wrist_yaw_link": [("capsule", 0.035, (0.07, 0, 0), (0.15, 0.02, 0))],
}

# Default pose (rad): BeyondMimic `G1_CYLINDER_CFG.init_state.joint_pos`; other joints 0.
DEFAULT_POSE = {
    "left_hip_pitch_joint": -0.312,
    "right_hip_pitch_joint": -0.312,
    "left_knee_joint": 0.669,
    "right_knee_joint": 0.669,
    "left_ankle_pitch_joint": -0.363,
    "right_ankle_pitch_joint": -0.363,
    "left_elbow_joint": 0.6,
    "right_elbow_joint": 0.6,
    "left_shoulder_roll_joint": 0.2,
    "left_shoulder_pitch_joint": 0.2,
    "right_shoulder_roll_joint": -0.2,
    "right_shoulder_pitch_joint": 0.2,
}

# BeyondMimic PD design: natural frequency 10 Hz, damping ratio 2, action scale 0.25.
OMEGA = 2.0 * math.pi * 10.0
ZETA = 2.0
ACTION_SCALE_FACTOR = 0.25


def normalized(q):
    n = math.sqrt(sum(x * x for x in q))
    return [x / n for x in q]


def quat_to_matrix(q):
    w, x, y, z = normalized(q)
    return [
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ]


def matrix_to_rpy(r):
    """R = Rz(yaw) Ry(pitch) Rx(roll) -> (roll, pitch, yaw)."""
    pitch = math.asin(max(-1.0, min(1.0, -r[2][0])))
    roll = math.atan2(r[2][1], r[2][2])
    yaw = math.atan2(r[1][0], r[0][0])
    return roll, pitch, yaw


def full_inertia(quat, diag):
    r = quat_to_matrix(quat)
    return [[sum(r[i][k] * diag[k] * r[j][k] for k in range(3)) for j in range(3)] for i in range(3)]


def fmt(v, digits=9):
    return " ".join(f"{x:.{digits}g}" if abs(x) > 1e-15 else "0" for x in v)


def capsule(radius, a, b):
    d = [b[i] - a[i] for i in range(3)]
    length = math.sqrt(sum(x * x for x in d))
    u = [x / length for x in d]
    mid = [(a[i] + b[i]) / 2 for i in range(3)]
    roll = math.atan2(-u[1], math.hypot(u[0], u[2]))
    pitch = math.atan2(u[0], u[2])
    geom = f'<capsule radius="{radius:.9g}" length="{length:.15g}"/>'
    return mid, (roll, pitch, 0.0), geom


def collision_xml(g):
    kind = g[0]
    if kind == "capsule":
        xyz, rpy, geom = capsule(g[1], g[2], g[3])
    elif kind == "sphere":
        _, radius, xyz = g
        rpy = (0, 0, 0)
        geom = f'<sphere radius="{radius:.9g}"/>'
    elif kind == "box":
        _, half, xyz = g
        rpy = (0, 0, 0)
        geom = f'<box size="{fmt([2 * h for h in half])}"/>'
    else:
        raise ValueError(f"unknown geom kind {kind}")
    return (
        "    <collision>\n"
        f'      <origin xyz="{fmt(xyz, 15)}" rpy="{fmt(rpy, 15)}"/>\n'
        f"      <geometry>{geom}</geometry>\n"
        "    </collision>\n"
    )


def link_xml(name):
    mass, com, quat, diag = INERTIALS[name]
    i = full_inertia(quat, diag)
    out = f'  <link name="{name}">\n'
    out += "    <inertial>\n"
    out += f'      <origin xyz="{fmt(com)}" rpy="0 0 0"/>\n'
    out += f'      <mass value="{mass}"/>\n'
    out += (
        f'      <inertia ixx="{i[0][0]:.15g}" ixy="{i[0][1]:.15g}" ixz="{i[0][2]:.15g}" '
        f'iyy="{i[1][1]:.15g}" iyz="{i[1][2]:.15g}" izz="{i[2][2]:.15g}"/>\n'
    )
    out += "    </inertial>\n"
    for g in GEOMS.get(name, []):
        out += collision_xml(g)
    return out + "  </link>\n"


def kind_of(joint):
    key = joint.removesuffix("_joint")
    for prefix in ("left_", "right_"):
        key = key.removeprefix(prefix)
    return key


def joint_xml(j):
    name, parent, child, pos, quat, axis = j
    lo, hi, effort = LIMITS[name]
    velocity, _ = KINDS[kind_of(name)]
    rpy = matrix_to_rpy(quat_to_matrix(quat))
    return (
        f'  <joint name="{name}" type="revolute">\n'
        f'    <origin xyz="{fmt(pos)}" rpy="{fmt(rpy, 17)}"/>\n'
        f'    <parent link="{parent}"/>\n'
        f'    <child link="{child}"/>\n'
        f'    <axis xyz="{fmt(axis)}"/>\n'
        f'    <limit lower="{lo}" upper="{hi}" effort="{effort}" velocity="{velocity}"/>\n'
        "  </joint>\n"
    )


HEADER = """<?xml version="1.0"?>
<!--
  Unitree G1 29-DoF rev 1.0 (29 actuated revolute joints, floating base at pelvis, 30 links),
  authored for interplay from published facts: the kinematic offsets and axes, joint ranges,
  actuator force ranges and the 33.341142 kg inertial set of MuJoCo Menagerie's unitree_g1
  (BSD-3-Clause, Unitree Robotics; principal inertias rotated into the link frame,
  I = R diag R^T), its MJX variant's primitive collision set, and Unitree's velocity limits.
  No third-party model file was copied. Joint order = MJCF depth-first order. Generated by
  generate_g1_urdf.py in this folder; do not edit by hand. Contact excludes, armature and
  gains live in g1.yaml.
-->
"""


def urdf():
    out = HEADER + '<robot name="g1">\n'
    out += link_xml("pelvis")
    for j in JOINTS:
        out += link_xml(j[2])
    for j in JOINTS:
        out += joint_xml(j)
    return out + "</robot>\n"


def gains(joint):
    """(armature, kp, kd, action_scale) of one joint (BeyondMimic's formulas)."""
    _, armature = KINDS[kind_of(joint)]
    kp = armature * OMEGA**2
    kd = 2.0 * ZETA * armature * OMEGA
    effort = LIMITS[joint][2]
    return armature, kp, kd, ACTION_SCALE_FACTOR * effort / kp


def yaml_joints():
    out = "joints:\n"
    for j in JOINTS:
        name = j[0]
        armature, kp, kd, scale = gains(name)
        default = DEFAULT_POSE.get(name, 0.0)
        out += (
            f"  {name}: {{default_pos: {default}, kp: {kp:.12g}, kd: {kd:.12g}, "
            f"armature: {armature}, action_scale: {scale:.12g}}}\n"
        )
    return out


def main():
    if sys.argv[1:] == ["--yaml-joints"]:
        print(yaml_joints(), end="")
    elif sys.argv[1:]:
        sys.exit(__doc__)
    else:
        print(urdf(), end="")


if __name__ == "__main__":
    main()
