//! Mesh–mesh contact detection between two skinned bodies, frame by frame.
//!
//! Per frame (the paper's `C_t`, see `paper.md` §2.2): every face pair `(f_a, f_b)` whose
//! exact triangle–triangle distance is ≤ ε, the per-body-part contacts derived from it
//! (face → dominant skinning joint), and the inter-body penetration depth.
//!
//! Pipeline: one parry [`Bvh`] per mesh over triangle AABBs loosened by ε/2, refitted every
//! frame (built once); `Bvh::leaf_pairs` for candidates; a plane-separation rejection and the
//! exact f64 triangle distance of [`crate::tri_dist`] on each candidate. Penetration: from
//! the vertices of intersecting faces, a flood fill over the vertices of each mesh that lie
//! inside the other (ray-crossing parity), the depth being the largest distance of such a
//! vertex to the other surface.

use crate::error::{HumanError, Result};
use crate::tri_dist::{
    closest_point_triangle, segment_hits_triangle, separated_by_plane, triangles_intersect,
    within_distance,
};
use nalgebra::Vector3;
use rapier3d::parry::bounding_volume::Aabb;
use rapier3d::parry::math::Vector as PVec;
use rapier3d::parry::partitioning::{Bvh, BvhBuildStrategy, BvhNode};
use std::collections::VecDeque;

type V3 = Vector3<f64>;

/// Default contact distance ε (m).
pub const DEFAULT_EPS: f64 = 0.005;

/// A triangle mesh's fixed topology plus per-face part labels.
#[derive(Debug, Clone)]
pub struct MeshTopology {
    /// Triangles.
    pub faces: Vec<[u32; 3]>,
    /// Dominant skinning joint of each face (its body-part label).
    pub face_joint: Vec<u8>,
    /// Number of vertices.
    pub num_vertices: usize,
    vertex_nbrs: Vec<Vec<u32>>,
}

impl MeshTopology {
    /// Builds adjacency for `faces` over `num_vertices` vertices.
    ///
    /// # Panics
    /// On a face index `>= num_vertices` or a label count other than the face count;
    /// [`Self::try_new`] returns an error instead.
    pub fn new(faces: Vec<[u32; 3]>, face_joint: Vec<u8>, num_vertices: usize) -> Self {
        match Self::try_new(faces, face_joint, num_vertices) {
            Ok(t) => t,
            Err(e) => panic!("{e}"),
        }
    }

    /// [`Self::new`] with an error for out-of-range face indices or a label count other than
    /// the face count.
    pub fn try_new(faces: Vec<[u32; 3]>, face_joint: Vec<u8>, num_vertices: usize) -> Result<Self> {
        let ctx = "contact mesh topology";
        if face_joint.len() != faces.len() {
            return Err(HumanError::invalid(
                ctx,
                format!("{} face labels for {} faces", face_joint.len(), faces.len()),
            ));
        }
        if let Some((f, tri)) = faces
            .iter()
            .enumerate()
            .find(|(_, t)| t.iter().any(|&i| i as usize >= num_vertices))
        {
            return Err(HumanError::invalid(
                ctx,
                format!("face {f} {tri:?} indexes past the {num_vertices} vertices"),
            ));
        }
        let mut vertex_nbrs = vec![Vec::new(); num_vertices];
        for f in &faces {
            for e in 0..3 {
                vertex_nbrs[f[e] as usize].push(f[(e + 1) % 3]);
                vertex_nbrs[f[(e + 1) % 3] as usize].push(f[e]);
            }
        }
        for n in &mut vertex_nbrs {
            n.sort_unstable();
            n.dedup();
        }
        Ok(Self {
            faces,
            face_joint,
            num_vertices,
            vertex_nbrs,
        })
    }

    /// Topology of a body model's mesh with its dominant-joint face labels.
    pub fn of_body(body: &dyn crate::BodyModel) -> Self {
        let lbs = body.lbs();
        Self::new(
            lbs.faces.clone(),
            lbs.dominant_face_joints(),
            lbs.num_vertices(),
        )
    }

    fn tri(&self, verts: &[V3], f: u32) -> [V3; 3] {
        self.faces[f as usize].map(|i| verts[i as usize])
    }
}

/// Contacts between the parts (joints) of body A and body B.
#[derive(Debug, Clone, PartialEq)]
pub struct PartContact {
    /// Joint (part) of body A.
    pub joint_a: u8,
    /// Joint (part) of body B.
    pub joint_b: u8,
    /// Number of face pairs within ε between these parts.
    pub face_pairs: usize,
}

