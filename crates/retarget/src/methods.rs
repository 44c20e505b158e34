//! The [`Retargeter`] trait, the method registry, the settings, and the four built-in methods:
//! [`DirectCopy`] (ExBody), [`Phc`] (Single PHC), [`PhcIc`] (Single PHC + interaction
//! constraint) and [`Harmanoid`] (contact-aware Harmanoid-Retarget).

// Re-exported: these were defined here before `context` existed.
use crate::contact_map::{ContactPoint, RootOffsetParams, optimize_offset, subsample};
pub use crate::context::{Method, PairResult, PreparedClip, RetargetContext, StageTimes};
use crate::direct_copy::direct_copy;
use crate::error::{Result, RetargetError};
use crate::interaction::{IcParams, IcTerm};
use crate::motion_fit::{FitProblem, FitTargets, MotionFitParams, RobotMotion, fit_motions};
use crate::robot_refine::{RefineParams, Refinement, apply_planar};
use crate::shape_fit::{FittedShape, ShapeFitParams};
use crate::targets::{PersonTargets, RobotShapedPerson};
use interplay_human::clip::TwoPersonClip;
use interplay_human::contact::DEFAULT_EPS;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::sync::{LazyLock, PoisonError, RwLock};
use std::time::Instant;

type V3 = Vector3<f64>;

impl Method {
    /// Every registered method: the built-in ones in report order, then the others in the
    /// order they were registered.
    pub fn all() -> Vec<Method> {
        retarget_methods().iter().map(|k| k.method).collect()
    }

    /// Parses the name of a registered method.
    pub fn parse(name: &str) -> Result<Self> {
        let known = retarget_methods();
        known
            .iter()
            .find(|k| k.method.name() == name)
            .map(|k| k.method)
            .ok_or_else(|| {
                let names: Vec<&str> = known.iter().map(|k| k.method.name()).collect();
                RetargetError::param(
                    "method",
                    format!("unknown method `{name}`; registered: {}", names.join(", ")),
                )
            })
    }
}

impl<'de> Deserialize<'de> for Method {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        Method::parse(&name).map_err(|e| serde::de::Error::custom(e.to_string()))
    }
}

/// One registered retargeting method.
#[derive(Clone, Copy)]
pub struct MethodKind {
    /// The method.
    pub method: Method,
    /// The retargeter, with the experiment's `retarget.params`.
    pub create: fn(params: &RetargetParams) -> Box<dyn Retargeter>,
}

impl std::fmt::Debug for MethodKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MethodKind")
            .field("method", &self.method)
            .finish()
    }
}

fn builtin_methods() -> Vec<MethodKind> {
    vec![
        MethodKind {
            method: Method::DIRECT_COPY,
            create: |p| Box::new(DirectCopy { params: p.clone() }),
        },
        MethodKind {
            method: Method::PHC,
            create: |p| Box::new(Phc { params: p.clone() }),
        },
        MethodKind {
            method: Method::PHC_IC,
            create: |p| Box::new(PhcIc { params: p.clone() }),
        },
        MethodKind {
            method: Method::HARMANOID,
            create: |p| Box::new(Harmanoid { params: p.clone() }),
        },
    ]
}

static METHODS: LazyLock<RwLock<Vec<MethodKind>>> =
    LazyLock::new(|| RwLock::new(builtin_methods()));

/// Makes a retargeting method selectable by name (replacing one of the same name, in place).
pub fn register_retarget_method(kind: MethodKind) {
    let mut reg = METHODS.write().unwrap_or_else(PoisonError::into_inner);
    match reg.iter_mut().find(|k| k.method == kind.method) {
        Some(slot) => *slot = kind,
        None => reg.push(kind),
    }
}

