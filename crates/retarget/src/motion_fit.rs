//! PHC per-frame motion fit (`humanoid_anchors.md` §2.3), optionally for two robots at once
//! with the interaction term of PHC + IC ([`crate::interaction`]).
//!
//! Variables per robot: joint angles `q_t` (init 0), root rotation `φ_t` per frame
//! (axis-angle, init the heading of the target root orientation) and one root offset `Δ`
//! shared over time (init 0); root translation = target pelvis + `Δ`. Loss:
//!
//! ```text
//! L = mean_{t,k} ‖p_k(q_t, φ_t, Δ) − p̂_{t,k}‖ + w_q · mean_{t,j} q_{t,j}²   (w_q = 0.01)
//! ```
//!
//! Gradients are analytic: `∂L/∂p` per keypoint, pulled back with the FK keypoint Jacobian
//! (columns `[δt, δθ (local), δq]`, see `interplay_robot::kinematics`); the local rotation
//! column maps to `φ` by the right Jacobian, `∂L/∂φ = J_r(φ)ᵀ ∂L/∂δθ`. Adam (lr 0.02, 500
//! iterations); after every step `q` is clamped to the joint limits and smoothed over time
//! (Gaussian kernel 5, σ 0.75). Finally each robot is grounded: its root z is lowered by the
//! lowest point of its collision shapes at frame 0.

use crate::collide::CollisionSet;
use crate::error::{Result, RetargetError};
use crate::interaction::IcTerm;
use crate::smooth::{gaussian_kernel, smooth_frames};
use crate::so3::{exp, heading, right_jacobian};
use interplay_core::optim::Adam;
use interplay_robot::{KeypointSet, ROOT_DOF, Robot, RobotModel};
use nalgebra::{DMatrix, DVector, Isometry3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

type V3 = Vector3<f64>;

/// Motion-fit settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionFitParams {
    /// Adam learning rate (PHC 0.02).
    pub lr: f64,
    /// Iterations (PHC 500).
    pub iterations: usize,
    /// Weight of `mean(q²)` (PHC 0.01).
    pub dof_reg: f64,
    /// Gaussian smoothing kernel size in frames (odd; 1 disables; PHC 5).
    pub smooth_size: usize,
    /// Gaussian smoothing σ in frames (PHC 0.75).
    pub smooth_sigma: f64,
    /// Ground each robot on its lowest collision point at frame 0.
    pub ground: bool,
    /// Weight of the foot-level term: keeps every foot link's x–y plane (the sole) parallel
    /// to the ground, `mean_{t,f} (Δz_x² + Δz_y²) / a²` over points `a` = 0.1 m ahead of and
    /// beside each foot origin. 0 (PHC) leaves the feet to the keypoints, which on H1 tip
    /// the toes 25° down to reach SMPL's toe joints, so the grounded robot stands on its toe
    /// edge and no PD stance can balance there.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub foot_level: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl Default for MotionFitParams {
    fn default() -> Self {
        Self {
            lr: 0.02,
            iterations: 500,
            dof_reg: 0.01,
            smooth_size: 5,
            smooth_sigma: 0.75,
            ground: true,
            foot_level: 0.0,
        }
    }
}

impl MotionFitParams {
    /// Checks ranges.
    pub fn validate(&self, key: &str) -> Result<()> {
        if !(self.lr > 0.0 && self.lr.is_finite()) {
            return Err(RetargetError::param(format!("{key}.lr"), "must be > 0"));
        }
        if self.smooth_size.is_multiple_of(2) {
            return Err(RetargetError::param(
                format!("{key}.smooth_size"),
                "must be odd",
            ));
        }
        if !(self.foot_level.is_finite() && self.foot_level >= 0.0) {
            return Err(RetargetError::param(
                format!("{key}.foot_level"),
                "must be finite and >= 0",
            ));
        }
        if !(self.smooth_sigma > 0.0 && self.dof_reg >= 0.0) {
            return Err(RetargetError::param(
                key,
                "smooth_sigma must be > 0 and dof_reg ≥ 0",
            ));
        }
        Ok(())
    }
}

/// What one robot is fitted to.
#[derive(Debug, Clone)]
pub struct FitTargets {
    /// Per frame, the target position of each fitted keypoint (`T × K`).
    pub points: Vec<Vec<V3>>,
    /// Per frame, the target pelvis (root translation before the shared offset).
    pub pelvis: Vec<V3>,
    /// Per frame, the target root orientation (its heading initialises `φ`).
    pub root_rot: Vec<UnitQuaternion<f64>>,
}

