//! Two-person motion clips: data model and editing helpers.
//!
//! Frames hold SMPL parameters per person in the world frame (z-up unless converted from a
//! y-up source): root orientation and 21 body-joint rotations (axis-angle, radians) and the
//! root translation (m). The SMPL global rotation pivots about the rest pelvis `J₀(β)`, so
//! the pelvis is at `J₀ + trans` whatever the root orientation.

use crate::body::{BodyModel, BodyPose};
use crate::error::{HumanError, Result};
use crate::rotation::{axis_angle, rodrigues, slerp};
use crate::skeleton::{NUM_BODY_JOINTS, mirror_joint};
use nalgebra::{Matrix3, Vector3};

/// Bounds [`TwoPersonClip::validate`] checks. Generous for real motion capture; what lies
/// beyond is a broken file, and would make skinning overflow or lose all precision.
pub mod limits {
    /// Lowest frame rate, frames/s.
    pub const MIN_FPS: f64 = 1e-3;
    /// Highest frame rate, frames/s (motion capture runs at up to a few hundred).
    pub const MAX_FPS: f64 = 10_000.0;
    /// Largest |β| (SMPL shapes lie within about ±5).
    pub const MAX_BETA: f64 = 100.0;
    /// Largest axis-angle component, rad (a few turns; datasets stay within ±2π).
    pub const MAX_ROTATION: f64 = 100.0;
    /// Largest root translation component, m.
    pub const MAX_TRANSLATION: f64 = 10_000.0;
    /// Most frames a resampled clip may have (over 9 hours at 30 fps).
    pub const MAX_FRAMES: usize = 1_000_000;
}

/// One person's motion.
#[derive(Debug, Clone, PartialEq)]
pub struct PersonMotion {
    /// Shape parameters β.
    pub betas: Vec<f64>,
    /// Per-frame pose.
    pub frames: Vec<BodyPose>,
}

/// A two-person clip.
#[derive(Debug, Clone, PartialEq)]
pub struct TwoPersonClip {
    /// Clip name (unique within its source).
    pub name: String,
    /// Interaction category (e.g. `handshake`).
    pub category: String,
    /// Where it came from (`builtin:<seed>`, `interx:<dir>`, a file path ...).
    pub source: String,
    /// Frames per second.
    pub fps: f64,
    /// The two people.
    pub persons: [PersonMotion; 2],
}

impl TwoPersonClip {
    /// Number of frames (both persons have the same count; see [`TwoPersonClip::validate`]).
    pub fn num_frames(&self) -> usize {
        self.persons[0].frames.len()
    }

    /// Duration in seconds (`(frames − 1) / fps`).
    pub fn duration(&self) -> f64 {
        (self.num_frames().saturating_sub(1)) as f64 / self.fps
    }

