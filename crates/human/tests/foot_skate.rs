//! Foot skating of the built-in walking clips: how fast a planted foot slides.
//!
//! Metric: for each person and foot (SMPL joints 10/11), a frame is planted when the foot
//! joint is within 2 cm of its lowest height in the clip; skate is the mean horizontal speed
//! of planted feet between consecutive planted frames (mm/s). A real walker's planted foot
//! stays still (0 mm/s). The walking gait plants each stance foot at a fixed footstep and
//! solves the leg towards it while the pelvis advances, so only the lowering and lifting
//! of the swing foot within the 2 cm band is counted.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use interplay_human::library::{CATEGORIES, generate};
use interplay_human::{BodyModel, BuiltinBody};
use nalgebra::Vector3;

/// Joint positions per person and frame of a generated built-in clip.
type Joints = Vec<Vec<Vec<Vector3<f64>>>>;

/// The clip's fps and, per person, the posed joint positions of every frame.
fn posed_joints(category: &str, variant: usize, seconds: f64) -> (f64, Joints) {
    let c = CATEGORIES.iter().position(|x| *x == category).unwrap();
    let clip = generate(5, c, variant, Some(seconds)).unwrap();
    let body = BuiltinBody::shared();
    let joints = clip
        .persons
        .iter()
        .map(|p| {
            let shaped = body.shaped(&p.betas);
            p.frames
                .iter()
                .map(|f| body.pose(&shaped, f).joints)
                .collect()
        })
        .collect();
    (clip.fps, joints)
}

fn skate_mm_s(category: &str, variant: usize) -> f64 {
    let (fps, people) = posed_joints(category, variant, 3.0);
    let (mut sum, mut n) = (0.0, 0usize);
    for joints in people {
        for foot in [10usize, 11] {
            let floor = joints
                .iter()
                .map(|j| j[foot].z)
                .fold(f64::INFINITY, f64::min);
            let planted = |t: usize| joints[t][foot].z - floor < 0.02;
            for t in 1..joints.len() {
                if planted(t) && planted(t - 1) {
                    let d = joints[t][foot] - joints[t - 1][foot];
                    sum += d.xy().norm() * fps;
                    n += 1;
                }
            }
        }
    }
    assert!(n > 10, "{category}: too few planted frames ({n})");
    1e3 * sum / n as f64
}

/// Threshold: 60 mm/s, the order of a real walker's planted foot (heel-to-toe roll). The
/// planted-foot gait measures 9 and 8 mm/s on variants 0 and 1 (a gait that only swings
/// the legs measured 449 and 490 mm/s, near the 0.55 m/s walking speed); a handshake
/// measures 0 mm/s.
#[test]
fn linked_arms_feet_slide_less_than_the_threshold() {
    const MAX_MM_S: f64 = 60.0;
    for v in 0..2 {
        let s = skate_mm_s("linked_arms", v);
        println!("linked_arms variant {v}: planted-foot skate {s:.0} mm/s");
        assert!(s < MAX_MM_S, "variant {v}: {s:.0} mm/s");
    }
    // A standing clip's planted feet hardly move: the metric separates the two.
    let still = skate_mm_s("handshake", 0);
    println!("handshake: planted-foot skate {still:.0} mm/s");
    assert!(still < 50.0, "{still}");
}

/// The feet really walk: each foot of each walker travels forward with the pelvis (within
/// a stride) and is lifted clear of the floor (> 4 cm) in at least two separate swings.
#[test]
fn linked_arms_feet_step_forward_alternately() {
    let (_, people) = posed_joints("linked_arms", 0, 4.0);
    for (i, joints) in people.iter().enumerate() {
        let n = joints.len() - 1;
        let pelvis = joints[n][0].x - joints[0][0].x;
        assert!(pelvis > 1.0, "person {i}: pelvis moved {pelvis} m");
        let mut first_swing = [usize::MAX; 2];
        for (k, foot) in [10usize, 11].into_iter().enumerate() {
            let moved = joints[n][foot].x - joints[0][foot].x;
            assert!(
                (moved - pelvis).abs() < 0.7,
                "person {i} foot {foot}: moved {moved} m, pelvis {pelvis} m"
            );
            let floor = joints
                .iter()
                .map(|j| j[foot].z)
                .fold(f64::INFINITY, f64::min);
            let up: Vec<bool> = joints.iter().map(|j| j[foot].z - floor > 0.04).collect();
            let swings = up.windows(2).filter(|w| !w[0] && w[1]).count();
            assert!(swings >= 2, "person {i} foot {foot}: {swings} swings");
            first_swing[k] = up.iter().position(|&u| u).unwrap();
        }
        // The feet alternate: both feet are never lifted together.
        let lo = |f: usize| joints.iter().map(|x| x[f].z).fold(f64::INFINITY, f64::min);
        let (lo10, lo11) = (lo(10), lo(11));
        let both = joints
            .iter()
            .filter(|j| j[10].z - lo10 > 0.04 && j[11].z - lo11 > 0.04)
            .count();
        assert_eq!(both, 0, "person {i}: both feet in the air in {both} frames");
        assert_ne!(first_swing[0], first_swing[1]);
    }
}
