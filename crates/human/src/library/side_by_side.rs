//! Linked arms (walking side by side) and shoulder to shoulder.

use super::Variation;
use super::poser::{Foot, HandGoal, Intent, Poser};
use super::shape::{ease, window};
use nalgebra::Vector3;
use std::f64::consts::TAU;

/// Walking forward side by side with A's right arm hooked into B's left.
pub fn linked_arms(t: f64, v: &Variation, p: &[Poser; 2]) -> [Intent; 2] {
    let step_hz = 1.7 / v.tempo;
    let cycle = 2.0 / step_hz;
    let speed = 0.55 * v.amplitude;
    let leg = 0.5 * (p[0].pelvis_height() + p[1].pelvis_height());
    let amp = (speed * cycle / 4.0 / leg).asin();
    let go = ease(t, 0.0, 1.0);
    let x_at = |t: f64| speed * (t - 0.5).max(0.0) * ease(t, 0.0, 1.0);
    let x = x_at(t);
    let phase = TAU * t / cycle + v.phase;
    let w_sep = 0.63 + v.distance;
    let link = ease(t, 0.1 * v.duration, 0.3 * v.duration);
    let mut a = Intent::stand([x, w_sep / 2.0], 0.0);
    let mut b = Intent::stand([x, -w_sep / 2.0], 0.0);
    // With footsteps set, `gait` only swings the arms. The footsteps run a quarter cycle
    // behind that phase, so each arm is furthest back as the same-side foot lands.
    a.gait = (phase, amp * go);
    b.gait = (phase + 0.3, amp * go);
    let lane = |y: f64, off: f64| {
        [0, 1].map(|side| footstep(t, cycle, off + 0.5 * side as f64, |t| [x_at(t), y]))
    };
    a.feet = Some(lane(w_sep / 2.0, v.phase / TAU - 0.25));
    b.feet = Some(lane(-w_sep / 2.0, (v.phase + 0.3) / TAU - 0.25));
    let za = p[0].height_of(0) + 0.1;
    let zb = p[1].height_of(0) + 0.14;
    a.hands[1] = Some(HandGoal {
        target: Vector3::new(x + 0.15, w_sep / 2.0 - 0.13, za),
        pole: Vector3::new(-0.2, -1.0, -0.4),
        weight: link,
    });
    b.hands[0] = Some(HandGoal {
        target: Vector3::new(x + 0.15, -w_sep / 2.0 + 0.13, zb),
        pole: Vector3::new(-0.2, 1.0, -0.4),
        weight: link,
    });
    [a, b]
}

/// Standing side by side, leaning in until the shoulders and upper arms press together.
pub fn shoulder_to_shoulder(t: f64, v: &Variation, _p: &[Poser; 2]) -> [Intent; 2] {
    let big_d = v.duration;
    let w = window(t, 0.15 * big_d, 0.35 * big_d, 0.78 * big_d, 0.95 * big_d);
    let s = 0.61 + v.distance;
    let sway = 0.02 * (TAU * t / (2.0 * v.tempo) + v.phase).sin();
    let lean = (0.13 * v.amplitude.max(1.0) + sway) * w;
    let mut a = Intent::stand([0.0, s / 2.0], 0.0);
    let mut b = Intent::stand([0.0, -s / 2.0], 0.0);
    a.side_lean = -lean;
    b.side_lean = lean;
    a.head = [-0.3 * w, 0.1 * w];
    b.head = [0.3 * w, -0.1 * w];
    [a, b]
}

/// Fraction of a gait cycle a foot stays planted (the rest it swings).
const STANCE: f64 = 0.6;

/// One foot of a walker whose pelvis follows `pelvis(t)`: planted for [`STANCE`] of each
/// `cycle` below where the pelvis is at mid-stance, then swung on a smooth (C¹, zero speed at
/// both ends) path to the next footstep. `offset` (cycles) staggers the feet.
fn footstep(t: f64, cycle: f64, offset: f64, pelvis: impl Fn(f64) -> [f64; 2]) -> Foot {
    let u = t / cycle + offset;
    let k = u.floor();
    let frac = u - k;
    let place = |k: f64| pelvis((k - offset + STANCE / 2.0) * cycle);
    if frac < STANCE {
        return Foot {
            at: place(k),
            lift: 0.0,
        };
    }
    let s = (frac - STANCE) / (1.0 - STANCE);
    let (from, to) = (place(k), place(k + 1.0));
    let e = ease(s, 0.0, 1.0);
    Foot {
        at: [0, 1].map(|i| from[i] + (to[i] - from[i]) * e),
        lift: (std::f64::consts::PI * s).sin().powi(2),
    }
}
