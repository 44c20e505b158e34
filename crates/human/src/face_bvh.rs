//! A refit-only bounding-volume hierarchy over the faces of a mesh of fixed topology, in f64.
//!
//! Built once (median splits on the rest pose), then refitted every frame in one linear pass:
//! skinning moves faces but keeps neighbours together, so the tree stays good and the refit
//! costs a few µs per thousand faces instead of a rebuild. Boxes are inflated by a margin
//! (ε/2 for contact queries), compared inclusively, so the face-box overlaps it reports are a
//! superset of the face pairs within ε; the exact tests decide.

use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// Faces per leaf: small enough that leaf–leaf work stays cheap, large enough to halve the
/// node count.
const LEAF: usize = 4;

#[derive(Debug, Clone, Copy)]
pub(crate) struct Box3 {
    pub lo: [f64; 3],
    pub hi: [f64; 3],
}

impl Box3 {
    const EMPTY: Box3 = Box3 {
        lo: [f64::INFINITY; 3],
        hi: [f64::NEG_INFINITY; 3],
    };

    fn of_tri(t: &[V3; 3], margin: f64) -> Box3 {
        Box3 {
            lo: std::array::from_fn(|k| min(min(t[0][k], t[1][k]), t[2][k]) - margin),
            hi: std::array::from_fn(|k| max(max(t[0][k], t[1][k]), t[2][k]) + margin),
        }
    }

    fn union(&self, o: &Box3) -> Box3 {
        Box3 {
            lo: std::array::from_fn(|k| min(self.lo[k], o.lo[k])),
            hi: std::array::from_fn(|k| max(self.hi[k], o.hi[k])),
        }
    }

    /// Non-short-circuit `&`: one well-predicted branch on the result instead of up to six
    /// data-dependent ones (the traversals' overlap outcomes are close to random).
    #[inline]
    pub fn overlaps(&self, o: &Box3) -> bool {
        (self.lo[0] <= o.hi[0])
            & (o.lo[0] <= self.hi[0])
            & (self.lo[1] <= o.hi[1])
            & (o.lo[1] <= self.hi[1])
            & (self.lo[2] <= o.hi[2])
            & (o.lo[2] <= self.hi[2])
    }

    fn half_area(&self) -> f64 {
        let d: [f64; 3] = std::array::from_fn(|k| self.hi[k] - self.lo[k]);
        d[0] * d[1] + d[1] * d[2] + d[2] * d[0]
    }

    /// Squared distance from `p` to the box (0 inside).
    #[inline]
    pub fn distance2(&self, p: &V3) -> f64 {
        let mut s = 0.0;
        for k in 0..3 {
            let d = max(max(self.lo[k] - p[k], p[k] - self.hi[k]), 0.0);
            s += d * d;
        }
        s
    }

    /// Slab test of the segment `o + t d`, `t ∈ [0, 1]` (every component of `inv_d` finite).
    #[inline]
    pub fn meets_segment(&self, o: &V3, inv_d: &[f64; 3]) -> bool {
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for k in 0..3 {
            let (mut a, mut c) = (
                (self.lo[k] - o[k]) * inv_d[k],
                (self.hi[k] - o[k]) * inv_d[k],
            );
            if a > c {
                std::mem::swap(&mut a, &mut c);
            }
            t0 = max(t0, a);
            t1 = min(t1, c);
            if t0 > t1 {
                return false;
            }
        }
        true
    }
}

/// `a.min(b)` for numbers that are never NaN (vertices are checked finite before a query):
/// one `minsd`, where `f64::min`'s NaN rule costs a compare and a blend more. This runs for
/// every face of both meshes every frame.
#[inline]
pub(crate) fn min(a: f64, b: f64) -> f64 {
    if a < b { a } else { b }
}

/// `a.max(b)` for numbers that are never NaN (see [`min`]).
#[inline]
pub(crate) fn max(a: f64, b: f64) -> f64 {
    if a > b { a } else { b }
}

/// Preorder node: a leaf holds `order[first..first + count]`; an inner node (`count == 0`)
/// has its left child right after it and its right child at `first`.
#[derive(Debug, Clone, Copy)]
struct Node {
    bx: Box3,
    first: u32,
    count: u32,
}

