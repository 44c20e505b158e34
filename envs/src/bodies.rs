//! Named body sets (tracked keypoints, upper/lower split, VR points, interaction keypoints),
//! configured by name and resolved to indices against the robot.

use serde::{Deserialize, Serialize};

use interplay_robot::Robot;

use crate::error::{EnvsError, Result};

/// Body-set names (checked against the robot by name when the env is built).
///
/// Defaults are for the H1 keypoint set (20 links, then `left_hand_link`, `right_hand_link`,
/// `head_link`, toes): HOVER's 23 extended bodies are tracked, its first 11 (pelvis and legs)
/// are the lower body, hands and head are the VR points, and the interaction keypoints are the
/// upper body the paper's r_int compares (torso, shoulders, elbows, hands, head).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BodySetsConfig {
    /// Keypoints tracked by body rewards, terminations, observations and metrics.
    pub tracked: Vec<String>,
    /// The subset of `tracked` that counts as lower body (HOVER's extended-position term).
    pub lower: Vec<String>,
    /// VR keypoints (hands and head) of HOVER's `track_body_position_vr_key_points`.
    pub vr: Vec<String>,
    /// Upper-body keypoints U of the interaction reward and the partner summary.
    pub interaction: Vec<String>,
}

fn names(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| (*s).to_owned()).collect()
}

const H1_LOWER: [&str; 11] = [
    "pelvis",
    "left_hip_yaw_link",
    "left_hip_roll_link",
    "left_hip_pitch_link",
    "left_knee_link",
    "left_ankle_link",
    "right_hip_yaw_link",
    "right_hip_roll_link",
    "right_hip_pitch_link",
    "right_knee_link",
    "right_ankle_link",
];

const H1_UPPER: [&str; 12] = [
    "torso_link",
    "left_shoulder_pitch_link",
    "left_shoulder_roll_link",
    "left_shoulder_yaw_link",
    "left_elbow_link",
    "right_shoulder_pitch_link",
    "right_shoulder_roll_link",
    "right_shoulder_yaw_link",
    "right_elbow_link",
    "left_hand_link",
    "right_hand_link",
    "head_link",
];

impl Default for BodySetsConfig {
    fn default() -> Self {
        let mut tracked = names(&H1_LOWER);
        tracked.extend(names(&H1_UPPER));
        BodySetsConfig {
            tracked,
            lower: names(&H1_LOWER),
            vr: names(&["left_hand_link", "right_hand_link", "head_link"]),
            interaction: names(&[
                "torso_link",
                "left_shoulder_roll_link",
                "right_shoulder_roll_link",
                "left_elbow_link",
                "right_elbow_link",
                "left_hand_link",
                "right_hand_link",
                "head_link",
            ]),
        }
    }
}

/// Body sets resolved to indices, plus the robot's structural sets.
#[derive(Clone, Debug, PartialEq)]
pub struct BodySets {
    /// Tracked keypoint indices (into the robot's keypoint set).
    pub tracked: Vec<usize>,
    /// Lower-body subset of `tracked` (keypoint indices).
    pub lower: Vec<usize>,
    /// Upper-body subset of `tracked` (the rest).
    pub upper: Vec<usize>,
    /// VR keypoint indices.
    pub vr: Vec<usize>,
    /// Interaction keypoint indices.
    pub interaction: Vec<usize>,
    /// Link indices of the tracked keypoints that are links (orientation terms).
    pub tracked_links: Vec<usize>,
    /// Anchor link index (BeyondMimic / the paper's success criterion: torso).
    pub anchor: usize,
    /// Foot link indices.
    pub feet: Vec<usize>,
    /// Every link that is not a foot (the paper's non-feet links B_nf).
    pub non_foot: Vec<usize>,
    /// Lower-body joint (dof) indices.
    pub lower_joints: Vec<usize>,
    /// Upper-body joint (dof) indices.
    pub upper_joints: Vec<usize>,
    /// Number of links.
    pub n_links: usize,
    /// Number of joints.
    pub n_joints: usize,
}

impl BodySets {
    /// Resolves `cfg` against `robot`; unknown names fail with `bodies.<set>[i]`.
    pub fn resolve(cfg: &BodySetsConfig, robot: &Robot) -> Result<Self> {
        let kps = robot.keypoints();
        let find = |set: &str, list: &[String]| -> Result<Vec<usize>> {
            list.iter()
                .enumerate()
                .map(|(i, n)| {
                    kps.index(n).ok_or_else(|| {
                        EnvsError::config(
                            format!("bodies.{set}[{i}]"),
                            format!("the robot has no keypoint `{n}`"),
                        )
                    })
                })
                .collect()
        };
        let tracked = find("tracked", &cfg.tracked)?;
        let lower = find("lower", &cfg.lower)?;
        if let Some(i) = lower.iter().position(|l| !tracked.contains(l)) {
            return Err(EnvsError::config(
                format!("bodies.lower[{i}]"),
                "must also be in bodies.tracked",
            ));
        }
        let upper = tracked
            .iter()
            .copied()
            .filter(|t| !lower.contains(t))
            .collect();
        let res = robot.resolved();
        let feet = res.feet.clone();
        let n_links = robot.model.links.len();
        let tracked_links = tracked
            .iter()
            .filter(|&&k| {
                kps.points[k].offset.norm() == 0.0
                    && robot.model.links[kps.points[k].link].name == kps.points[k].name
            })
            .map(|&k| kps.points[k].link)
            .collect();
        Ok(BodySets {
            tracked,
            lower,
            upper,
            vr: find("vr", &cfg.vr)?,
            interaction: find("interaction", &cfg.interaction)?,
            tracked_links,
            anchor: res.anchor_link,
            non_foot: (0..n_links).filter(|l| !feet.contains(l)).collect(),
            feet,
            lower_joints: res.lower_body.clone(),
            upper_joints: res.upper_body.clone(),
            n_links,
            n_joints: robot.model.dof(),
        })
    }
}
