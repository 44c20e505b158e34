//! A pushes B's chest with both hands; B staggers back a step.

use super::Variation;
use super::poser::{HandGoal, Intent, Poser};
use super::shape::{bump, ease, window};
use nalgebra::Vector3;
use std::f64::consts::PI;

/// Brief two-handed push on the chest, B displaced backwards.
pub fn push(t: f64, v: &Variation, p: &[Poser; 2]) -> [Intent; 2] {
    let big_d = v.duration;
    let d = 0.62 + v.distance;
    let w = window(t, 0.2 * big_d, 0.36 * big_d, 0.52 * big_d, 0.75 * big_d);
    let back = 0.2 * v.amplitude * ease(t, 0.44 * big_d, 0.62 * big_d);
    let xb = d + back;
    let mut a = Intent::stand([0.0, 0.0], 0.0);
    let mut b = Intent::stand([xb, 0.0], PI);
    b.lean = -0.12 * bump(t, 0.5 * big_d, 0.1 * big_d);
    b.gait = (
        PI * ease(t, 0.44 * big_d, 0.62 * big_d),
        0.15 * bump(t, 0.53 * big_d, 0.09 * big_d),
    );
    a.lean = 0.12 * w;
    let front = d - p[1].chest[0] - 0.028 + 0.01;
    let z = p[1].height_of(9) - 0.02;
    for (hand, y) in [(0usize, 0.1), (1, -0.1)] {
        a.hands[hand] = Some(HandGoal {
            target: Vector3::new(
                front + back - 0.12 * ease(t, 0.5 * big_d, 0.58 * big_d),
                y,
                z,
            ),
            pole: Vector3::new(-0.3, 2.0 * y, -1.0),
            weight: w,
        });
    }
    [a, b]
}
