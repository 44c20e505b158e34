//! Min and median frame times (one thread) of the two-H1 scene and its parts, robust to a
//! busy machine: `cargo run --release -p interplay-render --example frame_timing [out.png]`
//! (with a path, also writes the full scene at 640×480, 2×2 supersampled, for a look).

use std::time::Instant;

use interplay_render::{
    Camera, Frame, RenderOptions, Renderer, RobotLook, Scene, palette, write_png,
};
use interplay_robot::Robot;
use nalgebra::{Isometry3, Vector3};

fn pair_scene() -> Result<Scene, Box<dyn std::error::Error>> {
    let robot = Robot::h1();
    let mut scene = Scene::new();
    let z = robot.config.spawn_height;
    for (x, yaw, color) in [
        (-0.5, 0.0, palette::ROBOT_0),
        (0.5, std::f64::consts::PI, palette::ROBOT_1),
    ] {
        let root = Isometry3::new(Vector3::new(x, 0.0, z), Vector3::z() * yaw);
        let poses = robot.model.fk(&root, robot.default_q())?;
        scene.add_robot(&robot.model, &poses, &RobotLook::solid(color))?;
    }
    Ok(scene)
}

fn time_ms(
    renderer: &mut Renderer,
    scene: &Scene,
    camera: &Camera,
    frame: &mut Frame,
) -> (f64, f64) {
    let mut times: Vec<f64> = (0..200)
        .map(|_| {
            let start = Instant::now();
            let result = renderer.render(scene, camera, frame);
            let elapsed = start.elapsed().as_secs_f64() * 1e3;
            result.map(|()| elapsed).unwrap_or(f64::NAN)
        })
        .collect();
    times.sort_by(f64::total_cmp);
    (times[0], times[times.len() / 2])
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let full = pair_scene()?;
    let mut no_shadows = full.clone();
    if let Some(g) = no_shadows.ground.as_mut() {
        g.shadows = false;
    }
    let no_ground = Scene {
        ground: None,
        ..full.clone()
    };
    let ground_only = Scene {
        bodies: Vec::new(),
        ..full.clone()
    };
    let cases = [
        ("full", &full),
        ("no shadows", &no_shadows),
        ("bodies + sky", &no_ground),
        ("ground only", &ground_only),
    ];
    for (w, h) in [(320u32, 240u32), (640, 480)] {
        let aspect = f64::from(w) / f64::from(h);
        let camera =
            Camera::fit_spheres(&full.bounding_spheres(), -70.0, 15.0, 45.0, aspect, 1.05)?;
        let mut frame = Frame::new(w, h)?;
        for ss in [1, 2] {
            let mut renderer = Renderer::new(RenderOptions { supersample: ss });
            for (name, scene) in cases {
                let (min, median) = time_ms(&mut renderer, scene, &camera, &mut frame);
                println!("{w}x{h} ssaa{ss} {name:<13} min {min:6.2} ms  median {median:6.2} ms");
            }
        }
    }
    if let Some(out) = std::env::args().nth(1) {
        let camera =
            Camera::fit_spheres(&full.bounding_spheres(), -70.0, 15.0, 45.0, 4.0 / 3.0, 1.05)?;
        let mut renderer = Renderer::new(RenderOptions { supersample: 2 });
        write_png(&out, &renderer.render_new(&full, &camera, 640, 480)?)?;
        println!("wrote {out}");
    }
    Ok(())
}
