//! Mesh–mesh contact detection between two skinned bodies, frame by frame.
//!
//! Per frame (the paper's `C_t`, see `paper.md` §2.2): every face pair `(f_a, f_b)` whose
//! exact triangle–triangle distance is ≤ ε, the per-body-part contacts derived from it
//! (face → dominant skinning joint), and the inter-body penetration depth.
//!
//! Pipeline: one f64 BVH per mesh (`face_bvh`) over triangle boxes loosened by ε/2, built
//! on the first frame and refitted in one linear pass every frame; simultaneous descent for
//! candidate face pairs; per candidate, both plane-side tests from one set of signed
//! distances (a triangle strictly on one side of the other's plane cannot intersect it, so
//! the edge–triangle intersection tests run only on straddling pairs), then the exact f64
//! triangle distance of [`crate::tri_dist`]. Penetration: from the vertices of intersecting
//! faces, a flood fill over the vertices of each mesh that lie inside the other (ray-crossing
//! parity), the depth being the largest distance of such a vertex to the other surface.
//! Nothing is allocated per frame beyond the output and the flood-fill queue. The two
//! refits, the exact tests (in chunks) and the two penetration fills run on rayon's pool;
//! results do not depend on the thread count.

use crate::error::{HumanError, Result};
use crate::face_bvh::{FaceBvh, max, min};
use crate::tri_dist::{closest_point_triangle, segment_hits_triangle, segment_segment_dist2};
use nalgebra::Vector3;
use rayon::prelude::*;
use std::collections::VecDeque;

#[cfg(test)]
mod reference;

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
    /// Faces around each vertex: those of vertex `v` are
    /// `vertex_faces[vertex_faces_start[v]..vertex_faces_start[v + 1]]`.
    vertex_faces_start: Vec<u32>,
    vertex_faces: Vec<u32>,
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
        let mut vertex_faces_start = vec![0u32; num_vertices + 1];
        for &i in faces.iter().flatten() {
            vertex_faces_start[i as usize + 1] += 1;
        }
        for v in 0..num_vertices {
            vertex_faces_start[v + 1] += vertex_faces_start[v];
        }
        let mut fill = vertex_faces_start.clone();
        let mut vertex_faces = vec![0u32; 3 * faces.len()];
        for (f, tri) in faces.iter().enumerate() {
            for &i in tri {
                vertex_faces[fill[i as usize] as usize] = f as u32;
                fill[i as usize] += 1;
            }
        }
        Ok(Self {
            faces,
            face_joint,
            num_vertices,
            vertex_nbrs,
            vertex_faces_start,
            vertex_faces,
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

    /// The faces having both `u` and `v` as vertices (those of the edge `uv`).
    fn edge_faces(&self, u: u32, v: u32) -> impl Iterator<Item = u32> + Clone + '_ {
        let range = self.vertex_faces_start[u as usize] as usize
            ..self.vertex_faces_start[u as usize + 1] as usize;
        self.vertex_faces[range]
            .iter()
            .copied()
            .filter(move |&f| self.faces[f as usize].contains(&v))
    }
}

/// For each face of one mesh, the faces of the other within ε of it: this frame's pairs
/// grouped by one side, as linked lists through the pair indices, so that filling and
/// clearing cost a pass over the pairs and none over all faces.
#[derive(Debug, Default)]
struct NearFaces {
    /// Per face: the index of its last pair, or [`NearFaces::END`].
    head: Vec<u32>,
    /// Per pair: this side's face, the other side's face and the previous pair of the face.
    link: Vec<(u32, u32, u32)>,
}

impl NearFaces {
    const END: u32 = u32::MAX;

