//! Reference-motion export: one npz per robot pair.
//!
//! # Schema (`A` = 2 agents `humanoid_0`, `humanoid_1`; `T` frames; `J` joints; `L` links;
//! `K` keypoints; all `float64` unless noted; world frame z-up, SI units)
//!
//! | key | shape | meaning |
//! |---|---|---|
//! | `fps` | `(1,)` | frames per second |
//! | `agent_names`, `joint_names`, `body_names`, `keypoint_names` | uint8 | UTF-8 JSON lists of names (joint order = the model's `q` order, MJCF depth-first for H1) |
//! | `joint_pos`, `joint_vel` | `(A, T, J)` | joint angles (rad) and velocities (rad/s) |
//! | `root_pos_w` | `(A, T, 3)` | pelvis position |
//! | `root_quat_w` | `(A, T, 4)` | pelvis orientation, **w, x, y, z** |
//! | `body_pos_w`, `body_quat_w` | `(A, T, L, 3/4)` | link poses (quaternions w, x, y, z) |
//! | `body_lin_vel_w`, `body_ang_vel_w` | `(A, T, L, 3)` | link linear / angular velocity, world frame |
//! | `keypoints_w` | `(A, T, K, 3)` | all keypoints (links then extended points) |
//! | `contact_mask` | `(A, T, L)` float32 | 1 where the link is in intended contact |
//! | `provenance` | uint8 | UTF-8 JSON: method, params, source clip, input hash, versions |
//!
//! Velocities use consistent finite differences: central `(x_{t+1} − x_{t−1}) / 2Δt` inside,
//! one-sided at the ends; angular velocities `log(q_{t+1} q_{t−1}⁻¹) / 2Δt` (world frame).

use crate::error::Result;
use crate::motion_fit::RobotMotion;
use interplay_human::npz::{NpzIn, NpzOut};
use interplay_robot::{Robot, quat_wxyz};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use std::path::Path;

type V3 = Vector3<f64>;

/// Agent names, in file order.
pub const AGENT_NAMES: [&str; 2] = ["humanoid_0", "humanoid_1"];

/// Finite-difference derivative of a sequence of vectors (central inside, one-sided ends).
pub fn fd_linear<const N: usize>(x: &[[f64; N]], fps: f64) -> Vec<[f64; N]> {
    let n = x.len();
    (0..n)
        .map(|t| {
            if n < 2 {
                return [0.0; N];
            }
            let (a, b) = (t.saturating_sub(1), (t + 1).min(n - 1));
            let dt = (b - a) as f64 / fps;
            std::array::from_fn(|i| (x[b][i] - x[a][i]) / dt)
        })
        .collect()
}

/// World angular velocity of a rotation sequence by the same finite-difference stencil.
pub fn fd_angular(q: &[UnitQuaternion<f64>], fps: f64) -> Vec<V3> {
    let n = q.len();
    (0..n)
        .map(|t| {
            if n < 2 {
                return V3::zeros();
            }
            let (a, b) = (t.saturating_sub(1), (t + 1).min(n - 1));
            (q[b] * q[a].inverse()).scaled_axis() * fps / (b - a) as f64
        })
        .collect()
}

/// One agent's motion with what forward kinematics adds for the npz: link poses and keypoints.
struct Kinematics {
    /// Link poses per frame.
    body: Vec<Vec<Isometry3<f64>>>,
    /// Keypoints per frame.
    keypoints: Vec<Vec<V3>>,
}

impl Kinematics {
    /// Runs FK over `motion`.
    fn of(robot: &Robot, motion: &RobotMotion) -> Result<Self> {
        let model = &robot.model;
        let dof = model.dof();
        let mut body = Vec::with_capacity(motion.frames());
        let mut keypoints = Vec::with_capacity(motion.frames());
        for t in 0..motion.frames() {
            let poses = model.fk(&motion.root(t), motion.q_at(t, dof))?;
            keypoints.push(robot.keypoints().positions(&poses)?);
            body.push(poses);
        }
        Ok(Self { body, keypoints })
    }
}

