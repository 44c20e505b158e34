//! AMASS-style single-person npz (z-up): either `poses` `(T, ≥66)` (root + 21 body joints
//! first, hands after) or `root_orient` `(T, 3)` + `pose_body` `(T, 63)`; `trans` `(T, 3)`,
//! `betas` and `mocap_framerate` (or `mocap_frame_rate`).

use super::{betas, body_pose, frames, rows3, scalar};
use crate::clip::PersonMotion;
use crate::error::{HumanError, Result};
use crate::npz::NpzIn;
use nalgebra::Vector3;
use std::path::Path;

/// A single-person motion with its frame rate.
#[derive(Debug, Clone)]
pub struct SingleMotion {
    /// The motion.
    pub person: PersonMotion,
    /// Frames per second.
    pub fps: f64,
}

/// Loads an AMASS-style npz.
pub fn load_amass(path: &Path) -> Result<SingleMotion> {
    let mut z = NpzIn::open(path)?;
    let fps_key = ["mocap_framerate", "mocap_frame_rate"]
        .into_iter()
        .find(|k| z.has(k))
        .ok_or_else(|| HumanError::MissingKey {
            path: path.to_path_buf(),
            key: "mocap_framerate".into(),
        })?;
    let fps = scalar(&mut z, fps_key)?;
    if fps <= 0.0 {
        return Err(HumanError::BadArray {
            path: path.to_path_buf(),
            key: fps_key.into(),
            message: format!("frame rate must be positive, got {fps}"),
        });
    }
    let trans = rows3(&mut z, "trans", None)?;
    let t = trans.len();
    let (root, body) = if z.has("poses") {
        let a = z.f64_shaped("poses", &[Some(t), None])?;
        let root = (0..t)
            .map(|i| Vector3::new(a[[i, 0]], a[[i, 1]], a[[i, 2]]))
            .collect();
        (root, body_pose(&mut z, "poses", t, 3)?)
    } else if z.has("root_orient") {
        (
            rows3(&mut z, "root_orient", Some(t))?,
            body_pose(&mut z, "pose_body", t, 0)?,
        )
    } else {
        return Err(HumanError::MissingKey {
            path: path.to_path_buf(),
            key: "poses".into(),
        });
    };
    Ok(SingleMotion {
        person: PersonMotion {
            betas: betas(&mut z, "betas")?,
            frames: frames(root, body, trans),
        },
        fps,
    })
}
