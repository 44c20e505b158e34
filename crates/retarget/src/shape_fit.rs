//! PHC shape fit (optionally regularised as in Harmanoid): find body shape `β′` and a global
//! scale `s` so the body's joints in the robot-aligned rest pose match the robot's keypoints
//! at zero joint angles.
//!
//! Set-up (`humanoid_anchors.md` §2.2): the body is posed with PHC's rest-pose modifier
//! ([`rest_modifier`]: SMPL → robot root change, arms down, forearms forward) with its pelvis
//! at the origin; the robot stands at q = 0 with its root at the origin. Posed joints are
//! affine in `β` (`P_k(β) = a_k + B_k β`, exactly, because the pose is fixed and the rest
//! joints are linear in `β`), and scaled about the pelvis (`J′ = s·P`, the pelvis being the
//! origin). Loss:
//!
//! ```text
//! L(β, s) = Σ_pairs ‖r_k − s·P_k(β)‖² + λ‖β‖²
//! ∂L/∂β = −2s Σ B_kᵀ e_k + 2λβ,   ∂L/∂s = −2 Σ P_k·e_k,   e_k = r_k − s·P_k(β)
//! ```
//!
//! λ = 0 is PHC; λ = 0.0016 is Harmanoid's regulariser. Adam (lr 0.1, 3000 iterations by
//! default), β initialised to 0 and s to 1.

use crate::error::{Result, RetargetError};
use interplay_core::optim::Adam;
use interplay_human::BodyModel;
use interplay_human::skeleton::NUM_JOINTS;
use interplay_robot::Robot;
use nalgebra::{DMatrix, Isometry3, Matrix3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

type V3 = Vector3<f64>;

/// Shape-fit settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShapeFitParams {
    /// Adam learning rate (PHC 0.1).
    pub lr: f64,
    /// Iterations (PHC 3000).
    pub iterations: usize,
    /// `λ` of the `λ‖β‖²` regulariser (0 = PHC; Harmanoid 0.0016).
    pub lambda: f64,
    /// Whether the global scale `s` is fitted (PHC: yes).
    pub fit_scale: bool,
}

impl ShapeFitParams {
    /// PHC's shape fit (no regulariser).
    pub fn phc() -> Self {
        Self {
            lr: 0.1,
            iterations: 3000,
            lambda: 0.0,
            fit_scale: true,
        }
    }

    /// Harmanoid's regularised shape fit (λ = 0.0016).
    pub fn harmanoid() -> Self {
        Self {
            lambda: 0.0016,
            ..Self::phc()
        }
    }

    /// Checks ranges.
    pub fn validate(&self, key: &str) -> Result<()> {
        if !(self.lr > 0.0 && self.lr.is_finite()) {
            return Err(RetargetError::param(format!("{key}.lr"), "must be > 0"));
        }
        if !(self.lambda >= 0.0 && self.lambda.is_finite()) {
            return Err(RetargetError::param(format!("{key}.lambda"), "must be ≥ 0"));
        }
        Ok(())
    }
}

/// A fitted body shape.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FittedShape {
    /// Shape parameters `β′`.
    pub betas: Vec<f64>,
    /// Global scale `s` about the pelvis.
    pub scale: f64,
    /// Final loss.
    pub loss: f64,
    /// Mean keypoint distance at the fit (m).
    pub mean_error: f64,
}

/// PHC's SMPL rest-pose modifier as axis-angles per joint (root first): pelvis
/// `Rz(π/2)·Rx(π/2)` (SMPL y-up facing +z → z-up facing +x), shoulders `∓π/2` about z (arms
/// down), elbows `∓π/2` about y (forearms forward). Joints not listed are zero.
pub fn rest_modifier() -> [V3; NUM_JOINTS] {
    let mut m = [V3::zeros(); NUM_JOINTS];
    m[0] = root_modifier().scaled_axis();
    m[16] = V3::new(0.0, 0.0, -FRAC_PI_2);
    m[17] = V3::new(0.0, 0.0, FRAC_PI_2);
    m[18] = V3::new(0.0, -FRAC_PI_2, 0.0);
    m[19] = V3::new(0.0, FRAC_PI_2, 0.0);
    m
}

/// The SMPL-rest-frame → robot-frame root rotation (quaternion xyzw `[0.5, 0.5, 0.5, 0.5]`).
pub fn root_modifier() -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), FRAC_PI_2)
        * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), FRAC_PI_2)
}

/// Posed joints (before the global translation) for rest joints `rest` and per-joint
/// axis-angles `rots` (missing joints unrotated).
pub fn posed_joints(body: &dyn BodyModel, rest: &[V3], rots: &[V3]) -> Vec<V3> {
    chain_axis_angles(body, rest, rots).1
}

