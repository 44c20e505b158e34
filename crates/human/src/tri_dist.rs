//! Exact triangle geometry in f64: point–triangle closest points (with the closest feature),
//! segment–segment distance, segment–triangle intersection and triangle–triangle distance.

use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// The feature of a triangle a closest point lies on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Feature {
    /// Vertex `0..3`.
    Vertex(u8),
    /// Edge from vertex `i` to vertex `(i + 1) % 3`.
    Edge(u8),
    /// The interior.
    Face,
}

/// Closest point of triangle `t` to `p` and the feature it lies on (Ericson, RTCD §5.1.5).
pub fn closest_point_triangle(p: &V3, t: &[V3; 3]) -> (V3, Feature) {
    let [a, b, c] = *t;
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(&ap), ac.dot(&ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, Feature::Vertex(0));
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(&bp), ac.dot(&bp));
    if d3 >= 0.0 && d4 <= d3 {
        return (b, Feature::Vertex(1));
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return (a + ab * (d1 / (d1 - d3)), Feature::Edge(0));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(&cp), ac.dot(&cp));
    if d6 >= 0.0 && d5 <= d6 {
        return (c, Feature::Vertex(2));
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return (a + ac * (d2 / (d2 - d6)), Feature::Edge(2));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return (
            b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))),
            Feature::Edge(1),
        );
    }
    let denom = 1.0 / (va + vb + vc);
    (a + ab * (vb * denom) + ac * (vc * denom), Feature::Face)
}

/// Squared distance between segments `p1q1` and `p2q2` (Ericson, RTCD §5.1.9).
pub fn segment_segment_dist2(p1: &V3, q1: &V3, p2: &V3, q2: &V3) -> f64 {
    let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
    let (a, e, f) = (d1.norm_squared(), d2.norm_squared(), d2.dot(&r));
    let eps = 1e-20;
    let (s, t);
    if a <= eps && e <= eps {
        return r.norm_squared();
    }
    if a <= eps {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(&r);
        if e <= eps {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let mut s0 = if denom > eps {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t0 = 0.0;
                s0 = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t0 = 1.0;
                s0 = ((b - c) / a).clamp(0.0, 1.0);
            }
            s = s0;
            t = t0;
        }
    }
    ((p1 + d1 * s) - (p2 + d2 * t)).norm_squared()
}

/// Whether segment `pq` crosses triangle `t` (Möller–Trumbore, inclusive bounds).
pub fn segment_hits_triangle(p: &V3, q: &V3, t: &[V3; 3]) -> bool {
    let dir = q - p;
    let (e1, e2) = (t[1] - t[0], t[2] - t[0]);
    let h = dir.cross(&e2);
    let det = e1.dot(&h);
    if det.abs() < 1e-18 {
        return false; // parallel: coplanar contact shows up as a zero edge–edge distance
    }
    let inv = 1.0 / det;
    let s = p - t[0];
    let u = inv * s.dot(&h);
    if !(0.0..=1.0).contains(&u) {
        return false;
    }
    let qv = s.cross(&e1);
    let v = inv * dir.dot(&qv);
    if v < 0.0 || u + v > 1.0 {
        return false;
    }
    (0.0..=1.0).contains(&(inv * e2.dot(&qv)))
}

/// Whether the two triangles intersect (share at least one point).
pub fn triangles_intersect(a: &[V3; 3], b: &[V3; 3]) -> bool {
    (0..3).any(|i| segment_hits_triangle(&a[i], &a[(i + 1) % 3], b))
        || (0..3).any(|i| segment_hits_triangle(&b[i], &b[(i + 1) % 3], a))
}

/// Exact minimum distance between two triangles (0 when they intersect).
pub fn triangle_distance(a: &[V3; 3], b: &[V3; 3]) -> f64 {
    if triangles_intersect(a, b) {
        return 0.0;
    }
    let mut best = f64::INFINITY;
    for p in a {
        best = best.min((closest_point_triangle(p, b).0 - p).norm_squared());
    }
    for p in b {
        best = best.min((closest_point_triangle(p, a).0 - p).norm_squared());
    }
    for i in 0..3 {
        for j in 0..3 {
            best = best.min(segment_segment_dist2(
                &a[i],
                &a[(i + 1) % 3],
                &b[j],
                &b[(j + 1) % 3],
            ));
        }
    }
    best.sqrt()
}

/// `true` when one triangle lies entirely farther than `eps` on one side of the other's
/// plane: a cheap, exact rejection for `triangle_distance > eps`.
pub fn separated_by_plane(a: &[V3; 3], b: &[V3; 3], eps: f64) -> bool {
    let side = |t: &[V3; 3], o: &[V3; 3]| {
        let n = (t[1] - t[0]).cross(&(t[2] - t[0]));
        let len = n.norm();
        if len < 1e-18 {
            return false;
        }
        let d: [f64; 3] = std::array::from_fn(|i| n.dot(&(o[i] - t[0])) / len);
        d.iter().all(|&x| x > eps) || d.iter().all(|&x| x < -eps)
    };
    side(a, b) || side(b, a)
}

/// Whether two non-intersecting triangles are within `eps` (early exit on the first
/// vertex–face or edge–edge pair closer than `eps`); equals `triangle_distance(a, b) <= eps`.
pub fn within_distance(a: &[V3; 3], b: &[V3; 3], eps: f64) -> bool {
    let e2 = eps * eps;
    for p in a {
        if (closest_point_triangle(p, b).0 - p).norm_squared() <= e2 {
            return true;
        }
    }
    for p in b {
        if (closest_point_triangle(p, a).0 - p).norm_squared() <= e2 {
            return true;
        }
    }
    (0..3).any(|i| {
        (0..3).any(|j| segment_segment_dist2(&a[i], &a[(i + 1) % 3], &b[j], &b[(j + 1) % 3]) <= e2)
    })
}