/// The hierarchy plus the current per-face boxes.
#[derive(Debug, Clone)]
pub(crate) struct FaceBvh {
    nodes: Vec<Node>,
    /// Faces in leaf order.
    order: Vec<u32>,
    /// Face boxes in leaf order (`boxes[k]` is face `order[k]`'s): the refit writes them
    /// and the leaf loops read them sequentially.
    boxes: Vec<Box3>,
    /// Position of each face in `order`.
    pos: Vec<u32>,
    /// Leaf node indices, then inner node indices in reverse preorder (children first),
    /// so that the refit's loops do not branch on the node kind.
    leaves: Vec<u32>,
    inner: Vec<u32>,
}

impl FaceBvh {
    /// Builds the tree over `faces` at positions `verts`.
    pub fn build(faces: &[[u32; 3]], verts: &[V3]) -> Self {
        let centroid = |f: &[u32; 3]| f.iter().map(|&i| verts[i as usize]).sum::<V3>() / 3.0;
        let cents: Vec<V3> = faces.iter().map(centroid).collect();
        let mut order: Vec<u32> = (0..faces.len() as u32).collect();
        let mut nodes = Vec::with_capacity(2 * faces.len() / LEAF + 1);
        split(&mut nodes, &mut order, &cents, 0);
        let mut pos = vec![0u32; faces.len()];
        for (k, &f) in order.iter().enumerate() {
            pos[f as usize] = k as u32;
        }
        let (leaves, mut inner): (Vec<u32>, Vec<u32>) =
            (0..nodes.len() as u32).partition(|&i| nodes[i as usize].count > 0);
        inner.reverse();
        Self {
            nodes,
            order,
            boxes: vec![Box3::EMPTY; faces.len()],
            pos,
            leaves,
            inner,
        }
    }

    /// Recomputes every face box (inflated by `margin`) and every node box: each leaf with
    /// its faces' boxes, then the inner nodes, children before parents.
    pub fn refit(&mut self, faces: &[[u32; 3]], verts: &[V3], margin: f64) {
        let (nodes, order, boxes) = (&mut self.nodes, &self.order, &mut self.boxes);
        for &i in &self.leaves {
            let n = &mut nodes[i as usize];
            let range = n.first as usize..(n.first + n.count) as usize;
            let mut bx = Box3::EMPTY;
            for (b, &f) in boxes[range.clone()].iter_mut().zip(&order[range]) {
                *b = Box3::of_tri(&faces[f as usize].map(|i| verts[i as usize]), margin);
                bx = bx.union(b);
            }
            n.bx = bx;
        }
        for &i in &self.inner {
            let i = i as usize;
            nodes[i].bx = nodes[i + 1].bx.union(&nodes[nodes[i].first as usize].bx);
        }
    }

    /// Face `f`'s box (as of the last refit).
    #[inline]
    pub fn face_box(&self, f: u32) -> &Box3 {
        &self.boxes[self.pos[f as usize] as usize]
    }

    /// A leaf's faces and their boxes.
    #[inline]
    fn leaf(&self, n: &Node) -> impl Iterator<Item = (u32, &Box3)> + Clone {
        let range = n.first as usize..(n.first + n.count) as usize;
        self.order[range.clone()]
            .iter()
            .copied()
            .zip(&self.boxes[range])
    }

    /// Appends `(face of self, face of other)` to `out` for every pair of overlapping face
    /// boxes.
    pub fn overlapping_pairs(&self, other: &FaceBvh, out: &mut Vec<(u32, u32)>) {
        if self.nodes.is_empty() || other.nodes.is_empty() {
            return;
        }
        let mut stack = Stack::new((0u32, 0u32));
        while let Some((i, j)) = stack.pop() {
            let (a, b) = (&self.nodes[i as usize], &other.nodes[j as usize]);
            if !a.bx.overlaps(&b.bx) {
                continue;
            }
            match (a.count > 0, b.count > 0) {
                (true, true) => {
                    // Branch-free: every pair is written, the count advances on overlap
                    // (whether two face boxes overlap is close to a coin toss here).
                    let mut buf = [(0u32, 0u32); LEAF * LEAF];
                    let mut n = 0;
                    for (fa, ba) in self.leaf(a) {
                        for (fb, bb) in other.leaf(b) {
                            buf[n] = (fa, fb);
                            n += usize::from(ba.overlaps(bb));
                        }
                    }
                    out.extend_from_slice(&buf[..n]);
                }
                (false, true) => stack.push2((i + 1, j), (a.first, j)),
                (true, false) => stack.push2((i, j + 1), (i, b.first)),
                (false, false) if a.bx.half_area() >= b.bx.half_area() => {
                    stack.push2((i + 1, j), (a.first, j))
                }
                (false, false) => stack.push2((i, j + 1), (i, b.first)),
            }
        }
    }

