//! Per-frame preparation of bodies: local-frame ray setup and screen-space bounding rectangles.

use nalgebra::{Matrix3, Point3};

use crate::camera::Camera;
use crate::error::{RenderError, Result};
use crate::geometry::{Primitive, Vec3};
use crate::scene::Body;

/// Ray directions for pixel centres: `dir(x, y) = base + x * dx + y * dy` (world), scaled so
/// that `eye + t * dir` has view depth `t`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PixelRays {
    pub eye: Vec3,
    pub base: Vec3,
    pub dx: Vec3,
    pub dy: Vec3,
}

impl PixelRays {
    pub fn new(camera: &Camera, width: u32, height: u32) -> Self {
        let base = camera.ray_dir(0.5, 0.5, width, height);
        let dx = camera.ray_dir(1.5, 0.5, width, height) - base;
        let dy = camera.ray_dir(0.5, 1.5, width, height) - base;
        PixelRays {
            eye: camera.eye().coords.cast::<f32>(),
            base: base.cast::<f32>(),
            dx: dx.cast::<f32>(),
            dy: dy.cast::<f32>(),
        }
    }

    #[inline]
    pub fn dir(&self, x: usize, y: usize) -> Vec3 {
        self.base + self.dx * x as f32 + self.dy * y as f32
    }
}

/// Inclusive pixel rectangle `[x0, x1] × [y0, y1]`; empty when `x0 > x1` or `y0 > y1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Rect {
    pub x0: usize,
    pub x1: usize,
    pub y0: usize,
    pub y1: usize,
}

impl Rect {
    pub const EMPTY: Rect = Rect {
        x0: 1,
        x1: 0,
        y0: 1,
        y1: 0,
    };

    pub fn is_empty(&self) -> bool {
        self.x0 > self.x1 || self.y0 > self.y1
    }

    fn union(self, other: Rect) -> Rect {
        if self.is_empty() {
            return other;
        }
        if other.is_empty() {
            return self;
        }
        Rect {
            x0: self.x0.min(other.x0),
            x1: self.x1.max(other.x1),
            y0: self.y0.min(other.y0),
            y1: self.y1.max(other.y1),
        }
    }
}

/// A body ready for ray casting.
#[derive(Debug, Clone)]
pub(crate) struct Prepared {
    /// Index in the scene's bodies.
    pub index: usize,
    pub prim: Primitive,
    /// World → local rotation.
    pub to_local: Matrix3<f32>,
    /// Local → world rotation.
    pub to_world: Matrix3<f32>,
    /// World position of the shape's origin.
    pub centre: Vec3,
    /// The eye and pixel-ray basis in local coordinates.
    pub eye: Vec3,
    pub base: Vec3,
    pub dx: Vec3,
    pub dy: Vec3,
    /// Pixels the body can cover.
    pub rect: Rect,
    /// View depth of the centre (for sorting ghosts).
    pub depth: f32,
    pub color: [f32; 3],
    pub alpha: f32,
}

impl Prepared {
    pub fn new(
        index: usize,
        body: &Body,
        camera: &Camera,
        rays: &PixelRays,
        size: (u32, u32),
    ) -> Result<Self> {
        let prim = Primitive::from_shape(&body.shape);
        check_body(index, body, &prim)?;
        let to_world: Matrix3<f32> = body.pose.rotation.to_rotation_matrix().matrix().cast();
        let to_local = to_world.transpose();
        let centre: Vec3 = body.pose.translation.vector.cast();
        let depth = (centre - rays.eye).dot(&camera.basis().0.cast());
        Ok(Prepared {
            index,
            prim,
            to_local,
            to_world,
            centre,
            eye: to_local * (rays.eye - centre),
            base: to_local * rays.base,
            dx: to_local * rays.dx,
            dy: to_local * rays.dy,
            rect: screen_rect(&prim, body, camera, size),
            depth,
            color: body.color.map(f32::from),
            alpha: body.alpha.clamp(0.0, 1.0),
        })
    }

    /// Local ray direction through pixel `(x, y)`.
    #[inline]
    pub fn dir(&self, x: usize, y: usize) -> Vec3 {
        self.base + self.dx * x as f32 + self.dy * y as f32
    }
}

