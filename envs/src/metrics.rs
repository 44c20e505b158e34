//! Evaluation metrics, exactly as defined in the paper §5 and PHC's `compute_metrics_lite`.
//!
//! Choices where the paper is silent (documented in `docs/rewards.md` too):
//! - positions are the tracked keypoints (HOVER's 23 extended bodies for H1), world frame;
//!   the root of E_MPJPE is the first tracked keypoint (pelvis);
//! - a "frame" is one control step (50 Hz, HOVER's evaluator), so E_vel is mm/frame and E_acc
//!   mm/frame² at 50 Hz; E_vel is PHC's per-joint `vel_dist`, not root-only;
//! - position errors are averaged over every frame of every recorded episode and every agent
//!   (HOVER's element weighting), over all rollouts (not success-only);
//! - predicted contact of a link = the other robots' force above the contact threshold (1 N);
//!   Contact F1 pools TP/FP/FN over frames × links × agents per sequence, then averages over
//!   sequences with a defined F1 (a sequence with no predicted and no reference contact has
//!   none);
//! - an episode (a pair, or a scene of N robots) succeeds if no robot terminated before it
//!   ended (clip end or time limit); the per-robot rate counts robots.

use std::collections::BTreeMap;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::reference::BodyFrame;

type V3 = Vector3<f64>;

/// E_g-MPJPE (mm): mean over frames and joints of `‖gt − pred‖ · 1000`.
pub fn g_mpjpe(pred: &[Vec<V3>], gt: &[Vec<V3>]) -> f64 {
    mean(
        pred.iter()
            .zip(gt)
            .flat_map(|(p, g)| p.iter().zip(g).map(|(a, b)| (a - b).norm() * 1000.0)),
    )
}

/// E_MPJPE (mm): the same after subtracting each frame's root (index `root`) from both.
pub fn mpjpe(pred: &[Vec<V3>], gt: &[Vec<V3>], root: usize) -> f64 {
    mean(pred.iter().zip(gt).flat_map(|(p, g)| {
        let (pr, gr) = (p[root], g[root]);
        p.iter()
            .zip(g)
            .map(move |(a, b)| ((a - pr) - (b - gr)).norm() * 1000.0)
    }))
}

/// E_vel (mm/frame): mean over frames t < T−1 of mean_j `‖(p[t+1]−p[t]) − (g[t+1]−g[t])‖ · 1000`.
pub fn vel_error(pred: &[Vec<V3>], gt: &[Vec<V3>]) -> f64 {
    mean((0..pred.len().saturating_sub(1)).flat_map(|t| {
        (0..pred[t].len()).map(move |j| {
            ((pred[t + 1][j] - pred[t][j]) - (gt[t + 1][j] - gt[t][j])).norm() * 1000.0
        })
    }))
}

/// E_acc (mm/frame²): mean over interior frames of mean_j
/// `‖(p[t−1] − 2p[t] + p[t+1]) − (same for gt)‖ · 1000`.
pub fn accel_error(pred: &[Vec<V3>], gt: &[Vec<V3>]) -> f64 {
    mean((1..pred.len().saturating_sub(1)).flat_map(|t| {
        (0..pred[t].len()).map(move |j| {
            let a = pred[t - 1][j] - 2.0 * pred[t][j] + pred[t + 1][j];
            let b = gt[t - 1][j] - 2.0 * gt[t][j] + gt[t + 1][j];
            (a - b).norm() * 1000.0
        })
    }))
}

/// True positives, false positives and false negatives of predicted vs reference masks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct ContactCounts {
    /// Predicted and expected.
    pub tp: u64,
    /// Predicted, not expected.
    pub fp: u64,
    /// Expected, not predicted.
    pub fn_: u64,
}

