//! The built-in parametric body: the embedded default body model.
//!
//! - the SMPL 24-joint skeleton (same names, order, parents; SMPL's rest frame: y up,
//!   facing +z, left = +x, T-pose), so every SMPL motion drives it;
//! - a watertight genus-0 triangle mesh (≈7k vertices) of the zero level set of a smooth
//!   union of round cones and ellipsoids (torso, neck, head, arms, hands, legs, feet),
//!   extracted by marching tetrahedra and Taubin-smoothed;
//! - skinning weights from the primitive each vertex belongs to (linear ramps at joints);
//! - a joint regressor (minimum-norm affine weights of nearby vertices that reproduce the
//!   rest joints exactly);
//! - a linear shape space of [`SHAPE_PARAMS`] (8 components, each unit ≈ one standard
//!   deviation), stored as SMPL `shapedirs`. No pose blend shapes (`posedirs` = 0).
//!
//! It can be written in the SMPL npz key layout ([`crate::smpl::write_smpl_npz`]) and read
//! back by the SMPL loader.

mod layout;
mod mesher;
mod rig;

pub use layout::{SOLE_Y, rest_joints};

use crate::body::BodyModel;
use crate::lbs::LbsModel;
use mesher::{Grid, mesh_level_set, taubin_smooth};
use nalgebra::Vector3;
use std::sync::OnceLock;

/// Names of the shape parameters, in `betas` order.
pub const SHAPE_PARAMS: [&str; 8] = [
    "height",
    "leg_length",
    "arm_length",
    "shoulder_width",
    "girth",
    "torso_length",
    "hip_width",
    "head_size",
];

/// Grid spacing of the level-set mesher (m): sets the vertex count (≈7k).
const GRID_H: f64 = 0.031;

/// The built-in body model.
#[derive(Debug, Clone)]
pub struct BuiltinBody {
    lbs: LbsModel,
}

impl BuiltinBody {
    /// Builds the body (a few hundred milliseconds; see [`BuiltinBody::shared`]).
    pub fn new() -> Self {
        let prims = layout::primitives();
        let grid = Grid {
            origin: Vector3::new(-0.9, -0.98, -0.16),
            h: GRID_H,
            n: [
                (1.8 / GRID_H) as usize + 2,
                (1.8 / GRID_H) as usize + 2,
                (0.36 / GRID_H) as usize + 2,
            ],
        };
        let (mut verts, faces) = mesh_level_set(&grid, |p| layout::body_sdf(&prims, p));
        taubin_smooth(&mut verts, &faces, 4);
        let weights = rig::skin_weights(&prims, &verts);
        let joints = layout::rest_joints();
        let j_regressor = rig::joint_regressor(&verts, &joints);
        let shapedirs = rig::shape_dirs(&verts, &weights, &joints);
        let lbs = LbsModel {
            v_template: verts,
            shapedirs,
            num_betas: SHAPE_PARAMS.len(),
            posedirs: None,
            j_regressor,
            weights,
            parents: crate::skeleton::PARENTS.to_vec(),
            faces,
        };
        Self { lbs }
    }

    /// A process-wide shared instance (built once).
    pub fn shared() -> &'static BuiltinBody {
        static BODY: OnceLock<BuiltinBody> = OnceLock::new();
        BODY.get_or_init(BuiltinBody::new)
    }

    /// Height of the sole below the pelvis joint for shape `betas` in the rest pose (m, > 0).
    pub fn pelvis_height(&self, betas: &[f64]) -> f64 {
        let shaped = self.lbs.shape(betas);
        let min_y = shaped
            .vertices
            .iter()
            .map(|v| v.y)
            .fold(f64::INFINITY, f64::min);
        shaped.joints[0].y - min_y
    }
}

impl Default for BuiltinBody {
    fn default() -> Self {
        Self::new()
    }
}

impl BodyModel for BuiltinBody {
    fn name(&self) -> &str {
        "builtin"
    }
    fn lbs(&self) -> &LbsModel {
        &self.lbs
    }
}