/// The kinematic chain for per-joint axis-angles `rots` (missing joints unrotated):
/// global joint rotations and posed joint positions.
pub fn chain_axis_angles(
    body: &dyn BodyModel,
    rest: &[V3],
    rots: &[V3],
) -> (Vec<Matrix3<f64>>, Vec<V3>) {
    let mats: Vec<Matrix3<f64>> = (0..rest.len())
        .map(|j| {
            rots.get(j).map_or_else(Matrix3::identity, |r| {
                *UnitQuaternion::from_scaled_axis(*r)
                    .to_rotation_matrix()
                    .matrix()
            })
        })
        .collect();
    body.lbs().chain(rest, &mats)
}

/// The linear shape model of the fit: for each correspondence pair, the robot keypoint `r_k`,
/// the body joint `a_k` at β = 0 and the `3 × nβ` block `B_k` (pelvis at the origin).
#[derive(Debug, Clone)]
pub struct ShapeProblem {
    /// Robot keypoints at q = 0, root at the origin.
    pub robot: Vec<V3>,
    /// Body joints at β = 0 (pelvis-relative).
    pub a: Vec<V3>,
    /// `∂P_k/∂β` (3 × nβ each).
    pub b: Vec<DMatrix<f64>>,
}

impl ShapeProblem {
    /// Builds the problem for `robot`'s SMPL correspondence pairs and `body`.
    pub fn new(robot: &Robot, body: &dyn BodyModel) -> Result<Self> {
        let model = &robot.model;
        let pairs = &robot.resolved().smpl_pairs;
        if pairs.is_empty() {
            return Err(RetargetError::param(
                "smpl_correspondence",
                "the robot config has no pairs",
            ));
        }
        let kp = model.keypoint_positions(
            robot.keypoints(),
            &Isometry3::identity(),
            &vec![0.0; model.dof()],
        )?;
        let modifier = rest_modifier();
        let joints_at = |betas: &[f64]| -> Vec<V3> {
            let rest = body.rest_joints(betas);
            let posed = posed_joints(body, &rest, &modifier);
            posed.iter().map(|p| p - posed[0]).collect()
        };
        let nb = body.num_betas();
        let base = joints_at(&vec![0.0; nb]);
        let columns: Vec<Vec<V3>> = (0..nb)
            .map(|i| {
                let mut e = vec![0.0; nb];
                e[i] = 1.0;
                joints_at(&e)
                    .iter()
                    .zip(&base)
                    .map(|(p, b)| p - b)
                    .collect()
            })
            .collect();
        let robot_pts = pairs.iter().map(|&(k, _)| kp[k]).collect();
        let a = pairs.iter().map(|&(_, s)| base[s]).collect();
        let b = pairs
            .iter()
            .map(|&(_, s)| DMatrix::from_fn(3, nb, |r, c| columns[c][s][r]))
            .collect();
        Ok(Self {
            robot: robot_pts,
            a,
            b,
        })
    }

    /// Number of shape parameters.
    pub fn num_betas(&self) -> usize {
        self.b.first().map_or(0, |b| b.ncols())
    }

    /// Scaled joints `s·P_k(β)`.
    pub fn joints(&self, betas: &[f64], scale: f64) -> Vec<V3> {
        let beta = nalgebra::DVector::from_column_slice(betas);
        self.a
            .iter()
            .zip(&self.b)
            .map(|(a, b)| (a + V3::from_iterator((b * &beta).iter().copied())) * scale)
            .collect()
    }

    /// Loss and gradient `[∂L/∂β…, ∂L/∂s]`.
    pub fn loss_grad(&self, betas: &[f64], scale: f64, lambda: f64) -> (f64, Vec<f64>) {
        let nb = betas.len();
        let beta = nalgebra::DVector::from_column_slice(betas);
        let mut grad = vec![0.0; nb + 1];
        let mut loss = lambda * beta.norm_squared();
        for (i, b) in betas.iter().enumerate() {
            grad[i] = 2.0 * lambda * b;
        }
        for ((r, a), bm) in self.robot.iter().zip(&self.a).zip(&self.b) {
            let p = a + V3::from_iterator((bm * &beta).iter().copied());
            let e = r - p * scale;
            loss += e.norm_squared();
            let gb = bm.transpose() * e * (-2.0 * scale);
            for i in 0..nb {
                grad[i] += gb[i];
            }
            grad[nb] += -2.0 * p.dot(&e);
        }
        (loss, grad)
    }
}