    /// Groups `pairs` by their `side` (0 or 1) face; `faces` is that mesh's face count.
    fn fill(&mut self, pairs: &[(u32, u32)], side: usize, faces: usize) {
        // Only the previous frame's faces are set: reset those.
        for &(f, _, _) in &self.link {
            self.head[f as usize] = Self::END;
        }
        self.head.resize(faces, Self::END);
        self.link.clear();
        for (i, p) in pairs.iter().enumerate() {
            let (f, o) = if side == 0 { (p.0, p.1) } else { (p.1, p.0) };
            let prev = std::mem::replace(&mut self.head[f as usize], i as u32);
            self.link.push((f, o, prev));
        }
    }

    /// The faces of the other mesh within ε of face `f`.
    fn of(&self, f: u32) -> impl Iterator<Item = u32> + '_ {
        let mut i = self.head[f as usize];
        std::iter::from_fn(move || {
            let &(_, o, prev) = self.link.get(i as usize)?;
            i = prev;
            Some(o)
        })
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
    bvh: Option<(FaceBvh, FaceBvh)>,
    state: [Vec<u8>; 2],
    near: [NearFaces; 2],
    cand: Vec<(u32, u32)>,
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
            state: [Vec::new(), Vec::new()],
            near: Default::default(),
            cand: Vec::new(),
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
        let (a, b, eps) = (&self.a, &self.b, self.eps);
        let cand = &mut self.cand;
        cand.clear();
        bvh_a.overlapping_pairs(bvh_b, cand);
        // Exact tests in parallel chunks; `collect` keeps the candidate order, so the output
        // does not depend on the thread count.
        let kinds: Vec<Pair> = cand
            .par_iter()
            .with_min_len(1024)
            .map(|&(fa, fb)| classify(&a.tri(va, fa), &b.tri(vb, fb), eps))
            .collect();
        let mut out = FrameContacts {
            candidates: cand.len(),
            ..FrameContacts::default()
        };
        let mut hits = Vec::new();
        for (&pair, kind) in cand.iter().zip(&kinds) {
            match kind {
                Pair::Apart => {}
                Pair::Near => out.pairs.push(pair),
                Pair::Intersecting => {
                    out.pairs.push(pair);
                    hits.push(pair);
                }
            }
        }
        // One u64 compare per step instead of a tuple's two: the same order.
        out.pairs
            .sort_unstable_by_key(|&(fa, fb)| (u64::from(fa) << 32) | u64::from(fb));
        out.intersecting = hits.len();
        out.parts = summarize(&out.pairs, a, b);
        if self.penetration && !hits.is_empty() {
            let [st_a, st_b] = &mut self.state;
            let [near_a, near_b] = &mut self.near;
            near_a.fill(&out.pairs, 0, a.faces.len());
            near_b.fill(&out.pairs, 1, b.faces.len());
            let (da, db) = rayon::join(
                || {
                    let seeds = hits.iter().map(|h| h.0);
                    depth_inside(a, va, seeds, near_a, b, vb, bvh_b, st_a)
                },
                || {
                    let seeds = hits.iter().map(|h| h.1);
                    depth_inside(b, vb, seeds, near_b, a, va, bvh_a, st_b)
                },
            );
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
        self.cand.clear();
        if let Some((a, b)) = &self.bvh {
            a.overlapping_pairs(b, &mut self.cand);
        }
        self.cand.len()
    }

    fn refit(&mut self, va: &[V3], vb: &[V3]) {
        let (a, b) = (&self.a, &self.b);
        let (ba, bb) = self
            .bvh
            .get_or_insert_with(|| (FaceBvh::build(&a.faces, va), FaceBvh::build(&b.faces, vb)));
        let half = self.eps * 0.5;
        rayon::join(
            || ba.refit(&a.faces, va, half),
            || bb.refit(&b.faces, vb, half),
        );
    }
}

/// What the exact tests say about a candidate face pair.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Pair {
    Apart,
    Near,
    Intersecting,
}

/// Signed distances below this (m) count as touching the plane: the straddle shortcut is
/// taken only when a triangle is clearly off the other's plane, far above rounding.
const PLANE_TOL: f64 = 1e-9;

