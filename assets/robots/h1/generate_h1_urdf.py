#!/usr/bin/env python3
"""Author `h1.urdf` (Unitree H1, 19 DoF) from published numbers.

The tables below restate published facts about the Unitree H1 (kinematic offsets, joint
limits, effort/velocity limits, the 51.437 kg inertial set and the primitive collision set
used by PHC / HOVER / MuJoCo Menagerie). This script converts them to URDF conventions:

- inertia: MJCF gives a principal inertia `diag` in a frame rotated by `quat` (w, x, y, z);
  URDF wants the full tensor in the link frame about the COM: I = R diag(d) R^T.
- capsules: MJCF gives `fromto` (segment end points) and a radius; URDF capsules lie along
  the local z axis with `length` = segment length, so the origin is the midpoint and the
  rotation (roll, pitch, yaw = 0) maps +z onto the segment direction.
- cylinders: MJCF `quat` is turned into URDF rpy (fixed-axis x-y-z, i.e. R = Rz Ry Rx);
  URDF `length` = 2 * MJCF half-length; boxes: size = 2 * half-extents.

The Rust test suite re-derives the inertia tensors and capsule end points independently
from the same published tables and checks the URDF against them.

Usage: python3 generate_h1_urdf.py > h1.urdf
"""

import math

# (joint, parent link, child link, xyz, rpy, axis) in MJCF depth-first order.
JOINTS = [
    ("left_hip_yaw_joint", "pelvis", "left_hip_yaw_link", (0, 0.0875, -0.1742), (0, 0, 0), (0, 0, 1)),
    ("left_hip_roll_joint", "left_hip_yaw_link", "left_hip_roll_link", (0.039468, 0, 0), (0, 0, 0), (1, 0, 0)),
    ("left_hip_pitch_joint", "left_hip_roll_link", "left_hip_pitch_link", (0, 0.11536, 0), (0, 0, 0), (0, 1, 0)),
    ("left_knee_joint", "left_hip_pitch_link", "left_knee_link", (0, 0, -0.4), (0, 0, 0), (0, 1, 0)),
    ("left_ankle_joint", "left_knee_link", "left_ankle_link", (0, 0, -0.4), (0, 0, 0), (0, 1, 0)),
    ("right_hip_yaw_joint", "pelvis", "right_hip_yaw_link", (0, -0.0875, -0.1742), (0, 0, 0), (0, 0, 1)),
    ("right_hip_roll_joint", "right_hip_yaw_link", "right_hip_roll_link", (0.039468, 0, 0), (0, 0, 0), (1, 0, 0)),
    ("right_hip_pitch_joint", "right_hip_roll_link", "right_hip_pitch_link", (0, -0.11536, 0), (0, 0, 0), (0, 1, 0)),
    ("right_knee_joint", "right_hip_pitch_link", "right_knee_link", (0, 0, -0.4), (0, 0, 0), (0, 1, 0)),
    ("right_ankle_joint", "right_knee_link", "right_ankle_link", (0, 0, -0.4), (0, 0, 0), (0, 1, 0)),
    ("torso_joint", "pelvis", "torso_link", (0, 0, 0), (0, 0, 0), (0, 0, 1)),
    ("left_shoulder_pitch_joint", "torso_link", "left_shoulder_pitch_link", (0.0055, 0.15535, 0.42999), (0.43633, 0, 0), (0, 1, 0)),
    ("left_shoulder_roll_joint", "left_shoulder_pitch_link", "left_shoulder_roll_link", (-0.0055, 0.0565, -0.0165), (-0.43633, 0, 0), (1, 0, 0)),
    ("left_shoulder_yaw_joint", "left_shoulder_roll_link", "left_shoulder_yaw_link", (0, 0, -0.1343), (0, 0, 0), (0, 0, 1)),
    ("left_elbow_joint", "left_shoulder_yaw_link", "left_elbow_link", (0.0185, 0, -0.198), (0, 0, 0), (0, 1, 0)),
    ("right_shoulder_pitch_joint", "torso_link", "right_shoulder_pitch_link", (0.0055, -0.15535, 0.42999), (-0.43633, 0, 0), (0, 1, 0)),
    ("right_shoulder_roll_joint", "right_shoulder_pitch_link", "right_shoulder_roll_link", (-0.0055, -0.0565, -0.0165), (0.43633, 0, 0), (1, 0, 0)),
    ("right_shoulder_yaw_joint", "right_shoulder_roll_link", "right_shoulder_yaw_link", (0, 0, -0.1343), (0, 0, 0), (0, 0, 1)),
    ("right_elbow_joint", "right_shoulder_yaw_link", "right_elbow_link", (0.0185, 0, -0.198), (0, 0, 0), (0, 1, 0)),
]

