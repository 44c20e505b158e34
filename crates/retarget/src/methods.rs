//! The [`Retargeter`] trait and its four methods: [`DirectCopy`] (ExBody), [`Phc`]
//! (Single PHC), [`PhcIc`] (Single PHC + interaction constraint) and [`Harmanoid`]
//! (contact-aware Harmanoid-Retarget).

use crate::collide::CollisionSet;
use crate::contact_map::{ContactPoint, RootOffset, RootOffsetParams, optimize_offset, subsample};
use crate::direct_copy::direct_copy;
use crate::error::{Result, RetargetError};
use crate::interaction::{IcParams, IcTerm};
use crate::motion_fit::{FitProblem, FitTargets, MotionFitParams, RobotMotion, fit_motions};
use crate::robot_refine::{RefineParams, Refinement, apply_planar};
use crate::shape_fit::{FittedShape, ShapeFitParams, fit_shape};
use crate::targets::{PersonTargets, RobotShapedPerson};
use interplay_human::BodyModel;
use interplay_human::clip::TwoPersonClip;
use interplay_human::contact::{ContactDetector, DEFAULT_EPS, MeshTopology};
use interplay_robot::{KeypointSet, Robot};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::time::Instant;

type V3 = Vector3<f64>;

/// The retargeting methods.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// ExBody direct rotation copy.
    DirectCopy,
    /// Single PHC, each robot independently.
    Phc,
    /// Single PHC + the interaction constraint, both robots jointly.
    PhcIc,
    /// Harmanoid contact-aware retargeting.
    Harmanoid,
}

impl Method {
    /// All methods, in report order.
    pub const ALL: [Method; 4] = [
        Method::DirectCopy,
        Method::Phc,
        Method::PhcIc,
        Method::Harmanoid,
    ];

    /// The method's name as used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Method::DirectCopy => "direct_copy",
            Method::Phc => "phc",
            Method::PhcIc => "phc_ic",
            Method::Harmanoid => "harmanoid",
        }
    }

    /// Parses a method name.
    pub fn parse(name: &str) -> Result<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name).ok_or_else(|| {
            RetargetError::param("method", format!("unknown method `{name}`; expected one of direct_copy, phc, phc_ic, harmanoid"))
        })
    }
}

/// Harmanoid-specific settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HarmanoidParams {
    /// The regularised shape fit (λ = 0.0016).
    pub shape_fit: ShapeFitParams,
    /// The root-offset optimisation of agent 0.
    pub root_offset: RootOffsetParams,
    /// The refinement of robot 0's planar offset on the robots' collision shapes.
    pub refine: RefineParams,
}

impl Default for HarmanoidParams {
    fn default() -> Self {
        Self {
            shape_fit: ShapeFitParams::harmanoid(),
            root_offset: RootOffsetParams::default(),
            refine: RefineParams::default(),
        }
    }
}

/// All retargeting settings (every method reads the parts it needs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RetargetParams {
    /// PHC shape fit (used by `phc`, `phc_ic` and as the evaluation body of `direct_copy`).
    pub shape_fit: ShapeFitParams,
    /// Per-frame motion fit.
    pub motion_fit: MotionFitParams,
    /// The interaction term of `phc_ic`.
    pub ic: IcParams,
    /// Harmanoid's settings.
    pub harmanoid: HarmanoidParams,
    /// Contact distance ε for the human mesh–mesh contact detection (m).
    pub contact_eps: f64,
}

impl Default for RetargetParams {
    fn default() -> Self {
        Self {
            shape_fit: ShapeFitParams::phc(),
            motion_fit: MotionFitParams::default(),
            ic: IcParams::default(),
            harmanoid: HarmanoidParams::default(),
            contact_eps: DEFAULT_EPS,
        }
    }
}

impl RetargetParams {
    /// Reduced iteration counts for tests and quick looks (shape 600, motion 150, root 150).
    pub fn quick() -> Self {
        let mut p = Self::default();
        p.shape_fit.iterations = 600;
        p.harmanoid.shape_fit.iterations = 600;
        p.motion_fit.iterations = 150;
        p.harmanoid.root_offset.iterations = 150;
        p.harmanoid.refine.iterations = 60;
        p
    }
}

