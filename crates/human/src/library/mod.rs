//! The built-in interaction library: procedurally generated two-person clips with real
//! physical contact, driven on the built-in body.
//!
//! Categories ([`CATEGORIES`]): hug, handshake, high-five, linked arms (walking side by side),
//! shoulder-to-shoulder, dance holding hands, push, pat on the back. Each clip draws its
//! variation (tempo, distance, both people's shapes, amplitude, duration 3–8 s) from a
//! ChaCha8 generator seeded by `(seed, category, variant)`, so a clip depends only on those
//! three numbers. Clips are 30 fps, z-up, feet on the floor.

mod dance;
mod embrace;
mod greetings;
pub mod poser;
mod push;
mod side_by_side;

use crate::clip::{PersonMotion, TwoPersonClip};
use crate::error::{HumanError, Result};
use poser::{Intent, Poser};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Frame rate of the built-in clips.
pub const FPS: f64 = 30.0;
/// Default library seed.
pub const DEFAULT_SEED: u64 = 0;
/// Default clips per category (8 categories × 7 = 56 clips).
pub const DEFAULT_VARIANTS: usize = 7;

/// The built-in categories (names as used in clip names and labels).
pub const CATEGORIES: [&str; 8] = [
    "hug",
    "handshake",
    "high_five",
    "linked_arms",
    "shoulder_to_shoulder",
    "dance_holding_hands",
    "push",
    "pat_on_back",
];

/// Random variation of one clip.
#[derive(Debug, Clone)]
pub struct Variation {
    /// Time scale (>1 = slower).
    pub tempo: f64,
    /// Extra distance between the people (m).
    pub distance: f64,
    /// Motion amplitude multiplier.
    pub amplitude: f64,
    /// Duration (s).
    pub duration: f64,
    /// Phase offset for periodic motions (rad).
    pub phase: f64,
    /// Shapes of person 0 and person 1.
    pub betas: [Vec<f64>; 2],
}

impl Variation {
    fn draw(seed: u64, category: usize, variant: usize) -> Self {
        let key =
            seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ ((category as u64) << 32) ^ variant as u64;
        let mut rng = ChaCha8Rng::seed_from_u64(key);
        let shape = |rng: &mut ChaCha8Rng| {
            (0..8)
                .map(|_| rng.random_range(-1.0..1.0))
                .collect::<Vec<f64>>()
        };
        let betas = [shape(&mut rng), shape(&mut rng)];
        Self {
            tempo: rng.random_range(0.85..1.15),
            distance: rng.random_range(-0.02..0.03),
            amplitude: rng.random_range(0.8..1.2),
            duration: rng.random_range(4.0..7.5),
            phase: rng.random_range(0.0..std::f64::consts::TAU),
            betas,
        }
    }
}

/// A category's motion: the two people's intents at time `t`.
type Script = fn(t: f64, v: &Variation, p: &[Poser; 2]) -> [Intent; 2];

fn script(category: usize) -> Script {
    match category {
        0 => embrace::hug,
        1 => greetings::handshake,
        2 => greetings::high_five,
        3 => side_by_side::linked_arms,
        4 => side_by_side::shoulder_to_shoulder,
        5 => dance::holding_hands,
        6 => push::push,
        _ => embrace::pat_on_back,
    }
}

/// Name of a built-in clip, e.g. `handshake_03`.
pub fn clip_name(category: usize, variant: usize) -> String {
    format!("{}_{variant:02}", CATEGORIES[category])
}

/// Generates one clip. `duration` overrides the drawn duration (e.g. short clips in tests).
pub fn generate(
    seed: u64,
    category: usize,
    variant: usize,
    duration: Option<f64>,
) -> Result<TwoPersonClip> {
    if category >= CATEGORIES.len() {
        return Err(HumanError::invalid(
            "builtin library",
            format!("category index {category} ≥ {}", CATEGORIES.len()),
        ));
    }
    let mut v = Variation::draw(seed, category, variant);
    if let Some(d) = duration {
        v.duration = d;
    }
    let posers = [
        Poser::new(v.betas[0].clone()),
        Poser::new(v.betas[1].clone()),
    ];
    let n = (v.duration * FPS).round() as usize + 1;
    let run = script(category);
    let mut frames: [Vec<_>; 2] = [Vec::with_capacity(n), Vec::with_capacity(n)];
    for k in 0..n {
        let intents = run(k as f64 / FPS, &v, &posers);
        for i in 0..2 {
            frames[i].push(posers[i].pose(&intents[i]));
        }
    }
    let [f0, f1] = frames;
    let [b0, b1] = v.betas.clone();
    Ok(TwoPersonClip {
        name: clip_name(category, variant),
        category: CATEGORIES[category].to_string(),
        source: format!("builtin:seed={seed}"),
        fps: FPS,
        persons: [
            PersonMotion {
                betas: b0,
                frames: f0,
            },
            PersonMotion {
                betas: b1,
                frames: f1,
            },
        ],
    })
}

/// Names of all clips of the library (`variants` per category).
pub fn clip_names(variants: usize) -> Vec<String> {
    (0..CATEGORIES.len())
        .flat_map(|c| (0..variants).map(move |v| clip_name(c, v)))
        .collect()
}

/// Parses a clip name `<category>_<NN>` into `(category index, variant)`.
pub fn parse_name(name: &str) -> Option<(usize, usize)> {
    let (cat, num) = name.rsplit_once('_')?;
    let c = CATEGORIES.iter().position(|c| *c == cat)?;
    Some((c, num.parse().ok()?))
}

/// Generates a clip by name with the default seed.
pub fn by_name(name: &str) -> Result<TwoPersonClip> {
    let (c, v) = parse_name(name).ok_or_else(|| {
        HumanError::invalid(
            format!("clip `{name}`"),
            format!(
                "not a built-in clip name `<category>_<NN>`; categories: {}",
                CATEGORIES.join(", ")
            ),
        )
    })?;
    generate(DEFAULT_SEED, c, v, None)
}

/// Helpers shared by the category scripts.
pub(crate) mod shape {
    /// 0 → 1 ease between `a` and `b` (smoothstep; C¹).
    pub fn ease(t: f64, a: f64, b: f64) -> f64 {
        let x = ((t - a) / (b - a)).clamp(0.0, 1.0);
        x * x * x * (x * (6.0 * x - 15.0) + 10.0)
    }
    /// Up between `a`..`b`, hold, down between `c`..`d`.
    pub fn window(t: f64, a: f64, b: f64, c: f64, d: f64) -> f64 {
        ease(t, a, b) * (1.0 - ease(t, c, d))
    }
    /// A smooth bump of half-width `w` centred at `c` (raised cosine, 0..1).
    pub fn bump(t: f64, c: f64, w: f64) -> f64 {
        let x = (t - c) / w;
        if x.abs() >= 1.0 {
            0.0
        } else {
            0.5 * (1.0 + (std::f64::consts::PI * x).cos())
        }
    }
}
