//! The body-model trait: rest joints and skinned vertices from shape β and pose θ.

use crate::error::Result;
use crate::lbs::{LbsModel, ShapedBody, Skinned};
use crate::skeleton::{NUM_BODY_JOINTS, NUM_POSED_JOINTS};
use crate::smpl::{ModelKind, load_smpl_npz};
use nalgebra::Vector3;
use std::path::{Path, PathBuf};

/// One person's pose for one frame: SMPL parameters (axis-angle, radians; metres).
#[derive(Debug, Clone, PartialEq)]
pub struct BodyPose {
    /// Root (global) orientation, axis-angle.
    pub root_orient: Vector3<f64>,
    /// Joints 1..=21, axis-angle, relative to their parents.
    pub body: [Vector3<f64>; NUM_BODY_JOINTS],
    /// Root translation (added after the rotation about the rest pelvis `J₀(β)`).
    pub trans: Vector3<f64>,
}

impl BodyPose {
    /// The rest pose at the origin.
    pub fn rest() -> Self {
        Self {
            root_orient: Vector3::zeros(),
            body: [Vector3::zeros(); NUM_BODY_JOINTS],
            trans: Vector3::zeros(),
        }
    }

    /// The 22 joint rotations (root first) as LBS input.
    pub fn rotations(&self) -> [Vector3<f64>; NUM_POSED_JOINTS] {
        let mut r = [Vector3::zeros(); NUM_POSED_JOINTS];
        r[0] = self.root_orient;
        r[1..].copy_from_slice(&self.body);
        r
    }
}

/// A body model: rest joints and skinned vertices from shape β and pose θ.
pub trait BodyModel {
    /// A short human-readable name.
    fn name(&self) -> &str;
    /// The underlying linear-blend-skinning model.
    fn lbs(&self) -> &LbsModel;
    /// Triangles of the mesh (fixed topology for every shape and pose).
    fn faces(&self) -> &[[u32; 3]] {
        &self.lbs().faces
    }
    /// Number of shape parameters.
    fn num_betas(&self) -> usize {
        self.lbs().num_betas
    }
    /// Rest joints `J(β)` in the model's rest frame.
    fn rest_joints(&self, betas: &[f64]) -> Vec<Vector3<f64>> {
        self.lbs().shape(betas).joints
    }
    /// Shaped rest body (reuse it across frames of one person).
    fn shaped(&self, betas: &[f64]) -> ShapedBody {
        self.lbs().shape(betas)
    }
    /// Posed vertices and joints of a shaped body.
    fn pose(&self, shaped: &ShapedBody, pose: &BodyPose) -> Skinned {
        self.lbs().pose(shaped, &pose.rotations(), &pose.trans)
    }
    /// Shape and pose in one call.
    fn skin(&self, betas: &[f64], pose: &BodyPose) -> Skinned {
        self.pose(&self.shaped(betas), pose)
    }
}

/// A user-supplied SMPL / SMPL-H / SMPL-X model file (body subset).
#[derive(Debug, Clone)]
pub struct SmplModel {
    lbs: LbsModel,
    kind: ModelKind,
    path: PathBuf,
    name: String,
}

impl SmplModel {
    /// Loads an SMPL-format npz (see [`load_smpl_npz`]).
    pub fn load(path: &Path, num_betas: Option<usize>) -> Result<Self> {
        let (lbs, kind) = load_smpl_npz(path, num_betas)?;
        let name = format!(
            "{kind:?}:{}",
            path.file_name()
                .map(|n| n.to_string_lossy())
                .unwrap_or_default()
        );
        Ok(Self {
            lbs,
            kind,
            path: path.to_path_buf(),
            name,
        })
    }

    /// The model family.
    pub fn kind(&self) -> ModelKind {
        self.kind
    }

    /// The file it came from.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl BodyModel for SmplModel {
    fn name(&self) -> &str {
        &self.name
    }
    fn lbs(&self) -> &LbsModel {
        &self.lbs
    }
}
