//! Dancing while holding both hands.

use super::Variation;
use super::poser::{HandGoal, Intent, Poser};
use super::shape::{ease, window};
use nalgebra::{Rotation3, Vector3};
use std::f64::consts::{PI, TAU};

/// Facing each other holding both hands, swaying and turning together, stepping in place.
pub fn holding_hands(t: f64, v: &Variation, p: &[Poser; 2]) -> [Intent; 2] {
    let big_d = v.duration;
    let d = 0.72 + v.distance;
    let beat = TAU * t / (1.2 * v.tempo);
    let turn = 0.3 * v.amplitude * (beat / 2.5 + v.phase).sin() * ease(t, 0.0, 1.5);
    let hold = window(t, 0.08 * big_d, 0.22 * big_d, 0.9 * big_d, 0.99 * big_d);
    let rot = Rotation3::from_axis_angle(&Vector3::z_axis(), turn);
    let centre = Vector3::new(d / 2.0, 0.0, 0.0);
    let sway = 0.04 * beat.sin();
    let pa = centre + rot * Vector3::new(-d / 2.0, sway, 0.0);
    let pb = centre + rot * Vector3::new(d / 2.0, sway, 0.0);
    let mut a = Intent::stand([pa.x, pa.y], turn);
    let mut b = Intent::stand([pb.x, pb.y], turn + PI);
    a.gait = (beat, 0.06);
    b.gait = (beat + PI, 0.06);
    let z = 0.5 * (p[0].height_of(0) + p[1].height_of(0)) + 0.12 + 0.04 * (beat + 1.0).sin();
    for (y, a_hand, b_hand) in [(-0.2, 1usize, 0usize), (0.2, 0, 1)] {
        let m = centre + rot * Vector3::new(0.0, y + sway, z);
        let out = rot * Vector3::new(0.0, y.signum(), -1.5);
        a.hands[a_hand] = Some(HandGoal {
            target: m + rot * Vector3::new(-0.015, 0.0, 0.021),
            pole: out,
            weight: hold,
        });
        b.hands[b_hand] = Some(HandGoal {
            target: m + rot * Vector3::new(0.015, 0.0, -0.021),
            pole: out,
            weight: hold,
        });
    }
    [a, b]
}
