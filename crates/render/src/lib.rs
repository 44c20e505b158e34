//! interplay-render: a CPU software renderer for scenes of robots made of primitive shapes.
//!
//! Pure Rust, no GPU and no system libraries. Per-pixel ray casting with analytic
//! ray–sphere/capsule/cylinder/box intersections ([`geometry`]), each body cast only inside
//! its exact screen-space bounding rectangle, a depth buffer, Lambert + ambient shading with
//! one directional light, a checker ground with hard shadows, and semi-transparent ghosts
//! (e.g. the reference motion).
//!
//! ```no_run
//! use interplay_render::{Camera, Frame, Renderer, RobotLook, Scene, palette, write_png};
//! use interplay_robot::Robot;
//! use nalgebra::{Isometry3, Vector3};
//!
//! let robot = Robot::h1();
//! let root = Isometry3::translation(0.0, 0.0, robot.config.spawn_height);
//! let poses = robot.model.fk(&root, robot.default_q())?;
//! let mut scene = Scene::new();
//! scene.add_robot(&robot.model, &poses, &RobotLook::solid(palette::ROBOT_0))?;
//! let camera = Camera::fit_spheres(&scene.bounding_spheres(), -90.0, 15.0, 45.0, 4.0 / 3.0, 1.1)?;
//! let mut frame = Frame::new(320, 240)?;
//! Renderer::default().render(&scene, &camera, &mut frame)?;
//! write_png("h1.png", &frame)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Conventions: world z-up, SI units; poses are nalgebra `Isometry3<f64>` (its quaternion
//! stores `i, j, k, w` in memory). Frames are RGB8, row-major `height × width × 3`, the layout
//! PettingZoo's `render()` returns. Image y grows downwards; see [`Camera`] for projection.

pub mod camera;
pub mod error;
pub mod frame;
pub mod geometry;
pub mod io;
mod prepare;
pub mod renderer;
pub mod scene;
mod shadow;

pub use camera::{Camera, enclosing_sphere};
pub use error::{RenderError, Result};
pub use frame::Frame;
pub use geometry::{Hit, Primitive, Ray, Vec3, intersect_world};
pub use interplay_robot::Shape;
pub use io::{GifPalette, GifWriter, write_gif, write_png};
pub use renderer::{RenderOptions, Renderer};
pub use scene::{Body, Ground, Light, Rgb, RobotLook, Scene, palette};