fn check_body(index: usize, body: &Body, prim: &Primitive) -> Result<()> {
    let pose_ok = body.pose.translation.vector.iter().all(|v| v.is_finite())
        && body.pose.rotation.coords.iter().all(|v| v.is_finite());
    if !pose_ok {
        return Err(RenderError::NonFiniteBody {
            index,
            what: "pose",
        });
    }
    if !prim.is_valid() {
        return Err(RenderError::NonFiniteBody {
            index,
            what: "shape (dimensions must be finite and non-negative)",
        });
    }
    if !body.alpha.is_finite() {
        return Err(RenderError::NonFiniteBody {
            index,
            what: "alpha",
        });
    }
    Ok(())
}

/// Pixels covered by the body's projection, conservatively: capsules and cylinders by their
/// two end spheres (a capsule is the convex hull of those, a cylinder lies inside it), others
/// by their bounding sphere.
fn screen_rect(prim: &Primitive, body: &Body, camera: &Camera, size: (u32, u32)) -> Rect {
    let centre = Point3::from(body.pose.translation.vector);
    match *prim {
        Primitive::Capsule { r, h } | Primitive::Cylinder { r, h } => {
            let axis = body.pose.rotation * nalgebra::Vector3::z() * f64::from(h);
            let r = f64::from(r);
            sphere_rect(&(centre + axis), r, camera, size).union(sphere_rect(
                &(centre - axis),
                r,
                camera,
                size,
            ))
        }
        _ => sphere_rect(&centre, f64::from(prim.bounding_radius()), camera, size),
    }
}

/// Near plane for bounding purposes (m): spheres reaching closer than this cover the screen.
const NEAR: f64 = 1e-3;

/// The exact pixel bounds of a sphere's perspective projection (the tangent cones in the
/// camera's x–z and y–z planes), padded by one pixel; the whole image if it reaches the eye.
pub(crate) fn sphere_rect(c: &Point3<f64>, r: f64, camera: &Camera, size: (u32, u32)) -> Rect {
    let (width, height) = size;
    let (fwd, right, up) = camera.basis();
    let v = c - camera.eye();
    let (cx, cy, cz) = (v.dot(&right), v.dot(&up), v.dot(&fwd));
    let full = Rect {
        x0: 0,
        x1: width as usize - 1,
        y0: 0,
        y1: height as usize - 1,
    };
    if cz + r <= NEAR {
        return Rect::EMPTY;
    }
    if cz - r <= NEAR {
        return full;
    }
    let f = camera.focal_px(height);
    let (sx0, sx1) = tangent_slopes(cx, cz, r);
    let (sy0, sy1) = tangent_slopes(cy, cz, r);
    let to_px = |lo: f64, hi: f64, n: u32| -> Option<(usize, usize)> {
        // Pixel i (centre i + 0.5) is inside when lo <= i + 0.5 <= hi.
        let a = (lo - 0.5).ceil() - 1.0;
        let b = (hi - 0.5).floor() + 1.0;
        let max = f64::from(n) - 1.0;
        if b < 0.0 || a > max {
            return None;
        }
        Some((a.max(0.0) as usize, b.min(max) as usize))
    };
    let half_w = f64::from(width) / 2.0;
    let half_h = f64::from(height) / 2.0;
    let xs = to_px(half_w + f * sx0, half_w + f * sx1, width);
    let ys = to_px(half_h - f * sy1, half_h - f * sy0, height);
    match (xs, ys) {
        (Some((x0, x1)), Some((y0, y1))) => Rect { x0, x1, y0, y1 },
        _ => Rect::EMPTY,
    }
}

/// Slopes `a / z` of the two tangents from the origin to the circle of radius `r` centred at
/// `(a, z)` (with `z > r`), smaller first.
fn tangent_slopes(a: f64, z: f64, r: f64) -> (f64, f64) {
    let theta = a.atan2(z);
    let alpha = (r / a.hypot(z)).asin();
    ((theta - alpha).tan(), (theta + alpha).tan())
}