/// Writes a pair's reference npz (schema in the module docs): the two motions, with their
/// contact masks, and what forward kinematics and finite differences give.
pub fn write_pair_npz(
    path: &Path,
    robot: &Robot,
    fps: f64,
    motions: &[RobotMotion; 2],
    provenance: &serde_json::Value,
) -> Result<()> {
    let model = &robot.model;
    let kinematics = [
        Kinematics::of(robot, &motions[0])?,
        Kinematics::of(robot, &motions[1])?,
    ];
    let (t, j, l, k) = (
        motions[0].frames(),
        model.dof(),
        model.links.len(),
        robot.keypoints().len(),
    );
    let mut out = NpzOut::new();
    out.f64("fps", &[1], vec![fps])?;
    let json = |v: Vec<&str>| serde_json::to_string(&v).unwrap_or_default();
    out.utf8("agent_names", &json(AGENT_NAMES.to_vec()));
    out.utf8("joint_names", &json(model.dof_names()));
    out.utf8(
        "body_names",
        &json(model.links.iter().map(|x| x.name.as_str()).collect()),
    );
    out.utf8("keypoint_names", &json(robot.keypoints().names()));
    out.utf8("provenance", &provenance.to_string());
    let mut cols: [Vec<f64>; 9] = Default::default();
    let mut mask = Vec::new();
    for (motion, a) in motions.iter().zip(&kinematics) {
        let qs: Vec<[f64; 1]> = motion.q.iter().map(|&q| [q]).collect();
        let per_joint: Vec<Vec<[f64; 1]>> = (0..j)
            .map(|jj| (0..t).map(|tt| qs[tt * j + jj]).collect())
            .collect();
        let vel: Vec<Vec<[f64; 1]>> = per_joint.iter().map(|s| fd_linear(s, fps)).collect();
        cols[0].extend_from_slice(&motion.q);
        cols[1].extend(
            (0..t)
                .flat_map(|tt| (0..j).map(move |jj| (tt, jj)))
                .map(|(tt, jj)| vel[jj][tt][0]),
        );
        for tt in 0..t {
            let root = &a.body[tt][0];
            cols[2].extend(root.translation.vector.iter());
            cols[3].extend(quat_wxyz(&root.rotation));
        }
        let lin: Vec<Vec<[f64; 3]>> = (0..l)
            .map(|li| {
                fd_linear(
                    &(0..t)
                        .map(|tt| a.body[tt][li].translation.vector.into())
                        .collect::<Vec<_>>(),
                    fps,
                )
            })
            .collect();
        let ang: Vec<Vec<V3>> = (0..l)
            .map(|li| {
                fd_angular(
                    &(0..t).map(|tt| a.body[tt][li].rotation).collect::<Vec<_>>(),
                    fps,
                )
            })
            .collect();
        for tt in 0..t {
            for li in 0..l {
                cols[4].extend(a.body[tt][li].translation.vector.iter());
                cols[5].extend(quat_wxyz(&a.body[tt][li].rotation));
                cols[6].extend(lin[li][tt]);
                cols[7].extend(ang[li][tt].iter());
            }
            cols[8].extend(a.keypoints[tt].iter().flat_map(|p| p.iter().copied()));
            mask.extend((0..l).map(|li| {
                if motion
                    .contact
                    .get(tt)
                    .and_then(|m| m.get(li))
                    .copied()
                    .unwrap_or(false)
                {
                    1.0
                } else {
                    0.0
                }
            }));
        }
    }
    let [jp, jv, rp, rq, bp, bq, bl, ba, kp] = cols;
    out.f64("joint_pos", &[2, t, j], jp)?;
    out.f64("joint_vel", &[2, t, j], jv)?;
    out.f64("root_pos_w", &[2, t, 3], rp)?;
    out.f64("root_quat_w", &[2, t, 4], rq)?;
    out.f64("body_pos_w", &[2, t, l, 3], bp)?;
    out.f64("body_quat_w", &[2, t, l, 4], bq)?;
    out.f64("body_lin_vel_w", &[2, t, l, 3], bl)?;
    out.f64("body_ang_vel_w", &[2, t, l, 3], ba)?;
    out.f64("keypoints_w", &[2, t, k, 3], kp)?;
    out.f32("contact_mask", &[2, t, l], &mask)?;
    out.write(path)?;
    Ok(())
}

/// Reads back the provenance JSON of a reference npz.
pub fn read_provenance(path: &Path) -> Result<serde_json::Value> {
    let mut npz = NpzIn::open(path)?;
    let text = npz.utf8("provenance")?;
    serde_json::from_str(&text).map_err(|e| crate::error::RetargetError::File {
        path: path.to_path_buf(),
        message: format!("key `provenance`: {e}"),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_fd_recovers_constant_velocity_and_one_sided_ends() {
        let x: Vec<[f64; 2]> = (0..5)
            .map(|t| [0.1 * t as f64, 3.0 - 0.2 * t as f64])
            .collect();
        let v = fd_linear(&x, 30.0);
        for vt in &v {
            assert!((vt[0] - 3.0).abs() < 1e-9 && (vt[1] + 6.0).abs() < 1e-9);
        }
        let sq: Vec<[f64; 1]> = (0..4).map(|t| [(t * t) as f64]).collect();
        let v = fd_linear(&sq, 1.0);
        assert_eq!(
            v.iter().map(|a| a[0]).collect::<Vec<_>>(),
            vec![1.0, 2.0, 4.0, 5.0]
        );
    }

    #[test]
    fn angular_fd_recovers_a_constant_rate() {
        let w = V3::new(0.3, -1.2, 0.5);
        let q: Vec<UnitQuaternion<f64>> = (0..6)
            .map(|t| UnitQuaternion::from_scaled_axis(w * (t as f64 / 50.0)))
            .collect();
        for v in fd_angular(&q, 50.0) {
            assert!((v - w).norm() < 1e-9, "{v:?}");
        }
    }
}
