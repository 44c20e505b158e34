//! Ray–primitive intersections against hand-computed hits, and against sphere tracing of the
//! primitives' signed distance functions (an independent method) on random rays.

use approx::assert_relative_eq;
use interplay_render::{Hit, Primitive, Ray, Shape, Vec3, intersect_world};
use nalgebra::{Isometry3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn ray(o: [f32; 3], d: [f32; 3]) -> Ray {
    Ray {
        origin: Vec3::from(o),
        dir: Vec3::from(d),
    }
}

fn hit(p: Primitive, r: Ray) -> Hit {
    p.intersect(&r, 0.0)
        .unwrap_or_else(|| panic!("expected a hit of {p:?} by {r:?}"))
}

fn assert_hit(h: Hit, t: f32, n: [f32; 3]) {
    assert_relative_eq!(h.t, t, epsilon = 1e-5);
    assert_relative_eq!(h.normal, Vec3::from(n), epsilon = 1e-5);
}

const SPHERE: Primitive = Primitive::Sphere { r: 1.0 };
const CAPSULE: Primitive = Primitive::Capsule { r: 0.5, h: 1.0 };
const CYLINDER: Primitive = Primitive::Cylinder { r: 0.5, h: 1.0 };

fn boxed() -> Primitive {
    Primitive::Box {
        he: Vec3::new(1.0, 2.0, 3.0),
    }
}

#[test]
fn sphere_hits_and_misses() {
    assert_hit(
        hit(SPHERE, ray([0., 0., -5.], [0., 0., 1.])),
        4.0,
        [0., 0., -1.],
    );
    // t is in multiples of a non-unit direction.
    assert_hit(
        hit(SPHERE, ray([0., 0., -5.], [0., 0., 2.])),
        2.0,
        [0., 0., -1.],
    );
    // Off-centre: enters at z = -sqrt(1 - 0.36) = -0.8.
    assert_hit(
        hit(SPHERE, ray([0.6, 0., -5.], [0., 0., 1.])),
        4.2,
        [0.6, 0., -0.8],
    );
    // Grazing: the tangent ray touches at (1, 0, 0).
    assert_hit(
        hit(SPHERE, ray([1., 0., -5.], [0., 0., 1.])),
        5.0,
        [1., 0., 0.],
    );
    assert!(
        SPHERE
            .intersect(&ray([1.001, 0., -5.], [0., 0., 1.]), 0.0)
            .is_none()
    );
    assert!(
        SPHERE
            .intersect(&ray([0.999, 0., -5.], [0., 0., 1.]), 0.0)
            .is_some()
    );
    // Pointing away, starting inside, or hit before t_min: no hit.
    assert!(
        SPHERE
            .intersect(&ray([0., 0., -5.], [0., 0., -1.]), 0.0)
            .is_none()
    );
    assert!(
        SPHERE
            .intersect(&ray([0., 0., 0.], [0., 0., 1.]), 0.0)
            .is_none()
    );
    assert!(
        SPHERE
            .intersect(&ray([0., 0., -5.], [0., 0., 1.]), 4.5)
            .is_none()
    );
}

#[test]
fn capsule_side_caps_and_misses() {
    assert_hit(
        hit(CAPSULE, ray([-5., 0., 0.], [1., 0., 0.])),
        4.5,
        [-1., 0., 0.],
    );
    // Above the segment's end: the top sphere (centre z = 1) at x = -sqrt(0.25 - 0.09) = -0.4.
    assert_hit(
        hit(CAPSULE, ray([-5., 0., 1.3], [1., 0., 0.])),
        4.6,
        [-0.8, 0., 0.6],
    );
    assert_hit(
        hit(CAPSULE, ray([0., 0., 5.], [0., 0., -1.])),
        3.5,
        [0., 0., 1.],
    );
    assert_hit(
        hit(CAPSULE, ray([0., 0., -5.], [0., 0., 1.])),
        3.5,
        [0., 0., -1.],
    );
    // Near the rim: the cap is round, z = 1 + sqrt(0.25 - 0.2025).
    let z = 1.0 + (0.25f32 - 0.2025).sqrt();
    assert_hit(
        hit(CAPSULE, ray([0.45, 0., 5.], [0., 0., -1.])),
        5.0 - z,
        [0.9, 0., (z - 1.0) / 0.5],
    );
    assert!(
        CAPSULE
            .intersect(&ray([-5., 0., 1.51], [1., 0., 0.]), 0.0)
            .is_none()
    );
    assert!(
        CAPSULE
            .intersect(&ray([-5., 0.51, 0.], [1., 0., 0.]), 0.0)
            .is_none()
    );
    assert!(
        CAPSULE
            .intersect(&ray([0., 0., 0.], [1., 0., 0.]), 0.0)
            .is_none()
    );
}

#[test]
fn cylinder_side_flat_caps_and_misses() {
    assert_hit(
        hit(CYLINDER, ray([0., 0., 5.], [0., 0., -1.])),
        4.0,
        [0., 0., 1.],
    );
    assert_hit(
        hit(CYLINDER, ray([0.3, 0., -5.], [0., 0., 1.])),
        4.0,
        [0., 0., -1.],
    );
    assert_hit(
        hit(CYLINDER, ray([-5., 0., 0.5], [1., 0., 0.])),
        4.5,
        [-1., 0., 0.],
    );
    // Unlike the capsule, the cap is flat out to the rim.
    assert_hit(
        hit(CYLINDER, ray([0.45, 0., 5.], [0., 0., -1.])),
        4.0,
        [0., 0., 1.],
    );
    // Oblique: the side root lies above the top (z = 1.5), the cap is hit at t = 2, x = 0.
    assert_hit(
        hit(CYLINDER, ray([-2., 0., 3.], [1., 0., -1.])),
        2.0,
        [0., 0., 1.],
    );
    assert!(
        CYLINDER
            .intersect(&ray([-5., 0., 1.2], [1., 0., 0.]), 0.0)
            .is_none()
    );
    assert!(
        CYLINDER
            .intersect(&ray([0.51, 0., 5.], [0., 0., -1.]), 0.0)
            .is_none()
    );
    assert!(
        CYLINDER
            .intersect(&ray([0., 0., 0.], [0., 0., 1.]), 0.0)
            .is_none()
    );
}

#[test]
fn box_faces_edges_and_misses() {
    assert_hit(
        hit(boxed(), ray([-5., 0., 0.], [1., 0., 0.])),
        4.0,
        [-1., 0., 0.],
    );
    assert_hit(
        hit(boxed(), ray([0., 0., 10.], [0., 0., -1.])),
        7.0,
        [0., 0., 1.],
    );
    assert_hit(
        hit(boxed(), ray([0.5, -10., 0.5], [0., 1., 0.])),
        8.0,
        [0., -1., 0.],
    );
    // Diagonal: the y slab is entered at t = 3, the x slab at t = 4: the hit is on x = -1.
    assert_hit(
        hit(boxed(), ray([-5., -5., 0.], [1., 1., 0.])),
        4.0,
        [-1., 0., 0.],
    );
    assert!(
        boxed()
            .intersect(&ray([-5., 2.01, 0.], [1., 0., 0.]), 0.0)
            .is_none()
    );
    assert!(
        boxed()
            .intersect(&ray([-5., -5., 0.], [1., -1., 0.]), 0.0)
            .is_none()
    );
    assert!(
        boxed()
            .intersect(&ray([0., 0., 0.], [1., 0., 0.]), 0.0)
            .is_none()
    );
}

fn world_ray(o: [f32; 3], d: [f32; 3]) -> Ray {
    ray(o, d)
}

#[test]
fn rotated_and_translated_poses() {
    let cap = Shape::Capsule {
        radius: 0.5,
        half_height: 1.0,
    };
    // Rotated 90° about y: the capsule's axis lies along world x, so +x rays hit an end cap.
    let pose = Isometry3::new(Vector3::zeros(), Vector3::y() * std::f64::consts::FRAC_PI_2);
    let h = intersect_world(&cap, &pose, &world_ray([-5., 0., 0.], [1., 0., 0.]), 0.0);
    let h = h.expect("end cap");
    assert_hit(h, 3.5, [-1., 0., 0.]);
    // A box of half extents (1, 2, 3) turned 90° about z and moved to (10, 0, 0).
    let b = Shape::Box {
        half_extents: Vector3::new(1.0, 2.0, 3.0),
    };
    let pose = Isometry3::new(
        Vector3::new(10.0, 0.0, 0.0),
        Vector3::z() * std::f64::consts::FRAC_PI_2,
    );
    let h = intersect_world(&b, &pose, &world_ray([0., 0., 0.], [1., 0., 0.]), 0.0);
    assert_hit(h.expect("box face"), 8.0, [-1., 0., 0.]);
    let h = intersect_world(&b, &pose, &world_ray([10., -5., 0.], [0., 1., 0.]), 0.0);
    assert_hit(h.expect("box face"), 4.0, [0., -1., 0.]);
    // A unit cube turned 45° about z is hit on its vertical edge at x = -sqrt(2).
    let cube = Shape::Box {
        half_extents: Vector3::repeat(1.0),
    };
    let pose = Isometry3::new(Vector3::zeros(), Vector3::z() * std::f64::consts::FRAC_PI_4);
    let h = intersect_world(&cube, &pose, &world_ray([-5., 0., 0.], [1., 0., 0.]), 0.0);
    let h = h.expect("cube edge");
    assert_relative_eq!(h.t, 5.0 - 2f32.sqrt(), epsilon = 1e-5);
    assert_relative_eq!(h.normal.x, -std::f32::consts::FRAC_1_SQRT_2, epsilon = 1e-5);
    // A cylinder lying along world y (rotated -90° about x) shows its flat cap to -y rays.
    let cyl = Shape::Cylinder {
        radius: 0.5,
        half_height: 1.0,
    };
    let pose = Isometry3::new(
        Vector3::new(0.0, 0.0, 2.0),
        Vector3::x() * -std::f64::consts::FRAC_PI_2,
    );
    let h = intersect_world(&cyl, &pose, &world_ray([0.2, 5., 2.], [0., -1., 0.]), 0.0);
    assert_hit(h.expect("cylinder cap"), 4.0, [0., 1., 0.]);
}

/// Signed distance of `p` to a primitive.
fn sdf(prim: Primitive, p: Vec3) -> f32 {
    match prim {
        Primitive::Sphere { r } => p.norm() - r,
        Primitive::Capsule { r, h } => {
            let z = p.z.clamp(-h, h);
            (p - Vec3::new(0.0, 0.0, z)).norm() - r
        }
        Primitive::Cylinder { r, h } => {
            let d = (p.x.hypot(p.y) - r, p.z.abs() - h);
            d.0.max(d.1).min(0.0) + d.0.max(0.0).hypot(d.1.max(0.0))
        }
        Primitive::Box { he } => {
            let q = p.abs() - he;
            q.sup(&Vec3::zeros()).norm() + q.max().min(0.0)
        }
    }
}

/// First `t` where the SDF reaches 1e-5 along a unit ray, and the ray's closest approach.
fn sphere_trace(prim: Primitive, r: &Ray) -> (Option<f32>, f32) {
    let mut t = 0.0;
    let mut closest = f32::INFINITY;
    for _ in 0..10_000 {
        let d = sdf(prim, r.origin + r.dir * t);
        closest = closest.min(d);
        if d < 1e-5 {
            return (Some(t), closest);
        }
        t += d;
        if t > 40.0 {
            break;
        }
    }
    (None, closest)
}

#[test]
fn random_rays_agree_with_sphere_tracing() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let shapes = [
        Primitive::Sphere { r: 0.7 },
        Primitive::Capsule { r: 0.3, h: 0.8 },
        Primitive::Cylinder { r: 0.4, h: 0.6 },
        Primitive::Box {
            he: Vec3::new(0.3, 0.5, 0.9),
        },
    ];
    let mut unit = || {
        let v = Vec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        v.normalize()
    };
    for prim in shapes {
        let (mut hits, mut misses) = (0, 0);
        for _ in 0..2000 {
            let origin = unit() * 4.0;
            let aim = unit() * 0.9;
            let r = Ray {
                origin,
                dir: (aim - origin).normalize(),
            };
            let (traced, closest) = sphere_trace(prim, &r);
            match (prim.intersect(&r, 0.0), traced) {
                (Some(h), Some(t)) => {
                    hits += 1;
                    assert_relative_eq!(h.t, t, epsilon = 1e-3);
                    check_normal(prim, r.origin + r.dir * h.t, h.normal);
                }
                (None, None) => misses += 1,
                // Disagreement is only allowed for grazing rays.
                (a, b) => assert!(
                    closest.abs() < 1e-3,
                    "{prim:?}: analytic {a:?} vs traced {b:?} for {r:?}"
                ),
            }
        }
        assert!(
            hits > 200 && misses > 200,
            "{prim:?}: {hits} hits, {misses} misses"
        );
    }
}

/// The normal equals the SDF gradient (central differences) away from edges.
fn check_normal(prim: Primitive, p: Vec3, n: Vec3) {
    let e = 1e-3;
    let g = Vec3::new(
        sdf(prim, p + Vec3::x() * e) - sdf(prim, p - Vec3::x() * e),
        sdf(prim, p + Vec3::y() * e) - sdf(prim, p - Vec3::y() * e),
        sdf(prim, p + Vec3::z() * e) - sdf(prim, p - Vec3::z() * e),
    );
    if (g.norm() / (2.0 * e) - 1.0).abs() < 0.01 {
        assert!(
            (g.normalize() - n).norm() < 5e-3,
            "normal {n:?} vs gradient {g:?} at {p:?}"
        );
    }
}
