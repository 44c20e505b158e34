//! Scripted reference pairs built from robot forward kinematics, for tests, benchmarks and as
//! the built-in library until retargeted clips are supplied.
//!
//! - `reach_hands` (category `handshake`): both H1s stand in the default pose facing each
//!   other 0.84 m apart; their arms rise forward (shoulder pitch to −0.25, elbow to 0.45) over
//!   the first half of the clip and hold, so the hand keypoints end about 6 cm apart in front
//!   of the chests, at handshake height. Contact masks mark the link a hand keypoint is
//!   attached to whenever it is within [`CONTACT_DISTANCE`] of another agent's hand keypoint.
//! - `stand` (category `idle`): both stand still; no expected contacts.
//!
//! [`ScriptOptions::agents`] sets the robot count: two face each other along x; three or more
//! stand evenly spaced on a circle whose diameter is the `distance`, facing its centre.

use std::f64::consts::PI;

use nalgebra::{Translation3, UnitQuaternion, Vector3};

use interplay_robot::Robot;
use interplay_sim::ArticulationSpec;
use interplay_sim::scenes::standing_height;

use crate::error::Result;
use crate::reference::ReferencePair;
use interplay_robot::RobotMotion;

/// Hand-keypoint distance (m) under which the scripted references mark a contact.
pub const CONTACT_DISTANCE: f64 = 0.12;

/// Options of a scripted pair.
#[derive(Clone, Debug)]
pub struct ScriptOptions {
    /// Clip name.
    pub name: String,
    /// Category.
    pub category: String,
    /// Pelvis-to-pelvis distance (m).
    pub distance: f64,
    /// Clip length (s).
    pub seconds: f64,
    /// Source frame rate (Hz).
    pub fps: f64,
    /// Final shoulder pitch and elbow angles of the reach (rad); `None` stands still.
    pub reach: Option<(f64, f64)>,
    /// Number of robots (≥ 1).
    pub agents: usize,
}

impl ScriptOptions {
    /// The `reach_hands` clip: 0.84 m apart, 3 s at 30 fps, shoulder pitch −0.25, elbow 0.45.
    pub fn reach_hands() -> Self {
        ScriptOptions {
            name: "reach_hands".into(),
            category: "handshake".into(),
            distance: 0.84,
            seconds: 3.0,
            fps: 30.0,
            reach: Some((-0.25, 0.45)),
            agents: 2,
        }
    }
    /// The `stand` clip: 1 m apart, 2 s at 30 fps.
    pub fn stand() -> Self {
        ScriptOptions {
            name: "stand".into(),
            category: "idle".into(),
            distance: 1.0,
            seconds: 2.0,
            fps: 30.0,
            reach: None,
            agents: 2,
        }
    }
}

/// The built-in scripted library: `reach_hands` and `stand`.
pub fn library(robot: &Robot) -> Result<Vec<ReferencePair>> {
    library_of(&[robot, robot])
}

/// The built-in scripted library for a pair of (possibly different) robots.
pub fn library_of(robots: &[&Robot]) -> Result<Vec<ReferencePair>> {
    Ok(vec![
        scripted_scene(robots, &ScriptOptions::reach_hands())?,
        scripted_scene(robots, &ScriptOptions::stand())?,
    ])
}

/// Where agent `a` of `n` stands (x, y) and its yaw: two agents face each other along x (the
/// layout every two-agent number was recorded with, written out so it stays exact); more
/// stand evenly on a circle of diameter `distance`, facing its centre.
fn placement(a: usize, n: usize, distance: f64) -> (f64, f64, f64) {
    match (n, a) {
        (1, _) => (0.0, 0.0, 0.0),
        (2, 0) => (-distance / 2.0, 0.0, 0.0),
        (2, _) => (distance / 2.0, 0.0, PI),
        _ => {
            let angle = PI + 2.0 * PI * a as f64 / n as f64;
            let r = distance / 2.0;
            (r * angle.cos(), r * angle.sin(), angle + PI)
        }
    }
}

/// Builds a scripted pair (or scene of [`ScriptOptions::agents`] robots) for `robot` (it
/// must have `*_shoulder_pitch_joint` and `*_elbow_joint` joints and `left_hand_link` /
/// `right_hand_link` keypoints to reach).
pub fn scripted_pair(robot: &Robot, o: &ScriptOptions) -> Result<ReferencePair> {
    scripted_scene(&vec![robot; o.agents], o)
}

