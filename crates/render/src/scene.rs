//! What to draw: primitive bodies with world poses and colours, a ground plane, a light.

use std::ops::Range;

use interplay_robot::{RobotModel, Shape};
use nalgebra::{Isometry3, Point3, Vector3};

use crate::error::{RenderError, Result};

/// An sRGB colour, 8 bits per channel.
pub type Rgb = [u8; 3];

/// Default colours.
pub mod palette {
    use super::Rgb;
    /// The first robot (`humanoid_0`): blue.
    pub const ROBOT_0: Rgb = [66, 126, 222];
    /// The second robot (`humanoid_1`): orange.
    pub const ROBOT_1: Rgb = [232, 120, 48];
    /// Links in contact: yellow.
    pub const CONTACT: Rgb = [250, 222, 40];
    /// Reference-motion ghosts: pale grey.
    pub const GHOST: Rgb = [235, 235, 245];

    /// The colour of robot `a` of a scene: the two robot colours alternate (a third robot is
    /// blue again), since the GIF palette has shading ramps for these two only.
    pub const fn robot(a: usize) -> Rgb {
        if a.is_multiple_of(2) {
            ROBOT_0
        } else {
            ROBOT_1
        }
    }
}

/// One primitive shape placed in the world.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// The primitive, centred at the origin of its frame (capsules and cylinders along z).
    pub shape: Shape,
    /// World pose of the shape's frame.
    pub pose: Isometry3<f64>,
    /// Base colour (shaded by the light).
    pub color: Rgb,
    /// Opacity in (0, 1]: 1 is solid; below 1 the body is a "ghost" blended over the image
    /// without occluding anything (ghosts are drawn far to near).
    pub alpha: f32,
}

impl Body {
    /// A solid body.
    pub fn solid(shape: Shape, pose: Isometry3<f64>, color: Rgb) -> Self {
        Body {
            shape,
            pose,
            color,
            alpha: 1.0,
        }
    }

    /// Whether the body is drawn as a blended ghost (`alpha < 1`).
    pub fn is_ghost(&self) -> bool {
        self.alpha < 1.0
    }

    /// Lowest world z of the shape (exact: its support point in the -z direction).
    pub fn min_z(&self) -> f64 {
        let c = self.pose.translation.vector.z;
        let r = self.pose.rotation.to_rotation_matrix();
        let row = r.matrix().row(2); // world z of each local axis
        match self.shape {
            Shape::Sphere { radius } => c - radius,
            Shape::Capsule {
                radius,
                half_height,
            } => c - row[2].abs() * half_height - radius,
            Shape::Cylinder {
                radius,
                half_height,
            } => {
                let az = row[2].abs();
                c - az * half_height - radius * (1.0 - az * az).max(0.0).sqrt()
            }
            Shape::Box { half_extents } => {
                c - (0..3).map(|j| row[j].abs() * half_extents[j]).sum::<f64>()
            }
        }
    }

    /// World-space bounding sphere `(centre, radius)`.
    pub fn bounding_sphere(&self) -> (Point3<f64>, f64) {
        let radius = crate::geometry::Primitive::from_shape(&self.shape).bounding_radius();
        (
            Point3::from(self.pose.translation.vector),
            f64::from(radius),
        )
    }
}

/// The horizontal ground plane `z = height`, a checkerboard fading into the sky.
#[derive(Debug, Clone, PartialEq)]
pub struct Ground {
    /// Plane height (m).
    pub height: f64,
    /// Side of one checker square (m).
    pub tile: f64,
    /// The two checker colours.
    pub colors: [Rgb; 2],
    /// Distance from the camera (m) where the ground starts fading into the horizon colour.
    pub fade_start: f64,
    /// Distance (m) where the ground is fully the horizon colour.
    pub fade_end: f64,
    /// Whether opaque bodies cast hard shadows on the ground.
    pub shadows: bool,
}

impl Default for Ground {
    fn default() -> Self {
        Ground {
            height: 0.0,
            tile: 0.5,
            colors: [[196, 196, 190], [150, 152, 150]],
            fade_start: 8.0,
            fade_end: 25.0,
            shadows: true,
        }
    }
}