    /// Checks frame counts, fps and that every value is finite and physically plausible
    /// (bounds in [`limits`]): a clip that passes skins to finite meshes, so contacts and
    /// retargeting never meet a NaN.
    pub fn validate(&self) -> Result<()> {
        let ctx = format!("clip `{}`", self.name);
        if !(limits::MIN_FPS..=limits::MAX_FPS).contains(&self.fps) {
            return Err(HumanError::invalid(
                ctx,
                format!(
                    "fps must be in [{}, {}], got {:?}",
                    limits::MIN_FPS,
                    limits::MAX_FPS,
                    self.fps
                ),
            ));
        }
        if self.persons[0].frames.len() != self.persons[1].frames.len() {
            return Err(HumanError::invalid(
                ctx,
                "the two persons have different frame counts",
            ));
        }
        if self.num_frames() == 0 {
            return Err(HumanError::invalid(ctx, "the clip has no frames"));
        }
        for (i, p) in self.persons.iter().enumerate() {
            if let Some(b) = p
                .betas
                .iter()
                .find(|b| !(b.is_finite() && b.abs() <= limits::MAX_BETA))
            {
                return Err(HumanError::invalid(
                    ctx,
                    format!(
                        "person {i}: shape parameter {b:?} is not within ±{}",
                        limits::MAX_BETA
                    ),
                ));
            }
            for (t, f) in p.frames.iter().enumerate() {
                let rotations_ok = f
                    .root_orient
                    .iter()
                    .chain(f.body.iter().flat_map(|v| v.iter()))
                    .all(|x| x.is_finite() && x.abs() <= limits::MAX_ROTATION);
                let trans_ok = f
                    .trans
                    .iter()
                    .all(|x| x.is_finite() && x.abs() <= limits::MAX_TRANSLATION);
                if !(rotations_ok && trans_ok) {
                    return Err(HumanError::invalid(
                        ctx,
                        format!(
                            "person {i} frame {t}: a rotation beyond ±{} rad or a translation \
                             beyond ±{} m (or not finite)",
                            limits::MAX_ROTATION,
                            limits::MAX_TRANSLATION
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Frames `start..end` (clamped to the clip).
    pub fn crop(&self, start: usize, end: usize) -> Result<Self> {
        let end = end.min(self.num_frames());
        if start >= end {
            return Err(HumanError::invalid(
                format!("clip `{}`", self.name),
                format!("empty crop {start}..{end}"),
            ));
        }
        let mut out = self.clone();
        for p in &mut out.persons {
            p.frames = p.frames[start..end].to_vec();
        }
        Ok(out)
    }

    /// Resamples to `fps`: slerp for rotations, linear for translations, over the same
    /// duration (the last frame is kept when the duration is a multiple of the new period).
    pub fn resample(&self, fps: f64) -> Result<Self> {
        // Bounded like a clip's own fps: 1e300 would ask for more frames than memory holds.
        if !(fps.is_finite() && (limits::MIN_FPS..=limits::MAX_FPS).contains(&fps)) {
            return Err(HumanError::invalid(
                format!("clip `{}`", self.name),
                format!("bad target fps {fps:?}"),
            ));
        }
        if self.num_frames() == 0 {
            return Err(HumanError::invalid(
                format!("clip `{}`", self.name),
                "the clip has no frames",
            ));
        }
        let n = self.num_frames();
        let count = (self.duration() * fps + 1e-9).floor() + 1.0;
        if count > limits::MAX_FRAMES as f64 {
            return Err(HumanError::invalid(
                format!("clip `{}`", self.name),
                format!(
                    "resampling to {fps} fps gives more than {} frames",
                    limits::MAX_FRAMES
                ),
            ));
        }
        let count = count as usize;
        let mut out = self.clone();
        out.fps = fps;
        for (dst, src) in out.persons.iter_mut().zip(&self.persons) {
            dst.frames = (0..count)
                .map(|k| {
                    let s = (k as f64 * self.fps / fps).min((n - 1) as f64);
                    let i = (s.floor() as usize).min(n.saturating_sub(2));
                    interpolate(
                        &src.frames[i],
                        &src.frames[(i + 1).min(n - 1)],
                        s - i as f64,
                    )
                })
                .collect();
        }
        Ok(out)
    }

    /// Mirrors left ↔ right: reflects the world across its x–z plane (y → −y) and the body
    /// across its sagittal plane (rest-frame x → −x), swapping left and right joints. The
    /// pelvis world position is reflected (pivot-corrected with each person's `J₀(β)`).
    pub fn mirror(&self, body: &dyn BodyModel) -> Self {
        let mut out = self.clone();
        out.name = format!("{}_mirrored", self.name);
        let world = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 1.0));
        let local = Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, 1.0));
        for p in &mut out.persons {
            let j0 = body.rest_joints(&p.betas)[0];
            for f in &mut p.frames {
                let r = world * rodrigues(&f.root_orient) * local;
                f.root_orient = axis_angle(&r);
                f.trans = world * (f.trans + j0) - j0;
                let old = f.body;
                for j in 1..=NUM_BODY_JOINTS {
                    // Reflecting a rotation: R' = M R M, whose axis-angle is (x, −y, −z) for M = diag(−1, 1, 1).
                    let v = old[mirror_joint(j) - 1];
                    f.body[j - 1] = Vector3::new(v.x, -v.y, -v.z);
                }
            }
        }
        out
    }

    /// Converts a y-up clip to z-up: `R = Rx(+90°)`, `root' = R·root`,
    /// `trans' = R(trans + J₀) − J₀` with each person's `J₀(β)` from `body`.
    pub fn y_up_to_z_up(&mut self, body: &dyn BodyModel) {
        let r = rodrigues(&Vector3::new(std::f64::consts::FRAC_PI_2, 0.0, 0.0));
        for p in &mut self.persons {
            let j0 = body.rest_joints(&p.betas)[0];
            for f in &mut p.frames {
                f.root_orient = axis_angle(&(r * rodrigues(&f.root_orient)));
                f.trans = r * (f.trans + j0) - j0;
            }
        }
    }
}

/// Interpolates two poses: slerp per joint, lerp for the translation.
pub fn interpolate(a: &BodyPose, b: &BodyPose, t: f64) -> BodyPose {
    BodyPose {
        root_orient: slerp(&a.root_orient, &b.root_orient, t),
        body: std::array::from_fn(|j| slerp(&a.body[j], &b.body[j], t)),
        trans: a.trans + (b.trans - a.trans) * t,
    }
}