/// One frame's contacts.
#[derive(Debug, Clone, Default)]
pub struct FrameContacts {
    /// Face pairs `(face of A, face of B)` with distance ≤ ε, sorted.
    pub pairs: Vec<(u32, u32)>,
    /// Of those, the pairs that actually intersect (distance 0).
    pub intersecting: usize,
    /// Per-part summary, sorted by `(joint_a, joint_b)`.
    pub parts: Vec<PartContact>,
    /// Largest depth of a vertex of one body inside the other (m; 0 if none).
    pub penetration: f64,
    /// Broad-phase candidate pairs examined.
    pub candidates: usize,
}

impl FrameContacts {
    /// Whether any face of A labelled with a joint in `a` touches a face of B labelled with a
    /// joint in `b`.
    pub fn touches(&self, a: &[u8], b: &[u8]) -> bool {
        self.parts
            .iter()
            .any(|p| a.contains(&p.joint_a) && b.contains(&p.joint_b))
    }
}

/// Incremental contact detector for two deforming meshes of fixed topology.
pub struct ContactDetector {
    a: MeshTopology,
    b: MeshTopology,
    eps: f64,
    bvh: Option<(Bvh, Bvh)>,
    /// Whether to compute the penetration depth.
    pub penetration: bool,
}

impl ContactDetector {
    /// A detector for meshes `a` and `b` with contact distance `eps` (m).
    pub fn new(a: MeshTopology, b: MeshTopology, eps: f64) -> Self {
        Self {
            a,
            b,
            eps,
            bvh: None,

            penetration: true,
        }
    }

    /// The contact distance ε.
    pub fn eps(&self) -> f64 {
        self.eps
    }

    /// Mesh A's topology.
    pub fn mesh_a(&self) -> &MeshTopology {
        &self.a
    }

    /// Contacts for one frame's vertex positions.
    ///
    /// # Panics
    /// If a vertex count differs from its topology's; [`Self::try_detect`] returns an error
    /// instead and is the call for vertices that do not come from this topology's body model.
    pub fn detect(&mut self, va: &[V3], vb: &[V3]) -> FrameContacts {
        match self.try_detect(va, vb) {
            Ok(c) => c,
            Err(e) => panic!("{e}"),
        }
    }

    /// Contacts for one frame's vertex positions; an error if a vertex count differs from
    /// its mesh's topology or a vertex is not finite.
    pub fn try_detect(&mut self, va: &[V3], vb: &[V3]) -> Result<FrameContacts> {
        check_vertices("mesh A", &self.a, va)?;
        check_vertices("mesh B", &self.b, vb)?;
        Ok(self.detect_checked(va, vb))
    }

    fn detect_checked(&mut self, va: &[V3], vb: &[V3]) -> FrameContacts {
        self.refit(va, vb);
        let Some((bvh_a, bvh_b)) = &self.bvh else {
            return FrameContacts::default();
        };
        let mut out = FrameContacts::default();
        let mut hits = Vec::new();
        for (fa, fb) in bvh_a.leaf_pairs(bvh_b, |n1: &BvhNode, n2: &BvhNode| n1.intersects(n2)) {
            out.candidates += 1;
            let (ta, tb) = (self.a.tri(va, fa), self.b.tri(vb, fb));
            if separated_by_plane(&ta, &tb, self.eps) {
                continue;
            }
            if triangles_intersect(&ta, &tb) {
                out.pairs.push((fa, fb));
                hits.push((fa, fb));
            } else if within_distance(&ta, &tb, self.eps) {
                out.pairs.push((fa, fb));
            }
        }
        out.pairs.sort_unstable();
        out.intersecting = hits.len();
        out.parts = summarize(&out.pairs, &self.a, &self.b);
        if self.penetration && !hits.is_empty() {
            let (bvh_a, bvh_b) = (bvh_a, bvh_b);
            let da = depth_inside(&self.a, va, hits.iter().map(|h| h.0), &self.b, vb, bvh_b);
            let db = depth_inside(&self.b, vb, hits.iter().map(|h| h.1), &self.a, va, bvh_a);
            out.penetration = da.max(db);
        }
        out
    }

    /// Broad phase only: refits the BVHs and counts candidate face pairs (0 when a vertex
    /// count differs from its topology's).
    pub fn candidates(&mut self, va: &[V3], vb: &[V3]) -> usize {
        if check_vertices("mesh A", &self.a, va).is_err()
            || check_vertices("mesh B", &self.b, vb).is_err()
        {
            return 0;
        }
        self.refit(va, vb);
        self.bvh.as_ref().map_or(0, |(a, b)| {
            a.leaf_pairs(b, |n1: &BvhNode, n2: &BvhNode| n1.intersects(n2))
                .count()
        })
    }