/// Robot, body model and the shape fits shared by all clips.
pub struct RetargetContext {
    /// The robot.
    pub robot: Robot,
    /// The body model the clips are expressed in.
    pub body: Arc<dyn BodyModel + Send + Sync>,
    /// The robot's collision shapes.
    pub shapes: CollisionSet,
    /// The body mesh topology with face part labels.
    pub topology: MeshTopology,
    shape_cache: Mutex<HashMap<String, FittedShape>>,
}

impl RetargetContext {
    /// A context for `robot` and `body`.
    pub fn new(robot: Robot, body: Arc<dyn BodyModel + Send + Sync>) -> Self {
        let shapes = CollisionSet::of_model(&robot.model);
        let topology = MeshTopology::of_body(body.as_ref());
        Self {
            robot,
            body,
            shapes,
            topology,
            shape_cache: Mutex::new(HashMap::new()),
        }
    }

    /// The embedded H1 and the built-in body.
    pub fn h1_builtin() -> Self {
        Self::new(
            Robot::h1(),
            Arc::new(interplay_human::BuiltinBody::shared().clone()),
        )
    }

    /// The shape fit for `params` (computed once per distinct settings).
    pub fn shape(&self, params: &ShapeFitParams) -> Result<FittedShape> {
        let key = format!("{params:?}");
        if let Some(s) = self
            .shape_cache
            .lock()
            .ok()
            .and_then(|c| c.get(&key).cloned())
        {
            return Ok(s);
        }
        let fitted = fit_shape(&self.robot, self.body.as_ref(), params)?;
        if let Ok(mut c) = self.shape_cache.lock() {
            c.insert(key, fitted.clone());
        }
        Ok(fitted)
    }

    /// The fitted keypoints (the robot ends of the SMPL correspondence pairs).
    pub fn fit_keypoints(&self) -> KeypointSet {
        KeypointSet {
            points: self
                .robot
                .resolved()
                .smpl_pairs
                .iter()
                .map(|&(k, _)| self.robot.keypoints().points[k].clone())
                .collect(),
        }
    }

    /// Fit targets from a person's robot-shaped joints.
    pub fn fit_targets(&self, t: &PersonTargets) -> FitTargets {
        let pairs = &self.robot.resolved().smpl_pairs;
        FitTargets {
            points: t
                .joints
                .iter()
                .map(|j| pairs.iter().map(|&(_, s)| j[s]).collect())
                .collect(),
            pelvis: (0..t.len()).map(|f| t.pelvis(f)).collect(),
            root_rot: t.root_rot.clone(),
        }
    }

    /// Detects the human contacts of every frame (face pairs within ε on the humans' own
    /// shapes).
    pub fn detect_contacts(&self, clip: &TwoPersonClip, eps: f64) -> Vec<Vec<(u32, u32)>> {
        let body = self.body.as_ref();
        let mut det = ContactDetector::new(self.topology.clone(), self.topology.clone(), eps);
        det.penetration = false;
        let shaped = [
            body.shaped(&clip.persons[0].betas),
            body.shaped(&clip.persons[1].betas),
        ];
        (0..clip.num_frames())
            .map(|t| {
                let va = body.pose(&shaped[0], &clip.persons[0].frames[t]).vertices;
                let vb = body.pose(&shaped[1], &clip.persons[1].frames[t]).vertices;
                det.detect(&va, &vb).pairs
            })
            .collect()
    }
}

/// A clip prepared for retargeting: validated, with its human contacts.
#[derive(Debug, Clone)]
pub struct PreparedClip {
    /// The clip.
    pub clip: TwoPersonClip,
    /// Per frame, the contact face pairs `(face of person 0, face of person 1)`.
    pub contacts: Vec<Vec<(u32, u32)>>,
    /// Seconds spent detecting contacts.
    pub contact_seconds: f64,
}

