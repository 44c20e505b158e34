//! Retargeting quality report per clip and method (checked before any RL).
//!
//! | metric | definition |
//! |---|---|
//! | `keypoint_error_mm` | mean over agents, frames and fitted keypoints of ‖robot keypoint − target‖ (the method's own targets; PHC's for direct copy) |
//! | `penetration_max_mm` | largest depth between any collision shape of robot 0 and any of robot 1 over the clip |
//! | `penetration_mean_mm` | per-frame largest depth, averaged over all frames |
//! | `penetration_frames` | share of frames with a depth > 1 mm |
//! | `contact_distance_mm` | for every frame with human contacts, the distance between the collision shapes of the robot links in intended contact (SMPL part → link table), averaged over link pairs and then frames; 0 when touching or overlapping |
//! | `limit_violation_share` / `limit_violation_max_rad` | share of (frame, joint) entries outside the position limits and the largest excess |
//! | `foot_skating_mm_s` | mean horizontal speed of a foot link whose lowest point is below 2.5 cm in two consecutive frames |

use crate::contact_map::part_links;
use crate::context::{PairResult, PreparedClip, RetargetContext};
use crate::error::Result;
use crate::motion_fit::RobotMotion;
use nalgebra::Isometry3;
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;

/// Height below which a foot counts as on the ground (m).
pub const FOOT_CONTACT_Z: f64 = 0.025;
/// Depth above which a frame counts as interpenetrating (m).
pub const PENETRATION_FRAME_DEPTH: f64 = 0.001;

/// Quality metrics of one retargeted clip.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct QualityReport {
    /// Clip name.
    pub clip: String,
    /// Clip category.
    pub category: String,
    /// Method name.
    pub method: String,
    /// Frames.
    pub frames: usize,
    /// Mean keypoint error (mm).
    pub keypoint_error_mm: f64,
    /// Largest inter-robot penetration depth (mm).
    pub penetration_max_mm: f64,
    /// Mean per-frame largest penetration depth (mm).
    pub penetration_mean_mm: f64,
    /// Share of frames with penetration deeper than 1 mm.
    pub penetration_frames: f64,
    /// Mean distance between the robot links in intended contact (mm).
    pub contact_distance_mm: f64,
    /// Frames with intended contacts.
    pub contact_frames: usize,
    /// Share of joint entries outside the limits.
    pub limit_violation_share: f64,
    /// Largest limit excess (rad).
    pub limit_violation_max_rad: f64,
    /// Mean skating speed of grounded feet (mm/s).
    pub foot_skating_mm_s: f64,
}

fn link_poses(
    ctx: &RetargetContext,
    agent: usize,
    m: &RobotMotion,
) -> Result<Vec<Vec<Isometry3<f64>>>> {
    let model = &ctx.robot(agent).model;
    (0..m.frames())
        .map(|t| Ok(model.fk(&m.root(t), m.q_at(t, model.dof()))?))
        .collect()
}

/// Computes the report of `result` on `clip`.
pub fn evaluate(
    ctx: &RetargetContext,
    clip: &PreparedClip,
    result: &PairResult,
) -> Result<QualityReport> {
    let poses = [
        link_poses(ctx, 0, &result.motions[0])?,
        link_poses(ctx, 1, &result.motions[1])?,
    ];
    let frames = poses[0].len();
    let mut kp_sum = 0.0;
    let mut kp_n = 0usize;
    for (agent, p) in poses.iter().enumerate() {
        let kps = ctx.fit_keypoints(agent);
        for (t, pose) in p.iter().enumerate() {
            let pts = kps.positions(pose)?;
            for (a, b) in pts.iter().zip(&result.targets[agent][t]) {
                kp_sum += (a - b).norm();
                kp_n += 1;
            }
        }
    }
    let depths: Vec<f64> = (0..frames)
        .map(|t| {
            ctx.shapes(0)
                .max_penetration(&poses[0][t], ctx.shapes(1), &poses[1][t])
        })
        .collect();
    let (contact_distance_mm, contact_frames) = contact_distance(ctx, clip, &poses)?;
    let (share, max_ex) = limit_violations(ctx, &result.motions);
    Ok(QualityReport {
        clip: clip.clip.name.clone(),
        category: clip.clip.category.clone(),
        method: result.method.name().to_string(),
        frames,
        keypoint_error_mm: 1e3 * kp_sum / kp_n.max(1) as f64,
        penetration_max_mm: 1e3 * depths.iter().copied().fold(0.0, f64::max),
        penetration_mean_mm: 1e3 * depths.iter().sum::<f64>() / frames.max(1) as f64,
        penetration_frames: depths
            .iter()
            .filter(|d| **d > PENETRATION_FRAME_DEPTH)
            .count() as f64
            / frames.max(1) as f64,
        contact_distance_mm,
        contact_frames,
        limit_violation_share: share,
        limit_violation_max_rad: max_ex,
        foot_skating_mm_s: foot_skating(ctx, &poses, clip.clip.fps),
    })
}

/// Intended-contact link pairs `(link of robot 0, link of robot 1)` of one frame; each robot
/// has its own part → link table (`part_link[agent]`).
pub fn intended_link_pairs(
    ctx: &RetargetContext,
    pairs: &[(u32, u32)],
    part_link: [&[usize]; 2],
) -> BTreeSet<(usize, usize)> {
    let part = &ctx.topology.face_joint;
    pairs
        .iter()
        .filter_map(|&(fa, fb)| {
            Some((
                part_link[0][*part.get(fa as usize)? as usize],
                part_link[1][*part.get(fb as usize)? as usize],
            ))
        })
        .collect()
}