impl ContactCounts {
    /// Pools the counts of `pred` against `gt` (`frames × links`).
    pub fn add(&mut self, pred: &[Vec<bool>], gt: &[Vec<bool>]) {
        for (p, g) in pred.iter().zip(gt) {
            for (&p, &g) in p.iter().zip(g) {
                match (p, g) {
                    (true, true) => self.tp += 1,
                    (true, false) => self.fp += 1,
                    (false, true) => self.fn_ += 1,
                    (false, false) => {}
                }
            }
        }
    }
    /// `2TP / (2TP + FP + FN)`, `None` when nothing was predicted or expected.
    pub fn f1(&self) -> Option<f64> {
        let den = 2 * self.tp + self.fp + self.fn_;
        (den > 0).then(|| 2.0 * self.tp as f64 / den as f64)
    }
}

fn mean(it: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = it.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 { f64::NAN } else { s / n as f64 }
}

/// One recorded episode of a scene (a pair in the paper's task); every per-agent field has
/// one entry per agent.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct EpisodeRecord {
    /// Clip name.
    pub clip: String,
    /// Clip category.
    pub category: String,
    /// `pred[agent][frame][keypoint]`: simulated tracked keypoints (world, m).
    pub pred: Vec<Vec<Vec<V3>>>,
    /// `gt[agent][frame][keypoint]`: reference tracked keypoints.
    pub gt: Vec<Vec<Vec<V3>>>,
    /// `pred_contact[agent][frame][link]`: measured contact of the other robots above the
    /// threshold.
    pub pred_contact: Vec<Vec<Vec<bool>>>,
    /// `ref_contact[agent][frame][link]`: reference contact masks.
    pub ref_contact: Vec<Vec<Vec<bool>>>,
    /// Whether each robot terminated (failed).
    pub terminated: Vec<bool>,
    /// Why each robot terminated (`None`: it reached the clip end or the time limit); it
    /// terminated at its last recorded frame.
    pub reasons: Vec<Option<crate::terminations::TerminationReason>>,
}

impl EpisodeRecord {
    /// An empty record of `n_agents` robots.
    pub fn new(clip: &str, category: &str, n_agents: usize) -> Self {
        EpisodeRecord {
            clip: clip.into(),
            category: category.into(),
            pred: vec![Vec::new(); n_agents],
            gt: vec![Vec::new(); n_agents],
            pred_contact: vec![Vec::new(); n_agents],
            ref_contact: vec![Vec::new(); n_agents],
            terminated: vec![false; n_agents],
            reasons: vec![None; n_agents],
        }
    }

    /// Number of agents.
    pub fn n_agents(&self) -> usize {
        self.pred.len()
    }

    /// Appends one frame of agent `a` (an index of [`EpisodeRecord::new`]'s agents; another
    /// index is ignored).
    #[allow(clippy::too_many_arguments)]
    pub fn push(
        &mut self,
        a: usize,
        tracked: &[usize],
        sim: &BodyFrame,
        reference: &BodyFrame,
        robot_force: &[V3],
        ref_contact: &[bool],
        threshold: f64,
    ) {
        let (Some(pred), Some(gt), Some(pred_contact), Some(ref_contact_of)) = (
            self.pred.get_mut(a),
            self.gt.get_mut(a),
            self.pred_contact.get_mut(a),
            self.ref_contact.get_mut(a),
        ) else {
            return;
        };
        pred.push(tracked.iter().map(|&k| sim.keypoints[k]).collect());
        gt.push(tracked.iter().map(|&k| reference.keypoints[k]).collect());
        pred_contact.push(robot_force.iter().map(|f| f.norm() > threshold).collect());
        ref_contact_of.push(ref_contact.to_vec());
    }

    /// Whether every robot survived.
    pub fn success(&self) -> bool {
        !self.terminated.iter().any(|t| *t)
    }

    /// How the episode ended for each robot, with control period `dt` (s).
    pub fn outcome(&self, dt: f64) -> EpisodeOutcome {
        let agents = (0..self.n_agents())
            .map(|a| {
                // The reset frame is recorded too: n frames are n − 1 steps.
                let steps = self.pred[a].len().saturating_sub(1);
                AgentOutcome {
                    termination: self
                        .reasons
                        .get(a)
                        .copied()
                        .flatten()
                        .map(|r| r.name().to_owned()),
                    steps,
                    seconds: steps as f64 * dt,
                }
            })
            .collect();
        EpisodeOutcome {
            clip: self.clip.clone(),
            agents,
        }
    }
}

