//! `interplay render <robot> --out x.png|x.gif`: the robot in its default pose, facing a
//! second copy 1 m away, rendered with the software renderer (a still PNG, or a GIF in which
//! the camera turns once around the pair).

use std::path::Path;

use anyhow::{Context, Result, bail};
use interplay_render::{
    Camera, GifPalette, GifWriter, RenderOptions, Renderer, RobotLook, Scene, palette, write_png,
};
use interplay_robot::RobotModel;
use nalgebra::{Isometry3, Vector3};

/// Distance between the two robots' roots (m).
const PAIR_DISTANCE: f64 = 1.0;
/// Camera azimuth of the still image (degrees; -90 looks from -y, robot 0 on the left).
const STILL_AZIMUTH: f64 = -70.0;
/// Camera elevation (degrees).
const ELEVATION: f64 = 12.0;
/// Vertical field of view (degrees).
const FOV_Y: f64 = 40.0;
/// GIF turntable: frames per turn and frames per second.
const TURN_FRAMES: usize = 48;
const TURN_FPS: f64 = 16.0;

/// Renders `target` (`h1`, a URDF file, or a robot config `.yaml`) in its default pose with
/// a second copy facing it [`PAIR_DISTANCE`] away, to `out` (`.png`: one still; `.gif`: a
/// turntable), `width × height` pixels. Returns a one-line summary of what was written.
pub fn render_robot_pose(target: &str, out: &Path, width: u32, height: u32) -> Result<String> {
    let (model, q, height_m) = load_pose(target)?;
    let scene = pair_scene(&model, &q, height_m)?;
    let spheres = scene.bounding_spheres();
    let aspect = f64::from(width) / f64::from(height.max(1));
    let ext = out.extension().and_then(|e| e.to_str()).unwrap_or("");
    let mut renderer = Renderer::new(RenderOptions { supersample: 2 });
    let kind = match ext.to_ascii_lowercase().as_str() {
        "png" => {
            let camera =
                Camera::fit_spheres(&spheres, STILL_AZIMUTH, ELEVATION, FOV_Y, aspect, 1.05)?;
            let frame = renderer.render_new(&scene, &camera, width, height)?;
            write_png(out, &frame)?;
            "PNG".to_string()
        }
        "gif" => {
            let mut gif = GifWriter::create_with(out, width, height, TURN_FPS, GifPalette::Scene)?;
            for i in 0..TURN_FRAMES {
                let azimuth = STILL_AZIMUTH + 360.0 * i as f64 / TURN_FRAMES as f64;
                let camera =
                    Camera::fit_spheres(&spheres, azimuth, ELEVATION, FOV_Y, aspect, 1.05)?;
                gif.push(&renderer.render_new(&scene, &camera, width, height)?)?;
            }
            gif.finish()?;
            format!("GIF, {TURN_FRAMES} frames at {TURN_FPS} fps")
        }
        _ => bail!(
            "output '{}': unknown image type '{ext}'; use .png or .gif",
            out.display()
        ),
    };
    Ok(format!(
        "wrote {} ({kind}, {width}x{height}): two '{}' robots {PAIR_DISTANCE} m apart, {} shapes",
        out.display(),
        model.name,
        scene.bodies.len()
    ))
}

/// The model, its default joint positions and its root spawn height (0 for a bare URDF: zero
/// pose).
fn load_pose(target: &str) -> Result<(RobotModel, Vec<f64>, f64)> {
    let t = interplay_robot::RobotTarget::resolve(target)?;
    Ok(match t.robot {
        Some(robot) => {
            let q = robot.default_q().to_vec();
            (robot.model, q, robot.config.spawn_height)
        }
        None => {
            let q = vec![0.0; t.model.dof()];
            (t.model, q, 0.0)
        }
    })
}

/// Two copies facing each other along x, `PAIR_DISTANCE` apart, centred on the origin, with
/// the roots at the height where the lowest collision shape touches the ground (a config's
/// spawn height is meant for dropping into the simulator, usually a few cm above).
fn pair_scene(model: &RobotModel, q: &[f64], spawn_height: f64) -> Result<Scene> {
    let spawned = place_pair(model, q, spawn_height)?;
    let lowest = spawned
        .bodies
        .iter()
        .map(|b| b.min_z())
        .fold(f64::INFINITY, f64::min);
    if !lowest.is_finite() {
        bail!("robot '{}' has no collision shapes to render", model.name);
    }
    place_pair(model, q, spawn_height - lowest)
}

fn place_pair(model: &RobotModel, q: &[f64], height: f64) -> Result<Scene> {
    let half = PAIR_DISTANCE / 2.0;
    let placements = [
        (-half, 0.0, palette::ROBOT_0),
        (half, std::f64::consts::PI, palette::ROBOT_1),
    ];
    let mut scene = Scene::new();
    for (x, yaw, color) in placements {
        let root = Isometry3::new(Vector3::new(x, 0.0, height), Vector3::z() * yaw);
        let poses = model
            .fk(&root, q)
            .with_context(|| format!("forward kinematics of '{}'", model.name))?;
        scene.add_robot(model, &poses, &RobotLook::solid(color))?;
    }
    Ok(scene)
}
