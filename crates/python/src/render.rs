//! `rgb_array` frames of one scene: every robot's collision shapes at its simulated link
//! poses, drawn by the software renderer (the same look as `interplay render`).

use interplay_envs::InteractionEnv;
use interplay_render::{Camera, Frame, RenderOptions, Renderer, RobotLook, Scene, palette};

/// Camera azimuth (degrees; -90 looks from -y with robot 0 on the left), elevation and
/// vertical field of view, as in the CLI's still image.
const AZIMUTH: f64 = -70.0;
const ELEVATION: f64 = 12.0;
const FOV_Y: f64 = 40.0;

/// Renders env `e` of `env` at `width × height`.
pub fn render_scene(
    env: &InteractionEnv,
    e: usize,
    width: u32,
    height: u32,
) -> Result<Frame, String> {
    let mut scene = Scene::new();
    for a in 0..env.n_agents() {
        let frame = env
            .sim_frame(e, a)
            .ok_or_else(|| format!("render: no env {e} (n_envs = {})", env_count(env)))?;
        scene
            .add_robot(
                &env.robot(a).model,
                &frame.link_pose,
                &RobotLook::solid(palette::robot(a)),
            )
            .map_err(|err| err.to_string())?;
    }
    let aspect = f64::from(width) / f64::from(height.max(1));
    let camera = Camera::fit_spheres(
        &scene.bounding_spheres(),
        AZIMUTH,
        ELEVATION,
        FOV_Y,
        aspect,
        1.05,
    )
    .map_err(|err| err.to_string())?;
    Renderer::new(RenderOptions { supersample: 1 })
        .render_new(&scene, &camera, width, height)
        .map_err(|err| err.to_string())
}

fn env_count(env: &InteractionEnv) -> usize {
    use interplay_core::env::VecMultiAgentEnv;
    env.spec().n_envs
}
