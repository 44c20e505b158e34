//! Analytic ray–primitive intersections in the primitive's local frame.
//!
//! Primitives are centred at the local origin; capsules and cylinders lie along local z.
//! Rays need not be unit length: `t` is measured in multiples of the ray's direction vector
//! (the renderer uses this to get view-space depth directly). Only *entries* count: a ray that
//! starts inside a primitive does not hit it (the ray-casting analogue of back-face culling).
//! Math is `f32`, the renderer's working precision.

use interplay_robot::Shape;
use nalgebra::{Isometry3, Vector3};

/// A 3-vector in the renderer's working precision.
pub type Vec3 = Vector3<f32>;

/// A ray `origin + t * dir`, `t > t_min`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    /// Start point.
    pub origin: Vec3,
    /// Direction (any non-zero length).
    pub dir: Vec3,
}

/// The first entry of a ray into a primitive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit point.
    pub t: f32,
    /// Outward unit surface normal at the hit point.
    pub normal: Vec3,
}

/// A primitive in `f32`, centred at the origin of its local frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Primitive {
    /// Sphere of radius `r`.
    Sphere {
        /// Radius.
        r: f32,
    },
    /// Capsule: the segment z ∈ [-h, h] swept by a sphere of radius `r`.
    Capsule {
        /// Radius.
        r: f32,
        /// Half the segment length.
        h: f32,
    },
    /// Cylinder of radius `r`, z ∈ [-h, h], flat caps.
    Cylinder {
        /// Radius.
        r: f32,
        /// Half the length.
        h: f32,
    },
    /// Box with half side lengths `he`.
    Box {
        /// Half extents.
        he: Vec3,
    },
}

impl Primitive {
    /// Converts a robot-model shape to `f32`.
    pub fn from_shape(shape: &Shape) -> Self {
        match *shape {
            Shape::Sphere { radius } => Primitive::Sphere { r: radius as f32 },
            Shape::Capsule {
                radius,
                half_height,
            } => Primitive::Capsule {
                r: radius as f32,
                h: half_height as f32,
            },
            Shape::Cylinder {
                radius,
                half_height,
            } => Primitive::Cylinder {
                r: radius as f32,
                h: half_height as f32,
            },
            Shape::Box { half_extents } => Primitive::Box {
                he: half_extents.cast::<f32>(),
            },
        }
    }

    /// Whether every dimension is finite and non-negative.
    pub fn is_valid(&self) -> bool {
        let ok = |v: f32| v.is_finite() && v >= 0.0;
        match *self {
            Primitive::Sphere { r } => ok(r),
            Primitive::Capsule { r, h } | Primitive::Cylinder { r, h } => ok(r) && ok(h),
            Primitive::Box { he } => he.iter().all(|&v| ok(v)),
        }
    }

    /// Radius of the smallest origin-centred sphere containing the primitive.
    pub fn bounding_radius(&self) -> f32 {
        match *self {
            Primitive::Sphere { r } => r,
            Primitive::Capsule { r, h } => r + h,
            Primitive::Cylinder { r, h } => (r * r + h * h).sqrt(),
            Primitive::Box { he } => he.norm(),
        }
    }

    /// The first entry of `ray` (in local coordinates) with `t > t_min`.
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_min: f32) -> Option<Hit> {
        match *self {
            Primitive::Sphere { r } => sphere(ray.origin, ray.dir, r, t_min),
            Primitive::Capsule { r, h } => capsule(ray.origin, ray.dir, r, h, t_min),
            Primitive::Cylinder { r, h } => cylinder(ray.origin, ray.dir, r, h, t_min),
            Primitive::Box { he } => aabb(ray.origin, ray.dir, he, t_min),
        }
    }
}

/// Intersects a world-space ray with `shape` placed at world pose `pose`; the normal is
/// returned in world coordinates.
pub fn intersect_world(shape: &Shape, pose: &Isometry3<f64>, ray: &Ray, t_min: f32) -> Option<Hit> {
    let rot = pose.rotation.cast::<f32>();
    let inv = rot.inverse();
    let local = Ray {
        origin: inv * (ray.origin - pose.translation.vector.cast::<f32>()),
        dir: inv * ray.dir,
    };
    Primitive::from_shape(shape)
        .intersect(&local, t_min)
        .map(|hit| Hit {
            t: hit.t,
            normal: rot * hit.normal,
        })
}

/// Smaller root of `a t² + 2 b t + c = 0` when it exceeds `t_min`.
#[inline]
fn entry_root(a: f32, b: f32, c: f32, t_min: f32) -> Option<f32> {
    let disc = b * b - a * c;
    if disc < 0.0 || a <= 0.0 {
        return None;
    }
    let t = (-b - disc.sqrt()) / a;
    (t > t_min).then_some(t)
}

/// Entry of the ray into the sphere of radius `r` centred at `c`.
#[inline]
fn sphere_at(o: Vec3, d: Vec3, c: Vec3, r: f32, t_min: f32) -> Option<Hit> {
    let oc = o - c;
    let t = entry_root(d.dot(&d), oc.dot(&d), oc.dot(&oc) - r * r, t_min)?;
    Some(Hit {
        t,
        normal: (oc + d * t) / r,
    })
}