# PHC / HOVER position limits (hip pitch +-1.57), effort (N m), velocity (rad/s).
LIMITS = {
    "hip_yaw": (-0.43, 0.43, 200, 23),
    "hip_roll": (-0.43, 0.43, 200, 23),
    "hip_pitch": (-1.57, 1.57, 200, 23),
    "knee": (-0.26, 2.05, 300, 14),
    "ankle": (-0.87, 0.52, 40, 9),
    "torso": (-2.35, 2.35, 200, 23),
    "shoulder_pitch": (-2.87, 2.87, 40, 9),
    "left_shoulder_roll": (-0.34, 3.11, 40, 9),
    "right_shoulder_roll": (-3.11, 0.34, 40, 9),
    "left_shoulder_yaw": (-1.3, 4.45, 18, 20),
    "right_shoulder_yaw": (-4.45, 1.3, 18, 20),
    "elbow": (-1.25, 2.61, 18, 20),
}

# body: mass, COM, inertia-frame quat (w x y z), principal inertia.
INERTIALS = {
    "pelvis": (5.39, (-0.0002, 4e-05, -0.04522), (0.498303, 0.499454, -0.500496, 0.501741), (0.0490211, 0.0445821, 0.00824619)),
    "left_hip_yaw_link": (2.244, (-0.04923, 0.0001, 0.0072), (0.69699, 0.219193, 0.233287, 0.641667), (0.00304494, 0.00296885, 0.00189201)),
    "left_hip_roll_link": (2.232, (-0.0058, -0.00319, -9e-05), (0.0438242, 0.70721, -0.0729075, 0.701867), (0.00243264, 0.00225325, 0.00205492)),
    "left_hip_pitch_link": (4.152, (0.00746, -0.02346, -0.08193), (0.979828, 0.0513522, -0.0169854, -0.192382), (0.0829503, 0.0821457, 0.00510909)),
    "left_knee_link": (1.721, (-0.00136, -0.00512, -0.1384), (0.626132, -0.034227, -0.0416277, 0.777852), (0.0125237, 0.0123104, 0.0019428)),
    "left_ankle_link": (0.446, (0.06722, 0.00015, -0.04497), (0.489101, 0.503197, 0.565782, 0.432972), (0.00220848, 0.00218961, 0.000214202)),
    "right_hip_yaw_link": (2.244, (-0.04923, -0.0001, 0.0072), (0.641667, 0.233287, 0.219193, 0.69699), (0.00304494, 0.00296885, 0.00189201)),
    "right_hip_roll_link": (2.232, (-0.0058, 0.00319, -9e-05), (-0.0438242, 0.70721, 0.0729075, 0.701867), (0.00243264, 0.00225325, 0.00205492)),
    "right_hip_pitch_link": (4.152, (0.00746, 0.02346, -0.08193), (0.979828, -0.0513522, -0.0169854, 0.192382), (0.0829503, 0.0821457, 0.00510909)),
    "right_knee_link": (1.721, (-0.00136, 0.00512, -0.1384), (0.777852, -0.0416277, -0.034227, 0.626132), (0.0125237, 0.0123104, 0.0019428)),
    "right_ankle_link": (0.446, (0.06722, -0.00015, -0.04497), (0.432972, 0.565782, 0.503197, 0.489101), (0.00220848, 0.00218961, 0.000214202)),
    "torso_link": (17.789, (0.000489, 0.002797, 0.20484), (0.999989, -0.00130808, -0.00282289, -0.00349105), (0.487315, 0.409628, 0.127837)),
    "left_shoulder_pitch_link": (1.033, (0.005045, 0.053657, -0.015715), (0.814858, 0.579236, -0.0201072, -0.00936488), (0.00129936, 0.000987113, 0.000858198)),
    "left_shoulder_roll_link": (0.793, (0.000679, 0.00115, -0.094076), (0.732491, 0.00917179, 0.0766656, 0.676384), (0.00170388, 0.00158256, 0.00100336)),
    "left_shoulder_yaw_link": (0.839, (0.01365, 0.002767, -0.16266), (0.703042, -0.0331229, -0.0473362, 0.708798), (0.00408038, 0.00370367, 0.000622687)),
    "left_elbow_link": (0.669, (0.15908, -0.000144, -0.015776), (0.0765232, 0.720327, 0.0853116, 0.684102), (0.00601829, 0.00600579, 0.000408305)),
    "right_shoulder_pitch_link": (1.033, (0.005045, -0.053657, -0.015715), (0.579236, 0.814858, 0.00936488, 0.0201072), (0.00129936, 0.000987113, 0.000858198)),
    "right_shoulder_roll_link": (0.793, (0.000679, -0.00115, -0.094076), (0.676384, 0.0766656, 0.00917179, 0.732491), (0.00170388, 0.00158256, 0.00100336)),
    "right_shoulder_yaw_link": (0.839, (0.01365, -0.002767, -0.16266), (0.708798, -0.0473362, -0.0331229, 0.703042), (0.00408038, 0.00370367, 0.000622687)),
    "right_elbow_link": (0.669, (0.15908, 0.000144, -0.015776), (-0.0765232, 0.720327, -0.0853116, 0.684102), (0.00601829, 0.00600579, 0.000408305)),
}


