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

/// One agent's arrays of the npz (schema in the module docs), without the agent axis.
struct AgentArrays {
    /// `(T, J)`, `(T, J)`, `(T, 3)`, `(T, 4)`, `(T, L, 3)`, `(T, L, 4)`, `(T, L, 3)`,
    /// `(T, L, 3)`, `(T, K, 3)`, in the order of [`ARRAY_KEYS`].
    cols: [Vec<f64>; 9],
    /// `(T, L)`, 0 or 1 (written as float32).
    mask: Vec<f64>,
}

/// The per-agent float64 arrays, in file order (`contact_mask` is float32).
const ARRAY_KEYS: [&str; 9] = [
    "joint_pos",
    "joint_vel",
    "root_pos_w",
    "root_quat_w",
    "body_pos_w",
    "body_quat_w",
    "body_lin_vel_w",
    "body_ang_vel_w",
    "keypoints_w",
];

impl AgentArrays {
    fn of(robot: &Robot, motion: &RobotMotion, fps: f64) -> Result<Self> {
        let a = Kinematics::of(robot, motion)?;
        let model = &robot.model;
        let (t, j, l) = (motion.frames(), model.dof(), model.links.len());
        let mut cols: [Vec<f64>; 9] = Default::default();
        let mut mask = Vec::new();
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
                let on = motion.contact.get(tt).and_then(|m| m.get(li)).copied();
                if on.unwrap_or(false) { 1.0 } else { 0.0 }
            }));
        }
        Ok(Self { cols, mask })
    }
}

/// The shapes of one agent's arrays (no agent axis), in [`ARRAY_KEYS`] order, then the mask's.
fn array_shapes(robot: &Robot, t: usize) -> [Vec<usize>; 10] {
    let (j, l, k) = (
        robot.model.dof(),
        robot.model.links.len(),
        robot.keypoints().len(),
    );
    [
        vec![t, j],
        vec![t, j],
        vec![t, 3],
        vec![t, 4],
        vec![t, l, 3],
        vec![t, l, 4],
        vec![t, l, 3],
        vec![t, l, 3],
        vec![t, k, 3],
        vec![t, l],
    ]
}

/// The name lists of one robot: `(key, names)`.
fn name_lists(robot: &Robot) -> [(&'static str, String); 3] {
    let json = |v: Vec<&str>| serde_json::to_string(&v).unwrap_or_default();
    let model = &robot.model;
    [
        ("joint_names", json(model.dof_names())),
        (
            "body_names",
            json(model.links.iter().map(|x| x.name.as_str()).collect()),
        ),
        ("keypoint_names", json(robot.keypoints().names())),
    ]
}

/// Writes a pair's reference npz (schema in the module docs): the two motions, with their
/// contact masks, and what forward kinematics and finite differences give. Two robots of one
/// model share arrays with a leading agent axis; a mixed pair (`robots[0]` and `robots[1]`
/// differ) keeps each agent's arrays and names under `<agent>/<key>`.
pub fn write_pair_npz(
    path: &Path,
    robots: [&Robot; 2],
    fps: f64,
    motions: &[RobotMotion; 2],
    provenance: &serde_json::Value,
) -> Result<()> {
    let arrays = [
        AgentArrays::of(robots[0], &motions[0], fps)?,
        AgentArrays::of(robots[1], &motions[1], fps)?,
    ];
    let t = motions[0].frames();
    let json = |v: Vec<&str>| serde_json::to_string(&v).unwrap_or_default();
    let mut out = NpzOut::new();
    out.f64("fps", &[1], vec![fps])?;
    out.utf8("agent_names", &json(AGENT_NAMES.to_vec()));
    let shared = names_of(robots[0]) == names_of(robots[1]);
    if shared {
        for (key, names) in name_lists(robots[0]) {
            out.utf8(key, &names);
        }
    } else {
        out.utf8(
            "robot_names",
            &json(robots.iter().map(|r| r.config.name.as_str()).collect()),
        );
    }
    out.utf8("provenance", &provenance.to_string());
    if shared {
        let shapes = array_shapes(robots[0], t);
        for (i, key) in ARRAY_KEYS.iter().enumerate() {
            let both = [arrays[0].cols[i].as_slice(), &arrays[1].cols[i]].concat();
            out.f64(key, &[&[2][..], &shapes[i]].concat(), both)?;
        }
        let mask = [arrays[0].mask.as_slice(), &arrays[1].mask].concat();
        out.f32("contact_mask", &[&[2][..], &shapes[9]].concat(), &mask)?;
    } else {
        for (a, (robot, arr)) in robots.iter().zip(arrays).enumerate() {
            let agent = AGENT_NAMES[a];
            for (key, names) in name_lists(robot) {
                out.utf8(&format!("{agent}/{key}"), &names);
            }
            let shapes = array_shapes(robot, t);
            for (i, (key, col)) in ARRAY_KEYS.iter().zip(arr.cols).enumerate() {
                out.f64(&format!("{agent}/{key}"), &shapes[i], col)?;
            }
            out.f32(&format!("{agent}/contact_mask"), &shapes[9], &arr.mask)?;
        }
    }
    out.write(path)?;
    Ok(())
}

/// What makes two robots' arrays stackable: the same joints, links and keypoints.
fn names_of(robot: &Robot) -> [String; 3] {
    name_lists(robot).map(|(_, names)| names)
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
