//! The previous detector (parry BVHs over f32 boxes, separate plane and intersection tests),
//! kept for tests only: the fast path must report the same face pairs and penetration.

use super::{FrameContacts, MeshTopology, V3, summarize};
use crate::tri_dist::{
    closest_point_triangle, segment_hits_triangle, separated_by_plane, triangles_intersect,
    within_distance,
};
use rapier3d::parry::bounding_volume::Aabb;
use rapier3d::parry::math::Vector as PVec;
use rapier3d::parry::partitioning::{Bvh, BvhBuildStrategy, BvhNode};
use std::collections::VecDeque;

const RAY: V3 = super::RAY;

/// Contacts of one frame, the old way.
pub(crate) fn detect(
    a: &MeshTopology,
    b: &MeshTopology,
    eps: f64,
    va: &[V3],
    vb: &[V3],
    penetration: bool,
) -> FrameContacts {
    let boxes = |m: &MeshTopology, v: &[V3]| -> Vec<Aabb> {
        (0..m.faces.len())
            .map(|f| tri_aabb(&m.tri(v, f as u32), eps * 0.5))
            .collect()
    };
    let bvh_a = Bvh::from_leaves(BvhBuildStrategy::Binned, &boxes(a, va));
    let bvh_b = Bvh::from_leaves(BvhBuildStrategy::Binned, &boxes(b, vb));
    let mut out = FrameContacts::default();
    let mut hits = Vec::new();
    for (fa, fb) in bvh_a.leaf_pairs(&bvh_b, |n1: &BvhNode, n2: &BvhNode| n1.intersects(n2)) {
        out.candidates += 1;
        let (ta, tb) = (a.tri(va, fa), b.tri(vb, fb));
        if separated_by_plane(&ta, &tb, eps) {
            continue;
        }
        if triangles_intersect(&ta, &tb) {
            out.pairs.push((fa, fb));
            hits.push((fa, fb));
        } else if within_distance(&ta, &tb, eps) {
            out.pairs.push((fa, fb));
        }
    }
    out.pairs.sort_unstable();
    out.intersecting = hits.len();
    out.parts = summarize(&out.pairs, a, b);
    if penetration && !hits.is_empty() {
        let da = depth_inside(a, va, hits.iter().map(|h| h.0), b, vb, &bvh_b);
        let db = depth_inside(b, vb, hits.iter().map(|h| h.1), a, va, &bvh_a);
        out.penetration = da.max(db);
    }
    out
}

fn tri_aabb(t: &[V3; 3], margin: f64) -> Aabb {
    let lo = t[0].inf(&t[1]).inf(&t[2]).add_scalar(-margin);
    let hi = t[0].sup(&t[1]).sup(&t[2]).add_scalar(margin);
    let down = |x: f64| (x as f32).next_down();
    let up = |x: f64| (x as f32).next_up();
    Aabb::new(
        PVec::new(down(lo.x), down(lo.y), down(lo.z)),
        PVec::new(up(hi.x), up(hi.y), up(hi.z)),
    )
}

fn depth_inside(
    mesh: &MeshTopology,
    verts: &[V3],
    seed_faces: impl Iterator<Item = u32>,
    other: &MeshTopology,
    other_verts: &[V3],
    other_bvh: &Bvh,
) -> f64 {
    let mut seen = vec![false; mesh.num_vertices];
    let mut queue = VecDeque::new();
    for f in seed_faces {
        for &v in &mesh.faces[f as usize] {
            if !std::mem::replace(&mut seen[v as usize], true) {
                queue.push_back(v);
            }
        }
    }
    let mut depth: f64 = 0.0;
    while let Some(v) = queue.pop_front() {
        let Some(d) = inside_depth(&verts[v as usize], other, other_verts, other_bvh) else {
            continue;
        };
        depth = depth.max(d);
        for &n in &mesh.vertex_nbrs[v as usize] {
            if !std::mem::replace(&mut seen[n as usize], true) {
                queue.push_back(n);
            }
        }
    }
    depth
}

fn inside_depth(p: &V3, m: &MeshTopology, verts: &[V3], bvh: &Bvh) -> Option<f64> {
    let q = p + RAY * 10.0;
    let (o, d) = (
        PVec::new(p.x as f32, p.y as f32, p.z as f32),
        PVec::new(RAY.x as f32, RAY.y as f32, RAY.z as f32) * 10.0,
    );
    let crossings = bvh
        .leaves(|node: &BvhNode| segment_meets_aabb(o, d, &node.aabb()))
        .filter(|&f| segment_hits_triangle(p, &q, &m.tri(verts, f)))
        .count();
    if crossings % 2 == 0 {
        return None;
    }
    let pf = PVec::new(p.x as f32, p.y as f32, p.z as f32);
    let (_, (_, d)) = bvh.find_best(
        f32::MAX,
        |node: &BvhNode, _| aabb_distance(&node.aabb(), pf),
        |f, _| {
            let d = (closest_point_triangle(p, &m.tri(verts, f)).0 - p).norm();
            Some((d as f32, d))
        },
    )?;
    Some(d)
}

fn segment_meets_aabb(o: PVec, d: PVec, b: &Aabb) -> bool {
    let (mut t0, mut t1) = (0.0f32, 1.0f32);
    for k in 0..3 {
        let inv = 1.0 / d[k];
        let (mut a, mut c) = ((b.mins[k] - o[k]) * inv, (b.maxs[k] - o[k]) * inv);
        if a > c {
            std::mem::swap(&mut a, &mut c);
        }
        t0 = t0.max(a);
        t1 = t1.min(c);
        if t0 > t1 {
            return false;
        }
    }
    true
}

fn aabb_distance(b: &Aabb, p: PVec) -> f32 {
    let d = (b.mins - p).max(p - b.maxs).max(PVec::ZERO);
    d.length()
}
