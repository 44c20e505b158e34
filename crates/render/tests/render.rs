//! Rendered images: silhouette areas, projection, depth order, shading, shadows, ghosts,
//! the H1 pair, buffer reuse and input errors.

use std::f64::consts::{FRAC_PI_2, PI};

use interplay_render::{
    Body, Camera, Frame, RenderError, RenderOptions, Renderer, RobotLook, Scene, Shape, palette,
};
use interplay_robot::Robot;
use nalgebra::{Isometry3, Point3, Vector3};

const W: u32 = 320;
const H: u32 = 240;

fn at(x: f64, y: f64, z: f64) -> Isometry3<f64> {
    Isometry3::translation(x, y, z)
}

fn sphere(r: f64) -> Shape {
    Shape::Sphere { radius: r }
}

fn sky_scene(bodies: Vec<Body>) -> Scene {
    Scene {
        bodies,
        ground: None,
        ..Scene::new()
    }
}

/// Looks along +y at (0, 0, 1) from 5 m away, fov_y 40°.
fn front_camera() -> Camera {
    Camera::look_at(
        Point3::new(0.0, -5.0, 1.0),
        Point3::new(0.0, 0.0, 1.0),
        40.0,
    )
    .expect("camera")
}

fn render(scene: &Scene, camera: &Camera) -> (Renderer, Frame) {
    let mut renderer = Renderer::default();
    let frame = renderer.render_new(scene, camera, W, H).expect("render");
    (renderer, frame)
}

fn pixels_of(renderer: &Renderer, body: usize) -> Vec<(u32, u32)> {
    (0..H)
        .flat_map(|y| (0..W).map(move |x| (x, y)))
        .filter(|&(x, y)| renderer.body_at(x, y) == Some(body))
        .collect()
}

#[test]
fn sphere_silhouette_area_matches_its_projected_disc() {
    let camera = front_camera();
    for r in [0.2, 0.5, 1.0] {
        let scene = sky_scene(vec![Body::solid(
            sphere(r),
            at(0.0, 0.0, 1.0),
            [200, 50, 50],
        )]);
        let (renderer, _) = render(&scene, &camera);
        // The silhouette of a sphere at distance D on the optical axis is a disc of radius
        // f * tan(asin(r / D)) = f r / sqrt(D² - r²) pixels.
        let f = camera.focal_px(H);
        let rho = f * r / (25.0 - r * r).sqrt();
        let expected = PI * rho * rho;
        let got = pixels_of(&renderer, 0).len() as f64;
        let rel = (got - expected).abs() / expected;
        assert!(
            rel < 0.02,
            "r = {r}: {got} px vs π ρ² = {expected:.1} ({rel:.4})"
        );
    }
}

#[test]
fn a_small_sphere_lands_on_its_projected_pixel() {
    let camera = Camera::look_at(
        Point3::new(2.0, -4.0, 2.0),
        Point3::new(0.0, 0.0, 0.8),
        50.0,
    )
    .expect("camera");
    for p in [
        Point3::new(0.0, 0.0, 0.8),
        Point3::new(0.7, 0.3, 1.4),
        Point3::new(-0.9, -0.2, 0.2),
    ] {
        let scene = sky_scene(vec![Body::solid(sphere(0.03), at(p.x, p.y, p.z), [255; 3])]);
        let (renderer, _) = render(&scene, &camera);
        let px = pixels_of(&renderer, 0);
        assert!(px.len() > 5, "sphere at {p:?} covers {} px", px.len());
        let n = px.len() as f64;
        let cx = px.iter().map(|&(x, _)| f64::from(x) + 0.5).sum::<f64>() / n;
        let cy = px.iter().map(|&(_, y)| f64::from(y) + 0.5).sum::<f64>() / n;
        let (ex, ey, depth) = camera.project(&p, W, H).expect("in front");
        assert!(
            (cx - ex).abs() < 0.5 && (cy - ey).abs() < 0.5,
            "{cx},{cy} vs {ex},{ey}"
        );
        let (x, y) = (ex as u32, ey as u32);
        let d = f64::from(renderer.depth_at(x, y).expect("depth"));
        assert!((d - (depth - 0.03)).abs() < 0.02, "depth {d} vs {depth}");
    }
}

