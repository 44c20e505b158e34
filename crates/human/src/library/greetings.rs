//! Handshake and high-five.

use super::Variation;
use super::poser::{HandGoal, Intent, Poser};
use super::shape::{bump, window};
use nalgebra::Vector3;
use std::f64::consts::{PI, TAU};

/// Right hands meet between the two and shake (sustained contact in the middle).
pub fn handshake(t: f64, v: &Variation, p: &[Poser; 2]) -> [Intent; 2] {
    let big_d = v.duration;
    let d = 0.78 + v.distance;
    let w = window(t, 0.15 * big_d, 0.38 * big_d, 0.72 * big_d, 0.9 * big_d);
    let pump = 0.03
        * v.amplitude
        * (TAU * 2.0 * t / v.tempo + v.phase).sin()
        * window(t, 0.38 * big_d, 0.45 * big_d, 0.62 * big_d, 0.72 * big_d);
    let z = 0.5 * (p[0].height_of(0) + p[1].height_of(0)) + 0.14 + pump;
    let m = Vector3::new(d / 2.0, 0.0, z);
    let mut a = Intent::stand([0.0, 0.0], 0.0);
    let mut b = Intent::stand([d, 0.0], PI);
    a.hands[1] = Some(HandGoal {
        target: m + Vector3::new(-0.015, 0.0, 0.021),
        pole: Vector3::new(0.0, -0.5, -1.0),
        weight: w,
    });
    b.hands[1] = Some(HandGoal {
        target: m + Vector3::new(0.015, 0.0, -0.021),
        pole: Vector3::new(0.0, 0.5, -1.0),
        weight: w,
    });
    a.lean = 0.05 * w;
    b.lean = 0.05 * w;
    [a, b]
}

/// A's right hand claps B's left hand above head height (brief contact mid-clip).
pub fn high_five(t: f64, v: &Variation, p: &[Poser; 2]) -> [Intent; 2] {
    let big_d = v.duration;
    let d = 0.85 + v.distance;
    let w = window(t, 0.2 * big_d, 0.42 * big_d, 0.58 * big_d, 0.8 * big_d);
    let close = bump(t, 0.5 * big_d, 0.12 * big_d);
    let z = 0.5 * (p[0].height_of(15) + p[1].height_of(15)) + 0.08 * v.amplitude;
    let gap = 0.02 + 0.12 * (1.0 - close);
    let mut a = Intent::stand([0.0, 0.0], 0.0);
    let mut b = Intent::stand([d, 0.0], PI);
    let m = Vector3::new(d / 2.0, -0.17, z);
    a.hands[1] = Some(HandGoal {
        target: m - Vector3::x() * gap,
        pole: Vector3::new(-0.3, -1.0, -0.6),
        weight: w,
    });
    b.hands[0] = Some(HandGoal {
        target: m + Vector3::x() * gap,
        pole: Vector3::new(0.3, -1.0, -0.6),
        weight: w,
    });
    [a, b]
}