def side_geoms(side):
    """Collision primitives of one side (MJCF conventions). `s` = +1 left, -1 right."""
    s = 1.0 if side == "left" else -1.0
    return {
        f"{side}_hip_yaw_link": [("cylinder", 0.06, 0.035, (-0.067, 0, 0), (0.707123, 0, 0.70709, 0))],
        f"{side}_hip_roll_link": [("cylinder", 0.05, 0.03, (0, -0.02 * s, 0), (1, 1, 0, 0))],
        f"{side}_hip_pitch_link": [
            ("capsule", 0.03, (0.02, 0, -0.4), (-0.02, 0, 0.02)),
            ("capsule", 0.03, (0.02, 0, -0.4), (0.02, 0, 0.02)),
            ("cylinder", 0.05, 0.02, (0, -0.07 * s, 0), (1, 1, 0, 0)),
        ],
        f"{side}_knee_link": [
            ("capsule", 0.025, (0.02, 0, -0.4), (0.02, 0, 0)),
            ("sphere", 0.05, (0, 0, -0.115)),
        ],
        f"{side}_ankle_link": [
            ("capsule", 0.014, (-0.035, 0, -0.056), (0.02, 0, -0.045)),
            ("capsule", 0.014, (0.02, 0, -0.045), (0.115, 0, -0.056)),
            ("capsule", 0.014, (0.14, -0.03, -0.056), (0.14, 0.03, -0.056)),
        ],
        f"{side}_shoulder_roll_link": [("capsule", 0.04, (0, 0.01 * s, 0.008), (0, -0.07 * s, -0.02))],
        f"{side}_shoulder_yaw_link": [("capsule", 0.03, (0, 0, 0.15), (0, 0, -0.2))],
        f"{side}_elbow_link": [
            ("capsule", 0.025, (0, 0, 0), (0.28, 0, -0.015)),
            ("sphere", 0.033, (0.28, 0, -0.015)),
        ],
    }


GEOMS = {
    "torso_link": [
        ("capsule", 0.06, (0.05, 0, 0.68), (0.05, 0, 0.6)),
        ("sphere", 0.073, (0.045, 0, 0.68)),
        ("box", (0.07, 0.1, 0.22), (0, 0, 0.25)),
        ("capsule", 0.05, (0, -0.1, -0.05), (0, 0.1, -0.05)),
    ],
}
GEOMS.update(side_geoms("left"))
GEOMS.update(side_geoms("right"))