#[test]
fn a_near_box_occludes_a_far_sphere_in_either_order() {
    let camera = front_camera();
    let cube = Shape::Box {
        half_extents: Vector3::new(0.2, 0.2, 0.2),
    };
    let near = Body::solid(cube, at(0.0, -2.0, 1.0), [0, 200, 0]);
    let far = Body::solid(sphere(0.8), at(0.0, 2.0, 1.0), [200, 0, 0]);
    for (bodies, box_index) in [(vec![near.clone(), far.clone()], 0), (vec![far, near], 1)] {
        let (renderer, frame) = render(&sky_scene(bodies), &camera);
        let (cx, cy) = (W / 2, H / 2);
        assert_eq!(renderer.body_at(cx, cy), Some(box_index));
        // The box's front face is at y = -2.2: depth 2.8 from the eye at y = -5.
        let d = renderer.depth_at(cx, cy).expect("depth");
        assert!((d - 2.8).abs() < 1e-4, "depth {d}");
        let [r, g, _] = frame.pixel(cx, cy).expect("pixel");
        assert!(g > 50 && r == 0, "green box in front, got {r},{g}");
        // The sphere still shows around the box.
        let sphere_px = pixels_of(&renderer, 1 - box_index).len();
        assert!(sphere_px > 1000, "{sphere_px}");
    }
}

#[test]
fn the_ground_hides_what_is_below_it_and_bodies_hide_the_ground() {
    let camera = Camera::look_at(Point3::new(0.0, -4.0, 2.0), Point3::origin(), 45.0).expect("cam");
    let buried = Body::solid(sphere(0.3), at(0.0, 0.0, -0.5), [255, 0, 0]);
    let standing = Body::solid(sphere(0.3), at(0.0, 0.0, 0.3), [255, 0, 0]);
    let scene = Scene {
        bodies: vec![buried],
        ..Scene::new()
    };
    let (renderer, _) = render(&scene, &camera);
    assert!(pixels_of(&renderer, 0).is_empty());
    let scene = Scene {
        bodies: vec![standing],
        ..Scene::new()
    };
    let (renderer, _) = render(&scene, &camera);
    assert!(pixels_of(&renderer, 0).len() > 500);
}

/// Independent shading model: the pixel's ray hits the sphere (f64 quadratic), and the
/// colour is `c · (ambient + diffuse · max(0, n · to_light))` with the fill term off.
fn expected_lambert(
    camera: &Camera,
    x: u32,
    y: u32,
    r: f64,
    c: f64,
    to_light: Vector3<f64>,
) -> f64 {
    let d = camera.ray_dir(f64::from(x) + 0.5, f64::from(y) + 0.5, W, H);
    let o = camera.eye() - Point3::new(0.0, 0.0, 1.0);
    let (a, b, cc) = (d.dot(&d), o.dot(&d), o.dot(&o) - r * r);
    let t = (-b - (b * b - a * cc).sqrt()) / a;
    let n = (o + d * t) / r;
    c * (0.28 + 0.62 * n.dot(&to_light).max(0.0))
}

#[test]
fn lambert_shading_lights_the_side_facing_the_light() {
    let camera = front_camera();
    let mut scene = sky_scene(vec![Body::solid(sphere(0.6), at(0.0, 0.0, 1.0), [200; 3])]);
    // Light travelling towards +x: the sphere's -x side (image left) is lit.
    scene.light.direction = Vector3::new(1.0, 0.0, 0.0);
    scene.light.fill = 0.0;
    let (_, frame) = render(&scene, &camera);
    for (x, y) in [(134, 120), (186, 120), (160, 120), (150, 100), (140, 140)] {
        let got = f64::from(frame.pixel(x, y).expect("pixel")[0]);
        let expect = expected_lambert(&camera, x, y, 0.6, 200.0, -Vector3::x());
        assert!(
            (got - expect).abs() <= 1.0,
            "pixel ({x}, {y}): {got} vs {expect:.2}"
        );
    }
    // The lit side is brighter than the side facing away (ambient only: 0.28 · 200 = 56).
    assert!(frame.pixel(134, 120).expect("px")[0] > 120);
    assert_eq!(frame.pixel(186, 120).expect("px")[0], 56);
}

