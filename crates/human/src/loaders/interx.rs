//! Inter-X sequences: `motions/GgggTtttAaaaRrrr/{P1.npz, P2.npz}` (SMPL-X parameters,
//! 120 fps, y-up; see `humanoid_anchors.md` §8).

use super::{betas, body_pose, frames, rows3};
use crate::body::BodyModel;
use crate::clip::{PersonMotion, TwoPersonClip};
use crate::error::{HumanError, Result};
use crate::npz::NpzIn;
use std::path::Path;

/// Inter-X's frame rate (there is no fps key).
pub const INTERX_FPS: f64 = 120.0;

/// The 40 Inter-X action categories, indexed by the `Aaaa` number of the sequence name.
pub const CATEGORIES: [&str; 40] = [
    "Hug",
    "Handshake",
    "Wave",
    "Grab",
    "Hit",
    "Kick",
    "Posing",
    "Push",
    "Pull",
    "Sit on leg",
    "Slap",
    "Pat on back",
    "Point finger at",
    "Walk towards",
    "Knock over",
    "Step on foot",
    "High-five",
    "Chase",
    "Whisper in ear",
    "Support with hand",
    "Rock-paper-scissors",
    "Dance",
    "Link arms",
    "Shoulder to shoulder",
    "Bend",
    "Carry on back",
    "Massaging shoulder",
    "Massaging leg",
    "Hand wrestling",
    "Chat",
    "Pat on cheek",
    "Thumb up",
    "Touch head",
    "Imitate",
    "Kiss on cheek",
    "Help up",
    "Cover mouth",
    "Look back",
    "Block",
    "Fly kiss",
];

/// Category of a sequence name `GgggTtttAaaaRrrr` (e.g. `G001T000A001R000` → Handshake).
pub fn category_of(name: &str) -> Option<&'static str> {
    let i = name.find('A')?;
    let digits = name.get(i + 1..i + 4)?;
    CATEGORIES.get(digits.parse::<usize>().ok()?).copied()
}

/// Loads one person file (y-up, as stored).
pub fn load_person(path: &Path) -> Result<PersonMotion> {
    let mut z = NpzIn::open(path)?;
    let root = rows3(&mut z, "root_orient", None)?;
    let t = root.len();
    let body = body_pose(&mut z, "pose_body", t, 0)?;
    let trans = rows3(&mut z, "trans", Some(t))?;
    Ok(PersonMotion {
        betas: betas(&mut z, "betas")?,
        frames: frames(root, body, trans),
    })
}

/// Loads a sequence folder, converts it to z-up with `body`'s pelvis `J₀(β)` for the pivot
/// correction, and resamples to `fps` (Inter-X's own 120 when `None`).
pub fn load_sequence(dir: &Path, body: &dyn BodyModel, fps: Option<f64>) -> Result<TwoPersonClip> {
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let category = category_of(&name).ok_or_else(|| {
        HumanError::invalid(
            dir.display().to_string(),
            "folder name is not an Inter-X id GgggTtttAaaaRrrr with A < 40",
        )
    })?;
    let p1 = load_person(&dir.join("P1.npz"))?;
    let p2 = load_person(&dir.join("P2.npz"))?;
    if p1.frames.len() != p2.frames.len() {
        return Err(HumanError::invalid(
            dir.display().to_string(),
            format!(
                "P1 has {} frames, P2 has {}",
                p1.frames.len(),
                p2.frames.len()
            ),
        ));
    }
    let mut clip = TwoPersonClip {
        name,
        category: category.to_string(),
        source: format!("interx:{}", dir.display()),
        fps: INTERX_FPS,
        persons: [p1, p2],
    };
    // Before the conversion, which reads frame 0 (a sequence of no frames is an error).
    clip.validate()?;
    clip.y_up_to_z_up(body);
    match fps {
        Some(f) if (f - INTERX_FPS).abs() > 1e-9 => clip.resample(f),
        _ => Ok(clip),
    }
}