/// Runs the shape fit.
pub fn fit_shape(
    robot: &Robot,
    body: &dyn BodyModel,
    params: &ShapeFitParams,
) -> Result<FittedShape> {
    params.validate("shape_fit")?;
    let problem = ShapeProblem::new(robot, body)?;
    let nb = problem.num_betas();
    let mut x = vec![0.0; nb + 1];
    x[nb] = 1.0;
    let mut adam = Adam::new(nb + 1, params.lr);
    for _ in 0..params.iterations {
        let (_, mut g) = problem.loss_grad(&x[..nb], x[nb], params.lambda);
        if !params.fit_scale {
            g[nb] = 0.0;
        }
        adam.step(&mut x, &g);
    }
    let (loss, _) = problem.loss_grad(&x[..nb], x[nb], params.lambda);
    if !loss.is_finite() {
        return Err(RetargetError::NonFinite {
            clip: "(shape fit)".into(),
            stage: "shape fit",
        });
    }
    let joints = problem.joints(&x[..nb], x[nb]);
    let mean_error = joints
        .iter()
        .zip(&problem.robot)
        .map(|(j, r)| (j - r).norm())
        .sum::<f64>()
        / joints.len() as f64;
    Ok(FittedShape {
        betas: x[..nb].to_vec(),
        scale: x[nb],
        loss,
        mean_error,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use interplay_human::BuiltinBody;

    #[test]
    fn root_modifier_maps_smpl_axes_to_robot_axes() {
        let r = root_modifier();
        // SMPL up (+y) → world up (+z); SMPL forward (+z) → +x; SMPL left (+x) → +y.
        assert!((r * V3::y() - V3::z()).norm() < 1e-12);
        assert!((r * V3::z() - V3::x()).norm() < 1e-12);
        assert!((r * V3::x() - V3::y()).norm() < 1e-12);
        let c = r.coords;
        assert!((c - nalgebra::Vector4::new(0.5, 0.5, 0.5, 0.5)).norm() < 1e-12);
    }

    #[test]
    fn modified_rest_pose_has_arms_down_and_forearms_forward() {
        let body = BuiltinBody::shared();
        let rest = body.rest_joints(&[]);
        let p = posed_joints(body, &rest, &rest_modifier());
        let upper = (p[18] - p[16]).normalize();
        let fore = (p[20] - p[18]).normalize();
        assert!((upper - (-V3::z())).norm() < 1e-9, "upper arm {upper:?}");
        assert!((fore - V3::x()).norm() < 1e-9, "forearm {fore:?}");
        let rupper = (p[19] - p[17]).normalize();
        let rfore = (p[21] - p[19]).normalize();
        assert!((rupper + V3::z()).norm() < 1e-9 && (rfore - V3::x()).norm() < 1e-9);
        assert!(p[1].y > 0.0, "left hip on +y");
    }

    #[test]
    fn gradient_matches_finite_differences() {
        let problem = ShapeProblem::new(&Robot::h1(), BuiltinBody::shared()).expect("problem");
        let nb = problem.num_betas();
        let betas: Vec<f64> = (0..nb).map(|i| 0.3 * (i as f64) - 0.8).collect();
        let (s, lambda, h) = (1.07, 0.0016, 1e-6);
        let (_, g) = problem.loss_grad(&betas, s, lambda);
        for i in 0..=nb {
            let mut xp = betas.clone();
            let mut xm = betas.clone();
            let (mut sp, mut sm) = (s, s);
            if i < nb {
                xp[i] += h;
                xm[i] -= h;
            } else {
                sp += h;
                sm -= h;
            }
            let fd = (problem.loss_grad(&xp, sp, lambda).0 - problem.loss_grad(&xm, sm, lambda).0)
                / (2.0 * h);
            assert!(
                (fd - g[i]).abs() < 1e-6 * (1.0 + fd.abs()),
                "param {i}: {fd} vs {}",
                g[i]
            );
        }
    }

    #[test]
    fn linear_model_matches_the_body() {
        let body = BuiltinBody::shared();
        let robot = Robot::h1();
        let problem = ShapeProblem::new(&robot, body).expect("problem");
        let betas: Vec<f64> = (0..problem.num_betas())
            .map(|i| 0.5 - 0.2 * i as f64)
            .collect();
        let rest = body.rest_joints(&betas);
        let posed = posed_joints(body, &rest, &rest_modifier());
        let lin = problem.joints(&betas, 1.0);
        for (&(_, s), l) in robot.resolved().smpl_pairs.iter().zip(&lin) {
            assert!(((posed[s] - posed[0]) - l).norm() < 1e-9);
        }
    }

    #[test]
    fn fit_reduces_error_and_regulariser_shrinks_betas() {
        let body = BuiltinBody::shared();
        let robot = Robot::h1();
        let problem = ShapeProblem::new(&robot, body).expect("problem");
        let nb = problem.num_betas();
        let (l0, _) = problem.loss_grad(&vec![0.0; nb], 1.0, 0.0);
        let params = ShapeFitParams {
            iterations: 1500,
            ..ShapeFitParams::phc()
        };
        let plain = fit_shape(&robot, body, &params).expect("fit");
        let reg = fit_shape(
            &robot,
            body,
            &ShapeFitParams {
                lambda: 0.0016,
                ..params
            },
        )
        .expect("fit");
        assert!(plain.loss < 0.5 * l0, "{} vs {l0}", plain.loss);
        let norm = |b: &[f64]| b.iter().map(|x| x * x).sum::<f64>();
        assert!(
            norm(&reg.betas) < norm(&plain.betas),
            "{:?} vs {:?}",
            reg.betas,
            plain.betas
        );
        assert!(plain.mean_error < 0.06, "{}", plain.mean_error);
    }
}