#[test]
fn bodies_cast_shadows_on_the_ground() {
    let camera = Camera::look_at(Point3::new(0.0, -4.0, 2.0), Point3::origin(), 45.0).expect("cam");
    let mut scene = Scene {
        bodies: vec![Body::solid(sphere(0.3), at(0.0, 0.0, 1.0), [255, 0, 0])],
        ..Scene::new()
    };
    scene.light.direction = -Vector3::z();
    let (_, lit_frame) = render(&scene, &camera);
    if let Some(g) = scene.ground.as_mut() {
        g.shadows = false;
    }
    let (_, plain) = render(&scene, &camera);
    // The ground point under the sphere: darker by the shadow factor with shadows on.
    let (x, y, _) = camera.project(&Point3::origin(), W, H).expect("in front");
    let (x, y) = (x as u32, y as u32);
    let dark = lit_frame.pixel(x, y).expect("pixel");
    let bright = plain.pixel(x, y).expect("pixel");
    for c in 0..3 {
        let expect = f32::from(bright[c]) * scene.light.shadow;
        assert!(
            (f32::from(dark[c]) - expect).abs() <= 1.5,
            "{dark:?} vs {bright:?}"
        );
    }
    // Far from the sphere nothing changes.
    let (x, y, _) = camera
        .project(&Point3::new(1.5, 0.0, 0.0), W, H)
        .expect("front");
    assert_eq!(
        lit_frame.pixel(x as u32, y as u32),
        plain.pixel(x as u32, y as u32)
    );
}

#[test]
fn ghosts_blend_in_front_and_vanish_behind() {
    let camera = front_camera();
    let solid = Body::solid(sphere(0.5), at(0.0, 0.0, 1.0), [0, 0, 200]);
    let ghost = |y: f64| Body {
        alpha: 0.5,
        ..Body::solid(sphere(0.2), at(0.0, y, 1.0), [250, 250, 250])
    };
    let (_, base) = render(&sky_scene(vec![solid.clone()]), &camera);
    let (renderer, front) = render(&sky_scene(vec![solid.clone(), ghost(-1.0)]), &camera);
    let (cx, cy) = (W / 2, H / 2);
    // The ghost does not occlude: the solid is still the body seen there.
    assert_eq!(renderer.body_at(cx, cy), Some(0));
    let (b, f) = (
        base.pixel(cx, cy).expect("px"),
        front.pixel(cx, cy).expect("px"),
    );
    assert!(f[0] > b[0] + 60, "ghost brightens red: {b:?} -> {f:?}");
    assert!(f[2] < b[2] + 60, "blend, not replace: {b:?} -> {f:?}");
    let (_, behind) = render(&sky_scene(vec![solid, ghost(1.0)]), &camera);
    assert_eq!(behind.pixel(cx, cy), base.pixel(cx, cy));
}

fn h1_pair() -> (Scene, [std::ops::Range<usize>; 2]) {
    let robot = Robot::h1();
    let mut scene = Scene::new();
    let z = robot.config.spawn_height;
    let mut ranges = Vec::new();
    for (x, yaw, color) in [(-0.5, 0.0, palette::ROBOT_0), (0.5, PI, palette::ROBOT_1)] {
        let root = Isometry3::new(Vector3::new(x, 0.0, z), Vector3::z() * yaw);
        let poses = robot.model.fk(&root, robot.default_q()).expect("fk");
        let look = RobotLook::solid(color);
        ranges.push(scene.add_robot(&robot.model, &poses, &look).expect("add"));
    }
    let [a, b]: [_; 2] = ranges.try_into().expect("two robots");
    (scene, [a, b])
}