/// Same answers as `separated_by_plane`, then `triangles_intersect`, then `within_distance`,
/// with the signed plane distances computed once and the intersection tests skipped when one
/// triangle lies strictly on one side of the other's plane.
fn classify(ta: &[V3; 3], tb: &[V3; 3], eps: f64) -> Pair {
    if separated_along_centroids(ta, tb, eps) {
        return Pair::Apart;
    }
    // `db`: distances of tb's vertices to ta's plane; `da`: of ta's to tb's.
    let ((sa, db), (sb, da)) = (plane_side(ta, tb, eps), plane_side(tb, ta, eps));
    if sa == Side::Beyond || sb == Side::Beyond {
        return Pair::Apart;
    }
    let may_intersect = sa == Side::Straddles && sb == Side::Straddles;
    if may_intersect && triangles_intersect_pruned(ta, tb, &da, &db) {
        Pair::Intersecting
    } else if within_distance_pruned(ta, tb, eps, &da, &db) {
        Pair::Near
    } else {
        Pair::Apart
    }
}

/// Exact rejection: the gap between the triangles' projections on the line through their
/// centroids is a lower bound of their distance (as on any unit axis); it catches pairs
/// offset diagonally, which the boxes and planes let through.
fn separated_along_centroids(ta: &[V3; 3], tb: &[V3; 3], eps: f64) -> bool {
    let axis = (tb[0] + tb[1] + tb[2]) - (ta[0] + ta[1] + ta[2]);
    let len = axis.norm();
    if len < 1e-12 {
        return false;
    }
    let pa = ta.map(|v| v.dot(&axis));
    let pb = tb.map(|v| v.dot(&axis));
    let max_a = max(max(pa[0], pa[1]), pa[2]);
    let min_b = min(min(pb[0], pb[1]), pb[2]);
    // Margin far above rounding (a pair this close goes to the exact test), which also
    // covers multiplying by the length instead of dividing by it.
    min_b - max_a > (eps + 1e-12) * len
}

#[derive(PartialEq)]
enum Side {
    /// Entirely farther than ε on one side.
    Beyond,
    /// Entirely on one side, clear of the plane.
    Clear,
    /// Touches or crosses the plane (or the plane is degenerate).
    Straddles,
}

/// Where triangle `o` lies relative to the plane of `t`, and the signed distances of its
/// vertices to that plane (zeros for a degenerate `t`: they then prune nothing).
fn plane_side(t: &[V3; 3], o: &[V3; 3], eps: f64) -> (Side, [f64; 3]) {
    let n = (t[1] - t[0]).cross(&(t[2] - t[0]));
    let len = n.norm();
    if len < 1e-18 {
        return (Side::Straddles, [0.0; 3]);
    }
    let inv = 1.0 / len;
    let d: [f64; 3] = std::array::from_fn(|i| n.dot(&(o[i] - t[0])) * inv);
    // Beyond only with the pruning margin: then no rounding of `d` can reject a pair that
    // the exact test would accept.
    let far = eps + PRUNE_TOL;
    // Non-short-circuit `&` / `|`: these outcomes are data-dependent, two branches on the
    // results mispredict less than twelve on the single comparisons.
    let above = |t: f64| (d[0] > t) & (d[1] > t) & (d[2] > t);
    let below = |t: f64| (d[0] < -t) & (d[1] < -t) & (d[2] < -t);
    let side = if above(far) | below(far) {
        Side::Beyond
    } else if above(PLANE_TOL) | below(PLANE_TOL) {
        Side::Clear
    } else {
        Side::Straddles
    };
    (side, d)
}

/// Margin (m) on the plane-distance lower bounds of [`within_distance_pruned`]: a feature
/// pair is skipped only when its bound beats ε by far more than rounding.
const PRUNE_TOL: f64 = 1e-12;