impl FitTargets {
    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.points.len()
    }
}

pub use interplay_robot::RobotMotion;

/// Lowers the whole motion so the lowest collision point at frame 0 is at z = 0.
pub fn ground(motion: &mut RobotMotion, model: &RobotModel, shapes: &CollisionSet) -> Result<()> {
    if motion.frames() == 0 {
        return Ok(());
    }
    let poses = model.fk(&motion.root(0), motion.q_at(0, model.dof()))?;
    let low = shapes.lowest_z(&poses);
    for p in &mut motion.root_pos {
        p.z -= low;
    }
    Ok(())
}

/// One robot's fit problem: robot, fitted keypoints and targets.
pub struct FitProblem<'a> {
    /// The robot.
    pub robot: &'a Robot,
    /// The fitted keypoints (in target order).
    pub keypoints: KeypointSet,
    /// The targets.
    pub targets: FitTargets,
}

/// Per-frame FK results for one robot.
pub(crate) struct FrameEval {
    pub points: Vec<V3>,
    pub jac: DMatrix<f64>,
}

/// Parameter layout of one robot: `[q (T·dof) | φ (T·3) | Δ (3)]`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Layout {
    pub frames: usize,
    pub dof: usize,
}

impl Layout {
    pub fn len(&self) -> usize {
        self.frames * (self.dof + 3) + 3
    }
    pub fn q(&self, t: usize) -> std::ops::Range<usize> {
        t * self.dof..(t + 1) * self.dof
    }
    pub fn phi(&self, t: usize) -> usize {
        self.frames * self.dof + 3 * t
    }
    pub fn offset(&self) -> usize {
        self.frames * (self.dof + 3)
    }
}

fn v3(x: &[f64], i: usize) -> V3 {
    V3::new(x[i], x[i + 1], x[i + 2])
}

impl<'a> FitProblem<'a> {
    /// Checks that targets and keypoints agree.
    pub fn new(robot: &'a Robot, keypoints: KeypointSet, targets: FitTargets) -> Result<Self> {
        let (t, k) = (targets.frames(), keypoints.len());
        if t == 0 || targets.pelvis.len() != t || targets.root_rot.len() != t {
            return Err(RetargetError::param(
                "targets",
                "frame counts disagree or are zero",
            ));
        }
        if let Some(bad) = targets.points.iter().position(|p| p.len() != k) {
            return Err(RetargetError::param(
                "targets",
                format!("frame {bad} has the wrong keypoint count"),
            ));
        }
        Ok(Self {
            robot,
            keypoints,
            targets,
        })
    }

    pub(crate) fn layout(&self) -> Layout {
        Layout {
            frames: self.targets.frames(),
            dof: self.robot.model.dof(),
        }
    }

    /// The initial parameter vector (q = 0, φ = heading of the target root, Δ = 0).
    pub(crate) fn initial(&self) -> Vec<f64> {
        let l = self.layout();
        let mut x = vec![0.0; l.len()];
        for t in 0..l.frames {
            let phi = heading(&self.targets.root_rot[t]).scaled_axis();
            x[l.phi(t)..l.phi(t) + 3].copy_from_slice(phi.as_slice());
        }
        x
    }

    pub(crate) fn root(&self, x: &[f64], t: usize) -> Isometry3<f64> {
        let l = self.layout();
        let pos = self.targets.pelvis[t] + v3(x, l.offset());
        Isometry3::from_parts(Translation3::from(pos), exp(&v3(x, l.phi(t))))
    }

    /// FK and keypoint Jacobians of every frame.
    pub(crate) fn evaluate(&self, x: &[f64]) -> Result<Vec<FrameEval>> {
        let l = self.layout();
        let model = &self.robot.model;
        let mut poses = Vec::new();
        (0..l.frames)
            .map(|t| {
                model.fk_into(&self.root(x, t), &x[l.q(t)], &mut poses)?;
                let points = self.keypoints.positions(&poses)?;
                let mut jac = DMatrix::zeros(3 * self.keypoints.len(), ROOT_DOF + l.dof);
                model.keypoint_jacobian_into(&self.keypoints, &poses, &mut jac)?;
                Ok(FrameEval { points, jac })
            })
            .collect()
    }

