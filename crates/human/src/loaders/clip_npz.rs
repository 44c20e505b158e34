//! Our own two-person clip file (`.npz`).
//!
//! Schema `interplay.clip/1` (all arrays row-major; person `i` ∈ {0, 1}):
//!
//! | key | dtype | shape | meaning |
//! |---|---|---|---|
//! | `meta` | uint8 | (n,) | UTF-8 JSON `{"schema": "interplay.clip/1", "name", "category", "source"}` |
//! | `fps` | float64 | () | frames per second |
//! | `p{i}_root_orient` | float64 | (T, 3) | root orientation, axis-angle (rad), world z-up |
//! | `p{i}_pose_body` | float64 | (T, 21, 3) | SMPL joints 1..=21, axis-angle relative to parent |
//! | `p{i}_trans` | float64 | (T, 3) | root translation (m); pelvis = `J₀(β) + trans` |
//! | `p{i}_betas` | float64 | (B,) | shape parameters of the body model used |

use super::{betas, body_pose, frames, rows3, scalar};
use crate::clip::{PersonMotion, TwoPersonClip};
use crate::error::{HumanError, Result};
use crate::npz::{NpzIn, NpzOut};
use std::path::Path;

/// Schema identifier stored in `meta`.
pub const SCHEMA: &str = "interplay.clip/1";

#[derive(serde::Serialize, serde::Deserialize)]
struct Meta {
    schema: String,
    name: String,
    category: String,
    source: String,
}

/// Writes `clip` to `path` (atomically).
pub fn save_clip(clip: &TwoPersonClip, path: &Path) -> Result<()> {
    clip.validate()?;
    let mut out = NpzOut::new();
    let meta = Meta {
        schema: SCHEMA.into(),
        name: clip.name.clone(),
        category: clip.category.clone(),
        source: clip.source.clone(),
    };
    out.utf8(
        "meta",
        &serde_json::to_string(&meta)
            .map_err(|e| HumanError::invalid("clip meta", e.to_string()))?,
    );
    out.f64("fps", &[], vec![clip.fps])?;
    let t = clip.num_frames();
    for (i, p) in clip.persons.iter().enumerate() {
        let root = p
            .frames
            .iter()
            .flat_map(|f| f.root_orient.iter().copied())
            .collect();
        let body = p
            .frames
            .iter()
            .flat_map(|f| f.body.iter().flat_map(|v| v.iter().copied()))
            .collect();
        let trans = p
            .frames
            .iter()
            .flat_map(|f| f.trans.iter().copied())
            .collect();
        out.f64(&format!("p{i}_root_orient"), &[t, 3], root)?;
        out.f64(&format!("p{i}_pose_body"), &[t, 21, 3], body)?;
        out.f64(&format!("p{i}_trans"), &[t, 3], trans)?;
        out.f64(&format!("p{i}_betas"), &[p.betas.len()], p.betas.clone())?;
    }
    out.write(path)
}

/// Reads a clip written by [`save_clip`].
pub fn load_clip(path: &Path) -> Result<TwoPersonClip> {
    let mut z = NpzIn::open(path)?;
    let meta: Meta = serde_json::from_str(&z.utf8("meta")?).map_err(|e| HumanError::BadArray {
        path: path.to_path_buf(),
        key: "meta".into(),
        message: format!("invalid JSON: {e}"),
    })?;
    if meta.schema != SCHEMA {
        return Err(HumanError::BadArray {
            path: path.to_path_buf(),
            key: "meta".into(),
            message: format!("schema `{}`, expected `{SCHEMA}`", meta.schema),
        });
    }
    let fps = scalar(&mut z, "fps")?;
    let mut persons = Vec::with_capacity(2);
    let mut count = None;
    for i in 0..2 {
        let root = rows3(&mut z, &format!("p{i}_root_orient"), count)?;
        let t = root.len();
        count = Some(t);
        let body = body_pose(&mut z, &format!("p{i}_pose_body"), t, 0)?;
        let trans = rows3(&mut z, &format!("p{i}_trans"), Some(t))?;
        persons.push(PersonMotion {
            betas: betas(&mut z, &format!("p{i}_betas"))?,
            frames: frames(root, body, trans),
        });
    }
    let [p0, p1]: [PersonMotion; 2] = persons
        .try_into()
        .map_err(|_| HumanError::invalid(path.display().to_string(), "expected two persons"))?;
    let clip = TwoPersonClip {
        name: meta.name,
        category: meta.category,
        source: meta.source,
        fps,
        persons: [p0, p1],
    };
    clip.validate()
        .map_err(|e| HumanError::invalid(path.display().to_string(), e.to_string()))?;
    Ok(clip)
}