/// [`within_distance`] for non-intersecting `a`, `b`, given `da` (signed distances of `a`'s
/// vertices to `b`'s plane) and `db` (of `b`'s to `a`'s), skipping the feature pairs whose
/// distance these bound above ε: a vertex is at least its plane distance from the other
/// triangle, and an edge with both ends on one side of the other triangle's plane is at
/// least the nearer end's plane distance from every edge in that plane. Same answer as
/// `within_distance` (the bounds are exact, taken with the margin [`PRUNE_TOL`]), at a
/// fraction of the cost for pairs that only their boxes and planes brought together.
fn within_distance_pruned(
    a: &[V3; 3],
    b: &[V3; 3],
    eps: f64,
    da: &[f64; 3],
    db: &[f64; 3],
) -> bool {
    let (e2, lim) = (eps * eps, eps + PRUNE_TOL);
    for (p, d) in a.iter().zip(da) {
        if d.abs() <= lim && (closest_point_triangle(p, b).0 - p).norm_squared() <= e2 {
            return true;
        }
    }
    for (p, d) in b.iter().zip(db) {
        if d.abs() <= lim && (closest_point_triangle(p, a).0 - p).norm_squared() <= e2 {
            return true;
        }
    }
    // Whether edge `i` (vertices `i`, `i + 1`) lies beyond `lim` on one side of the plane.
    let beyond = |d: &[f64; 3], i: usize| {
        let (x, y) = (d[i], d[(i + 1) % 3]);
        (x > lim && y > lim) || (x < -lim && y < -lim)
    };
    (0..3).filter(|&i| !beyond(da, i)).any(|i| {
        (0..3)
            .filter(|&j| !beyond(db, j))
            .any(|j| segment_segment_dist2(&a[i], &a[(i + 1) % 3], &b[j], &b[(j + 1) % 3]) <= e2)
    })
}

/// [`triangles_intersect`] given the plane distances of [`within_distance_pruned`],
/// testing only the edges that reach the other triangle's plane: an edge with both ends
/// farther than [`PLANE_TOL`] on one side cannot cross it (the same rule that lets
/// `classify` skip the test for a triangle clear of the other's plane).
fn triangles_intersect_pruned(a: &[V3; 3], b: &[V3; 3], da: &[f64; 3], db: &[f64; 3]) -> bool {
    let reaches = |d: &[f64; 3], i: usize| {
        let (x, y) = (d[i], d[(i + 1) % 3]);
        !((x > PLANE_TOL && y > PLANE_TOL) || (x < -PLANE_TOL && y < -PLANE_TOL))
    };
    (0..3).any(|i| reaches(da, i) && segment_hits_triangle(&a[i], &a[(i + 1) % 3], b))
        || (0..3).any(|i| reaches(db, i) && segment_hits_triangle(&b[i], &b[(i + 1) % 3], a))
}

