//! GIF encoding cost per 320×240 frame of the two-H1 scene: the per-frame NeuQuant palette
//! against the fixed scene palette (min and median over 60 frames, one thread, plus the file
//! sizes): `cargo run --release -p interplay-render --example gif_timing`.

use std::time::Instant;

use interplay_render::{Camera, GifPalette, GifWriter, Renderer, RobotLook, Scene, palette};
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
        let look = RobotLook::solid(color).with_highlight(10, palette::CONTACT);
        scene.add_robot(&robot.model, &poses, &look)?;
    }
    Ok(scene)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let scene = pair_scene()?;
    let (w, h) = (320, 240);
    let mut renderer = Renderer::default();
    let frames: Vec<_> = (0..60)
        .map(|i| {
            let az = -70.0 + 6.0 * f64::from(i);
            let cam =
                Camera::fit_spheres(&scene.bounding_spheres(), az, 12.0, 40.0, 4.0 / 3.0, 1.2)?;
            Ok(renderer.render_new(&scene, &cam, w, h)?)
        })
        .collect::<Result<_, Box<dyn std::error::Error>>>()?;
    let dir = tempfile::tempdir()?;
    for (name, p) in [
        ("adaptive (NeuQuant, speed 10)", GifPalette::Adaptive),
        ("scene palette", GifPalette::Scene),
    ] {
        let path = dir.path().join("t.gif");
        let mut gif = GifWriter::create_with(&path, w, h, 25.0, p)?;
        let mut times = Vec::new();
        for f in &frames {
            let t = Instant::now();
            gif.push(f)?;
            times.push(t.elapsed().as_secs_f64() * 1e3);
        }
        gif.finish()?;
        times.sort_by(f64::total_cmp);
        let size = std::fs::metadata(&path)?.len();
        println!(
            "{name:<30} min {:6.2} ms  median {:6.2} ms per frame  file {:>7} bytes",
            times[0],
            times[times.len() / 2],
            size
        );
    }
    Ok(())
}
