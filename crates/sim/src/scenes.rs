//! Standard H1 scenes used by tests, benchmarks and the MuJoCo comparison.
//!
//! - one H1 standing;
//! - two H1 facing each other 1 m apart (pelvis to pelvis);
//! - two H1 0.75 m apart with arms raised forward (shoulder pitch −1.2, elbow 0.3) so that the
//!   hands and forearms touch.
//!
//! The stand pose is hip pitch −0.4, knee 0.8, ankle −0.4 (flat feet), the rest zero, with
//! the embedded H1 config's gains (HOVER), armature and joint damping. Robot 1 is yawed by π to face robot 0. `benchmarks/mujoco_compare.py`
//! builds the same three scenes in MuJoCo.

use std::collections::BTreeMap;
use std::sync::Arc;

use interplay_robot::Robot;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::actuation::{Actuation, ActuationTables};
use crate::backend::{RobotSpawn, SceneSpec};
use crate::config::SimConfig;
use crate::error::SimError;
use crate::spec::ArticulationSpec;

/// The three benchmark scenes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum H1Scene {
    /// A single H1.
    One,
    /// Two H1 facing each other, 1 m apart.
    TwoApart,
    /// Two H1 0.75 m apart, arms raised forward so the hands touch.
    TwoTouching,
}

impl H1Scene {
    /// All scenes, in benchmark order.
    pub const ALL: [H1Scene; 3] = [H1Scene::One, H1Scene::TwoApart, H1Scene::TwoTouching];

    /// Stable short name (`one_h1`, `two_h1_apart`, `two_h1_touch`).
    pub fn name(self) -> &'static str {
        match self {
            H1Scene::One => "one_h1",
            H1Scene::TwoApart => "two_h1_apart",
            H1Scene::TwoTouching => "two_h1_touch",
        }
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

/// The stand pose: hip pitch −0.4, knee 0.8, ankle −0.4, everything else 0.
pub fn h1_stand_pose(model: &ArticulationSpec) -> BTreeMap<String, f64> {
    let mut pose = BTreeMap::new();
    for j in &model.joints {
        let v = if j.name.ends_with("hip_pitch_joint") {
            -0.4
        } else if j.name.ends_with("knee_joint") {
            0.8
        } else if j.name.ends_with("ankle_joint") {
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

/// A robot facing +x (yaw 0) or −x (yaw π) at `(x, 0)` standing on the ground in its default pose.
pub fn spawn_standing(
    model: &Arc<ArticulationSpec>,
    actuation: &Arc<Actuation>,
    x: f64,
    yaw: f64,
) -> RobotSpawn {
    let z = standing_height(model, &actuation.default_pos, 0.0);
    let pose = Isometry3::from_parts(
        Translation3::new(x, 0.0, z),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
    );
    RobotSpawn::at_default_pose(model.clone(), actuation.clone(), h1_feet(), pose)
}

/// The spec of a standard scene with the given settings.
pub fn h1_scene(kind: H1Scene, config: SimConfig) -> Result<SceneSpec, SimError> {
    let model = h1_model()?;
    let mut pose = h1_stand_pose(&model);
    if kind == H1Scene::TwoTouching {
        for side in ["left", "right"] {
            pose.insert(format!("{side}_shoulder_pitch_joint"), -1.2);
            pose.insert(format!("{side}_elbow_joint"), 0.3);
        }
    }
    let act = Arc::new(h1_actuation(&model, pose, false)?);
    let robots = match kind {
        H1Scene::One => vec![spawn_standing(&model, &act, 0.0, 0.0)],
        H1Scene::TwoApart => vec![
            spawn_standing(&model, &act, -0.5, 0.0),
            spawn_standing(&model, &act, 0.5, std::f64::consts::PI),
        ],
        H1Scene::TwoTouching => vec![
            spawn_standing(&model, &act, -0.375, 0.0),
            spawn_standing(&model, &act, 0.375, std::f64::consts::PI),
        ],
    };
    Ok(SceneSpec { config, robots })
}