impl PreparedClip {
    /// Validates `clip` and detects its contacts.
    pub fn new(ctx: &RetargetContext, clip: TwoPersonClip, eps: f64) -> Result<Self> {
        clip.validate()?;
        if clip.num_frames() == 0 {
            return Err(RetargetError::clip(&clip.name, "no frames"));
        }
        let start = Instant::now();
        let contacts = ctx.detect_contacts(&clip, eps);
        Ok(Self {
            clip,
            contacts,
            contact_seconds: start.elapsed().as_secs_f64(),
        })
    }
}

/// Seconds per stage.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct StageTimes {
    /// Human contact detection.
    pub contacts: f64,
    /// Shape fit(s) (0 when cached).
    pub shape_fit: f64,
    /// Root-offset optimisation.
    pub root_offset: f64,
    /// Motion fit or direct copy.
    pub motion: f64,
}

/// A retargeted pair.
#[derive(Debug, Clone)]
pub struct PairResult {
    /// The method.
    pub method: Method,
    /// The two robot motions (`humanoid_0`, `humanoid_1`).
    pub motions: [RobotMotion; 2],
    /// The keypoint targets the motions were evaluated against (`T × K` per agent).
    pub targets: [Vec<Vec<V3>>; 2],
    /// Harmanoid's root offset of agent 0 (and the contact loss before/after).
    pub root_offset: Option<(RootOffset, f64, f64)>,
    /// Stage timings.
    pub times: StageTimes,
}

/// A retargeting method.
pub trait Retargeter: Send + Sync {
    /// Which method this is.
    fn method(&self) -> Method;
    /// Retargets both persons of a clip.
    fn retarget_pair(&self, ctx: &RetargetContext, clip: &PreparedClip) -> Result<PairResult>;
    /// Retargets one person (`agent` 0 or 1); pair methods run the pair and return one.
    fn retarget_agent(
        &self,
        ctx: &RetargetContext,
        clip: &PreparedClip,
        agent: usize,
    ) -> Result<RobotMotion> {
        if agent > 1 {
            return Err(RetargetError::param(
                "agent",
                format!("{agent} is not 0 or 1"),
            ));
        }
        let [a, b] = self.retarget_pair(ctx, clip)?.motions;
        Ok(if agent == 0 { a } else { b })
    }
}

/// The retargeter for `method` with `params`.
pub fn retargeter(method: Method, params: &RetargetParams) -> Box<dyn Retargeter> {
    match method {
        Method::DirectCopy => Box::new(DirectCopy {
            params: params.clone(),
        }),
        Method::Phc => Box::new(Phc {
            params: params.clone(),
        }),
        Method::PhcIc => Box::new(PhcIc {
            params: params.clone(),
        }),
        Method::Harmanoid => Box::new(Harmanoid {
            params: params.clone(),
        }),
    }
}

fn timed<T>(acc: &mut f64, f: impl FnOnce() -> Result<T>) -> Result<T> {
    let start = Instant::now();
    let out = f();
    *acc += start.elapsed().as_secs_f64();
    out
}

/// Robot-shaped targets of both persons for `shape`.
fn person_targets(
    ctx: &RetargetContext,
    shape: &FittedShape,
    clip: &TwoPersonClip,
) -> [PersonTargets; 2] {
    let body = ctx.body.as_ref();
    std::array::from_fn(|i| {
        RobotShapedPerson::new(body, shape, &clip.persons[i]).targets(&clip.persons[i])
    })
}

/// ExBody direct copy.
pub struct DirectCopy {
    /// Settings (the PHC shape fit gives the evaluation targets).
    pub params: RetargetParams,
}

impl Retargeter for DirectCopy {
    fn method(&self) -> Method {
        Method::DirectCopy
    }
    fn retarget_pair(&self, ctx: &RetargetContext, clip: &PreparedClip) -> Result<PairResult> {
        let mut times = StageTimes {
            contacts: clip.contact_seconds,
            ..StageTimes::default()
        };
        let shape = timed(&mut times.shape_fit, || ctx.shape(&self.params.shape_fit))?;
        let targets = person_targets(ctx, &shape, &clip.clip);
        let motions = timed(&mut times.motion, || {
            let m = |i: usize| {
                direct_copy(
                    &ctx.robot,
                    &ctx.shapes,
                    ctx.body.as_ref(),
                    &clip.clip.persons[i],
                )
            };
            Ok([m(0)?, m(1)?])
        })?;
        Ok(PairResult {
            method: self.method(),
            motions,
            targets: targets.map(|t| ctx.fit_targets(&t).points),
            root_offset: None,
            times,
        })
    }
}

