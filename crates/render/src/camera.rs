//! A perspective look-at camera, world z-up.
//!
//! Image conventions: pixel `(x, y)` has its centre at `(x + 0.5, y + 0.5)`; x grows to the
//! right, y grows downwards; the principal point is the image centre. The focal length in
//! pixels is `f = (height / 2) / tan(fov_y / 2)`, square pixels.

use nalgebra::{Point3, Vector3};

use crate::error::{RenderError, Result};

/// A pinhole camera looking from `eye` at `target`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    eye: Point3<f64>,
    target: Point3<f64>,
    fov_y_deg: f64,
    forward: Vector3<f64>,
    right: Vector3<f64>,
    up: Vector3<f64>,
}

impl Camera {
    /// A camera at `eye` looking at `target` with vertical field of view `fov_y_deg`
    /// (degrees, in (0, 179]). The image's up is world +z (world +y when looking straight
    /// up or down).
    pub fn look_at(eye: Point3<f64>, target: Point3<f64>, fov_y_deg: f64) -> Result<Self> {
        if !(fov_y_deg > 0.0 && fov_y_deg <= 179.0) {
            return Err(RenderError::InvalidCamera(format!(
                "fov_y_deg must be in (0, 179], got {fov_y_deg}"
            )));
        }
        let view = target - eye;
        let dist = view.norm();
        if !(dist.is_finite() && dist > 1e-9 && eye.coords.iter().all(|v| v.is_finite())) {
            return Err(RenderError::InvalidCamera(format!(
                "eye {eye:?} and target {target:?} must be finite and distinct"
            )));
        }
        let forward = view / dist;
        let hint = if forward.cross(&Vector3::z()).norm() < 1e-6 {
            Vector3::y()
        } else {
            Vector3::z()
        };
        let right = forward.cross(&hint).normalize();
        let up = right.cross(&forward);
        Ok(Camera {
            eye,
            target,
            fov_y_deg,
            forward,
            right,
            up,
        })
    }

    /// A camera on a sphere around `target`: `azimuth_deg` measured from +x towards +y,
    /// `elevation_deg` above the horizontal (`-90` below .. `90` above).
    pub fn orbit(
        target: Point3<f64>,
        distance: f64,
        azimuth_deg: f64,
        elevation_deg: f64,
        fov_y_deg: f64,
    ) -> Result<Self> {
        let (az, el) = (azimuth_deg.to_radians(), elevation_deg.to_radians());
        let offset = Vector3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin()) * distance;
        Self::look_at(target + offset, target, fov_y_deg)
    }

    /// An orbit camera that frames every sphere `(centre, radius)` in an image of aspect
    /// ratio `aspect = width / height`, with `margin` (≥ 1, e.g. 1.1) of slack.
    pub fn fit_spheres(
        spheres: &[(Point3<f64>, f64)],
        azimuth_deg: f64,
        elevation_deg: f64,
        fov_y_deg: f64,
        aspect: f64,
        margin: f64,
    ) -> Result<Self> {
        let (centre, radius) = enclosing_sphere(spheres).ok_or_else(|| {
            RenderError::InvalidCamera("nothing to frame: no finite bounding spheres".into())
        })?;
        if !(aspect.is_finite() && aspect > 0.0) {
            return Err(RenderError::InvalidCamera(format!(
                "aspect must be positive, got {aspect}"
            )));
        }
        let half_y = (fov_y_deg.to_radians() / 2.0).min(1.56);
        let half_x = (half_y.tan() * aspect).atan();
        let distance = radius.max(1e-3) * margin.max(1.0) / half_x.min(half_y).sin();
        Self::orbit(centre, distance, azimuth_deg, elevation_deg, fov_y_deg)
    }

    /// The same view moved so that it looks at `target` (eye shifted by the same offset):
    /// use it to follow a moving subject at a fixed distance.
    pub fn track(&self, target: Point3<f64>) -> Self {
        let shift = target - self.target;
        Camera {
            eye: self.eye + shift,
            target,
            ..*self
        }
    }

    /// Eye position.
    pub fn eye(&self) -> Point3<f64> {
        self.eye
    }

    /// Look-at target.
    pub fn target(&self) -> Point3<f64> {
        self.target
    }

    /// Vertical field of view (degrees).
    pub fn fov_y_deg(&self) -> f64 {
        self.fov_y_deg
    }

    /// Unit view direction, image right and image up (world coordinates).
    pub fn basis(&self) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        (self.forward, self.right, self.up)
    }

    /// Focal length in pixels for an image `height` pixels tall.
    pub fn focal_px(&self, height: u32) -> f64 {
        f64::from(height) / 2.0 / (self.fov_y_deg.to_radians() / 2.0).tan()
    }

    /// Projects world point `p` to continuous pixel coordinates `(x, y)` and view depth
    /// (distance along the view direction); `None` when `p` is not in front of the camera.
    pub fn project(&self, p: &Point3<f64>, width: u32, height: u32) -> Option<(f64, f64, f64)> {
        let v = p - self.eye;
        let depth = v.dot(&self.forward);
        if depth <= 1e-9 {
            return None;
        }
        let f = self.focal_px(height);
        let x = f64::from(width) / 2.0 + f * v.dot(&self.right) / depth;
        let y = f64::from(height) / 2.0 - f * v.dot(&self.up) / depth;
        Some((x, y, depth))
    }

    /// The (non-unit) direction through continuous pixel coordinates `(x, y)`, scaled so
    /// that its component along the view direction is 1: `eye + t * dir` has view depth `t`.
    pub fn ray_dir(&self, x: f64, y: f64, width: u32, height: u32) -> Vector3<f64> {
        let f = self.focal_px(height);
        let dx = (x - f64::from(width) / 2.0) / f;
        let dy = (f64::from(height) / 2.0 - y) / f;
        self.forward + self.right * dx + self.up * dy
    }
}

/// A sphere enclosing every finite input sphere (centre of their bounding box; not minimal).
pub fn enclosing_sphere(spheres: &[(Point3<f64>, f64)]) -> Option<(Point3<f64>, f64)> {
    let finite = || {
        spheres
            .iter()
            .filter(|(c, r)| r.is_finite() && c.coords.iter().all(|v| v.is_finite()))
    };
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for (c, r) in finite() {
        lo = lo.inf(&(c.coords - Vector3::repeat(*r)));
        hi = hi.sup(&(c.coords + Vector3::repeat(*r)));
    }
    if lo.x > hi.x {
        return None;
    }
    let centre = Point3::from((lo + hi) / 2.0);
    let radius = finite()
        .map(|(c, r)| (c - centre).norm() + r)
        .fold(0.0, f64::max);
    Some((centre, radius))
}
