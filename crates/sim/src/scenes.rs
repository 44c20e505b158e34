//! Standard scenes used by tests, benchmarks and the MuJoCo comparison, for the built-in H1
//! and G1:
//!
//! - one robot standing;
//! - two robots facing each other 1 m apart (pelvis to pelvis);
//! - two robots close, arms raised forward (shoulder pitch −1.2, elbow 0.3) so that the hands
//!   and forearms touch: 0.75 m apart for the H1 (the arms' collision shapes overlap by about
//!   5 cm at the start), 0.82 m for the G1 (about 3 cm: its arms' shapes first touch at
//!   0.85 m, and 0.80 m starts deeper than the simulators' 5 cm health limit).
//!
//! The stand pose is hip pitch −0.4, knee 0.8, ankle (pitch) −0.4 (flat feet), the rest zero,
//! with the robot config's gains, armature and joint damping (the H1's are HOVER's, the G1's
//! BeyondMimic's). Robot 1 is yawed by π to face robot 0. `benchmarks/mujoco_compare.py`
//! builds the same scenes in MuJoCo from the Menagerie models.

use std::collections::BTreeMap;
use std::sync::Arc;

use interplay_robot::Robot;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::actuation::{Actuation, ActuationTables};
use crate::backend::{RobotSpawn, SceneSpec};
use crate::config::SimConfig;
use crate::error::SimError;
use crate::spec::ArticulationSpec;

/// The layouts of the standard scenes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// A single robot.
    One,
    /// Two robots facing each other, 1 m apart.
    TwoApart,
    /// Two robots close together, arms raised forward so the hands touch.
    TwoTouching,
}

impl Layout {
    /// All layouts, in benchmark order.
    pub const ALL: [Layout; 3] = [Layout::One, Layout::TwoApart, Layout::TwoTouching];
}

/// The robots of the standard scenes (built in).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneRobot {
    /// Unitree H1, 19 DoF.
    H1,
    /// Unitree G1, 29 DoF.
    G1,
}

impl SceneRobot {
    /// The built-in robot's name (`h1`, `g1`).
    pub fn name(self) -> &'static str {
        match self {
            SceneRobot::H1 => "h1",
            SceneRobot::G1 => "g1",
        }
    }

    /// The built-in robot.
    pub fn robot(self) -> Result<Robot, SimError> {
        Robot::builtin(self.name()).map_err(|e| SimError::param("scene.robot", e.to_string()))
    }

    /// Pelvis x of each robot when they touch (± this).
    fn touching_x(self) -> f64 {
        match self {
            SceneRobot::H1 => 0.375,
            SceneRobot::G1 => 0.41,
        }
    }
}

/// A standard scene: a robot in a layout.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StandardScene {
    /// The robot (both robots of a pair are the same).
    pub robot: SceneRobot,
    /// The layout.
    pub layout: Layout,
}

impl StandardScene {
    /// Every standard scene: the H1's three, then the G1's.
    pub const ALL: [StandardScene; 6] = {
        let r = [SceneRobot::H1, SceneRobot::G1];
        let l = Layout::ALL;
        [
            StandardScene {
                robot: r[0],
                layout: l[0],
            },
            StandardScene {
                robot: r[0],
                layout: l[1],
            },
            StandardScene {
                robot: r[0],
                layout: l[2],
            },
            StandardScene {
                robot: r[1],
                layout: l[0],
            },
            StandardScene {
                robot: r[1],
                layout: l[1],
            },
            StandardScene {
                robot: r[1],
                layout: l[2],
            },
        ]
    };

    /// Stable short name: `one_h1`, `two_h1_apart`, `two_h1_touch`, `one_g1`, ...
    pub fn name(self) -> String {
        let r = self.robot.name();
        match self.layout {
            Layout::One => format!("one_{r}"),
            Layout::TwoApart => format!("two_{r}_apart"),
            Layout::TwoTouching => format!("two_{r}_touch"),
        }
    }

    /// The scene's spec with the given settings.
    pub fn spec(self, config: SimConfig) -> Result<SceneSpec, SimError> {
        let robot = self.robot.robot()?;
        let model = Arc::new(ArticulationSpec::from_robot(&robot)?);
        let mut pose = stand_pose(&model);
        if self.layout == Layout::TwoTouching {
            for side in ["left", "right"] {
                pose.insert(format!("{side}_shoulder_pitch_joint"), -1.2);
                pose.insert(format!("{side}_elbow_joint"), 0.3);
            }
        }
        let mut tables = ActuationTables::from_robot(&robot);
        tables.default_pos = pose;
        let act = Arc::new(Actuation::from_tables(&model, &tables)?);
        let feet = robot.config.feet.clone();
        let spawn = |x, yaw| spawn_standing_with(&model, &act, feet.clone(), x, yaw);
        let pi = std::f64::consts::PI;
        let robots = match self.layout {
            Layout::One => vec![spawn(0.0, 0.0)],
            Layout::TwoApart => vec![spawn(-0.5, 0.0), spawn(0.5, pi)],
            Layout::TwoTouching => {
                let x = self.robot.touching_x();
                vec![spawn(-x, 0.0), spawn(x, pi)]
            }
        };
        Ok(SceneSpec { config, robots })
    }
}

