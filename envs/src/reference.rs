//! Reference motions: the env's input type and its control-rate, forward-kinematics view.
//!
//! A [`ReferencePair`] holds one [`RobotMotion`] per agent at a source frame rate: root
//! pose, joint positions (robot `q` order) and per-link contact masks (model link order). The
//! env resamples it to the control rate and runs forward kinematics once at load time
//! ([`ReferenceTrack`]): every control frame then has link poses, link and keypoint velocities
//! (finite differences) and joint velocities, the same [`BodyFrame`] the simulator produces.
//!
//! Rotations are nalgebra `UnitQuaternion<f64>` (i, j, k, w storage); files store w, x, y, z.

use nalgebra::{Isometry3, Translation3, Vector3};

use interplay_robot::{Robot, RobotMotion};

use crate::error::{EnvsError, Result};
use crate::math::angular_velocity;

/// Synchronised reference motions, one per agent (`humanoid_0`, `humanoid_1`, ...): a pair in
/// the paper's task, any number of agents (≥ 1) in general. The scene the env builds has one
/// robot per motion, so the agent count of an env is its clips' agent count.
#[derive(Clone, Debug, PartialEq)]
pub struct ReferencePair {
    /// Clip name (unique in a library).
    pub name: String,
    /// Interaction category (e.g. `hug`, `handshake`); metrics are broken down by it.
    pub category: String,
    /// Source frame rate (Hz).
    pub fps: f64,
    /// One motion per agent, in agent order, each with its contact mask (`frames × links`).
    pub agents: Vec<RobotMotion>,
}

impl ReferencePair {
    /// Number of agents (robots) the pair drives.
    pub fn n_agents(&self) -> usize {
        self.agents.len()
    }
}

/// The kinematic state of one robot at one instant (simulated or reference), world frame.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct BodyFrame {
    /// World pose of every link (model link order; link 0 is the root).
    pub link_pose: Vec<Isometry3<f64>>,
    /// World linear velocity of every link frame origin (m/s).
    pub link_linvel: Vec<Vector3<f64>>,
    /// World angular velocity of every link (rad/s).
    pub link_angvel: Vec<Vector3<f64>>,
    /// World positions of the robot's keypoints (links, then extended points).
    pub keypoints: Vec<Vector3<f64>>,
    /// World velocities of the keypoints (m/s).
    pub keypoint_vel: Vec<Vector3<f64>>,
    /// Joint positions (rad).
    pub q: Vec<f64>,
    /// Joint velocities (rad/s).
    pub qd: Vec<f64>,
}

impl BodyFrame {
    /// The root link pose.
    pub fn root(&self) -> &Isometry3<f64> {
        &self.link_pose[0]
    }
}

/// A reference pair resampled to the control rate with forward kinematics applied.
#[derive(Clone, Debug)]
pub struct ReferenceTrack {
    /// Clip name.
    pub name: String,
    /// Category.
    pub category: String,
    /// Control period (s) between frames.
    pub dt: f64,
    /// `frames[agent][k]`: the reference state at control frame `k`.
    pub frames: Vec<Vec<BodyFrame>>,
    /// `contact[agent][k][link]`: the reference contact mask.
    pub contact: Vec<Vec<Vec<bool>>>,
}

impl ReferenceTrack {
    /// Number of agents.
    pub fn n_agents(&self) -> usize {
        self.frames.len()
    }
    /// Number of control frames.
    pub fn len(&self) -> usize {
        self.frames.first().map_or(0, Vec::len)
    }
    /// Whether the track has no frame.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Duration (s) from the first to the last frame.
    pub fn duration(&self) -> f64 {
        self.len().saturating_sub(1) as f64 * self.dt
    }

    /// Resamples `pair` to the control period `dt` (lerp positions and joints, slerp rotations,
    /// nearest frame for contact masks) and computes link poses, keypoints and velocities.
    /// `robots` has one robot per agent of the pair (agents may be different robots).
    pub fn build(pair: &ReferencePair, robots: &[&Robot], dt: f64) -> Result<Self> {
        pair.validate(robots)?;
        let src_frames = pair.agents[0].root_pos.len();
        let duration = (src_frames - 1) as f64 / pair.fps;
        let n = (duration / dt + 1e-9).floor() as usize + 1;
        let mut frames = vec![Vec::new(); pair.n_agents()];
        let mut contact = vec![Vec::new(); pair.n_agents()];
        for (a, (motion, robot)) in pair.agents.iter().zip(robots).enumerate() {
            let mut roots = Vec::with_capacity(n);
            let mut qs = Vec::with_capacity(n);
            for k in 0..n {
                let s = (k as f64 * dt * pair.fps).min((src_frames - 1) as f64);
                let (root, q, mask) = sample(motion, s, robot.model.dof());
                roots.push(root);
                qs.push(q);
                contact[a].push(mask);
            }
            frames[a] = kinematic_frames(robot, &roots, &qs, dt)?;
        }
        Ok(ReferenceTrack {
            name: pair.name.clone(),
            category: pair.category.clone(),
            dt,
            frames,
            contact,
        })
    }
}