/// Single PHC.
pub struct Phc {
    /// Settings.
    pub params: RetargetParams,
}

fn fit_independently(
    ctx: &RetargetContext,
    targets: [FitTargets; 2],
    params: &MotionFitParams,
    clip: &str,
) -> Result<[RobotMotion; 2]> {
    let [a, b] = targets;
    let fit = |t: FitTargets| -> Result<RobotMotion> {
        let p = FitProblem::new(&ctx.robot, ctx.fit_keypoints(), t)?;
        let (mut m, _) = fit_motions(std::slice::from_ref(&p), None, params, clip)?;
        m.pop()
            .ok_or_else(|| RetargetError::clip(clip, "motion fit returned nothing"))
    };
    let (ra, rb) = rayon::join(|| fit(a), || fit(b));
    Ok([ra?, rb?])
}

impl Retargeter for Phc {
    fn method(&self) -> Method {
        Method::Phc
    }
    fn retarget_pair(&self, ctx: &RetargetContext, clip: &PreparedClip) -> Result<PairResult> {
        let mut times = StageTimes {
            contacts: clip.contact_seconds,
            ..StageTimes::default()
        };
        let shape = timed(&mut times.shape_fit, || ctx.shape(&self.params.shape_fit))?;
        let fit = person_targets(ctx, &shape, &clip.clip).map(|t| ctx.fit_targets(&t));
        let points = [fit[0].points.clone(), fit[1].points.clone()];
        let motions = timed(&mut times.motion, || {
            fit_independently(ctx, fit, &self.params.motion_fit, &clip.clip.name)
        })?;
        Ok(PairResult {
            method: self.method(),
            motions,
            targets: points,
            root_offset: None,
            times,
        })
    }
}

/// Single PHC + interaction constraint.
pub struct PhcIc {
    /// Settings.
    pub params: RetargetParams,
}