    /// Keypoint term: its value and `∂L/∂p` per frame and keypoint (added to `gp`).
    pub(crate) fn keypoint_term(&self, evals: &[FrameEval], gp: &mut [Vec<V3>]) -> f64 {
        let n = (evals.len() * self.keypoints.len()) as f64;
        let mut loss = 0.0;
        for ((e, tgt), g) in evals.iter().zip(&self.targets.points).zip(gp.iter_mut()) {
            for ((p, q), gk) in e.points.iter().zip(tgt).zip(g.iter_mut()) {
                let d = p - q;
                let norm = d.norm();
                loss += norm / n;
                if norm > 1e-12 {
                    *gk += d / (norm * n);
                }
            }
        }
        loss
    }

    /// Pulls `∂L/∂p` back to the parameters and adds the `q²` regulariser; returns its value.
    pub(crate) fn backprop(
        &self,
        x: &[f64],
        evals: &[FrameEval],
        gp: &[Vec<V3>],
        dof_reg: f64,
        grad: &mut [f64],
    ) -> f64 {
        let l = self.layout();
        grad.iter_mut().for_each(|g| *g = 0.0);
        let off = l.offset();
        for (t, (e, g)) in evals.iter().zip(gp).enumerate() {
            let flat =
                DVector::from_iterator(3 * g.len(), g.iter().flat_map(|v| v.iter().copied()));
            let gx = e.jac.tr_mul(&flat);
            for i in 0..3 {
                grad[off + i] += gx[i];
            }
            let g_local = V3::new(gx[3], gx[4], gx[5]);
            let g_phi = right_jacobian(&v3(x, l.phi(t))).tr_mul(&g_local);
            grad[l.phi(t)..l.phi(t) + 3].copy_from_slice(g_phi.as_slice());
            for (j, gi) in l.q(t).zip(ROOT_DOF..) {
                grad[j] = gx[gi];
            }
        }
        let n = (l.frames * l.dof) as f64;
        let mut reg = 0.0;
        for t in 0..l.frames {
            for j in l.q(t) {
                reg += dof_reg * x[j] * x[j] / n;
                grad[j] += 2.0 * dof_reg * x[j] / n;
            }
        }
        reg
    }

    /// Clamps and smooths the joint angles of `x` in place.
    pub(crate) fn project(&self, x: &mut [f64], kernel: &[f64]) {
        let l = self.layout();
        let q = &mut x[..l.frames * l.dof];
        for t in 0..l.frames {
            self.robot.model.clamp_to_limits(&mut q[l.q(t)]);
        }
        // A convex combination of in-range values stays in range.
        smooth_frames(q, l.dof, kernel);
    }

    /// The motion encoded by `x`.
    pub(crate) fn motion(&self, x: &[f64]) -> RobotMotion {
        let l = self.layout();
        let roots: Vec<Isometry3<f64>> = (0..l.frames).map(|t| self.root(x, t)).collect();
        RobotMotion {
            root_pos: roots.iter().map(|r| r.translation.vector).collect(),
            root_rot: roots.iter().map(|r| r.rotation).collect(),
            q: x[..l.frames * l.dof].to_vec(),
            contact: Vec::new(),
        }
    }
}

/// Distance of the foot-level points from the foot origin (m).
const FOOT_LEVEL_ARM: f64 = 0.1;

/// `problem` with three keypoints per foot link appended after the fitted ones (origin,
/// origin + a·x, origin + a·y in the foot frame): their FK and Jacobians then come with the
/// fitted keypoints', and the keypoint term ignores them (it stops at the targets' count).
fn with_foot_points<'a>(problem: &FitProblem<'a>) -> FitProblem<'a> {
    let model = &problem.robot.model;
    let mut keypoints = problem.keypoints.clone();
    for foot in &problem.robot.config.feet {
        let Some(link) = model.link_index(foot) else {
            continue;
        };
        for (i, offset) in [V3::zeros(), V3::x(), V3::y()].into_iter().enumerate() {
            keypoints.points.push(interplay_robot::Keypoint {
                name: format!("{foot}#level{i}"),
                link,
                offset: offset * FOOT_LEVEL_ARM,
            });
        }
    }
    FitProblem {
        robot: problem.robot,
        keypoints,
        targets: problem.targets.clone(),
    }
}