/// How one robot's episode ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AgentOutcome {
    /// The termination that ended it (`anchor_height`, ...); `None`: it reached the clip end
    /// or the time limit.
    pub termination: Option<String>,
    /// Control steps taken.
    pub steps: usize,
    /// Simulated time (s) at the end.
    pub seconds: f64,
}

/// How one evaluated episode ended, per robot (the evaluation's diagnostics).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeOutcome {
    /// Clip name.
    pub clip: String,
    /// One entry per agent.
    pub agents: Vec<AgentOutcome>,
}

/// Aggregated metrics of a set of episodes.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EvalSummary {
    /// Number of episodes.
    pub episodes: usize,
    /// Episode success rate (every robot of the pair or scene survived).
    pub success_rate: f64,
    /// Per-robot success rate.
    pub robot_success_rate: f64,
    /// E_g-MPJPE (mm).
    pub g_mpjpe_mm: f64,
    /// E_MPJPE (mm).
    pub mpjpe_mm: f64,
    /// E_acc (mm/frame², 50 Hz frames).
    pub acc_mm_per_frame2: f64,
    /// E_vel (mm/frame, 50 Hz frames).
    pub vel_mm_per_frame: f64,
    /// Contact F1 (mean over sequences with a defined F1; `None` if no sequence has one).
    pub contact_f1: Option<f64>,
}

/// The full evaluation report: overall and per category.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EvalReport {
    /// Every episode.
    pub all: EvalSummary,
    /// By clip category.
    pub per_category: BTreeMap<String, EvalSummary>,
}

#[derive(Default)]
struct Acc {
    n: usize,
    ok: usize,
    robots_ok: usize,
    robots: usize,
    sums: [(f64, usize); 4],
    f1: Vec<f64>,
}

impl Acc {
    fn add(&mut self, r: &EpisodeRecord) {
        self.n += 1;
        self.ok += usize::from(r.success());
        self.robots_ok += r.terminated.iter().filter(|t| !**t).count();
        self.robots += r.terminated.len();
        for (p, g) in r.pred.iter().zip(&r.gt) {
            let weights = [
                p.len(),
                p.len(),
                p.len().saturating_sub(2),
                p.len().saturating_sub(1),
            ];
            let vals = [
                g_mpjpe(p, g),
                mpjpe(p, g, 0),
                accel_error(p, g),
                vel_error(p, g),
            ];
            for ((s, w), v) in self.sums.iter_mut().zip(weights).zip(vals) {
                if w > 0 && v.is_finite() {
                    s.0 += v * w as f64;
                    s.1 += w;
                }
            }
        }
        let mut c = ContactCounts::default();
        for (pred, reference) in r.pred_contact.iter().zip(&r.ref_contact) {
            c.add(pred, reference);
        }
        self.f1.extend(c.f1());
    }
    fn summary(&self) -> EvalSummary {
        let m = |(s, n): (f64, usize)| if n == 0 { f64::NAN } else { s / n as f64 };
        EvalSummary {
            episodes: self.n,
            success_rate: self.ok as f64 / self.n.max(1) as f64,
            robot_success_rate: self.robots_ok as f64 / self.robots.max(1) as f64,
            g_mpjpe_mm: m(self.sums[0]),
            mpjpe_mm: m(self.sums[1]),
            acc_mm_per_frame2: m(self.sums[2]),
            vel_mm_per_frame: m(self.sums[3]),
            contact_f1: (!self.f1.is_empty())
                .then(|| self.f1.iter().sum::<f64>() / self.f1.len() as f64),
        }
    }
}

impl EvalReport {
    /// Aggregates recorded episodes.
    pub fn from_records(records: &[EpisodeRecord]) -> Self {
        let mut all = Acc::default();
        let mut cats: BTreeMap<String, Acc> = BTreeMap::new();
        for r in records {
            all.add(r);
            cats.entry(r.category.clone()).or_default().add(r);
        }
        EvalReport {
            all: all.summary(),
            per_category: cats.iter().map(|(k, v)| (k.clone(), v.summary())).collect(),
        }
    }
}
