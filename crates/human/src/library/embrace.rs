//! Hug and pat on the back.

use super::Variation;
use super::poser::{HandGoal, Intent, Poser};
use super::shape::{bump, window};
use nalgebra::Vector3;
use std::f64::consts::PI;

/// Chest to chest, A's arms over B's shoulders, B's arms around A's waist.
pub fn hug(t: f64, v: &Variation, p: &[Poser; 2]) -> [Intent; 2] {
    let big_d = v.duration;
    let w = window(t, 0.1 * big_d, 0.35 * big_d, 0.75 * big_d, 0.92 * big_d);
    let d = p[0].chest[0] + p[1].chest[0] + 0.035 + v.distance * 0.3 - 0.06 * w;
    let side = 0.07;
    let sway = 0.03 * v.amplitude * (2.0 * PI * t / (2.5 * v.tempo) + v.phase).sin() * w;
    let mut a = Intent::stand([0.0, side / 2.0], 0.0);
    let mut b = Intent::stand([d, -side / 2.0], PI);
    a.side_lean = sway;
    b.side_lean = -sway;
    for (me, other, over) in [(0usize, 1usize, true), (1, 0, false)] {
        let (ox, oy) = if me == 0 {
            (d, -side / 2.0)
        } else {
            (0.0, side / 2.0)
        };
        let behind = if me == 0 { 1.0 } else { -1.0 };
        let back = p[other].chest[1] + 0.03;
        let z = if over {
            p[other].height_of(9) + 0.06
        } else {
            p[other].height_of(3) + 0.02
        };
        let lateral = if me == 0 { 1.0 } else { -1.0 }; // the person's left in world y
        let intent = if me == 0 { &mut a } else { &mut b };
        for hand in 0..2 {
            let s = if hand == 0 { lateral } else { -lateral };
            let target = Vector3::new(ox + behind * back, oy + s * 0.09, z);
            let pole = Vector3::new(0.0, s, if over { 0.4 } else { -0.4 });
            intent.hands[hand] = Some(HandGoal {
                target,
                pole,
                weight: w,
            });
        }
        intent.lean = 0.04 * w;
        intent.head = [0.5 * w, 0.15 * w];
    }
    [a, b]
}

/// A stands at B's left and pats B's upper back three times with the right hand.
pub fn pat_on_back(t: f64, v: &Variation, p: &[Poser; 2]) -> [Intent; 2] {
    let big_d = v.duration;
    let w = window(t, 0.15 * big_d, 0.32 * big_d, 0.72 * big_d, 0.88 * big_d);
    let pats: f64 = [0.4, 0.5, 0.6]
        .iter()
        .map(|c| bump(t, c * big_d, 0.06 * big_d * v.tempo.min(1.0)))
        .fold(0.0, f64::max);
    let b = Intent::stand([0.0, 0.0], 0.0);
    let mut a = Intent::stand([-0.22 - v.distance, 0.42], -0.5);
    let back = -(p[1].chest[1] + 0.028 - 0.015);
    let target = Vector3::new(
        back - 0.09 * v.amplitude * (1.0 - pats),
        0.07,
        p[1].height_of(6) + 0.08,
    );
    a.hands[1] = Some(HandGoal {
        target,
        pole: Vector3::new(-1.0, 0.2, -1.0),
        weight: w,
    });
    [a, b]
}