/// One directional light plus ambient and a weak camera-side fill, and the sky colours.
#[derive(Debug, Clone, PartialEq)]
pub struct Light {
    /// Direction the light travels (pointing down for a sun); need not be unit length.
    pub direction: Vector3<f64>,
    /// Weight of the directional (Lambert) term.
    pub diffuse: f32,
    /// Weight of the ambient term.
    pub ambient: f32,
    /// Weight of a Lambert term lit from the camera (keeps sides facing away readable).
    pub fill: f32,
    /// Shadowed ground brightness relative to lit ground.
    pub shadow: f32,
    /// Sky colour at the horizon.
    pub horizon: Rgb,
    /// Sky colour straight up.
    pub zenith: Rgb,
}

impl Default for Light {
    fn default() -> Self {
        Light {
            direction: Vector3::new(-0.45, 0.55, -1.0),
            diffuse: 0.62,
            ambient: 0.28,
            fill: 0.18,
            shadow: 0.6,
            horizon: [214, 224, 236],
            zenith: [120, 158, 210],
        }
    }
}

/// Everything to draw.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Scene {
    /// Solid bodies and ghosts.
    pub bodies: Vec<Body>,
    /// The ground plane; `None` draws sky only.
    pub ground: Option<Ground>,
    /// The light.
    pub light: Light,
}

/// How to draw a robot: a base colour, an opacity and per-link colour overrides.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotLook {
    /// Colour of every link without an override.
    pub color: Rgb,
    /// Opacity (1 solid, < 1 ghost).
    pub alpha: f32,
    /// `(link index, colour)` overrides, e.g. links in contact.
    pub highlights: Vec<(usize, Rgb)>,
}

impl RobotLook {
    /// A solid robot in one colour.
    pub fn solid(color: Rgb) -> Self {
        RobotLook {
            color,
            alpha: 1.0,
            highlights: Vec::new(),
        }
    }

    /// A semi-transparent ghost (e.g. the reference motion).
    pub fn ghost(color: Rgb, alpha: f32) -> Self {
        RobotLook {
            color,
            alpha,
            highlights: Vec::new(),
        }
    }

    /// Adds a colour override for link `link` (index in the model's `links`).
    pub fn with_highlight(mut self, link: usize, color: Rgb) -> Self {
        self.highlights.push((link, color));
        self
    }

    fn color_of(&self, link: usize) -> Rgb {
        self.highlights
            .iter()
            .rev()
            .find(|(l, _)| *l == link)
            .map_or(self.color, |(_, c)| *c)
    }
}

impl Scene {
    /// An empty scene with the default ground and light.
    pub fn new() -> Self {
        Scene {
            bodies: Vec::new(),
            ground: Some(Ground::default()),
            light: Light::default(),
        }
    }

    /// Adds every collision shape of `model` at the link world poses `link_poses` (one per
    /// link, in model order, e.g. from [`RobotModel::fk`]); returns the added bodies' indices.
    pub fn add_robot(
        &mut self,
        model: &RobotModel,
        link_poses: &[Isometry3<f64>],
        look: &RobotLook,
    ) -> Result<Range<usize>> {
        if link_poses.len() != model.links.len() {
            return Err(RenderError::LinkPoseCount {
                robot: model.name.clone(),
                expected: model.links.len(),
                got: link_poses.len(),
            });
        }
        if let Some(&(link, _)) = look
            .highlights
            .iter()
            .find(|(l, _)| *l >= model.links.len())
        {
            return Err(RenderError::HighlightLink {
                robot: model.name.clone(),
                link,
                links: model.links.len(),
            });
        }
        let start = self.bodies.len();
        for (index, (link, pose)) in model.links.iter().zip(link_poses).enumerate() {
            for collision in &link.collisions {
                self.bodies.push(Body {
                    shape: collision.shape,
                    pose: pose * collision.origin,
                    color: look.color_of(index),
                    alpha: look.alpha,
                });
            }
        }
        Ok(start..self.bodies.len())
    }

    /// World bounding spheres of all bodies (solid and ghost).
    pub fn bounding_spheres(&self) -> Vec<(Point3<f64>, f64)> {
        self.bodies.iter().map(Body::bounding_sphere).collect()
    }
}
