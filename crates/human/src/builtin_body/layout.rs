//! The built-in body's rest layout: SMPL-ordered joint positions and the implicit-surface
//! primitives (round cones and ellipsoids) that give it its shape.
//!
//! Rest frame as SMPL's: y up, facing +z, the body's left towards +x, T-pose, the pelvis
//! joint at the origin. Neutral stature 1.70 m (sole at y = −0.93, crown at y = +0.77).

use nalgebra::Vector3;

/// Neutral rest positions of the 24 SMPL joints.
pub fn rest_joints() -> [Vector3<f64>; 24] {
    let v = Vector3::new;
    let mut j = [Vector3::zeros(); 24];
    j[0] = v(0.0, 0.0, 0.0);
    j[3] = v(0.0, 0.11, -0.01);
    j[6] = v(0.0, 0.24, -0.01);
    j[9] = v(0.0, 0.31, 0.0);
    j[12] = v(0.0, 0.50, -0.01);
    j[15] = v(0.0, 0.60, 0.0);
    for (side, s) in [(0usize, 1.0), (1, -1.0)] {
        j[1 + side] = v(0.09 * s, -0.07, 0.0);
        j[4 + side] = v(0.10 * s, -0.48, 0.005);
        j[7 + side] = v(0.10 * s, -0.86, -0.03);
        j[10 + side] = v(0.105 * s, -0.905, 0.09);
        j[13 + side] = v(0.07 * s, 0.42, -0.01);
        j[16 + side] = v(0.19 * s, 0.43, -0.02);
        j[18 + side] = v(0.45 * s, 0.43, -0.02);
        j[20 + side] = v(0.69 * s, 0.43, -0.02);
        j[22 + side] = v(0.77 * s, 0.43, -0.02);
    }
    j
}

/// Height of the sole below the pelvis joint in the neutral rest pose (m).
pub const SOLE_Y: f64 = -0.93;

/// How a primitive's vertices are skinned.
#[derive(Debug, Clone, Copy)]
pub enum Skin {
    /// Torso: weights interpolated by height along the spine chain 0–3–6–9–12.
    Spine,
    /// A limb segment owned by `owner`; blends with `parent` near its start and hands over
    /// to `next` around parameter `split` along the segment.
    Limb {
        /// Joint that rotates this segment.
        owner: usize,
        /// Joint before it in the chain (blended in near the segment start).
        parent: usize,
        /// Joint that takes over past `split`, if any.
        next: Option<usize>,
        /// Where along the segment (0..1) `next` takes over.
        split: f64,
    },
}

/// One implicit-surface primitive.
#[derive(Debug, Clone, Copy)]
pub struct Primitive {
    /// Segment start: the cone's axis, or the bone an ellipsoid is skinned along.
    pub a: Vector3<f64>,
    /// Segment end.
    pub b: Vector3<f64>,
    /// Radii at `a` and `b` (round cone).
    pub r: (f64, f64),
    /// `Some((centre, radii))` for an ellipsoid.
    pub ellipsoid: Option<(Vector3<f64>, Vector3<f64>)>,
    /// Skinning rule.
    pub skin: Skin,
}

impl Primitive {
    fn cone(a: Vector3<f64>, b: Vector3<f64>, ra: f64, rb: f64, skin: Skin) -> Self {
        Self {
            a,
            b,
            r: (ra, rb),
            ellipsoid: None,
            skin,
        }
    }
    fn ellipsoid(
        c: Vector3<f64>,
        radii: Vector3<f64>,
        seg: (Vector3<f64>, Vector3<f64>),
        skin: Skin,
    ) -> Self {
        Self {
            a: seg.0,
            b: seg.1,
            r: (0.0, 0.0),
            ellipsoid: Some((c, radii)),
            skin,
        }
    }

    /// Approximate signed distance (negative inside).
    pub fn sdf(&self, p: &Vector3<f64>) -> f64 {
        if let Some((c, radii)) = self.ellipsoid {
            let q = (p - c).component_div(&radii);
            return (q.norm() - 1.0) * radii.min();
        }
        let (t, d) = self.project(p);
        d - (self.r.0 + t * (self.r.1 - self.r.0))
    }

