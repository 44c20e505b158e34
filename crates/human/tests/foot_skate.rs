//! Foot skating of the built-in walking clips: how fast a planted foot slides.
//!
//! Metric: for each person and foot (SMPL joints 10/11), a frame is planted when the foot
//! joint is within 2 cm of its lowest height in the clip; skate is the mean horizontal speed
//! of planted feet between consecutive planted frames (mm/s). A real walker's planted foot
//! stays still (0 mm/s); the gait generator moves the pelvis at constant speed while the legs
//! swing, so planted feet slide.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use interplay_human::library::{CATEGORIES, generate};
use interplay_human::{BodyModel, BuiltinBody};

fn skate_mm_s(category: &str, variant: usize) -> f64 {
    let c = CATEGORIES.iter().position(|x| *x == category).unwrap();
    let clip = generate(5, c, variant, Some(3.0)).unwrap();
    let body = BuiltinBody::shared();
    let (mut sum, mut n) = (0.0, 0usize);
    for p in &clip.persons {
        let shaped = body.shaped(&p.betas);
        let joints: Vec<_> = p
            .frames
            .iter()
            .map(|f| body.pose(&shaped, f).joints)
            .collect();
        for foot in [10usize, 11] {
            let floor = joints
                .iter()
                .map(|j| j[foot].z)
                .fold(f64::INFINITY, f64::min);
            let planted = |t: usize| joints[t][foot].z - floor < 0.02;
            for t in 1..joints.len() {
                if planted(t) && planted(t - 1) {
                    let d = joints[t][foot] - joints[t - 1][foot];
                    sum += d.xy().norm() * clip.fps;
                    n += 1;
                }
            }
        }
    }
    assert!(n > 10, "{category}: too few planted frames ({n})");
    1e3 * sum / n as f64
}

/// Threshold: 600 mm/s. The current generator measures 449 and 490 mm/s on variants 0 and
/// 1, close to the 0.55 m/s walking speed, so the planted feet hardly hold. This only guards
/// against regressions until the gait plants its feet (docs/human.md); a handshake measures
/// 0 mm/s.
#[test]
fn linked_arms_feet_slide_less_than_the_threshold() {
    const MAX_MM_S: f64 = 600.0;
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