    /// Faces whose box the segment `o + t d`, `t ∈ [0, 1]`, meets (`inv_d = 1 / d`).
    pub fn segment_faces(&self, o: &V3, inv_d: &[f64; 3], mut f: impl FnMut(u32)) {
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = Stack::new(0u32);
        while let Some(i) = stack.pop() {
            let n = &self.nodes[i as usize];
            if !n.bx.meets_segment(o, inv_d) {
                continue;
            }
            if n.count > 0 {
                for (face, bx) in self.leaf(n) {
                    if bx.meets_segment(o, inv_d) {
                        f(face);
                    }
                }
            } else {
                stack.push2(n.first, i + 1);
            }
        }
    }

    /// Smallest `dist2(face)` (a squared distance) over all faces, pruning subtrees whose
    /// box is farther from `p` than the best so far (`dist2` must be ≥ the squared distance
    /// from `p` to the face's box). `hint`, a face likely to be close, seeds the bound. The
    /// search stops early once the best is ≤ `enough` (then it is only an upper bound).
    pub fn min_distance2(
        &self,
        p: &V3,
        hint: Option<u32>,
        enough: f64,
        mut dist2: impl FnMut(u32) -> f64,
    ) -> (f64, u32) {
        let mut best = (f64::INFINITY, u32::MAX);
        if self.nodes.is_empty() {
            return best;
        }
        if let Some(h) = hint {
            best = (dist2(h), h);
        }
        let mut stack = Stack::new((0u32, self.nodes[0].bx.distance2(p)));
        while let Some((i, d)) = stack.pop() {
            if best.0 <= enough {
                break;
            }
            if d > best.0 {
                continue;
            }
            let n = &self.nodes[i as usize];
            if n.count > 0 {
                for (face, bx) in self.leaf(n) {
                    if bx.distance2(p) <= best.0 {
                        let d = dist2(face);
                        if d < best.0 {
                            best = (d, face);
                        }
                    }
                }
            } else {
                let (l, r) = (i + 1, n.first);
                let (dl, dr) = (
                    self.nodes[l as usize].bx.distance2(p),
                    self.nodes[r as usize].bx.distance2(p),
                );
                // Push the farther child first so the nearer one is searched first.
                if dl <= dr {
                    stack.push2((r, dr), (l, dl));
                } else {
                    stack.push2((l, dl), (r, dr));
                }
            }
        }
        best
    }
}

/// Entries a [`Stack`] holds without allocating.
const STACK_INLINE: usize = 64;

/// A depth-first traversal stack kept on the call stack up to [`STACK_INLINE`] entries
/// (a body mesh's tree needs about 30; deeper trees spill to the heap), so the many small
/// queries of a frame (an edge or a closest-point search per flood-filled vertex) allocate
/// nothing. Pops are last in, first out, as with a `Vec`.
struct Stack<T: Copy + Default> {
    inline: [T; STACK_INLINE],
    len: usize,
    spill: Vec<T>,
}

impl<T: Copy + Default> Stack<T> {
    fn new(first: T) -> Self {
        let mut s = Self {
            inline: [T::default(); STACK_INLINE],
            len: 0,
            spill: Vec::new(),
        };
        s.push(first);
        s
    }

    #[inline]
    fn push(&mut self, t: T) {
        if self.len < self.inline.len() {
            self.inline[self.len] = t;
            self.len += 1;
        } else {
            self.spill.push(t);
        }
    }

    /// Pushes `a`, then `b` (so `b` pops first).
    #[inline]
    fn push2(&mut self, a: T, b: T) {
        self.push(a);
        self.push(b);
    }

    #[inline]
    fn pop(&mut self) -> Option<T> {
        if let Some(t) = self.spill.pop() {
            return Some(t);
        }
        self.len = self.len.checked_sub(1)?;
        Some(self.inline[self.len])
    }
}