/// [`scripted_pair`] with one robot per agent (`robots.len()` must be `o.agents`): each robot
/// reaches with its own arm joints and stands at its own height.
pub fn scripted_scene(robots: &[&Robot], o: &ScriptOptions) -> Result<ReferencePair> {
    if o.agents == 0 || robots.len() != o.agents {
        return Err(crate::error::EnvsError::reference(
            &o.name,
            format!(
                "a scripted clip needs at least one agent and one robot per agent (agents {}, \
                 robots {})",
                o.agents,
                robots.len()
            ),
        ));
    }
    let frames = (o.seconds * o.fps).round().max(1.0) as usize + 1;
    let mut agents = vec![RobotMotion::default(); o.agents];
    for (a, (agent, robot)) in agents.iter_mut().zip(robots).enumerate() {
        let spec = ArticulationSpec::from_robot(robot)?;
        let default_q = robot.default_q().to_vec();
        let joints = |name: &str| robot.model.dof_index(name);
        let arm: Vec<(usize, usize)> = ["left", "right"]
            .iter()
            .filter_map(|s| {
                Some((
                    joints(&format!("{s}_shoulder_pitch_joint"))?,
                    joints(&format!("{s}_elbow_joint"))?,
                ))
            })
            .collect();
        let (x, y, yaw) = placement(a, o.agents, o.distance);
        let rot = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw);
        for f in 0..frames {
            let t = f as f64 / o.fps;
            let mut q = default_q.clone();
            if let Some((pitch, elbow)) = o.reach {
                let s = reach_profile(t / (o.seconds / 2.0));
                for &(sp, el) in &arm {
                    q[sp] = default_q[sp] + (pitch - default_q[sp]) * s;
                    q[el] = default_q[el] + (elbow - default_q[el]) * s;
                }
            }
            let z = standing_height(&spec, &q, 0.0);
            agent.root_pos.push(Vector3::new(x, y, z));
            agent.root_rot.push(rot);
            agent.q.extend(q);
        }
    }
    let contact = hand_contacts(robots, &agents)?;
    for (agent, c) in agents.iter_mut().zip(contact) {
        agent.contact = c;
    }
    Ok(ReferencePair {
        name: o.name.clone(),
        category: o.category.clone(),
        fps: o.fps,
        agents,
    })
}

/// Smooth 0 → 1 ramp over `u ∈ [0, 1]`, 1 after.
fn reach_profile(u: f64) -> f64 {
    0.5 * (1.0 - (PI * u.clamp(0.0, 1.0)).cos())
}

/// Contact masks from hand-keypoint proximity, between every pair of agents.
fn hand_contacts(robots: &[&Robot], agents: &[RobotMotion]) -> Result<Vec<Vec<Vec<bool>>>> {
    // Per agent: the keypoint and link index of each hand.
    let hands: Vec<Vec<(usize, usize)>> = robots
        .iter()
        .map(|r| {
            let kps = r.keypoints();
            ["left_hand_link", "right_hand_link"]
                .iter()
                .filter_map(|n| kps.index(n).map(|k| (k, kps.points[k].link)))
                .collect()
        })
        .collect();
    let frames = agents.first().map_or(0, RobotMotion::frames);
    let mut masks: Vec<Vec<Vec<bool>>> = robots
        .iter()
        .map(|r| vec![vec![false; r.model.links.len()]; frames])
        .collect();
    #[allow(clippy::needless_range_loop)] // f indexes every agent's motion and mask arrays
    for f in 0..frames {
        let mut pts = Vec::new();
        for (agent, robot) in agents.iter().zip(robots) {
            let root = nalgebra::Isometry3::from_parts(
                Translation3::from(agent.root_pos[f]),
                agent.root_rot[f],
            );
            let poses = robot.model.fk(&root, agent.q_at(f, robot.model.dof()))?;
            pts.push(robot.keypoints().positions(&poses)?);
        }
        for i in 0..agents.len() {
            for j in i + 1..agents.len() {
                for &(ki, li) in &hands[i] {
                    for &(kj, lj) in &hands[j] {
                        if (pts[i][ki] - pts[j][kj]).norm() < CONTACT_DISTANCE {
                            masks[i][f][li] = true;
                            masks[j][f][lj] = true;
                        }
                    }
                }
            }
        }
    }
    Ok(masks)
}
