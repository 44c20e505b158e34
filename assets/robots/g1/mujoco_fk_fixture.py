#!/usr/bin/env python3
"""Compute the Unitree G1 forward-kinematics fixture with MuJoCo.

Loads MuJoCo Menagerie's G1 description (the MJX variant `g1_mjx.xml`, whose collision
geoms are primitives; the meshes it references are visual only and need not exist: mesh
assets and mesh geoms are stripped in memory before compiling) and writes, as JSON:

- `total_mass` and per-body inertials (mass, COM and the full inertia tensor about the COM
  in the body frame, I = R(iquat) diag(inertia) R(iquat)^T), in MuJoCo body order;
- the hinge joints in qpos order with axis, range, actuator force limit and armature;
- the primitive collision geoms (body, type, MuJoCo size, pos and quat in the body frame);
- body world positions and orientations (w, x, y, z) at the zero pose, at the default pose
  of g1.yaml (read from DEFAULT_POSE in generate_g1_urdf.py, root at the origin) and at
  seeded random poses inside the joint ranges, with the lowest point of any collision geom.

`crates/robot/tests/g1_model.rs` checks our g1.urdf against this file.

Needs `mujoco` and `numpy`. Usage:

  python mujoco_fk_fixture.py PATH/TO/g1_mjx.xml [--mjcf PATH/TO/g1.xml] \
      > crates/robot/tests/data/g1_mujoco_fk.json

With `--mjcf`, the plain MJCF (mesh collisions) is loaded too and its kinematics, inertials,
ranges and force limits are checked to agree with the MJX variant's.
"""

import argparse
import json
import os
import sys
import xml.etree.ElementTree as ET

import mujoco
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from generate_g1_urdf import DEFAULT_POSE  # noqa: E402

SEED = 20240611
N_RANDOM = 5
# A fixed, non-trivial root pose for the zero and random poses.
ROOT_POS = [0.3, -0.2, 0.9]
ROOT_QUAT = [0.9, 0.2, -0.3, 0.25]  # w x y z, normalised below


def load(path):
    """Compile an MJCF with its mesh assets and mesh geoms removed."""
    root = ET.parse(path).getroot()
    for asset in root.iter("asset"):
        for mesh in list(asset.findall("mesh")):
            asset.remove(mesh)
    for parent in root.iter():
        for geom in list(parent.findall("geom")):
            if "mesh" in geom.attrib:
                parent.remove(geom)
    return mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))


def name(m, objtype, i):
    return mujoco.mj_id2name(m, objtype, i)


def quat_matrix(q):
    r = np.zeros(9)
    mujoco.mju_quat2Mat(r, np.asarray(q, dtype=float))
    return r.reshape(3, 3)


def hinge_joints(m):
    out = []
    for j in range(m.njnt):
        if m.jnt_type[j] != mujoco.mjtJoint.mjJNT_HINGE:
            continue
        out.append(
            {
                "name": name(m, mujoco.mjtObj.mjOBJ_JOINT, j),
                "qpos_index": int(m.jnt_qposadr[j]),
                "body": name(m, mujoco.mjtObj.mjOBJ_BODY, m.jnt_bodyid[j]),
                "axis": m.jnt_axis[j].tolist(),
                "range": m.jnt_range[j].tolist(),
                "effort": float(m.jnt_actfrcrange[j][1]),
                "armature": float(m.dof_armature[m.jnt_dofadr[j]]),
            }
        )
    return out


def bodies(m):
    out = []
    for b in range(1, m.nbody):
        r = quat_matrix(m.body_iquat[b])
        inertia = r @ np.diag(m.body_inertia[b]) @ r.T
        out.append(
            {
                "name": name(m, mujoco.mjtObj.mjOBJ_BODY, b),
                "parent": name(m, mujoco.mjtObj.mjOBJ_BODY, m.body_parentid[b]),
                "mass": float(m.body_mass[b]),
                "com": m.body_ipos[b].tolist(),
                "inertia": inertia.tolist(),
            }
        )
    return out


GEOM_TYPES = {
    mujoco.mjtGeom.mjGEOM_SPHERE: "sphere",
    mujoco.mjtGeom.mjGEOM_CAPSULE: "capsule",
    mujoco.mjtGeom.mjGEOM_BOX: "box",
    mujoco.mjtGeom.mjGEOM_CYLINDER: "cylinder",
}


def geoms(m):
    out = []
    for g in range(m.ngeom):
        kind = GEOM_TYPES.get(int(m.geom_type[g]))
        if kind is None:
            continue
        out.append(
            {
                "name": name(m, mujoco.mjtObj.mjOBJ_GEOM, g),
                "body": name(m, mujoco.mjtObj.mjOBJ_BODY, m.geom_bodyid[g]),
                "type": kind,
                "size": m.geom_size[g].tolist(),
                "pos": m.geom_pos[g].tolist(),
                "quat": m.geom_quat[g].tolist(),
            }
        )
    return out


