//! Camera projection against hand-computed pixels, ray/projection round trips, framing.

use approx::assert_relative_eq;
use interplay_render::{Camera, RenderError, enclosing_sphere};
use nalgebra::{Point3, Vector3};

fn side_camera() -> Camera {
    // Looks along +y from 5 m away; right = +x, up = +z.
    Camera::look_at(
        Point3::new(0.0, -5.0, 1.0),
        Point3::new(0.0, 0.0, 1.0),
        90.0,
    )
    .expect("camera")
}

#[test]
fn projects_known_points_to_hand_computed_pixels() {
    let cam = side_camera();
    // 200×100, fov_y 90°: f = 50 / tan(45°) = 50 px; principal point (100, 50).
    assert_relative_eq!(cam.focal_px(100), 50.0, epsilon = 1e-12);
    let (x, y, d) = cam
        .project(&Point3::new(1.0, 0.0, 1.0), 200, 100)
        .expect("in front");
    assert_relative_eq!(x, 110.0, epsilon = 1e-9);
    assert_relative_eq!(y, 50.0, epsilon = 1e-9);
    assert_relative_eq!(d, 5.0, epsilon = 1e-12);
    // 1 m up at depth 2.5 m: 20 px above the centre.
    let (x, y, d) = cam
        .project(&Point3::new(0.0, -2.5, 2.0), 200, 100)
        .expect("in front");
    assert_relative_eq!(x, 100.0, epsilon = 1e-9);
    assert_relative_eq!(y, 30.0, epsilon = 1e-9);
    assert_relative_eq!(d, 2.5, epsilon = 1e-12);
    assert!(
        cam.project(&Point3::new(0.0, -6.0, 1.0), 200, 100)
            .is_none()
    );
    let (fwd, right, up) = cam.basis();
    assert_relative_eq!(fwd, Vector3::y(), epsilon = 1e-12);
    assert_relative_eq!(right, Vector3::x(), epsilon = 1e-12);
    assert_relative_eq!(up, Vector3::z(), epsilon = 1e-12);
}

#[test]
fn ray_directions_project_back_to_their_pixel() {
    let cam = Camera::look_at(
        Point3::new(3.0, -2.0, 2.5),
        Point3::new(0.2, 0.1, 0.9),
        50.0,
    )
    .expect("camera");
    for &(px, py) in &[(0.5, 0.5), (319.5, 239.5), (10.25, 200.75), (160.0, 120.0)] {
        let dir = cam.ray_dir(px, py, 320, 240);
        let p = cam.eye() + dir * 3.7;
        let (x, y, depth) = cam.project(&p, 320, 240).expect("in front");
        assert_relative_eq!(x, px, epsilon = 1e-9);
        assert_relative_eq!(y, py, epsilon = 1e-9);
        // The direction is scaled to unit view depth.
        assert_relative_eq!(depth, 3.7, epsilon = 1e-9);
    }
}

#[test]
fn orbit_places_the_eye_by_azimuth_and_elevation() {
    let target = Point3::new(1.0, 2.0, 0.5);
    let cam = Camera::orbit(target, 4.0, 0.0, 0.0, 45.0).expect("camera");
    assert_relative_eq!(cam.eye(), Point3::new(5.0, 2.0, 0.5), epsilon = 1e-12);
    let cam = Camera::orbit(target, 4.0, -90.0, 30.0, 45.0).expect("camera");
    let expect = Point3::new(1.0, 2.0 - 4.0 * 30f64.to_radians().cos(), 0.5 + 2.0);
    assert_relative_eq!(cam.eye(), expect, epsilon = 1e-12);
    assert_relative_eq!(cam.target(), target);
    // Straight down: the image up falls back to world y and the basis stays orthonormal.
    let cam = Camera::orbit(target, 4.0, 0.0, 90.0, 45.0).expect("camera");
    let (f, r, u) = cam.basis();
    assert_relative_eq!(f, -Vector3::z(), epsilon = 1e-12);
    assert_relative_eq!(r.dot(&u), 0.0, epsilon = 1e-12);
    assert_relative_eq!(r.norm(), 1.0, epsilon = 1e-12);
}

#[test]
fn fit_keeps_every_sphere_inside_the_image() {
    let spheres = [
        (Point3::new(-0.5, 0.0, 1.0), 0.6),
        (Point3::new(0.5, 0.0, 1.0), 0.6),
        (Point3::new(0.0, 0.3, 0.1), 0.1),
    ];
    for (w, h) in [(320u32, 240u32), (100, 300)] {
        for az in [-90.0, -30.0, 45.0, 180.0] {
            let aspect = f64::from(w) / f64::from(h);
            let cam = Camera::fit_spheres(&spheres, az, 20.0, 45.0, aspect, 1.0).expect("fit");
            let (fwd, right, up) = cam.basis();
            for (c, r) in &spheres {
                // The sphere's extreme points in the image plane directions stay inside.
                for dir in [right, -right, up, -up] {
                    let v = c - cam.eye();
                    let depth = v.dot(&fwd);
                    assert!(depth > *r, "sphere in front");
                    let p = c + dir * *r;
                    let (x, y, _) = cam.project(&p, w, h).expect("in front");
                    assert!((-0.5..=f64::from(w) + 0.5).contains(&x), "x {x} at az {az}");
                    assert!((-0.5..=f64::from(h) + 0.5).contains(&y), "y {y} at az {az}");
                }
            }
        }
    }
    let (c, r) = enclosing_sphere(&spheres).expect("sphere");
    for (s, sr) in &spheres {
        assert!((s - c).norm() + sr <= r + 1e-12);
    }
}

#[test]
fn track_moves_eye_and_target_together() {
    let cam = side_camera();
    let moved = cam.track(Point3::new(2.0, 1.0, 1.0));
    assert_relative_eq!(moved.eye(), Point3::new(2.0, -4.0, 1.0), epsilon = 1e-12);
    assert_relative_eq!(moved.basis().0, cam.basis().0, epsilon = 1e-12);
}

#[test]
fn invalid_cameras_are_errors() {
    let p = Point3::new(0.0, 0.0, 1.0);
    for fov in [0.0, -10.0, 180.0, f64::NAN] {
        let err = Camera::look_at(Point3::origin(), p, fov).expect_err("bad fov");
        assert!(matches!(err, RenderError::InvalidCamera(_)), "{err}");
    }
    assert!(Camera::look_at(p, p, 45.0).is_err());
    assert!(Camera::look_at(Point3::new(f64::NAN, 0.0, 0.0), p, 45.0).is_err());
    assert!(Camera::fit_spheres(&[], 0.0, 0.0, 45.0, 1.0, 1.1).is_err());
    assert!(Camera::fit_spheres(&[(p, 1.0)], 0.0, 0.0, 45.0, 0.0, 1.1).is_err());
}