impl Retargeter for PhcIc {
    fn method(&self) -> Method {
        Method::PhcIc
    }
    fn retarget_pair(&self, ctx: &RetargetContext, clip: &PreparedClip) -> Result<PairResult> {
        let mut times = StageTimes {
            contacts: clip.contact_seconds,
            ..StageTimes::default()
        };
        let shape = timed(&mut times.shape_fit, || ctx.shape(&self.params.shape_fit))?;
        let [a, b] = person_targets(ctx, &shape, &clip.clip).map(|t| ctx.fit_targets(&t));
        let kps = ctx.fit_keypoints();
        let idx = self
            .params
            .ic
            .keypoints
            .iter()
            .map(|n| {
                kps.index(n).ok_or_else(|| {
                    RetargetError::param("ic.keypoints", format!("`{n}` is not a fitted keypoint"))
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let term = IcTerm::new(&self.params.ic, idx, &a.points, &b.points);
        let points = [a.points.clone(), b.points.clone()];
        let problems = [
            FitProblem::new(&ctx.robot, kps.clone(), a)?,
            FitProblem::new(&ctx.robot, kps, b)?,
        ];
        let (motions, _) = timed(&mut times.motion, || {
            fit_motions(
                &problems,
                Some(&term),
                &self.params.motion_fit,
                &clip.clip.name,
            )
        })?;
        let [ma, mb]: [RobotMotion; 2] = motions
            .try_into()
            .map_err(|_| RetargetError::clip(&clip.clip.name, "expected two motions"))?;
        Ok(PairResult {
            method: self.method(),
            motions: [ma, mb],
            targets: points,
            root_offset: None,
            times,
        })
    }
}

/// Harmanoid contact-aware retargeting.
pub struct Harmanoid {
    /// Settings.
    pub params: RetargetParams,
}

impl Harmanoid {
    /// Contact points on the robot-shaped meshes for every detected face pair.
    fn contact_points(
        ctx: &RetargetContext,
        shape: &FittedShape,
        clip: &PreparedClip,
        max_pairs: usize,
    ) -> Vec<ContactPoint> {
        let body = ctx.body.as_ref();
        let c = &clip.clip;
        let people = [
            RobotShapedPerson::new(body, shape, &c.persons[0]),
            RobotShapedPerson::new(body, shape, &c.persons[1]),
        ];
        let faces = &ctx.topology.faces;
        let total: usize = clip.contacts.iter().map(Vec::len).sum();
        let per = if total > max_pairs {
            max_pairs as f64 / total as f64
        } else {
            1.0
        };
        let mut points = Vec::new();
        for (t, pairs) in clip
            .contacts
            .iter()
            .enumerate()
            .filter(|(_, p)| !p.is_empty())
        {
            let va = people[0].vertices(&c.persons[0].frames[t]);
            let vb = people[1].vertices(&c.persons[1].frames[t]);
            let pivot = people[0].joints(&c.persons[0].frames[t])[0];
            let keep = ((pairs.len() as f64 * per).ceil() as usize).max(1);
            for &(fa, fb) in &subsample(pairs, keep) {
                let tri = |v: &[V3], f: u32| faces[f as usize].map(|i| v[i as usize]);
                let (ta, tb) = (tri(&va, fa), tri(&vb, fb));
                let normal = (tb[1] - tb[0])
                    .cross(&(tb[2] - tb[0]))
                    .try_normalize(1e-15)
                    .unwrap_or_else(V3::zeros);
                points.push(ContactPoint {
                    a: (ta[0] + ta[1] + ta[2]) / 3.0,
                    b: (tb[0] + tb[1] + tb[2]) / 3.0,
                    normal_b: normal,
                    pivot,
                });
            }
        }
        points
    }
}

impl Retargeter for Harmanoid {
    fn method(&self) -> Method {
        Method::Harmanoid
    }
    fn retarget_pair(&self, ctx: &RetargetContext, clip: &PreparedClip) -> Result<PairResult> {
        let hp = &self.params.harmanoid;
        let mut times = StageTimes {
            contacts: clip.contact_seconds,
            ..StageTimes::default()
        };
        let shape = timed(&mut times.shape_fit, || ctx.shape(&hp.shape_fit))?;
        let mut targets = person_targets(ctx, &shape, &clip.clip);
        let offset = timed(&mut times.root_offset, || {
            let pts = Self::contact_points(ctx, &shape, clip, hp.root_offset.max_pairs);
            Ok(optimize_offset(&pts, &hp.root_offset))
        })?;
        let (off, _, _) = offset;
        let rot = off.rotation();
        let t0 = &mut targets[0];
        for (joints, root) in t0.joints.iter_mut().zip(t0.root_rot.iter_mut()) {
            let pivot = joints[0];
            joints.iter_mut().for_each(|j| *j = off.apply(j, &pivot));
            *root = rot * *root;
        }
        let fit = targets.map(|t| ctx.fit_targets(&t));
        let mut points = [fit[0].points.clone(), fit[1].points.clone()];
        let mut motions = timed(&mut times.motion, || {
            fit_independently(ctx, fit, &self.params.motion_fit, &clip.clip.name)
        })?;
        if hp.refine.iterations > 0 {
            timed(&mut times.root_offset, || {
                let problem = Refinement::new(ctx, clip, &motions, &hp.refine)?;
                let (x, _, _) = problem.optimize(&hp.refine);
                apply_planar(&mut motions[0], &x);
                // Move robot 0's targets with it: p′ = R(ψ)(p − o) + o + Δ, o = old root.
                let r = nalgebra::UnitQuaternion::from_axis_angle(&V3::z_axis(), x[2]);
                let shift = V3::new(x[0], x[1], 0.0);
                for (frame, m) in points[0].iter_mut().zip(&motions[0].root_pos) {
                    frame.iter_mut().for_each(|p| *p = r * (*p - m + shift) + m);
                }
                Ok(())
            })?;
        }
        Ok(PairResult {
            method: self.method(),
            motions,
            targets: points,
            root_offset: Some(offset),
            times,
        })
    }
}