/// Every registered retargeting method (see [`Method::all`] for the order).
pub fn retarget_methods() -> Vec<MethodKind> {
    METHODS
        .read()
        .unwrap_or_else(PoisonError::into_inner)
        .clone()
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

/// The retargeter for `method` with `params` (an error if `method` was never registered).
pub fn retargeter(method: Method, params: &RetargetParams) -> Result<Box<dyn Retargeter>> {
    let kind = retarget_methods()
        .into_iter()
        .find(|k| k.method == method)
        .ok_or_else(|| RetargetError::param("method", format!("`{method}` is not registered")))?;
    Ok((kind.create)(params))
}

fn timed<T>(acc: &mut f64, f: impl FnOnce() -> Result<T>) -> Result<T> {
    let start = Instant::now();
    let out = f();
    *acc += start.elapsed().as_secs_f64();
    out
}

/// Robot-shaped targets of both persons, person `i` shaped as its own robot (`shapes[i]`).
fn person_targets(
    ctx: &RetargetContext,
    shapes: &[FittedShape; 2],
    clip: &TwoPersonClip,
) -> [PersonTargets; 2] {
    let body = ctx.body.as_ref();
    std::array::from_fn(|i| {
        RobotShapedPerson::new(body, &shapes[i], &clip.persons[i]).targets(&clip.persons[i])
    })
}

/// Each robot's fit targets from its person's targets.
fn fit_targets(ctx: &RetargetContext, targets: &[PersonTargets; 2]) -> [FitTargets; 2] {
    std::array::from_fn(|i| ctx.fit_targets(i, &targets[i]))
}

/// ExBody direct copy.
pub struct DirectCopy {
    /// Settings (the PHC shape fit gives the evaluation targets).
    pub params: RetargetParams,
}

impl Retargeter for DirectCopy {
    fn method(&self) -> Method {
        Method::DIRECT_COPY
    }
    fn retarget_pair(&self, ctx: &RetargetContext, clip: &PreparedClip) -> Result<PairResult> {
        let mut times = StageTimes {
            contacts: clip.contact_seconds,
            ..StageTimes::default()
        };
        let shapes = timed(&mut times.shape_fit, || {
            ctx.shapes_fitted(&self.params.shape_fit)
        })?;
        let targets = person_targets(ctx, &shapes, &clip.clip);
        let motions = timed(&mut times.motion, || {
            let m = |i: usize| {
                direct_copy(
                    ctx.robot(i),
                    ctx.shapes(i),
                    ctx.body.as_ref(),
                    &clip.clip.persons[i],
                )
            };
            Ok([m(0)?, m(1)?])
        })?;
        Ok(PairResult {
            method: self.method(),
            motions,
            targets: fit_targets(ctx, &targets).map(|t| t.points),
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
    let fit = |agent: usize, t: FitTargets| -> Result<RobotMotion> {
        let p = FitProblem::new(ctx.robot(agent), ctx.fit_keypoints(agent), t)?;
        let (mut m, _) = fit_motions(std::slice::from_ref(&p), None, params, clip)?;
        m.pop()
            .ok_or_else(|| RetargetError::clip(clip, "motion fit returned nothing"))
    };
    let (ra, rb) = rayon::join(|| fit(0, a), || fit(1, b));
    Ok([ra?, rb?])
}

impl Retargeter for Phc {
    fn method(&self) -> Method {
        Method::PHC
    }
    fn retarget_pair(&self, ctx: &RetargetContext, clip: &PreparedClip) -> Result<PairResult> {
        let mut times = StageTimes {
            contacts: clip.contact_seconds,
            ..StageTimes::default()
        };
        let shapes = timed(&mut times.shape_fit, || {
            ctx.shapes_fitted(&self.params.shape_fit)
        })?;
        let fit = fit_targets(ctx, &person_targets(ctx, &shapes, &clip.clip));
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
        Method::PHC_IC
    }
    fn retarget_pair(&self, ctx: &RetargetContext, clip: &PreparedClip) -> Result<PairResult> {
        let mut times = StageTimes {
            contacts: clip.contact_seconds,
            ..StageTimes::default()
        };
        let shapes = timed(&mut times.shape_fit, || {
            ctx.shapes_fitted(&self.params.shape_fit)
        })?;
        let [a, b] = fit_targets(ctx, &person_targets(ctx, &shapes, &clip.clip));
        let kps = [ctx.fit_keypoints(0), ctx.fit_keypoints(1)];
        // The same keypoint names on each robot: the robots may differ.
        let idx = |agent: usize| {
            self.params
                .ic
                .keypoints
                .iter()
                .map(|n| {
                    kps[agent].index(n).ok_or_else(|| {
                        RetargetError::param(
                            "ic.keypoints",
                            format!(
                                "`{n}` is not a fitted keypoint of robot `{}`",
                                ctx.robot(agent).config.name
                            ),
                        )
                    })
                })
                .collect::<Result<Vec<_>>>()
        };
        let term = IcTerm::new(&self.params.ic, [idx(0)?, idx(1)?], &a.points, &b.points);
        let points = [a.points.clone(), b.points.clone()];
        let [ka, kb] = kps;
        let problems = [
            FitProblem::new(ctx.robot(0), ka, a)?,
            FitProblem::new(ctx.robot(1), kb, b)?,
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
        shapes: &[FittedShape; 2],
        clip: &PreparedClip,
        max_pairs: usize,
    ) -> Vec<ContactPoint> {
        let body = ctx.body.as_ref();
        let c = &clip.clip;
        let people = [
            RobotShapedPerson::new(body, &shapes[0], &c.persons[0]),
            RobotShapedPerson::new(body, &shapes[1], &c.persons[1]),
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
        Method::HARMANOID
    }
    fn retarget_pair(&self, ctx: &RetargetContext, clip: &PreparedClip) -> Result<PairResult> {
        let hp = &self.params.harmanoid;
        let mut times = StageTimes {
            contacts: clip.contact_seconds,
            ..StageTimes::default()
        };
        let shapes = timed(&mut times.shape_fit, || ctx.shapes_fitted(&hp.shape_fit))?;
        let mut targets = person_targets(ctx, &shapes, &clip.clip);
        let offset = timed(&mut times.root_offset, || {
            let pts = Self::contact_points(ctx, &shapes, clip, hp.root_offset.max_pairs);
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
        let fit = fit_targets(ctx, &targets);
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
