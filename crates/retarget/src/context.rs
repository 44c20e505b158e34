//! What every retargeting method shares: the method's name, the robot and body context with
//! its cached shape fits, a prepared clip (validated, with its human contacts), and the
//! retargeted pair a method returns. The method registry and the built-in methods are in
//! [`crate::methods`].

use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use interplay_human::BodyModel;
use interplay_human::clip::TwoPersonClip;
use interplay_human::contact::{ContactDetector, MeshTopology};
use interplay_robot::{KeypointSet, Robot};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::collide::CollisionSet;
use crate::contact_map::RootOffset;
use crate::error::{Result, RetargetError};
use crate::motion_fit::{FitTargets, RobotMotion};
use crate::shape_fit::{FittedShape, ShapeFitParams, fit_shape};
use crate::targets::PersonTargets;

type V3 = Vector3<f64>;

/// A retargeting method, by its registered name (`retarget.method`, `--method`).
///
/// The four built-in methods are constants; another crate adds one with
/// [`register_retarget_method`] (see `docs/extending.md`). Only registered methods parse from
/// files and the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Method(&'static str);

impl Method {
    /// ExBody direct rotation copy.
    pub const DIRECT_COPY: Method = Method("direct_copy");
    /// Single PHC, each robot independently.
    pub const PHC: Method = Method("phc");
    /// Single PHC + the interaction constraint, both robots jointly.
    pub const PHC_IC: Method = Method("phc_ic");
    /// Harmanoid contact-aware retargeting.
    pub const HARMANOID: Method = Method("harmanoid");

    /// The identity of a method named `name` (register it to make it usable).
    pub const fn new(name: &'static str) -> Method {
        Method(name)
    }

    /// The method's name as used on the command line and in files.
    pub fn name(self) -> &'static str {
        self.0
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.0)
    }
}

impl Serialize for Method {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(self.0)
    }
}

/// One person's robot: its collision shapes and its shape fits, cached across clips.
pub struct AgentRobot {
    /// The robot.
    pub robot: Robot,
    /// The robot's collision shapes.
    pub shapes: CollisionSet,
    shape_cache: Mutex<HashMap<String, FittedShape>>,
}

impl AgentRobot {
    fn new(robot: Robot) -> Self {
        Self {
            shapes: CollisionSet::of_model(&robot.model),
            robot,
            shape_cache: Mutex::new(HashMap::new()),
        }
    }
}

/// The two persons' robots, the body model and the shape fits shared by all clips.
///
/// Person `i` becomes `robot(i)`; both persons share one [`AgentRobot`] (and its shape fits)
/// when they become the same robot.
pub struct RetargetContext {
    agents: [Arc<AgentRobot>; 2],
    /// The body model the clips are expressed in.
    pub body: Arc<dyn BodyModel + Send + Sync>,
    /// The body mesh topology with face part labels.
    pub topology: MeshTopology,
}

impl RetargetContext {
    /// A context where both persons become `robot`.
    pub fn new(robot: Robot, body: Arc<dyn BodyModel + Send + Sync>) -> Self {
        let agent = Arc::new(AgentRobot::new(robot));
        Self::of(
            [agent.clone(), agent],
            MeshTopology::of_body(body.as_ref()),
            body,
        )
    }

    /// A context where person 0 becomes `robots[0]` and person 1 `robots[1]` (a mixed pair).
    pub fn with_robots(robots: [Robot; 2], body: Arc<dyn BodyModel + Send + Sync>) -> Self {
        let topology = MeshTopology::of_body(body.as_ref());
        Self::of(robots.map(|r| Arc::new(AgentRobot::new(r))), topology, body)
    }

    fn of(
        agents: [Arc<AgentRobot>; 2],
        topology: MeshTopology,
        body: Arc<dyn BodyModel + Send + Sync>,
    ) -> Self {
        Self {
            agents,
            body,
            topology,
        }
    }

    /// The embedded H1 and the built-in body.
    pub fn h1_builtin() -> Self {
        Self::new(
            Robot::h1(),
            Arc::new(interplay_human::BuiltinBody::shared().clone()),
        )
    }

    /// The robot person `agent` (0 or 1) becomes.
    pub fn robot(&self, agent: usize) -> &Robot {
        &self.agents[agent].robot
    }

    /// Both robots, person 0's first.
    pub fn robots(&self) -> [&Robot; 2] {
        [self.robot(0), self.robot(1)]
    }

    /// Robot `agent`'s collision shapes.
    pub fn shapes(&self, agent: usize) -> &CollisionSet {
        &self.agents[agent].shapes
    }

    /// This context with each robot's collision shapes replaced by `f(shapes)` (studies of
    /// shape choices; shape fits are computed again).
    pub fn with_collision_shapes(self, f: impl Fn(&CollisionSet) -> CollisionSet) -> Self {
        let remake = |a: &AgentRobot| {
            Arc::new(AgentRobot {
                robot: a.robot.clone(),
                shapes: f(&a.shapes),
                shape_cache: Mutex::new(HashMap::new()),
            })
        };
        let first = remake(&self.agents[0]);
        let second = if self.same_robot() {
            first.clone()
        } else {
            remake(&self.agents[1])
        };
        Self::of([first, second], self.topology, self.body)
    }

    /// Whether both persons become one robot (then everything robot-specific is shared).
    pub fn same_robot(&self) -> bool {
        Arc::ptr_eq(&self.agents[0], &self.agents[1])
    }

    /// Robot `agent`'s shape fit for `params` (computed once per robot and settings).
    pub fn shape(&self, agent: usize, params: &ShapeFitParams) -> Result<FittedShape> {
        let a = &self.agents[agent];
        let key = format!("{params:?}");
        if let Some(s) = a.shape_cache.lock().ok().and_then(|c| c.get(&key).cloned()) {
            return Ok(s);
        }
        let fitted = fit_shape(&a.robot, self.body.as_ref(), params)?;
        if let Ok(mut c) = a.shape_cache.lock() {
            c.insert(key, fitted.clone());
        }
        Ok(fitted)
    }

    /// Both robots' shape fits for `params`, person 0's first.
    pub fn shapes_fitted(&self, params: &ShapeFitParams) -> Result<[FittedShape; 2]> {
        Ok([self.shape(0, params)?, self.shape(1, params)?])
    }

    /// Robot `agent`'s fitted keypoints (the robot ends of its SMPL correspondence pairs).
    pub fn fit_keypoints(&self, agent: usize) -> KeypointSet {
        let robot = self.robot(agent);
        KeypointSet {
            points: robot
                .resolved()
                .smpl_pairs
                .iter()
                .map(|&(k, _)| robot.keypoints().points[k].clone())
                .collect(),
        }
    }

    /// Fit targets of robot `agent` from its person's robot-shaped joints.
    pub fn fit_targets(&self, agent: usize, t: &PersonTargets) -> FitTargets {
        let pairs = &self.robot(agent).resolved().smpl_pairs;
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