#[test]
fn the_h1_pair_shows_one_robot_in_each_half() {
    let (scene, [r0, r1]) = h1_pair();
    assert_eq!(r0.len(), 32);
    assert_eq!(r1.len(), 32);
    let camera = Camera::fit_spheres(
        &scene.bounding_spheres(),
        -90.0,
        10.0,
        45.0,
        4.0 / 3.0,
        1.05,
    )
    .expect("camera");
    let (renderer, frame) = render(&scene, &camera);
    let mut counts = [[0usize; 2]; 2]; // [robot][half]
    let mut tinted = [[0usize; 2]; 2]; // [blue, orange][half]
    for y in 0..H {
        for x in 0..W {
            let half = usize::from(x >= W / 2);
            if let Some(b) = renderer.body_at(x, y) {
                counts[usize::from(r1.contains(&b))][half] += 1;
            }
            let [r, _, b] = frame.pixel(x, y).expect("pixel").map(i32::from);
            tinted[0][half] += usize::from(b > r + 60);
            tinted[1][half] += usize::from(r > b + 60);
        }
    }
    assert!(
        counts[0][0] > 1500 && counts[0][1] == 0,
        "robot 0: {:?}",
        counts[0]
    );
    assert!(
        counts[1][1] > 1500 && counts[1][0] == 0,
        "robot 1: {:?}",
        counts[1]
    );
    assert!(
        tinted[0][0] > 1500 && tinted[0][1] < 50,
        "blue pixels {:?}",
        tinted[0]
    );
    assert!(
        tinted[1][1] > 1500 && tinted[1][0] < 50,
        "orange pixels {:?}",
        tinted[1]
    );
}

#[test]
fn highlights_recolour_links_and_bad_inputs_are_errors() {
    let robot = Robot::h1();
    let root = Isometry3::translation(0.0, 0.0, 1.0);
    let poses = robot.model.fk(&root, robot.default_q()).expect("fk");
    let hand = robot.model.link_index("left_elbow_link").expect("link");
    let look = RobotLook::solid(palette::ROBOT_0).with_highlight(hand, palette::CONTACT);
    let mut scene = Scene::new();
    scene.add_robot(&robot.model, &poses, &look).expect("add");
    let highlighted = scene
        .bodies
        .iter()
        .filter(|b| b.color == palette::CONTACT)
        .count();
    assert_eq!(highlighted, robot.model.links[hand].collisions.len());
    assert!(highlighted > 0);

    let err = scene
        .add_robot(&robot.model, &poses[1..], &look)
        .expect_err("short poses");
    assert!(
        matches!(
            err,
            RenderError::LinkPoseCount {
                expected: 20,
                got: 19,
                ..
            }
        ),
        "{err}"
    );
    let bad = RobotLook::solid(palette::ROBOT_0).with_highlight(99, palette::CONTACT);
    let err = scene
        .add_robot(&robot.model, &poses, &bad)
        .expect_err("bad link");
    assert!(
        matches!(err, RenderError::HighlightLink { link: 99, .. }),
        "{err}"
    );

    let mut broken = sky_scene(vec![Body::solid(
        sphere(0.1),
        at(f64::NAN, 0.0, 0.0),
        [1; 3],
    )]);
    let err = Renderer::default()
        .render_new(&broken, &front_camera(), 8, 8)
        .expect_err("NaN pose");
    assert!(
        matches!(
            err,
            RenderError::NonFiniteBody {
                index: 0,
                what: "pose"
            }
        ),
        "{err}"
    );
    broken.bodies[0] = Body::solid(sphere(-1.0), at(0.0, 0.0, 0.0), [1; 3]);
    assert!(
        Renderer::default()
            .render_new(&broken, &front_camera(), 8, 8)
            .is_err()
    );
    let mut frame = Frame {
        width: 4,
        height: 4,
        rgb: vec![0; 5],
    };
    let err = Renderer::default()
        .render(&broken, &front_camera(), &mut frame)
        .expect_err("short buffer");
    assert!(matches!(err, RenderError::InvalidFrame(_)), "{err}");
    assert!(Frame::new(0, 10).is_err());
}