/// Vertex count and finiteness: a wrong count would index out of bounds, a NaN would
/// poison the BVH.
fn check_vertices(which: &str, topo: &MeshTopology, verts: &[V3]) -> Result<()> {
    // `x * 0` is ±0 for a finite x and NaN otherwise, and a NaN stays in the sum: one
    // branch-free pass for the common case, the exact search only when it fails (a vertex
    // sum overflowing to infinity just takes that slower path).
    let all_finite = || verts.iter().fold(0.0, |s, v| s + (v.x + v.y + v.z) * 0.0) == 0.0;
    if verts.len() == topo.num_vertices && all_finite() {
        return Ok(());
    }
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

/// Flood-fill state of a vertex.
const UNSEEN: u8 = 0;
const QUEUED: u8 = 1;
const OUTSIDE: u8 = 2;
const INSIDE: u8 = 3;

/// Largest distance to `other`'s surface of a vertex of `mesh` that lies inside `other`,
/// flood-filling from the vertices of `seed_faces` (`state` is scratch space; `near` lists
/// the faces of `other` within ε of each face of `mesh`).
///
/// Inside-ness is the parity of surface crossings of a ray to infinity. For a vertex with an
/// already classified neighbour it is that neighbour's, flipped once per crossing of the
/// edge between them: for a closed surface (folded or not) the crossing parity of any path
/// between two points is the difference of their ray parities, and a centimetre edge is far
/// cheaper to test than a ray through a whole body. Only vertices without such a neighbour
/// shoot the ray.
#[allow(clippy::too_many_arguments)]
fn depth_inside(
    mesh: &MeshTopology,
    verts: &[V3],
    seed_faces: impl Iterator<Item = u32>,
    near: &NearFaces,
    other: &MeshTopology,
    other_verts: &[V3],
    other_bvh: &FaceBvh,
    state: &mut Vec<u8>,
) -> f64 {
    state.clear();
    state.resize(mesh.num_vertices, UNSEEN);
    let mut queue = VecDeque::new();
    for f in seed_faces {
        for &v in &mesh.faces[f as usize] {
            if std::mem::replace(&mut state[v as usize], QUEUED) == UNSEEN {
                queue.push_back(v);
            }
        }
    }
    let mut depth: f64 = 0.0;
    let mut hint = None;
    while let Some(v) = queue.pop_front() {
        let p = &verts[v as usize];
        let nbrs = &mesh.vertex_nbrs[v as usize];
        let inside = match nbrs.iter().find(|&&u| state[u as usize] >= OUTSIDE) {
            Some(&u) => {
                let edge = EdgeQuery {
                    mesh,
                    verts,
                    u,
                    v,
                    near,
                };
                match edge.parity(other, other_verts, other_bvh) {
                    Some(odd) => (state[u as usize] == INSIDE) != odd,
                    None => inside_by_parity(p, other, other_verts, other_bvh),
                }
            }
            None => inside_by_parity(p, other, other_verts, other_bvh),
        };
        state[v as usize] = if inside { INSIDE } else { OUTSIDE };
        if !inside {
            continue;
        }
        let (d, face) = closest_face(p, other, other_verts, other_bvh, hint, depth);
        hint = Some(face);
        depth = depth.max(d);
        for &n in nbrs {
            if state[n as usize] == UNSEEN {
                state[n as usize] = QUEUED;
                queue.push_back(n);
            }
        }
    }
    depth
}

/// Distance from `p` to the surface of `m` and the closest face, by a branch-and-bound BVH
/// search with exact point–triangle distances, seeded with `hint` (the previous inside
/// vertex's closest face: flood-fill neighbours are centimetres apart, so that bound prunes
/// most of the tree at once). Only the deepest vertex matters, so the search stops as soon
/// as the distance is known to be ≤ `depth`, the deepest so far (then it returns a bound
/// that is ≤ `depth`, which leaves the maximum unchanged).
fn closest_face(
    p: &V3,
    m: &MeshTopology,
    verts: &[V3],
    bvh: &FaceBvh,
    hint: Option<u32>,
    depth: f64,
) -> (f64, u32) {
    let (d2, face) = bvh.min_distance2(p, hint, depth * depth, |f| {
        (closest_point_triangle(p, &m.tri(verts, f)).0 - p).norm_squared()
    });
    (d2.sqrt(), face)
}

/// Number of faces of `m` that the segment `pq` crosses.
fn crossings(p: &V3, q: &V3, m: &MeshTopology, verts: &[V3], bvh: &FaceBvh) -> usize {
    let d = q - p;
    let inv_d = [0, 1, 2].map(|k| 1.0 / d[k]);
    let mut n = 0usize;
    bvh.segment_faces(p, &inv_d, |f| {
        n += usize::from(segment_hits_triangle(p, q, &m.tri(verts, f)));
    });
    n
}

/// An edge `uv` of `mesh` whose crossings with the other mesh are wanted.
struct EdgeQuery<'a> {
    mesh: &'a MeshTopology,
    verts: &'a [V3],
    u: u32,
    v: u32,
    near: &'a NearFaces,
}