    fn refit(&mut self, va: &[V3], vb: &[V3]) {
        let half = self.eps * 0.5;
        let aabbs_a: Vec<Aabb> = (0..self.a.faces.len())
            .map(|f| tri_aabb(&self.a.tri(va, f as u32), half))
            .collect();
        let aabbs_b: Vec<Aabb> = (0..self.b.faces.len())
            .map(|f| tri_aabb(&self.b.tri(vb, f as u32), half))
            .collect();
        match &mut self.bvh {
            None => {
                self.bvh = Some((
                    Bvh::from_leaves(BvhBuildStrategy::Binned, &aabbs_a),
                    Bvh::from_leaves(BvhBuildStrategy::Binned, &aabbs_b),
                ));
            }
            Some((ba, bb)) => {
                for (bvh, aabbs) in [(ba, &aabbs_a), (bb, &aabbs_b)] {
                    for (i, aabb) in aabbs.iter().enumerate() {
                        bvh.insert_or_update_partially(*aabb, i as u32, 0.0);
                    }
                    bvh.refit_without_opt();
                }
            }
        }
    }
}

/// Vertex count and finiteness: a wrong count would index out of bounds, a NaN would
/// poison the BVH.
fn check_vertices(which: &str, topo: &MeshTopology, verts: &[V3]) -> Result<()> {
    let ctx = format!("contact detection, {which}");
    if verts.len() != topo.num_vertices {
        return Err(HumanError::invalid(
            ctx,
            format!(
                "{} vertices given, the topology has {}",
                verts.len(),
                topo.num_vertices
            ),
        ));
    }
    match verts.iter().position(|v| !v.iter().all(|x| x.is_finite())) {
        Some(i) => Err(HumanError::invalid(
            ctx,
            format!("vertex {i} is not finite: {:?}", verts[i]),
        )),
        None => Ok(()),
    }
}

fn tri_aabb(t: &[V3; 3], margin: f64) -> Aabb {
    let lo = t[0].inf(&t[1]).inf(&t[2]).add_scalar(-margin);
    let hi = t[0].sup(&t[1]).sup(&t[2]).add_scalar(margin);
    // Round outwards so the f32 box still encloses the f64 triangle.
    let down = |x: f64| (x as f32).next_down();
    let up = |x: f64| (x as f32).next_up();
    Aabb::new(
        PVec::new(down(lo.x), down(lo.y), down(lo.z)),
        PVec::new(up(hi.x), up(hi.y), up(hi.z)),
    )
}

fn summarize(pairs: &[(u32, u32)], a: &MeshTopology, b: &MeshTopology) -> Vec<PartContact> {
    let mut counts = std::collections::BTreeMap::new();
    for &(fa, fb) in pairs {
        *counts
            .entry((a.face_joint[fa as usize], b.face_joint[fb as usize]))
            .or_insert(0usize) += 1;
    }
    counts
        .into_iter()
        .map(|((joint_a, joint_b), face_pairs)| PartContact {
            joint_a,
            joint_b,
            face_pairs,
        })
        .collect()
}

/// Largest distance to `other`'s surface of a vertex of `mesh` that lies inside `other`,
/// flood-filling from the vertices of `seed_faces`.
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

/// `Some(distance to the surface)` if `p` is inside the closed mesh `m`: inside-ness by the
/// parity of crossings of an oblique ray (robust to the local folds that skinning can make),
/// distance by a best-first BVH search with exact point–triangle distances.
fn inside_depth(p: &V3, m: &MeshTopology, verts: &[V3], bvh: &Bvh) -> Option<f64> {
    if !inside_by_parity(p, m, verts, bvh) {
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

/// Ray direction for the parity test: oblique, so it rarely grazes an edge or vertex.
const RAY: V3 = V3::new(0.573_462, 0.579_391, 0.578_934);

fn inside_by_parity(p: &V3, m: &MeshTopology, verts: &[V3], bvh: &Bvh) -> bool {
    let q = p + RAY * 10.0;
    let (o, d) = (
        PVec::new(p.x as f32, p.y as f32, p.z as f32),
        PVec::new(RAY.x as f32, RAY.y as f32, RAY.z as f32) * 10.0,
    );
    let crossings = bvh
        .leaves(|node: &BvhNode| segment_meets_aabb(o, d, &node.aabb()))
        .filter(|&f| segment_hits_triangle(p, &q, &m.tri(verts, f)))
        .count();
    crossings % 2 == 1
}

/// Slab test of the segment `o + t d`, `t ∈ [0, 1]`, against a box.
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