/// The interpolated root pose and joints and the nearest contact mask of `motion` at
/// fractional frame `s`.
fn sample(motion: &RobotMotion, s: f64, dof: usize) -> (Isometry3<f64>, Vec<f64>, Vec<bool>) {
    let last = motion.frames() - 1;
    let i0 = (s.floor() as usize).min(last);
    let i1 = (i0 + 1).min(last);
    let u = s - i0 as f64;
    let pos = motion.root_pos[i0].lerp(&motion.root_pos[i1], u);
    let rot = motion.root_rot[i0].slerp(&motion.root_rot[i1], u);
    let q = motion
        .q_at(i0, dof)
        .iter()
        .zip(motion.q_at(i1, dof))
        .map(|(a, b)| a + (b - a) * u)
        .collect();
    let mask = motion.contact[if u < 0.5 { i0 } else { i1 }].clone();
    (Isometry3::from_parts(Translation3::from(pos), rot), q, mask)
}

impl ReferencePair {
    /// Checks the agent count, frame counts, vector lengths and finiteness against `robots`
    /// (one per agent).
    pub fn validate(&self, robots: &[&Robot]) -> Result<()> {
        let bad = |m: String| Err(EnvsError::reference(&self.name, m));
        if !(self.fps.is_finite() && self.fps > 0.0) {
            return bad(format!("fps must be finite and > 0, got {}", self.fps));
        }
        let Some(first) = self.agents.first() else {
            return bad("has no agent".into());
        };
        let t = first.frames();
        if t < 2 {
            return bad(format!("needs at least 2 frames, got {t}"));
        }
        if robots.len() != self.agents.len() {
            return bad(format!(
                "has {} agents, but {} robots were given",
                self.agents.len(),
                robots.len()
            ));
        }
        for (a, (m, robot)) in self.agents.iter().zip(robots).enumerate() {
            let (dof, links) = (robot.model.dof(), robot.model.links.len());
            let lens = [
                ("root_pos", m.root_pos.len()),
                ("root_rot", m.root_rot.len()),
                ("contact", m.contact.len()),
            ];
            if let Some((what, len)) = lens.iter().find(|(_, l)| *l != t) {
                return bad(format!("agent {a}: {what} has {len} frames, expected {t}"));
            }
            if m.q.len() != t * dof {
                return bad(format!(
                    "agent {a}: {} joint values, expected {t} frames × {dof} joints",
                    m.q.len()
                ));
            }
            if let Some(i) = m.q.iter().position(|v| !v.is_finite()) {
                return bad(format!(
                    "agent {a}: joint {} of frame {} is not finite",
                    i % dof,
                    i / dof
                ));
            }
            if let Some(f) = m.contact.iter().position(|c| c.len() != links) {
                return bad(format!(
                    "agent {a}: contact[{f}] has {} links, expected {links}",
                    m.contact[f].len()
                ));
            }
            if let Some(f) = m
                .root_pos
                .iter()
                .position(|p| !p.iter().all(|v| v.is_finite()))
            {
                return bad(format!("agent {a}: root_pos[{f}] is not finite"));
            }
            if let Some(f) = m
                .root_rot
                .iter()
                .position(|r| !r.coords.iter().all(|v| v.is_finite()))
            {
                return bad(format!("agent {a}: root_rot[{f}] is not finite"));
            }
        }
        Ok(())
    }
}

/// Body frames along a trajectory of root poses and joint positions sampled every `dt`:
/// FK for poses and keypoints, central finite differences for velocities (one-sided at the
/// ends).
pub fn kinematic_frames(
    robot: &Robot,
    roots: &[Isometry3<f64>],
    qs: &[Vec<f64>],
    dt: f64,
) -> Result<Vec<BodyFrame>> {
    let kps = robot.keypoints();
    let mut frames = Vec::with_capacity(roots.len());
    for (root, q) in roots.iter().zip(qs) {
        let link_pose = robot.model.fk(root, q)?;
        let keypoints = kps.positions(&link_pose)?;
        frames.push(BodyFrame {
            link_pose,
            keypoints,
            q: q.clone(),
            ..BodyFrame::default()
        });
    }
    let n = frames.len();
    for k in 0..n {
        let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
        let h = (b - a) as f64 * dt;
        let (fa, fb) = (&frames[a], &frames[b]);
        let diff = |x: &Vector3<f64>, y: &Vector3<f64>| {
            if h > 0.0 {
                (y - x) / h
            } else {
                Vector3::zeros()
            }
        };
        let linvel = fa
            .link_pose
            .iter()
            .zip(&fb.link_pose)
            .map(|(p, r)| diff(&p.translation.vector, &r.translation.vector))
            .collect();
        let angvel = fa
            .link_pose
            .iter()
            .zip(&fb.link_pose)
            .map(|(p, r)| {
                if h > 0.0 {
                    angular_velocity(&p.rotation, &r.rotation, h)
                } else {
                    Vector3::zeros()
                }
            })
            .collect();
        let kvel = fa
            .keypoints
            .iter()
            .zip(&fb.keypoints)
            .map(|(p, r)| diff(p, r))
            .collect();
        let qd =
            fa.q.iter()
                .zip(&fb.q)
                .map(|(x, y)| if h > 0.0 { (y - x) / h } else { 0.0 })
                .collect();
        let f = &mut frames[k];
        f.link_linvel = linvel;
        f.link_angvel = angvel;
        f.keypoint_vel = kvel;
        f.qd = qd;
    }
    Ok(frames)
}
