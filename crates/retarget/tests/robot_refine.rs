//! Harmanoid's planar refinement of robot 0: the analytic gradient of its loss against central
//! finite differences, on the robots' collision shapes and on all-sphere shapes.

use interplay_human::library;
use interplay_retarget::robot_refine::{RefineParams, Refinement};
use interplay_retarget::{Method, PreparedClip, RetargetContext, RetargetParams, retargeter};
use interplay_robot::RobotMotion;
use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// The H1 context, a 1-s library clip prepared, and its single-PHC motions.
fn phc_pair() -> (RetargetContext, PreparedClip, [RobotMotion; 2]) {
    let ctx = RetargetContext::h1_builtin();
    let params = RetargetParams::quick();
    let clip = library::generate(library::DEFAULT_SEED, 0, 0, Some(1.0)).expect("clip");
    let prepared = PreparedClip::new(&ctx, clip, params.contact_eps).expect("prepare");
    let r = retargeter(Method::PHC, &params)
        .expect("registered")
        .retarget_pair(&ctx, &prepared)
        .expect("phc");
    (ctx, prepared, r.motions)
}

#[test]
fn gradient_agrees_with_finite_differences() {
    let (ctx, prepared, motions) = phc_pair();
    let problem =
        Refinement::new(&ctx, &prepared, &motions, &RefineParams::default()).expect("problem");
    // parry's shape-pair distances are f32 and only approximately differentiable (its
    // capsule–capsule closest points were seen to change faster than the 1-Lipschitz
    // bound allows), so the analytic gradient is checked for direction and magnitude
    // rather than to many digits.
    for x in [[0.01, -0.02, 0.03], [-0.03, 0.01, -0.02], [0.0, 0.0, 0.0]] {
        let (_, g) = problem.loss_grad(&x);
        let h = 1e-3;
        let fd: Vec<f64> = (0..3)
            .map(|i| {
                let (mut xp, mut xm) = (x, x);
                xp[i] += h;
                xm[i] -= h;
                (problem.loss_grad(&xp).0 - problem.loss_grad(&xm).0) / (2.0 * h)
            })
            .collect();
        let (a, b) = (V3::from(g), V3::from_column_slice(&fd));
        let cos = a.dot(&b) / (a.norm() * b.norm()).max(1e-300);
        assert!(cos > 0.9, "x {x:?}: analytic {a:?} vs fd {b:?} (cos {cos})");
        assert!(
            (a.norm() / b.norm() - 1.0).abs() < 0.5,
            "x {x:?}: {a:?} vs {b:?}"
        );
    }
}

/// Where every distance is smooth (all shapes spheres: sphere–sphere distance is the
/// centre distance minus the radii, differentiable away from coincident centres) and no
/// term switches on or off within ±h, the analytic gradient matches central finite
/// differences to 1 %, per component.
#[test]
fn gradient_matches_finite_differences_on_smooth_distances() {
    let (ctx, prepared, motions) = phc_pair();
    let ctx = ctx
        .with_collision_shapes(|s| s.with_shape(interplay_robot::Shape::Sphere { radius: 0.06 }));
    let problem =
        Refinement::new(&ctx, &prepared, &motions, &RefineParams::default()).expect("problem");
    let mut checked = 0;
    for x in [[0.01, -0.02, 0.03], [-0.03, 0.01, -0.02], [0.02, 0.02, 0.0]] {
        let (l, g) = problem.loss_grad(&x);
        assert!(l > 0.0);
        let h = 1e-4;
        for i in 0..3 {
            let (mut xp, mut xm) = (x, x);
            xp[i] += h;
            xm[i] -= h;
            let fd = (problem.loss_grad(&xp).0 - problem.loss_grad(&xm).0) / (2.0 * h);
            assert!(
                (fd - g[i]).abs() <= 1e-2 * fd.abs().max(1e-3),
                "x {x:?} component {i}: analytic {} vs fd {fd}",
                g[i]
            );
            checked += usize::from(fd.abs() > 1e-3);
        }
    }
    assert!(checked >= 6, "too few informative components: {checked}");
}