/// Both robots' part → link tables, robot 0's first.
pub(crate) fn both_part_links(ctx: &RetargetContext) -> Result<[Vec<usize>; 2]> {
    Ok([part_links(ctx.robot(0))?, part_links(ctx.robot(1))?])
}

fn contact_distance(
    ctx: &RetargetContext,
    clip: &PreparedClip,
    poses: &[Vec<Vec<Isometry3<f64>>>; 2],
) -> Result<(f64, usize)> {
    let [pa, pb] = both_part_links(ctx)?;
    let (mut sum, mut n) = (0.0, 0usize);
    for (t, pairs) in clip.contacts.iter().enumerate().take(poses[0].len()) {
        let links = intended_link_pairs(ctx, pairs, [&pa, &pb]);
        let d: Vec<f64> = links
            .iter()
            .filter_map(|&(la, lb)| {
                ctx.shapes(0)
                    .link_distance(&poses[0][t], la, ctx.shapes(1), &poses[1][t], lb)
            })
            .collect();
        if !d.is_empty() {
            sum += d.iter().sum::<f64>() / d.len() as f64;
            n += 1;
        }
    }
    Ok((if n > 0 { 1e3 * sum / n as f64 } else { 0.0 }, n))
}

fn limit_violations(ctx: &RetargetContext, motions: &[RobotMotion; 2]) -> (f64, f64) {
    let (mut bad, mut total, mut worst) = (0usize, 0usize, 0.0f64);
    for (agent, m) in motions.iter().enumerate() {
        let (lo, hi) = ctx.robot(agent).model.position_limits();
        let dof = lo.len();
        for (i, q) in m.q.iter().enumerate() {
            let j = i % dof;
            let excess = (lo[j] - q).max(q - hi[j]).max(0.0);
            total += 1;
            if excess > 1e-9 {
                bad += 1;
                worst = worst.max(excess);
            }
        }
    }
    (bad as f64 / total.max(1) as f64, worst)
}

fn foot_skating(ctx: &RetargetContext, poses: &[Vec<Vec<Isometry3<f64>>>; 2], fps: f64) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for (agent, p) in poses.iter().enumerate() {
        for &foot in &ctx.robot(agent).resolved().feet {
            for t in 1..p.len() {
                let low = |k: usize| ctx.shapes(agent).lowest_z_of_link(&p[k], foot);
                if low(t - 1) < FOOT_CONTACT_Z && low(t) < FOOT_CONTACT_Z {
                    let d = p[t][foot].translation.vector - p[t - 1][foot].translation.vector;
                    sum += d.xy().norm() * fps;
                    n += 1;
                }
            }
        }
    }
    if n > 0 { 1e3 * sum / n as f64 } else { 0.0 }
}

/// Formats reports as a markdown table (one row per report).
pub fn markdown_table(reports: &[QualityReport]) -> String {
    let mut s = String::from(
        "| clip | method | kp err mm | pen max mm | pen mean mm | pen frames | contact dist mm | limit viol | skate mm/s |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in reports {
        s += &format!(
            "| {} | {} | {:.1} | {:.1} | {:.2} | {:.2} | {:.1} | {:.3} | {:.1} |\n",
            r.clip,
            r.method,
            r.keypoint_error_mm,
            r.penetration_max_mm,
            r.penetration_mean_mm,
            r.penetration_frames,
            r.contact_distance_mm,
            r.limit_violation_share,
            r.foot_skating_mm_s
        );
    }
    s
}

/// Averages reports by (category, method): a methods × categories summary table.
pub fn summary_table(reports: &[QualityReport]) -> String {
    let mut keys: Vec<(String, String)> = reports
        .iter()
        .map(|r| (r.category.clone(), r.method.clone()))
        .collect();
    keys.sort();
    keys.dedup();
    let mut rows = Vec::new();
    for (cat, method) in keys {
        let group: Vec<&QualityReport> = reports
            .iter()
            .filter(|r| r.category == cat && r.method == method)
            .collect();
        let mean = |f: fn(&QualityReport) -> f64| {
            group.iter().map(|r| f(r)).sum::<f64>() / group.len() as f64
        };
        rows.push(QualityReport {
            clip: format!("{cat} (n={})", group.len()),
            category: cat.clone(),
            method,
            frames: group.iter().map(|r| r.frames).sum(),
            keypoint_error_mm: mean(|r| r.keypoint_error_mm),
            penetration_max_mm: mean(|r| r.penetration_max_mm),
            penetration_mean_mm: mean(|r| r.penetration_mean_mm),
            penetration_frames: mean(|r| r.penetration_frames),
            contact_distance_mm: mean(|r| r.contact_distance_mm),
            contact_frames: group.iter().map(|r| r.contact_frames).sum(),
            limit_violation_share: mean(|r| r.limit_violation_share),
            limit_violation_max_rad: mean(|r| r.limit_violation_max_rad),
            foot_skating_mm_s: mean(|r| r.foot_skating_mm_s),
        });
    }
    markdown_table(&rows)
}