impl EdgeQuery<'_> {
    /// Parity of the crossings of the edge with `m`, or `None` when a crossing is within
    /// rounding of a triangle's edge or of an end of the segment (a hit there may be counted
    /// on both neighbouring faces, or on neither): then the caller shoots a ray instead.
    ///
    /// Only faces of `m` within ε of a face of the edge are tested: a face the edge crosses
    /// or grazes (barycentric and segment margins [`GRAZE`]) lies within about `GRAZE` times
    /// a triangle's size of the edge's faces, so the pair is among this frame's pairs, and
    /// the BVH search for those few faces would only repeat the broad and narrow phases.
    /// Each face is tested once (it can be near both faces of the edge) and only if its box
    /// meets the edge, as the BVH search would.
    fn parity(&self, m: &MeshTopology, verts: &[V3], bvh: &FaceBvh) -> Option<bool> {
        let (p, q) = (&self.verts[self.u as usize], &self.verts[self.v as usize]);
        let d = q - p;
        let inv_d = [0, 1, 2].map(|k| 1.0 / d[k]);
        let (mut odd, mut clean) = (false, true);
        let sides = self.mesh.edge_faces(self.u, self.v);
        for (k, fa) in sides.clone().enumerate() {
            for f in self.near.of(fa) {
                if !bvh.face_box(f).meets_segment(p, &inv_d)
                    || sides
                        .clone()
                        .take(k)
                        .any(|e| self.near.of(e).any(|g| g == f))
                {
                    continue;
                }
                match segment_crossing(p, q, &m.tri(verts, f)) {
                    Crossing::Miss => {}
                    Crossing::Clean => odd = !odd,
                    Crossing::Degenerate => clean = false,
                }
            }
        }
        clean.then_some(odd)
    }
}

enum Crossing {
    Miss,
    Clean,
    Degenerate,
}

/// Barycentric / segment-parameter margin below which a hit counts as degenerate.
const GRAZE: f64 = 1e-7;

/// Möller–Trumbore as in [`segment_hits_triangle`], telling clean hits from grazing ones.
fn segment_crossing(p: &V3, q: &V3, t: &[V3; 3]) -> Crossing {
    let dir = q - p;
    let (e1, e2) = (t[1] - t[0], t[2] - t[0]);
    let h = dir.cross(&e2);
    let det = e1.dot(&h);
    if det.abs() < 1e-18 {
        // Parallel: a miss unless the segment lies in the plane, which is degenerate.
        let n = e1.cross(&e2);
        let off = n.dot(&(p - t[0])).abs();
        return if off <= GRAZE * n.norm() * dir.norm().max(e1.norm()) {
            Crossing::Degenerate
        } else {
            Crossing::Miss
        };
    }
    let inv = 1.0 / det;
    let s = p - t[0];
    let u = inv * s.dot(&h);
    let qv = s.cross(&e1);
    let v = inv * dir.dot(&qv);
    let w = inv * e2.dot(&qv);
    let coords = [u, v, 1.0 - u - v, w, 1.0 - w];
    if coords.iter().any(|&c| c < -GRAZE) {
        Crossing::Miss
    } else if coords.iter().any(|&c| c <= GRAZE) {
        Crossing::Degenerate
    } else {
        Crossing::Clean
    }
}

/// Ray direction for the parity test: oblique, so it rarely grazes an edge or vertex.
const RAY: V3 = V3::new(0.573_462, 0.579_391, 0.578_934);
/// Ray length (m): past any body.
const RAY_LEN: f64 = 10.0;