/// The embedded H1 robot (model + config).
pub fn h1_robot() -> Robot {
    Robot::h1()
}

/// The embedded H1 as a simulation model (with the config's collision excludes).
pub fn h1_model() -> Result<Arc<ArticulationSpec>, SimError> {
    Ok(Arc::new(ArticulationSpec::from_robot(&h1_robot())?))
}

/// Foot links of the embedded H1 config.
pub fn h1_feet() -> Vec<String> {
    h1_robot().config.feet.clone()
}

/// Stiff ankles for fixed-pose tests (a passive H1 cannot balance on HOVER's ankle gains):
/// kp, kd, torque limit.
pub const STIFF_ANKLE: (f64, f64, f64) = (1000.0, 20.0, 300.0);

/// Hip, knee and torso gains used with stiff ankles: a PD statue needs joint stiffness well
/// above the gravitational stiffness m g h of the mass it carries (≈ 470 N m/rad at the
/// ankles, ≈ 220 at the knees), or it slowly folds: kp, kd.
pub const STIFF_LEG: (f64, f64) = (1000.0, 20.0);

/// The stand pose: hip pitch −0.4, knee 0.8, ankle (the H1's ankle, the G1's ankle pitch)
/// −0.4, everything else 0.
pub fn stand_pose(model: &ArticulationSpec) -> BTreeMap<String, f64> {
    let mut pose = BTreeMap::new();
    for j in &model.joints {
        let v = if j.name.ends_with("hip_pitch_joint") {
            -0.4
        } else if j.name.ends_with("knee_joint") {
            0.8
        } else if j.name.ends_with("ankle_joint") || j.name.ends_with("ankle_pitch_joint") {
            -0.4
        } else {
            0.0
        };
        pose.insert(j.name.clone(), v);
    }
    pose
}

/// H1 actuation from the embedded config (HOVER gains, armature 0.1, damping 1, action scale
/// 0.25, effort limits from the model) with the given default pose and optionally stiff legs
/// for passive standing ([`STIFF_ANKLE`], [`STIFF_LEG`]).
pub fn h1_actuation(
    model: &ArticulationSpec,
    default_pos: BTreeMap<String, f64>,
    stiff_legs: bool,
) -> Result<Actuation, SimError> {
    let mut t = ActuationTables::from_robot(&h1_robot());
    t.default_pos = default_pos;
    if stiff_legs {
        for j in &model.joints {
            if j.name.ends_with("ankle_joint") {
                let (kp, kd, effort) = STIFF_ANKLE;
                t.kp.insert(j.name.clone(), kp);
                t.kd.insert(j.name.clone(), kd);
                t.effort.insert(j.name.clone(), effort);
            } else if [
                "hip_roll_joint",
                "hip_pitch_joint",
                "knee_joint",
                "torso_joint",
            ]
            .iter()
            .any(|s| j.name.ends_with(s))
            {
                t.kp.insert(j.name.clone(), STIFF_LEG.0);
                t.kd.insert(j.name.clone(), STIFF_LEG.1);
            }
        }
    }
    Actuation::from_tables(model, &t)
}

/// Root height that puts the lowest collision point of the pose `clearance` above z = 0.
pub fn standing_height(model: &ArticulationSpec, q: &[f64], clearance: f64) -> f64 {
    let poses = model.fk(&Isometry3::identity(), q);
    clearance - model.lowest_point(&poses)
}

/// An H1 facing +x (yaw 0) or −x (yaw π) at `(x, 0)` standing on the ground in its default
/// pose.
pub fn spawn_standing(
    model: &Arc<ArticulationSpec>,
    actuation: &Arc<Actuation>,
    x: f64,
    yaw: f64,
) -> RobotSpawn {
    spawn_standing_with(model, actuation, h1_feet(), x, yaw)
}

/// [`spawn_standing`] for a robot with these feet.
pub fn spawn_standing_with(
    model: &Arc<ArticulationSpec>,
    actuation: &Arc<Actuation>,
    feet: Vec<String>,
    x: f64,
    yaw: f64,
) -> RobotSpawn {
    let z = standing_height(model, &actuation.default_pos, 0.0);
    let pose = Isometry3::from_parts(
        Translation3::new(x, 0.0, z),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
    );
    RobotSpawn::at_default_pose(model.clone(), actuation.clone(), feet, pose)
}

/// The spec of a standard H1 scene with the given settings.
pub fn h1_scene(layout: Layout, config: SimConfig) -> Result<SceneSpec, SimError> {
    StandardScene {
        robot: SceneRobot::H1,
        layout,
    }
    .spec(config)
}