def lowest_point(m, d):
    """Lowest world z over the primitive geoms (sphere, capsule, box, cylinder)."""
    low = np.inf
    for g in range(m.ngeom):
        t = int(m.geom_type[g])
        if t not in GEOM_TYPES:
            continue
        z = d.geom_xpos[g][2]
        r = d.geom_xmat[g].reshape(3, 3)
        s = m.geom_size[g]
        if t == mujoco.mjtGeom.mjGEOM_SPHERE:
            z -= s[0]
        elif t == mujoco.mjtGeom.mjGEOM_CAPSULE:
            z -= abs(r[2, 2]) * s[1] + s[0]
        elif t == mujoco.mjtGeom.mjGEOM_BOX:
            z -= sum(abs(r[2, i]) * s[i] for i in range(3))
        else:
            z -= abs(r[2, 2]) * s[1] + s[0] * np.sqrt(max(0.0, 1.0 - r[2, 2] ** 2))
        low = min(low, z)
    return float(low)


def pose_entry(m, label, root_pos, root_quat, q):
    d = mujoco.MjData(m)
    d.qpos[:3] = root_pos
    d.qpos[3:7] = root_quat
    for j in hinge_joints(m):
        d.qpos[j["qpos_index"]] = q.get(j["name"], 0.0)
    mujoco.mj_kinematics(m, d)
    return {
        "name": label,
        "root_pos": list(map(float, root_pos)),
        "root_quat": list(map(float, root_quat)),
        "q": {k: float(v) for k, v in q.items()},
        "bodies": {
            name(m, mujoco.mjtObj.mjOBJ_BODY, b): {
                "pos": d.xpos[b].tolist(),
                "quat": d.xquat[b].tolist(),
            }
            for b in range(1, m.nbody)
        },
        "lowest_collision_z": lowest_point(m, d),
    }


def poses(m):
    joints = hinge_joints(m)
    root_quat = np.asarray(ROOT_QUAT) / np.linalg.norm(ROOT_QUAT)
    out = [pose_entry(m, "zero", ROOT_POS, root_quat, {j["name"]: 0.0 for j in joints})]
    unknown = set(DEFAULT_POSE) - {j["name"] for j in joints}
    if unknown:
        sys.exit(f"DEFAULT_POSE names unknown joints: {sorted(unknown)}")
    default = {j["name"]: DEFAULT_POSE.get(j["name"], 0.0) for j in joints}
    out.append(pose_entry(m, "default", [0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], default))
    rng = np.random.default_rng(SEED)
    for i in range(N_RANDOM):
        q = {j["name"]: float(rng.uniform(*j["range"])) for j in joints}
        out.append(pose_entry(m, f"random_{i}", ROOT_POS, root_quat, q))
    return out


def check_same(mjx, mjcf):
    """The plain MJCF and the MJX variant share kinematics, inertials, ranges and efforts."""
    a, b = poses(mjx), poses(mjcf)
    for pa, pb in zip(a, b):
        for body, fa in pa["bodies"].items():
            fb = pb["bodies"][body]
            if not np.allclose(fa["pos"], fb["pos"], atol=1e-12, rtol=0):
                sys.exit(f"--mjcf disagrees on body {body} in pose {pa['name']}")
    for key, fn in (("bodies", bodies), ("joints", hinge_joints)):
        ja, jb = fn(mjx), fn(mjcf)
        strip = [{k: v for k, v in x.items() if k != "armature"} for x in ja]
        stripb = [{k: v for k, v in x.items() if k != "armature"} for x in jb]
        if strip != stripb:
            sys.exit(f"--mjcf disagrees on {key}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mjx", help="MuJoCo Menagerie unitree_g1 MJX variant (g1_mjx.xml)")
    parser.add_argument("--mjcf", help="the plain MJCF (g1.xml), to cross-check")
    args = parser.parse_args()
    m = load(args.mjx)
    if args.mjcf:
        check_same(m, load(args.mjcf))
    fixture = {
        "about": (
            "Unitree G1 29-DoF forward kinematics, inertials and collision primitives computed "
            "with MuJoCo from MuJoCo Menagerie's unitree_g1 MJX description by "
            "assets/robots/g1/mujoco_fk_fixture.py. Quaternions are w, x, y, z."
        ),
        "mujoco_version": mujoco.__version__,
        "seed": SEED,
        "total_mass": float(sum(m.body_mass)),
        "joints": hinge_joints(m),
        "bodies": bodies(m),
        "geoms": geoms(m),
        "poses": poses(m),
    }
    json.dump(fixture, sys.stdout, indent=1)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