/// Inside-ness of `p` by the parity of crossings of an oblique ray (robust to the local
/// folds that skinning can make).
fn inside_by_parity(p: &V3, m: &MeshTopology, verts: &[V3], bvh: &FaceBvh) -> bool {
    crossings(p, &(p + RAY * RAY_LEN), m, verts, bvh) % 2 == 1
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::BuiltinBody;
    use crate::tri_dist::{
        separated_by_plane, triangle_distance, triangles_intersect, within_distance,
    };
    use rand::{Rng, SeedableRng};

    /// The pruned distance test against the plain one, with both plane-distance triples as
    /// `classify` computes them.
    fn pruned(a: &[V3; 3], b: &[V3; 3], eps: f64) -> bool {
        let ((_, db), (_, da)) = (plane_side(a, b, eps), plane_side(b, a, eps));
        within_distance_pruned(a, b, eps, &da, &db)
    }

    /// The detector's classification done the straightforward way.
    fn classify_reference(a: &[V3; 3], b: &[V3; 3], eps: f64) -> Pair {
        if separated_by_plane(a, b, eps) {
            Pair::Apart
        } else if triangles_intersect(a, b) {
            Pair::Intersecting
        } else if within_distance(a, b, eps) {
            Pair::Near
        } else {
            Pair::Apart
        }
    }

    fn v(x: f64, y: f64, z: f64) -> V3 {
        V3::new(x, y, z)
    }

    /// Pairs exactly ε apart (and just farther) in each configuration: vertex–vertex and
    /// edge–edge in one plane, parallel planes (vertex–face), skew edges, and a vertex
    /// pointing at a face interior. Dyadic coordinates make the distances exact.
    #[test]
    fn pruned_distance_test_agrees_at_the_boundary() {
        let unit = [v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), v(0.0, 1.0, 0.0)];
        let shift = |t: &[V3; 3], d: V3| t.map(|p| p + d);
        let cases: [([V3; 3], [V3; 3]); 6] = [
            // Coplanar, vertex to vertex along x.
            (unit, [v(1.5, 0.0, 0.0), v(2.5, 0.0, 0.0), v(1.5, 1.0, 0.0)]),
            // Coplanar, edge to parallel edge (a's along y = 0, b's along y = -0.5).
            (
                unit,
                [v(0.25, -0.5, 0.0), v(0.75, -0.5, 0.0), v(0.5, -1.5, 0.0)],
            ),
            // Parallel planes half a unit apart, overlapping in projection.
            (unit, shift(&unit, v(0.25, 0.25, 0.5))),
            // Skew edges: a's along x at z = 0, b's along y at z = 0.5.
            (
                [v(-1.0, 0.0, 0.0), v(1.0, 0.0, 0.0), v(0.0, 0.0, -1.0)],
                [v(0.0, -1.0, 0.5), v(0.0, 1.0, 0.5), v(0.0, 0.0, 1.5)],
            ),
            // A vertex of b half a unit above a's interior.
            (
                unit,
                [v(0.25, 0.25, 0.5), v(0.0, 0.0, 2.0), v(1.0, 1.0, 2.0)],
            ),
            // Edge of b parallel to a's plane above its interior.
            (
                unit,
                [v(0.125, 0.25, 0.5), v(0.5, 0.25, 0.5), v(0.25, 0.25, 2.0)],
            ),
        ];
        for (k, (a, b)) in cases.iter().enumerate() {
            let d = triangle_distance(a, b);
            assert!(d > 0.0, "case {k}: intersecting");
            for eps in [0.5, 0.5 - 1e-9, 0.5 + 1e-9, d, d.next_down(), d.next_up()] {
                for (x, y) in [(a, b), (b, a)] {
                    let want = within_distance(x, y, eps);
                    assert_eq!(pruned(x, y, eps), want, "case {k}, eps {eps}");
                    assert_eq!(
                        classify(x, y, eps),
                        classify_reference(x, y, eps),
                        "case {k}"
                    );
                }
            }
            assert!(
                within_distance(a, b, 0.5) == (d <= 0.5),
                "case {k}: d = {d}"
            );
        }
    }

    /// Random centimetre triangles at millimetre gaps around ε, in every orientation, some
    /// nearly coplanar: the pruned test never drops a pair the plain test accepts (nor adds
    /// one), and the classification equals the straightforward one.
    #[test]
    fn pruned_distance_test_matches_the_plain_one_on_random_triangles() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let eps = DEFAULT_EPS;
        let (mut near, mut apart, mut hit) = (0, 0, 0);
        for k in 0..200_000 {
            let mut r = |s: f64| V3::from_fn(|_, _| rng.random_range(-s..s));
            let c = r(0.5);
            let a: [V3; 3] = std::array::from_fn(|_| c + r(0.015));
            let flat = k % 4 == 0;
            let mut off = r(0.012);
            let mut b: [V3; 3] = std::array::from_fn(|_| c + off + r(0.015));
            if flat {
                // Nearly in a's plane: project b onto it, then lift by a hair.
                let n = (a[1] - a[0]).cross(&(a[2] - a[0])).normalize();
                off = n * rng.random_range(-1e-6..1e-6);
                b = b.map(|p| p - n * n.dot(&(p - a[0])) + off);
            }
            let want = within_distance(&a, &b, eps);
            assert_eq!(pruned(&a, &b, eps), want, "pair {k}: {a:?} {b:?}");
            let kind = classify(&a, &b, eps);
            assert_eq!(
                kind,
                classify_reference(&a, &b, eps),
                "pair {k}: {a:?} {b:?}"
            );
            match kind {
                Pair::Near => near += 1,
                Pair::Apart => apart += 1,
                Pair::Intersecting => hit += 1,
            }
        }
        assert!(
            near > 10_000 && apart > 10_000 && hit > 10_000,
            "{near} {apart} {hit}"
        );
    }

    /// Pairs grouped by either side, then regrouped for another frame's pairs: each face
    /// lists exactly its partners.
    #[test]
    fn near_faces_group_the_pairs_by_either_side() {
        let mut near = NearFaces::default();
        let frames: [&[(u32, u32)]; 2] = [&[(0, 3), (0, 5), (2, 3), (4, 1)], &[(1, 1), (4, 0)]];
        for pairs in frames {
            for side in 0..2 {
                near.fill(pairs, side, 6);
                for f in 0..6u32 {
                    let mut got: Vec<u32> = near.of(f).collect();
                    got.sort_unstable();
                    let want: Vec<u32> = pairs
                        .iter()
                        .filter(|p| if side == 0 { p.0 == f } else { p.1 == f })
                        .map(|p| if side == 0 { p.1 } else { p.0 })
                        .collect();
                    assert_eq!(got, want, "side {side} face {f}");
                }
            }
        }
    }

    /// The fast detector reports exactly the old detector's face pairs, intersection count
    /// and (to rounding) penetration, on deep-hug and handshake frames.
    #[test]
    fn same_results_as_the_previous_detector() {
        let topo = MeshTopology::of_body(BuiltinBody::shared());
        let scenes = crate::bench::scenes(3).unwrap();
        for s in &scenes {
            let mut det = ContactDetector::new(topo.clone(), topo.clone(), DEFAULT_EPS);
            for (k, f) in s.frames.iter().enumerate() {
                let new = det.try_detect(&f[0], &f[1]).unwrap();
                let old = reference::detect(&topo, &topo, DEFAULT_EPS, &f[0], &f[1], true);
                assert!(!old.pairs.is_empty(), "{} frame {k}: no contact", s.label);
                assert_eq!(new.pairs, old.pairs, "{} frame {k}", s.label);
                assert_eq!(new.intersecting, old.intersecting, "{} frame {k}", s.label);
                assert_eq!(new.parts, old.parts, "{} frame {k}", s.label);
                assert!(
                    (new.penetration - old.penetration).abs() < 1e-6,
                    "{} frame {k}: {} vs {}",
                    s.label,
                    new.penetration,
                    old.penetration
                );
            }
        }
    }
}
