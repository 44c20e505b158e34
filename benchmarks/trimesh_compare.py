#!/usr/bin/env python3
"""Per-frame mesh-mesh contact: interplay (parry BVH refit + exact triangle tests) vs
trimesh + python-fcl (the paper's tool), on the same deforming meshes, in one run.

    pip install trimesh python-fcl
    python benchmarks/trimesh_compare.py [--frames 30] [--trimesh-frames 10]

The script runs `cargo bench -p interplay-human --bench contacts`, which times interplay and
dumps the posed frames (two built-in bodies, ~7k vertices each, deforming every frame) to an
npz; it then runs trimesh's CollisionManager on the same frames the way a per-frame SMPL
pipeline must (fresh meshes and BVHs each frame: python-fcl has no refit) and prints the
ratio. trimesh reports intersecting face pairs; interplay reports pairs within eps = 5 mm
(a superset), so interplay does at least the same work.
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile
import time

import numpy as np

try:
    import trimesh
    import fcl  # noqa: F401  (trimesh's collision module needs python-fcl)
except ImportError as exc:  # pragma: no cover
    sys.exit(f"needs trimesh and python-fcl: pip install trimesh python-fcl ({exc})")


def run_interplay(frames, dump, extra=()):
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    cmd = ["cargo", "bench", "-q", "-p", "interplay-human", "--bench", "contacts", "--",
           "--frames", str(frames), "--dump", dump, *extra]
    out = subprocess.run(cmd, cwd=root, check=True, capture_output=True, text=True).stdout
    times = {}
    for line in out.splitlines():
        m = re.match(r"interplay (.+?)\s+([0-9.]+) ms/frame median", line)
        if m:
            times[m.group(1).strip()] = float(m.group(2))
    return out, times


def trimesh_frame(va, vb, faces):
    t0 = time.perf_counter()
    ma = trimesh.Trimesh(vertices=va, faces=faces, process=False)
    mb = trimesh.Trimesh(vertices=vb, faces=faces, process=False)
    cm = trimesh.collision.CollisionManager()
    cm.add_object("a", ma)
    cm.add_object("b", mb)
    _, contacts = cm.in_collision_internal(return_data=True)
    pairs = {(c.index("a"), c.index("b")) for c in contacts}
    return (time.perf_counter() - t0) * 1e3, len(pairs)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=30, help="frames timed by interplay per scene")
    ap.add_argument("--trimesh-frames", type=int, default=10, help="frames timed by trimesh per scene")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        dump = os.path.join(tmp, "scenes.npz")
        report, ours = run_interplay(args.frames, dump)
        # The query trimesh answers (face pairs, no penetration depth), timed on the same frames.
        _, pairs_only = run_interplay(args.frames, dump, ["--no-penetration"])
        data = np.load(dump)
        faces = data["faces"]
        print(report, end="")
        print(f"{'scene':<20} {'trimesh+fcl ms/frame':>21} {'interplay ms/frame':>19} {'ratio':>8}"
              f"   {'pairs only':>10} {'ratio':>7}")
        k = 0
        while f"scene{k}_a" in data:
            label = bytes(data[f"scene{k}_label"]).decode()
            va, vb = data[f"scene{k}_a"], data[f"scene{k}_b"]
            n = min(args.trimesh_frames, len(va))
            runs = [trimesh_frame(va[i], vb[i], faces) for i in range(n)]
            ms = float(np.median([r[0] for r in runs]))
            pairs = np.mean([r[1] for r in runs])
            ratio = ms / ours[label]
            po = pairs_only[label]
            print(f"{label:<20} {ms:>21.1f} {ours[label]:>19.3f} {ratio:>7.0f}x   {po:>10.3f} {ms / po:>6.0f}x"
                  f"   (trimesh: {pairs:.0f} intersecting pairs/frame)")
            k += 1


if __name__ == "__main__":
    main()
