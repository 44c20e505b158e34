//! Motion-file loaders: Inter-X sequences, AMASS-style single-person npz, and our own
//! two-person clip npz (schema in [`clip_npz`]).

pub mod amass;
pub mod clip_npz;
pub mod interx;

use crate::body::BodyPose;
use crate::error::{HumanError, Result};
use crate::npz::NpzIn;
use crate::skeleton::NUM_BODY_JOINTS;
use nalgebra::Vector3;
use ndarray::ArrayD;

/// Reads `(T, 3)` rows.
fn rows3(z: &mut NpzIn, key: &str, frames: Option<usize>) -> Result<Vec<Vector3<f64>>> {
    let a = z.f64_shaped(key, &[frames, Some(3)])?;
    Ok((0..a.shape()[0])
        .map(|t| Vector3::new(a[[t, 0]], a[[t, 1]], a[[t, 2]]))
        .collect())
}

/// Reads body poses shaped `(T, 63)` or `(T, 21, 3)`; extra columns (hands) are ignored
/// when `allow_extra` (AMASS `poses` holds root + body + hands).
fn body_pose(
    z: &mut NpzIn,
    key: &str,
    frames: usize,
    col0: usize,
) -> Result<Vec<[Vector3<f64>; NUM_BODY_JOINTS]>> {
    let a = z.f64(key)?;
    let flat: ArrayD<f64> = match a.shape() {
        [t, 21, 3] if *t == frames && col0 == 0 => a
            .into_shape_with_order(vec![frames, 63])
            .map_err(|e| shape_err(z, key, e.to_string()))?,
        [t, c] if *t == frames && *c >= col0 + 63 => a,
        s => {
            let want = if col0 == 0 {
                format!("({frames}, 63) or ({frames}, 21, 3)")
            } else {
                format!("({frames}, ≥{})", col0 + 63)
            };
            return Err(shape_err(
                z,
                key,
                format!("expected shape {want}, found {s:?}"),
            ));
        }
    };
    Ok((0..frames)
        .map(|t| {
            std::array::from_fn(|j| {
                let c = col0 + 3 * j;
                Vector3::new(flat[[t, c]], flat[[t, c + 1]], flat[[t, c + 2]])
            })
        })
        .collect())
}

/// Reads betas shaped `(B,)` or `(1, B)`.
fn betas(z: &mut NpzIn, key: &str) -> Result<Vec<f64>> {
    let a = z.f64(key)?;
    match a.shape() {
        [_] | [1, _] => Ok(a.iter().copied().collect()),
        s => Err(shape_err(
            z,
            key,
            format!("expected shape (B,) or (1, B), found {s:?}"),
        )),
    }
}

/// Reads a scalar (shape `()` or `(1,)`).
fn scalar(z: &mut NpzIn, key: &str) -> Result<f64> {
    let a = z.f64(key)?;
    if a.len() != 1 {
        return Err(shape_err(
            z,
            key,
            format!("expected a scalar, found shape {:?}", a.shape()),
        ));
    }
    Ok(a.iter().copied().next().unwrap_or_default())
}

fn shape_err(z: &NpzIn, key: &str, message: String) -> HumanError {
    HumanError::BadArray {
        path: z.path().to_path_buf(),
        key: key.to_string(),
        message,
    }
}

/// Assembles frames from per-key arrays of equal length.
fn frames(
    root: Vec<Vector3<f64>>,
    body: Vec<[Vector3<f64>; NUM_BODY_JOINTS]>,
    trans: Vec<Vector3<f64>>,
) -> Vec<BodyPose> {
    root.into_iter()
        .zip(body)
        .zip(trans)
        .map(|((root_orient, body), trans)| BodyPose {
            root_orient,
            body,
            trans,
        })
        .collect()
}

/// Resolves a clip spec: a built-in clip name (`handshake_03`), our clip npz file, or an
/// Inter-X sequence folder (converted to z-up with the built-in body and resampled to 30 fps).
pub fn load_any(spec: &str) -> Result<crate::clip::TwoPersonClip> {
    let path = std::path::Path::new(spec);
    if path.is_dir() {
        return interx::load_sequence(
            path,
            crate::builtin_body::BuiltinBody::shared(),
            Some(crate::library::FPS),
        );
    }
    if path.extension().is_some_and(|e| e == "npz") || path.exists() {
        return clip_npz::load_clip(path);
    }
    crate::library::by_name(spec)
}
