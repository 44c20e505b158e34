//! Named body sets (tracked keypoints, upper/lower split, VR points, interaction keypoints),
//! configured by name and resolved to indices against the robot.

use serde::{Deserialize, Serialize};

use interplay_robot::Robot;

use crate::error::{EnvsError, Result};

/// Body-set names (checked against the robot by name when the env is built). A set left out
/// is the robot config's (`body_sets` in `assets/robots/<robot>/<robot>.yaml`), so an env
/// config carries no robot's link names unless it changes a set.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BodySetsConfig {
    /// Keypoints tracked by body rewards, terminations, observations and metrics.
    pub tracked: Option<Vec<String>>,
    /// The subset of `tracked` that counts as lower body (HOVER's extended-position term).
    pub lower: Option<Vec<String>>,
    /// VR keypoints (hands and head) of HOVER's `track_body_position_vr_key_points`.
    pub vr: Option<Vec<String>>,
    /// Upper-body keypoints U of the interaction reward and the partner summary.
    pub interaction: Option<Vec<String>>,
}

impl BodySetsConfig {
    /// Every set given: this config's, else the robot config's. A set neither gives is an
    /// error at `bodies.<set>`.
    pub fn filled_from(&self, robot: &Robot) -> Result<BodySetsConfig> {
        let defaults = robot.config.body_sets.as_ref();
        let fill = |set: &str, own: &Option<Vec<String>>, theirs: Option<&Vec<String>>| {
            own.clone()
                .or_else(|| theirs.cloned())
                .map(Some)
                .ok_or_else(|| {
                    EnvsError::config(
                        format!("bodies.{set}"),
                        format!(
                            "not given, and robot `{}` has no body_sets in its config",
                            robot.config.name
                        ),
                    )
                })
        };
        Ok(BodySetsConfig {
            tracked: fill("tracked", &self.tracked, defaults.map(|d| &d.tracked))?,
            lower: fill("lower", &self.lower, defaults.map(|d| &d.lower))?,
            vr: fill("vr", &self.vr, defaults.map(|d| &d.vr))?,
            interaction: fill(
                "interaction",
                &self.interaction,
                defaults.map(|d| &d.interaction),
            )?,
        })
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
    /// Resolves `cfg` (its sets left out taken from the robot) against `robot`; unknown
    /// names fail with `bodies.<set>[i]`.
    pub fn resolve(cfg: &BodySetsConfig, robot: &Robot) -> Result<Self> {
        let cfg = cfg.filled_from(robot)?;
        let list = |l: &Option<Vec<String>>| l.clone().unwrap_or_default();
        let (tracked, lower, vr, interaction) = (
            list(&cfg.tracked),
            list(&cfg.lower),
            list(&cfg.vr),
            list(&cfg.interaction),
        );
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
        let tracked = find("tracked", &tracked)?;
        let lower = find("lower", &lower)?;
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
            vr: find("vr", &vr)?,
            interaction: find("interaction", &interaction)?,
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
