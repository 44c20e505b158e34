//! Frame-rendering throughput: two H1 robots (2 × 32 collision primitives) facing each other
//! 1 m apart, default pose, shadows on, at 320×240 and 640×480, one thread.

use criterion::{Criterion, criterion_group, criterion_main};
use interplay_render::{
    Camera, Frame, GifWriter, RenderOptions, Renderer, RobotLook, Scene, palette,
};
use interplay_robot::Robot;
use nalgebra::{Isometry3, Vector3};
use std::hint::black_box;

fn pair_scene() -> Scene {
    let robot = Robot::h1();
    let mut scene = Scene::new();
    let z = robot.config.spawn_height;
    let roots = [
        Isometry3::new(Vector3::new(-0.5, 0.0, z), Vector3::zeros()),
        Isometry3::new(
            Vector3::new(0.5, 0.0, z),
            Vector3::z() * std::f64::consts::PI,
        ),
    ];
    for (root, color) in roots.iter().zip([palette::ROBOT_0, palette::ROBOT_1]) {
        let poses = robot.model.fk(root, robot.default_q()).expect("fk");
        scene
            .add_robot(&robot.model, &poses, &RobotLook::solid(color))
            .expect("robot");
    }
    scene
}

fn bench_render(c: &mut Criterion) {
    let scene = pair_scene();
    for (w, h) in [(320u32, 240u32), (640, 480)] {
        let camera = Camera::fit_spheres(
            &scene.bounding_spheres(),
            -70.0,
            15.0,
            45.0,
            f64::from(w) / f64::from(h),
            1.05,
        )
        .expect("camera");
        let mut frame = Frame::new(w, h).expect("frame");
        let mut renderer = Renderer::default();
        c.bench_function(&format!("render_h1_pair_{w}x{h}"), |b| {
            b.iter(|| {
                renderer
                    .render(black_box(&scene), &camera, &mut frame)
                    .expect("render")
            })
        });
        let mut no_shadows = scene.clone();
        if let Some(g) = no_shadows.ground.as_mut() {
            g.shadows = false;
        }
        c.bench_function(&format!("render_h1_pair_{w}x{h}_no_shadows"), |b| {
            b.iter(|| {
                renderer
                    .render(black_box(&no_shadows), &camera, &mut frame)
                    .expect("render")
            })
        });
        let no_ground = Scene {
            ground: None,
            ..scene.clone()
        };
        c.bench_function(&format!("render_h1_pair_{w}x{h}_no_ground"), |b| {
            b.iter(|| {
                renderer
                    .render(black_box(&no_ground), &camera, &mut frame)
                    .expect("render")
            })
        });
        let mut ssaa = Renderer::new(RenderOptions { supersample: 2 });
        c.bench_function(&format!("render_h1_pair_{w}x{h}_ssaa2"), |b| {
            b.iter(|| {
                ssaa.render(black_box(&scene), &camera, &mut frame)
                    .expect("render")
            })
        });
    }
}

fn bench_gif(c: &mut Criterion) {
    let scene = pair_scene();
    let camera = Camera::fit_spheres(
        &scene.bounding_spheres(),
        -70.0,
        15.0,
        45.0,
        4.0 / 3.0,
        1.05,
    )
    .expect("camera");
    let frame = Renderer::default()
        .render_new(&scene, &camera, 320, 240)
        .expect("render");
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("bench.gif");
    let mut gif = GifWriter::create(&path, 320, 240, 25.0).expect("gif");
    c.bench_function("gif_push_320x240", |b| {
        b.iter(|| gif.push(black_box(&frame)).expect("push"))
    });
}

criterion_group!(benches, bench_render, bench_gif);
criterion_main!(benches);