    /// Parameter along the segment (clamped to 0..1) and distance to it.
    pub fn project(&self, p: &Vector3<f64>) -> (f64, f64) {
        let ab = self.b - self.a;
        let t = ((p - self.a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
        (t, (p - (self.a + ab * t)).norm())
    }

    /// Segment length.
    pub fn length(&self) -> f64 {
        (self.b - self.a).norm()
    }
}

/// The primitives of the neutral body.
pub fn primitives() -> Vec<Primitive> {
    let j = rest_joints();
    let v = Vector3::new;
    let mut p = vec![
        Primitive::ellipsoid(
            v(0.0, -0.04, 0.0),
            v(0.165, 0.12, 0.11),
            (j[0], j[3]),
            Skin::Spine,
        ),
        Primitive::ellipsoid(
            v(0.0, 0.14, 0.0),
            v(0.14, 0.14, 0.10),
            (j[3], j[6]),
            Skin::Spine,
        ),
        Primitive::ellipsoid(
            v(0.0, 0.32, 0.0),
            v(0.165, 0.13, 0.11),
            (j[6], j[12]),
            Skin::Spine,
        ),
        Primitive::cone(
            v(0.0, 0.42, -0.01),
            v(0.0, 0.57, 0.0),
            0.05,
            0.048,
            limb(12, 9, Some(15), 0.75),
        ),
        Primitive::ellipsoid(
            v(0.0, 0.665, 0.015),
            v(0.078, 0.105, 0.095),
            (j[15], v(0.0, 0.77, 0.015)),
            limb(15, 15, None, 1.0),
        ),
    ];
    for side in 0..2 {
        let s = if side == 0 { 1.0 } else { -1.0 };
        let (hip, knee, ankle, toe) = (1 + side, 4 + side, 7 + side, 10 + side);
        let (collar, sh, el, wr, hand) = (13 + side, 16 + side, 18 + side, 20 + side, 22 + side);
        p.push(Primitive::cone(
            v(0.06 * s, 0.41, -0.01),
            j[sh],
            0.06,
            0.052,
            limb(collar, 9, Some(sh), 0.85),
        ));
        p.push(Primitive::cone(
            j[sh],
            j[el],
            0.05,
            0.038,
            limb(sh, collar, Some(el), 1.0),
        ));
        p.push(Primitive::cone(
            j[el],
            j[wr],
            0.037,
            0.027,
            limb(el, sh, Some(wr), 1.0),
        ));
        let hand_c = (j[wr] + j[hand]) * 0.5 + v(0.02 * s, 0.0, 0.0);
        let tip = j[hand] + v(0.06 * s, 0.0, 0.0);
        p.push(Primitive::ellipsoid(
            hand_c,
            v(0.075, 0.028, 0.045),
            (j[wr], tip),
            limb(wr, el, Some(hand), 0.55),
        ));
        p.push(Primitive::cone(
            j[hip],
            j[knee],
            0.085,
            0.055,
            limb(hip, 0, Some(knee), 1.0),
        ));
        p.push(Primitive::cone(
            j[knee],
            j[ankle],
            0.052,
            0.036,
            limb(knee, hip, Some(ankle), 1.0),
        ));
        let heel = v(0.10 * s, -0.895, -0.07);
        let tip = v(0.11 * s, -0.90, 0.16);
        p.push(Primitive::cone(
            heel,
            tip,
            0.035,
            0.028,
            limb(ankle, knee, Some(toe), 0.68),
        ));
    }
    p
}

fn limb(owner: usize, parent: usize, next: Option<usize>, split: f64) -> Skin {
    Skin::Limb {
        owner,
        parent,
        next,
        split,
    }
}

/// Polynomial smooth minimum with blend radius `k`.
pub fn smin(a: f64, b: f64, k: f64) -> f64 {
    let h = (0.5 + 0.5 * (b - a) / k).clamp(0.0, 1.0);
    b + (a - b) * h - k * h * (1.0 - h)
}

/// Signed distance of the whole body: smooth union of the primitives.
pub fn body_sdf(prims: &[Primitive], p: &Vector3<f64>) -> f64 {
    prims
        .iter()
        .map(|q| q.sdf(p))
        .fold(f64::INFINITY, |acc, d| {
            if acc.is_infinite() {
                d
            } else {
                smin(acc, d, 0.02)
            }
        })
}