#[test]
fn renderer_reuse_and_supersampling_are_consistent() {
    let (scene, _) = h1_pair();
    let camera = Camera::fit_spheres(
        &scene.bounding_spheres(),
        -60.0,
        15.0,
        45.0,
        4.0 / 3.0,
        1.05,
    )
    .expect("camera");
    let mut renderer = Renderer::default();
    let a = renderer.render_new(&scene, &camera, W, H).expect("a");
    let _ = renderer.render_new(&scene, &camera, 64, 48).expect("small");
    let b = renderer.render_new(&scene, &camera, W, H).expect("b");
    assert_eq!(a, b, "same scene, same pixels after rendering another size");
    // 2×2 supersampling changes edges only: most pixels are within a few levels.
    let mut ssaa = Renderer::new(RenderOptions { supersample: 2 });
    let c = ssaa.render_new(&scene, &camera, W, H).expect("c");
    let close = a
        .rgb
        .chunks(3)
        .zip(c.rgb.chunks(3))
        .filter(|(p, q)| p.iter().zip(q.iter()).all(|(u, v)| u.abs_diff(*v) <= 12))
        .count();
    let total = (W * H) as usize;
    assert!(close > total * 9 / 10, "{close} of {total} pixels close");
    assert!(close < total, "supersampling changed some edge pixels");
}

#[test]
fn a_capsule_lying_across_the_view_covers_its_projected_outline() {
    // Capsule along world x (rotated 90° about y), r = 0.1, segment ±0.5, seen front-on at
    // 5 m: its outline is a stadium of half-length 0.5 f/5 and radius ≈ 0.1 f/5 pixels.
    // The expected count is the number of pixel centres inside that stadium (a thin shape,
    // so count centres rather than use the area).
    let camera = front_camera();
    let cap = Shape::Capsule {
        radius: 0.1,
        half_height: 0.5,
    };
    let pose = Isometry3::new(Vector3::new(0.0, 0.0, 1.0), Vector3::y() * FRAC_PI_2);
    let (renderer, _) = render(&sky_scene(vec![Body::solid(cap, pose, [9; 3])]), &camera);
    let scale = camera.focal_px(H) / 5.0;
    let (half_len, radius) = (0.5 * scale, 0.1 * scale / (1.0f64 - 0.01 / 25.0).sqrt());
    let inside = |x: u32, y: u32| {
        let (u, v) = (f64::from(x) + 0.5 - 160.0, f64::from(y) + 0.5 - 120.0);
        let du = (u.abs() - half_len).max(0.0);
        du.hypot(v) <= radius
    };
    let expected = (0..H)
        .flat_map(|y| (0..W).map(move |x| (x, y)))
        .filter(|&(x, y)| inside(x, y))
        .count() as f64;
    let got = pixels_of(&renderer, 0).len() as f64;
    assert!(
        (got - expected).abs() / expected < 0.02,
        "{got} vs {expected}"
    );
}

#[test]
fn min_z_is_the_lowest_surface_point_found_by_upward_rays() {
    use interplay_render::{Ray, Vec3, intersect_world};
    let pose = Isometry3::new(Vector3::new(0.1, -0.2, 1.0), Vector3::new(0.7, -0.4, 0.3));
    let shapes = [
        sphere(0.3),
        Shape::Capsule {
            radius: 0.1,
            half_height: 0.4,
        },
        Shape::Cylinder {
            radius: 0.2,
            half_height: 0.3,
        },
        Shape::Box {
            half_extents: Vector3::new(0.1, 0.25, 0.4),
        },
    ];
    for shape in shapes {
        let body = Body::solid(shape, pose, [0; 3]);
        // Coarse grid of upward rays, then a fine grid around the lowest hit.
        let (mut lowest, mut at_xy) = (f64::INFINITY, (0.0, 0.0));
        for (centre, step) in [((0.0, -0.2), 0.008), ((f64::NAN, f64::NAN), 0.0001)] {
            let centre = if centre.0.is_nan() { at_xy } else { centre };
            for i in -100..=100 {
                for j in -100..=100 {
                    let x = centre.0 + step * f64::from(i);
                    let y = centre.1 + step * f64::from(j);
                    let ray = Ray {
                        origin: Vec3::new(x as f32, y as f32, 0.0),
                        dir: Vec3::z(),
                    };
                    if let Some(h) = intersect_world(&shape, &pose, &ray, 0.0) {
                        let z = f64::from(h.t);
                        if z < lowest {
                            (lowest, at_xy) = (z, (x, y));
                        }
                    }
                }
            }
        }
        let z = body.min_z();
        // The grid finds a point at most a little above the true minimum.
        assert!(
            lowest >= z - 1e-5 && lowest - z < 3e-3,
            "{shape:?}: {lowest} vs {z}"
        );
    }
}