def quat_to_matrix(q):
    w, x, y, z = q
    n = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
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


def fmt(v):
    return " ".join(f"{x:.9g}" if abs(x) > 1e-15 else "0" for x in v)


def capsule(radius, a, b):
    d = [b[i] - a[i] for i in range(3)]
    length = math.sqrt(sum(x * x for x in d))
    u = [x / length for x in d]
    mid = [(a[i] + b[i]) / 2 for i in range(3)]
    roll = math.atan2(-u[1], math.hypot(u[0], u[2]))
    pitch = math.atan2(u[0], u[2])
    geom = f'<capsule radius="{radius:.9g}" length="{length:.9g}"/>'
    return mid, (roll, pitch, 0.0), geom


def collision_xml(g):
    kind = g[0]
    if kind == "capsule":
        xyz, rpy, geom = capsule(g[1], g[2], g[3])
    elif kind == "cylinder":
        _, radius, half, xyz, quat = g
        rpy = matrix_to_rpy(quat_to_matrix(quat))
        geom = f'<cylinder radius="{radius:.9g}" length="{2 * half:.9g}"/>'
    elif kind == "sphere":
        _, radius, xyz = g
        rpy = (0, 0, 0)
        geom = f'<sphere radius="{radius:.9g}"/>'
    else:
        _, half, xyz = g
        rpy = (0, 0, 0)
        geom = f'<box size="{fmt([2 * h for h in half])}"/>'
    return (
        "    <collision>\n"
        f'      <origin xyz="{fmt(xyz)}" rpy="{fmt(rpy)}"/>\n'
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
        f'      <inertia ixx="{i[0][0]:.9g}" ixy="{i[0][1]:.9g}" ixz="{i[0][2]:.9g}" '
        f'iyy="{i[1][1]:.9g}" iyz="{i[1][2]:.9g}" izz="{i[2][2]:.9g}"/>\n'
    )
    out += "    </inertial>\n"
    for g in GEOMS.get(name, []):
        out += collision_xml(g)
    return out + "  </link>\n"


def limit_for(joint):
    key = joint.removesuffix("_joint")
    if key in LIMITS:
        return LIMITS[key]
    return LIMITS[key.split("_", 1)[1]]


def joint_xml(j):
    name, parent, child, xyz, rpy, axis = j
    lo, hi, effort, vel = limit_for(name)
    return (
        f'  <joint name="{name}" type="revolute">\n'
        f'    <origin xyz="{fmt(xyz)}" rpy="{fmt(rpy)}"/>\n'
        f'    <parent link="{parent}"/>\n'
        f'    <child link="{child}"/>\n'
        f'    <axis xyz="{fmt(axis)}"/>\n'
        f'    <limit lower="{lo}" upper="{hi}" effort="{effort}" velocity="{vel}"/>\n'
        "  </joint>\n"
    )


HEADER = """<?xml version="1.0"?>
<!--
  Unitree H1 (19 actuated revolute joints, floating base, 20 links), authored for interplay
  from published facts: kinematic offsets and axes, PHC/HOVER joint limits (hip pitch +-1.57),
  effort and velocity limits, the 51.437 kg inertial set (principal inertias rotated into the
  link frame, I = R diag R^T) and the primitive collision set of the PHC / HOVER / MuJoCo
  Menagerie H1 descriptions. No third-party model file was copied. Joint order = MJCF
  depth-first order. Generated by generate_h1_urdf.py in this folder; do not edit by hand.
  Contact excludes (torso_link <-> *_shoulder_roll_link) live in h1.yaml.
-->
"""


def main():
    out = HEADER + '<robot name="h1">\n'
    out += link_xml("pelvis")
    for j in JOINTS:
        out += link_xml(j[2])
    for j in JOINTS:
        out += joint_xml(j)
    out += "</robot>\n"
    print(out, end="")


if __name__ == "__main__":
    main()