/// Appends the subtree over `order` (faces, by centroid) to `nodes`; `offset` is the
/// position of `order[0]` in the full order.
fn split(nodes: &mut Vec<Node>, order: &mut [u32], cents: &[V3], offset: u32) {
    let me = nodes.len();
    nodes.push(Node {
        bx: Box3::EMPTY,
        first: offset,
        count: order.len() as u32,
    });
    if order.len() <= LEAF {
        return;
    }
    let mut lo = V3::repeat(f64::INFINITY);
    let mut hi = V3::repeat(f64::NEG_INFINITY);
    for &f in order.iter() {
        lo = lo.inf(&cents[f as usize]);
        hi = hi.sup(&cents[f as usize]);
    }
    let axis = (hi - lo).imax();
    // The left part a whole number of leaves: then every leaf but at most one is full, and
    // the leaf loops run a fixed count (their exits predict).
    let mid = (order.len() / 2).div_ceil(LEAF) * LEAF;
    order.select_nth_unstable_by(mid, |&x, &y| {
        cents[x as usize][axis].total_cmp(&cents[y as usize][axis])
    });
    let (left, right) = order.split_at_mut(mid);
    split(nodes, left, cents, offset);
    let right_index = nodes.len() as u32;
    split(nodes, right, cents, offset + mid as u32);
    nodes[me].first = right_index;
    nodes[me].count = 0;
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn soup(rng: &mut rand_chacha::ChaCha8Rng, n: usize, off: f64) -> (Vec<[u32; 3]>, Vec<V3>) {
        let mut verts = Vec::new();
        let mut faces = Vec::new();
        for i in 0..n {
            let c = V3::new(
                rng.random_range(0.0..1.0) + off,
                rng.random_range(0.0..1.0),
                0.0,
            );
            for _ in 0..3 {
                verts.push(c + V3::from_fn(|_, _| rng.random_range(-0.05..0.05)));
            }
            faces.push([3 * i as u32, 3 * i as u32 + 1, 3 * i as u32 + 2]);
        }
        (faces, verts)
    }

    /// Pair, segment and nearest-face queries agree with brute force after a refit.
    #[test]
    fn queries_match_brute_force() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let (fa, va) = soup(&mut rng, 300, 0.0);
        let (fb, mut vb) = soup(&mut rng, 200, 0.5);
        let (mut ta, mut tb) = (FaceBvh::build(&fa, &va), FaceBvh::build(&fb, &vb));
        // Deform B after the build: the refit alone must keep the queries exact.
        for v in &mut vb {
            v.x -= 0.3 * v.y;
        }
        ta.refit(&fa, &va, 0.01);
        tb.refit(&fb, &vb, 0.01);
        let mut got = Vec::new();
        ta.overlapping_pairs(&tb, &mut got);
        got.sort_unstable();
        let boxes = |f: &[[u32; 3]], v: &[V3]| -> Vec<Box3> {
            f.iter()
                .map(|t| Box3::of_tri(&t.map(|i| v[i as usize]), 0.01))
                .collect()
        };
        let (ba, bb) = (boxes(&fa, &va), boxes(&fb, &vb));
        let mut want = Vec::new();
        for (i, x) in ba.iter().enumerate() {
            for (j, y) in bb.iter().enumerate() {
                if x.overlaps(y) {
                    want.push((i as u32, j as u32));
                }
            }
        }
        assert!(want.len() > 50, "{}", want.len());
        assert_eq!(got, want);
        let p = V3::new(0.3, 0.6, 0.02);
        let d = V3::new(0.7, -0.2, 0.0);
        let inv = [1.0 / d.x, 1.0 / d.y, 1.0 / d.z];
        let mut seg = Vec::new();
        ta.segment_faces(&p, &inv, |f| seg.push(f));
        seg.sort_unstable();
        let want_seg: Vec<u32> = (0..ba.len() as u32)
            .filter(|&f| ba[f as usize].meets_segment(&p, &inv))
            .collect();
        assert!(!want_seg.is_empty());
        assert_eq!(seg, want_seg);
        let dist2 = |f: u32| {
            let c: V3 = fa[f as usize].iter().map(|&i| va[i as usize]).sum::<V3>() / 3.0;
            (c - p).norm_squared() + 0.01 // ≥ the box distance: centroid is inside the box
        };
        let brute = (0..fa.len() as u32)
            .map(|f| (dist2(f), f))
            .min_by(|x, y| x.0.total_cmp(&y.0))
            .unwrap();
        assert_eq!(ta.min_distance2(&p, None, 0.0, dist2), brute);
        assert_eq!(ta.min_distance2(&p, Some(7), 0.0, dist2), brute);
    }

    #[test]
    fn the_traversal_stack_is_last_in_first_out_past_its_inline_part() {
        let n = STACK_INLINE as u32 * 2 + 3;
        let mut s = Stack::new(0u32);
        for v in 1..n {
            s.push(v);
            if v == STACK_INLINE as u32 + 5 {
                // Interleave pops at the spill boundary.
                assert_eq!(s.pop(), Some(v));
                s.push(v);
            }
        }
        let popped: Vec<u32> = std::iter::from_fn(|| s.pop()).collect();
        assert_eq!(popped, (0..n).rev().collect::<Vec<_>>());
    }
}