/// The foot-level term over the points [`with_foot_points`] appended from index `first`:
/// its value, and `∂L/∂p` added to `gp`.
fn foot_level_term(evals: &[FrameEval], first: usize, weight: f64, gp: &mut [Vec<V3>]) -> f64 {
    let feet = evals.first().map_or(0, |e| (e.points.len() - first) / 3);
    if feet == 0 || weight == 0.0 {
        return 0.0;
    }
    let n = (evals.len() * feet) as f64;
    let a2 = FOOT_LEVEL_ARM * FOOT_LEVEL_ARM;
    let mut loss = 0.0;
    for (e, g) in evals.iter().zip(gp.iter_mut()) {
        for f in 0..feet {
            let o = first + 3 * f;
            for side in [o + 1, o + 2] {
                let dz = e.points[side].z - e.points[o].z;
                loss += weight * dz * dz / (a2 * n);
                let d = 2.0 * weight * dz / (a2 * n);
                g[side].z += d;
                g[o].z -= d;
            }
        }
    }
    loss
}

/// Total loss and gradients of one or two robots (two with an optional interaction term).
pub(crate) fn loss_grad(
    problems: &[FitProblem<'_>],
    ic: Option<&IcTerm>,
    xs: &[Vec<f64>],
    (dof_reg, foot_level): (f64, f64),
    grads: &mut [Vec<f64>],
) -> Result<f64> {
    let evals: Vec<Vec<FrameEval>> = problems
        .iter()
        .zip(xs)
        .map(|(p, x)| p.evaluate(x))
        .collect::<Result<_>>()?;
    let mut gps: Vec<Vec<Vec<V3>>> = problems
        .iter()
        .map(|p| vec![vec![V3::zeros(); p.keypoints.len()]; p.targets.frames()])
        .collect();
    let mut loss = 0.0;
    for ((p, e), gp) in problems.iter().zip(&evals).zip(gps.iter_mut()) {
        loss += p.keypoint_term(e, gp);
        let fitted = p.targets.points.first().map_or(0, Vec::len);
        loss += foot_level_term(e, fitted, foot_level, gp);
    }
    if let (Some(ic), [e0, e1]) = (ic, evals.as_slice()) {
        let (g0, g1) = gps.split_at_mut(1);
        loss += ic.loss_grad(
            |t| e0[t].points.as_slice(),
            |t| e1[t].points.as_slice(),
            &mut g0[0],
            &mut g1[0],
        );
    }
    for (((p, x), (e, gp)), g) in problems
        .iter()
        .zip(xs)
        .zip(evals.iter().zip(&gps))
        .zip(grads.iter_mut())
    {
        loss += p.backprop(x, e, gp, dof_reg, g);
    }
    Ok(loss)
}

/// Fits one robot (PHC) or two robots jointly (with `ic`, PHC + IC).
pub fn fit_motions(
    problems: &[FitProblem<'_>],
    ic: Option<&IcTerm>,
    params: &MotionFitParams,
    clip: &str,
) -> Result<(Vec<RobotMotion>, f64)> {
    params.validate("motion_fit")?;
    let leveled: Vec<FitProblem<'_>>;
    let problems = if params.foot_level > 0.0 {
        leveled = problems.iter().map(with_foot_points).collect();
        &leveled[..]
    } else {
        problems
    };
    let kernel = gaussian_kernel(params.smooth_size, params.smooth_sigma);
    let mut xs: Vec<Vec<f64>> = problems.iter().map(FitProblem::initial).collect();
    let mut grads: Vec<Vec<f64>> = xs.iter().map(|x| vec![0.0; x.len()]).collect();
    let mut adams: Vec<Adam<f64>> = xs.iter().map(|x| Adam::new(x.len(), params.lr)).collect();
    let mut loss = f64::NAN;
    for _ in 0..params.iterations {
        loss = loss_grad(
            problems,
            ic,
            &xs,
            (params.dof_reg, params.foot_level),
            &mut grads,
        )?;
        if !loss.is_finite() {
            return Err(RetargetError::NonFinite {
                clip: clip.into(),
                stage: "motion fit",
            });
        }
        for (((x, g), adam), p) in xs.iter_mut().zip(&grads).zip(&mut adams).zip(problems) {
            adam.step(x, g);
            p.project(x, &kernel);
        }
    }
    let mut out = Vec::with_capacity(problems.len());
    for (p, x) in problems.iter().zip(&xs) {
        let mut m = p.motion(x);
        if params.ground {
            ground(
                &mut m,
                &p.robot.model,
                &CollisionSet::of_model(&p.robot.model),
            )?;
        }
        out.push(m);
    }
    Ok((out, loss))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A fit problem whose targets come from robot FK of known, smooth joint angles.
    pub(crate) fn fk_problem(
        robot: &Robot,
        frames: usize,
        shift: V3,
        seed: f64,
    ) -> (FitProblem<'_>, RobotMotion) {
        let model = &robot.model;
        let dof = model.dof();
        let (lo, hi) = model.position_limits();
        let mut q = vec![0.0; frames * dof];
        for t in 0..frames {
            for j in 0..dof {
                let mid = 0.5 * (lo[j] + hi[j]).clamp(-1.0, 1.0);
                let amp = 0.25 * (hi[j] - lo[j]).min(2.0);
                let phase = 0.7 * j as f64 + seed;
                q[t * dof + j] = (mid + amp * (0.08 * t as f64 + phase).sin()).clamp(lo[j], hi[j]);
            }
        }
        let roots: Vec<Isometry3<f64>> = (0..frames)
            .map(|t| {
                let yaw =
                    UnitQuaternion::from_axis_angle(&V3::z_axis(), 0.3 + 0.01 * t as f64 + seed);
                let tilt = UnitQuaternion::from_axis_angle(&V3::y_axis(), 0.05);
                Isometry3::from_parts(
                    Translation3::from(shift + V3::new(0.01 * t as f64, 0.0, 1.0)),
                    yaw * tilt,
                )
            })
            .collect();
        let pairs = &robot.resolved().smpl_pairs;
        let keypoints = KeypointSet {
            points: pairs
                .iter()
                .map(|&(k, _)| robot.keypoints().points[k].clone())
                .collect(),
        };
        let points = (0..frames)
            .map(|t| {
                model
                    .keypoint_positions(&keypoints, &roots[t], &q[t * dof..(t + 1) * dof])
                    .expect("fk")
            })
            .collect();
        let truth = RobotMotion {
            root_pos: roots.iter().map(|r| r.translation.vector).collect(),
            root_rot: roots.iter().map(|r| r.rotation).collect(),
            q,
            contact: Vec::new(),
        };
        let targets = FitTargets {
            points,
            pelvis: truth
                .root_pos
                .iter()
                .map(|p| p + V3::new(0.02, -0.01, 0.03))
                .collect(),
            root_rot: truth.root_rot.clone(),
        };
        (
            FitProblem::new(robot, keypoints, targets).expect("problem"),
            truth,
        )
    }

    pub(crate) fn perturbed(x: &[f64], seed: f64) -> Vec<f64> {
        x.iter()
            .enumerate()
            .map(|(i, v)| v + 0.2 * ((i as f64) * 1.37 + seed).sin())
            .collect()
    }

    #[test]
    fn gradient_matches_finite_differences() {
        let robot = Robot::h1();
        let (p, _) = fk_problem(&robot, 3, V3::zeros(), 0.0);
        let x = perturbed(&p.initial(), 0.5);
        // Without and with the foot-level term (its points appended as the fit does).
        for (problem, weights) in [
            (fk_problem(&robot, 3, V3::zeros(), 0.0).0, (0.01, 0.0)),
            (with_foot_points(&p), (0.01, 0.7)),
        ] {
            let problems = [problem];
            let mut g = vec![vec![0.0; x.len()]];
            let l = loss_grad(&problems, None, std::slice::from_ref(&x), weights, &mut g);
            l.expect("grad");
            let h = 1e-6;
            let mut scratch = vec![vec![0.0; x.len()]];
            for i in 0..x.len() {
                let (mut xp, mut xm) = (x.clone(), x.clone());
                xp[i] += h;
                xm[i] -= h;
                let lp = loss_grad(&problems, None, &[xp], weights, &mut scratch).expect("loss");
                let lm = loss_grad(&problems, None, &[xm], weights, &mut scratch).expect("loss");
                let fd = (lp - lm) / (2.0 * h);
                assert!(
                    (fd - g[0][i]).abs() < 1e-6,
                    "{weights:?} param {i}: fd {fd} vs {}",
                    g[0][i]
                );
            }
        }
    }

    /// Foot tilt (degrees) of every foot link over a motion: the angle between the link's z
    /// axis and the world's.
    fn foot_tilts(robot: &Robot, m: &RobotMotion) -> Vec<f64> {
        let dof = robot.model.dof();
        let feet: Vec<usize> = robot
            .config
            .feet
            .iter()
            .filter_map(|f| robot.model.link_index(f))
            .collect();
        (0..m.frames())
            .flat_map(|t| {
                let poses = robot.model.fk(&m.root(t), m.q_at(t, dof)).expect("fk");
                feet.iter()
                    .map(|&f| {
                        (poses[f].rotation * V3::z())
                            .z
                            .clamp(-1.0, 1.0)
                            .acos()
                            .to_degrees()
                    })
                    .collect::<Vec<_>>()
            })
            .collect()
    }

    #[test]
    fn foot_level_term_flattens_feet_the_keypoints_tip() {
        // Targets from robot FK of a pose with both ankles pitched 0.4 rad (23°): the keypoints
        // alone reproduce the tilt; with the foot-level term the fitted feet end up level
        // (the same FK targets are reached elsewhere, e.g. by the knees and hips).
        let robot = Robot::h1();
        let dof = robot.model.dof();
        let frames = 2;
        let mut q = vec![0.0; frames * dof];
        for t in 0..frames {
            for name in ["left_ankle_joint", "right_ankle_joint"] {
                let j = robot.model.dof_index(name).expect("ankle");
                q[t * dof + j] = 0.4;
            }
        }
        let truth = RobotMotion {
            root_pos: vec![V3::new(0.0, 0.0, 1.0); frames],
            root_rot: vec![UnitQuaternion::identity(); frames],
            q,
            contact: Vec::new(),
        };
        let keypoints = KeypointSet {
            points: robot
                .config
                .smpl_correspondence
                .iter()
                .filter_map(|(k, _)| robot.keypoints().index(k))
                .map(|k| robot.keypoints().points[k].clone())
                .collect(),
        };
        let points = (0..frames)
            .map(|t| {
                let poses = robot
                    .model
                    .fk(&truth.root(t), truth.q_at(t, dof))
                    .expect("fk");
                keypoints.positions(&poses).expect("points")
            })
            .collect();
        let targets = FitTargets {
            points,
            pelvis: truth.root_pos.clone(),
            root_rot: truth.root_rot.clone(),
        };
        let fit = |foot_level: f64| {
            let p = FitProblem::new(&robot, keypoints.clone(), targets.clone()).expect("problem");
            let params = MotionFitParams {
                ground: false,
                foot_level,
                ..Default::default()
            };
            let (m, _) = fit_motions(std::slice::from_ref(&p), None, &params, "t").expect("fit");
            foot_tilts(&robot, &m[0])
        };
        let plain = fit(0.0);
        let level = fit(1.0);
        assert!(
            plain.iter().all(|t| *t > 15.0),
            "keypoints alone: {plain:?}"
        );
        assert!(level.iter().all(|t| *t < 3.0), "with foot_level: {level:?}");
    }

    #[test]
    fn two_robot_gradient_matches_finite_differences() {
        let robot = Robot::h1();
        let (pa, _) = fk_problem(&robot, 2, V3::zeros(), 0.0);
        let (pb, _) = fk_problem(&robot, 2, V3::new(0.6, 0.1, 0.0), 1.0);
        // Upper-body indices among the 16 PHC pairs: shoulders, elbows, hands, head.
        let idx = vec![7, 8, 9, 10, 11, 12, 13];
        let params = crate::interaction::IcParams {
            weight: 2.0,
            ..crate::interaction::IcParams::default()
        };
        let term = IcTerm::new(
            &params,
            [idx.clone(), idx],
            &pa.targets.points,
            &pb.targets.points,
        );
        let xs = vec![perturbed(&pa.initial(), 0.1), perturbed(&pb.initial(), 0.9)];
        let problems = [pa, pb];
        let mut g: Vec<Vec<f64>> = xs.iter().map(|x| vec![0.0; x.len()]).collect();
        let mut scratch = g.clone();
        loss_grad(&problems, Some(&term), &xs, (0.01, 0.0), &mut g).expect("grad");
        let h = 1e-6;
        for r in 0..2 {
            for i in 0..xs[r].len() {
                let (mut xp, mut xm) = (xs.clone(), xs.clone());
                xp[r][i] += h;
                xm[r][i] -= h;
                let lp = loss_grad(&problems, Some(&term), &xp, (0.01, 0.0), &mut scratch)
                    .expect("loss");
                let lm = loss_grad(&problems, Some(&term), &xm, (0.01, 0.0), &mut scratch)
                    .expect("loss");
                let fd = (lp - lm) / (2.0 * h);
                assert!(
                    (fd - g[r][i]).abs() < 1e-6,
                    "robot {r} param {i}: fd {fd} vs {}",
                    g[r][i]
                );
            }
        }
    }
}
