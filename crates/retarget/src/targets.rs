//! Keypoint targets from a human motion on the robot-shaped body.
//!
//! PHC (`humanoid_anchors.md` §2.3): the person's joints are recomputed with the fitted
//! robot shape `β′` (the human's own shape is only used to keep the pelvis where it was),
//! scaled by `s` about the pelvis, and grounded by subtracting the lowest vertex z of the
//! robot-shaped mesh at frame 0. The robot root orientation that corresponds to the SMPL root
//! orientation `R` is `R · R_mod⁻¹` ([`crate::shape_fit::root_modifier`]).

use crate::shape_fit::{FittedShape, posed_joints, root_modifier};
use interplay_human::clip::PersonMotion;
use interplay_human::lbs::ShapedBody;
use interplay_human::{BodyModel, BodyPose};
use nalgebra::{UnitQuaternion, Vector3};

type V3 = Vector3<f64>;

/// A person's motion on the robot-shaped body.
#[derive(Debug, Clone)]
pub struct PersonTargets {
    /// Per frame, the 24 joints (world, metres, grounded).
    pub joints: Vec<Vec<V3>>,
    /// Per frame, the robot-frame root orientation `R_root · R_mod⁻¹`.
    pub root_rot: Vec<UnitQuaternion<f64>>,
    /// The z subtracted to ground the body (lowest robot-shaped vertex at frame 0).
    pub ground: f64,
}

impl PersonTargets {
    /// Number of frames.
    pub fn len(&self) -> usize {
        self.joints.len()
    }

    /// Whether there are no frames.
    pub fn is_empty(&self) -> bool {
        self.joints.is_empty()
    }

    /// Pelvis position of frame `t`.
    pub fn pelvis(&self, t: usize) -> V3 {
        self.joints[t][0]
    }
}

/// The robot-shaped body of one person: shape `β′`, scale and the pelvis-preserving shift.
pub struct RobotShapedPerson<'a> {
    body: &'a dyn BodyModel,
    shaped: ShapedBody,
    scale: f64,
    /// `J₀(β_human) − J₀(β′)`: keeps the pelvis where the human's was.
    shift: V3,
    ground: f64,
}

impl<'a> RobotShapedPerson<'a> {
    /// Prepares person `person` with the fitted `shape`; grounds on frame 0.
    pub fn new(body: &'a dyn BodyModel, shape: &FittedShape, person: &PersonMotion) -> Self {
        let shaped = body.shaped(&shape.betas);
        let human_j0 = body.rest_joints(&person.betas)[0];
        let mut me = Self {
            body,
            shift: human_j0 - shaped.joints[0],
            shaped,
            scale: shape.scale,
            ground: 0.0,
        };
        if let Some(f0) = person.frames.first() {
            me.ground = me
                .vertices(f0)
                .iter()
                .map(|v| v.z)
                .fold(f64::INFINITY, f64::min);
        }
        me
    }

    /// The grounding offset (subtracted from z).
    pub fn ground(&self) -> f64 {
        self.ground
    }

    fn place(&self, points: &mut [V3], pelvis: V3) {
        for p in points.iter_mut() {
            *p = (*p - pelvis) * self.scale + pelvis;
            p.z -= self.ground;
        }
    }

    /// Joints of one frame (world, scaled, grounded).
    pub fn joints(&self, pose: &BodyPose) -> Vec<V3> {
        let rots = pose.rotations();
        let trans = pose.trans + self.shift;
        let mut j: Vec<V3> = posed_joints(self.body, &self.shaped.joints, &rots)
            .into_iter()
            .map(|p| p + trans)
            .collect();
        let pelvis = j[0];
        self.place(&mut j, pelvis);
        j
    }

    /// Mesh vertices of one frame (world, scaled about the pelvis, grounded).
    pub fn vertices(&self, pose: &BodyPose) -> Vec<V3> {
        let trans = pose.trans + self.shift;
        let skinned = self.body.pose(
            &self.shaped,
            &BodyPose {
                trans,
                ..pose.clone()
            },
        );
        let mut v = skinned.vertices;
        let pelvis = skinned.joints[0];
        self.place(&mut v, pelvis);
        v
    }

    /// Targets for every frame of `person`.
    pub fn targets(&self, person: &PersonMotion) -> PersonTargets {
        let inv_mod = root_modifier().inverse();
        PersonTargets {
            joints: person.frames.iter().map(|f| self.joints(f)).collect(),
            root_rot: person
                .frames
                .iter()
                .map(|f| UnitQuaternion::from_scaled_axis(f.root_orient) * inv_mod)
                .collect(),
            ground: self.ground,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use interplay_human::BuiltinBody;

    fn standing(x: f64) -> PersonMotion {
        let mut pose = BodyPose::rest();
        pose.root_orient = root_modifier().scaled_axis();
        pose.trans = V3::new(x, 0.0, 1.0);
        PersonMotion {
            betas: vec![0.0; 8],
            frames: vec![pose.clone(), pose],
        }
    }

    #[test]
    fn identity_shape_keeps_the_pelvis_and_grounds_the_feet() {
        let body = BuiltinBody::shared();
        let shape = FittedShape {
            betas: vec![0.0; 8],
            scale: 1.0,
            loss: 0.0,
            mean_error: 0.0,
        };
        let person = standing(0.4);
        let rs = RobotShapedPerson::new(body, &shape, &person);
        let t = rs.targets(&person);
        // Standing upright: the sole is SOLE_Y below the pelvis joint; after grounding the
        // pelvis is at the pelvis height above z = 0.
        let h = body.pelvis_height(&[]);
        assert!((t.pelvis(0).z - h).abs() < 1e-9, "{} vs {h}", t.pelvis(0).z);
        assert!((t.pelvis(0).x - 0.4).abs() < 1e-9);
        // Robot-frame root orientation of an upright SMPL person facing +x is identity.
        assert!(t.root_rot[0].angle() < 1e-9);
        let v = rs.vertices(&person.frames[0]);
        let zmin = v.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
        assert!(zmin.abs() < 1e-9);
    }

    #[test]
    fn scale_shrinks_about_the_pelvis() {
        let body = BuiltinBody::shared();
        let person = standing(0.0);
        let mk = |scale| FittedShape {
            betas: vec![0.0; 8],
            scale,
            loss: 0.0,
            mean_error: 0.0,
        };
        let a = RobotShapedPerson::new(body, &mk(1.0), &person).targets(&person);
        let b = RobotShapedPerson::new(body, &mk(0.5), &person).targets(&person);
        let head_a = a.joints[0][15] - a.joints[0][0];
        let head_b = b.joints[0][15] - b.joints[0][0];
        assert!((head_a * 0.5 - head_b).norm() < 1e-9);
    }
}