#[inline]
fn sphere(o: Vec3, d: Vec3, r: f32, t_min: f32) -> Option<Hit> {
    sphere_at(o, d, Vec3::zeros(), r, t_min)
}

/// How a ray meets the infinite z-cylinder of radius `r`.
enum Tube {
    /// The ray's line misses it: nothing inside it can be hit.
    Miss,
    /// No side entry after `t_min` (parallel to the axis within the radius, or the entry lies
    /// before `t_min`): only the ends can still be entered.
    NoEntry,
    /// Side entry at `t`, point `p`.
    Entry(f32, Vec3),
}

#[inline]
fn infinite_cylinder(o: Vec3, d: Vec3, r: f32, t_min: f32) -> Tube {
    let a = d.x * d.x + d.y * d.y;
    let c = o.x * o.x + o.y * o.y - r * r;
    if a <= 1e-12 * d.z * d.z {
        return if c <= 0.0 { Tube::NoEntry } else { Tube::Miss };
    }
    let b = o.x * d.x + o.y * d.y;
    let disc = b * b - a * c;
    if disc < 0.0 {
        return Tube::Miss;
    }
    let t = (-b - disc.sqrt()) / a;
    if t > t_min {
        Tube::Entry(t, o + d * t)
    } else {
        Tube::NoEntry
    }
}

#[inline]
fn side_normal(p: Vec3, r: f32) -> Vec3 {
    Vec3::new(p.x / r, p.y / r, 0.0)
}

#[inline]
fn nearer(a: Option<Hit>, b: Option<Hit>) -> Option<Hit> {
    match (a, b) {
        (Some(x), Some(y)) => Some(if y.t < x.t { y } else { x }),
        (x, None) => x,
        (None, y) => y,
    }
}

/// A capsule lies inside the infinite cylinder of its radius, so a ray missing that misses
/// the capsule. An entry into the infinite cylinder with |z| ≤ h is the capsule's first hit;
/// one above the top (below the bottom) means the first hit, if any, is on the top (bottom)
/// sphere: to reach the side the ray would cross the end disc, which lies inside that sphere.
#[inline]
fn capsule(o: Vec3, d: Vec3, r: f32, h: f32, t_min: f32) -> Option<Hit> {
    match infinite_cylinder(o, d, r, t_min) {
        Tube::Miss => None,
        Tube::Entry(t, p) if p.z.abs() <= h => Some(Hit {
            t,
            normal: side_normal(p, r),
        }),
        Tube::Entry(_, p) => sphere_at(o, d, Vec3::new(0.0, 0.0, h.copysign(p.z)), r, t_min),
        Tube::NoEntry => {
            let top = sphere_at(o, d, Vec3::new(0.0, 0.0, h), r, t_min);
            nearer(top, sphere_at(o, d, Vec3::new(0.0, 0.0, -h), r, t_min))
        }
    }
}

/// Like the capsule: the side entry is final when |z| ≤ h; otherwise a flat cap may be hit.
#[inline]
fn cylinder(o: Vec3, d: Vec3, r: f32, h: f32, t_min: f32) -> Option<Hit> {
    match infinite_cylinder(o, d, r, t_min) {
        Tube::Miss => return None,
        Tube::Entry(t, p) if p.z.abs() <= h => {
            return Some(Hit {
                t,
                normal: side_normal(p, r),
            });
        }
        _ => {}
    }
    // A cap is entered from outside its plane only: from above the top, from below the bottom.
    if o.z > h && d.z < 0.0 {
        cap_hit(o, d, r, h, 1.0, t_min)
    } else if o.z < -h && d.z > 0.0 {
        cap_hit(o, d, r, -h, -1.0, t_min)
    } else {
        None
    }
}

#[inline]
fn cap_hit(o: Vec3, d: Vec3, r: f32, z: f32, nz: f32, t_min: f32) -> Option<Hit> {
    let t = (z - o.z) / d.z;
    let p = o + d * t;
    (t > t_min && p.x * p.x + p.y * p.y <= r * r).then(|| Hit {
        t,
        normal: Vec3::new(0.0, 0.0, nz),
    })
}

/// Slab method. `f32::max`/`min` ignore the NaN of `0 * inf` for rays in a slab's plane.
#[inline]
fn aabb(o: Vec3, d: Vec3, he: Vec3, t_min: f32) -> Option<Hit> {
    let mut t_near = f32::NEG_INFINITY;
    let mut t_far = f32::INFINITY;
    let mut axis = 0;
    for i in 0..3 {
        let inv = 1.0 / d[i];
        let (t0, t1) = ((-he[i] - o[i]) * inv, (he[i] - o[i]) * inv);
        let (lo, hi) = if t0 <= t1 { (t0, t1) } else { (t1, t0) };
        if lo > t_near {
            t_near = lo;
            axis = i;
        }
        t_far = t_far.min(hi);
    }
    if t_near > t_far || t_near <= t_min || !t_near.is_finite() {
        return None;
    }
    let mut normal = Vec3::zeros();
    normal[axis] = -d[axis].signum();
    Some(Hit { t: t_near, normal })
}
