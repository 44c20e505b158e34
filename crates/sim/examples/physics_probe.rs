//! The H1 physics experiments of `benchmarks/mujoco_physics.py` on both backends, printed as
//! one JSON object (the script builds the same experiments in MuJoCo and prints the
//! differences):
//!
//! - `step`: PD step response on a fixed base without ground. The stand pose is held for
//!   `settle_s`, then the targets of [`STEP`]'s joints jump by their deltas, and those joints
//!   are recorded every physics step for `record_s`.
//! - `stand`: the H1 standing passively on the ground for `settle_s` (stiff legs, so a PD
//!   statue stands); the vertical ground force on each foot and on the whole robot, averaged
//!   over the last `average_s`, and the pelvis height.
//!
//! Both experiments use one actuation (HOVER gains, stiff legs as in
//! `scenes::h1_actuation(.., true)`, the physics tests' straight standing pose), printed per joint under `actuation` so that
//! the MuJoCo side copies it instead of keeping its own table.
//!
//! ```text
//! cargo run --release -q -p interplay-sim --example physics_probe
//! ```

use std::collections::BTreeMap;
use std::sync::Arc;

use interplay_sim::scenes::{self, h1_actuation, h1_model, spawn_standing};
use interplay_sim::{
    Actuation, ArticulationSpec, Backend, BackendKind, Scene, SceneSpec, SimConfig,
};
use serde_json::{Value, json};

/// Joints stepped in the step-response experiment and their target deltas (rad).
const STEP: [(&str, f64); 2] = [
    ("left_elbow_joint", 0.5),
    ("left_shoulder_pitch_joint", -0.5),
];
/// Stand pose held before the step (s).
const STEP_SETTLE_S: f64 = 0.5;
/// Recording window after the step (s).
const STEP_RECORD_S: f64 = 1.0;
/// Standing time before the forces are read (s).
const STAND_SETTLE_S: f64 = 2.0;
/// Window at the end of the standing time over which forces are averaged (s).
const STAND_AVERAGE_S: f64 = 0.5;

type Result<T> = std::result::Result<T, Box<dyn std::error::Error>>;

fn main() -> Result<()> {
    let model = h1_model()?;
    let act = Arc::new(h1_actuation(&model, pose(&model), true)?);
    let config = SimConfig::default();
    let mut backends = serde_json::Map::new();
    for kind in [BackendKind::Rapier, BackendKind::Articulated] {
        let name = serde_json::to_value(kind)?;
        let name = name.as_str().unwrap_or("?").to_owned();
        let result = json!({
            "step": step_response(&model, &act, &config, kind)?,
            "stand": standing(&model, &act, &config, kind)?,
        });
        backends.insert(name, result);
    }
    let out = json!({
        "dt": config.dt,
        "decimation": config.decimation,
        "gravity": config.gravity,
        "mass": model.total_mass(),
        "feet": scenes::h1_feet(),
        "actuation": actuation_json(&model, &act),
        "step": {
            "settle_s": STEP_SETTLE_S,
            "record_s": STEP_RECORD_S,
            "deltas": STEP.iter().map(|(j, d)| (j.to_string(), json!(d))).collect::<serde_json::Map<_, _>>(),
        },
        "stand": {"settle_s": STAND_SETTLE_S, "average_s": STAND_AVERAGE_S},
        "backends": backends,
    });
    println!("{}", serde_json::to_string(&out)?);
    Ok(())
}

/// Straight legs leaning 0.03 rad forward at the ankles, the rest zero: the pose in which the
/// physics tests' PD statue stands (in the bent stand pose of `scenes` it tips over).
fn pose(model: &ArticulationSpec) -> BTreeMap<String, f64> {
    let lean = |name: &str| {
        if name.ends_with("ankle_joint") {
            -0.03
        } else {
            0.0
        }
    };
    model
        .joints
        .iter()
        .map(|j| (j.name.clone(), lean(&j.name)))
        .collect()
}

/// Per joint: kp, kd, effort, armature, damping, default (stand-pose) position.
fn actuation_json(model: &ArticulationSpec, act: &Actuation) -> Value {
    let joints: serde_json::Map<String, Value> = model
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| {
            let row = json!({
                "kp": act.kp[i],
                "kd": act.kd[i],
                "effort": act.effort[i],
                "armature": act.armature[i],
                "damping": act.damping[i],
                "default": act.default_pos[i],
            });
            (j.name.clone(), row)
        })
        .collect();
    Value::Object(joints)
}

fn scene(
    model: &Arc<ArticulationSpec>,
    act: &Arc<Actuation>,
    config: &SimConfig,
    kind: BackendKind,
    fixed_base: bool,
) -> Result<Scene> {
    let mut spawn = spawn_standing(model, act, 0.0, 0.0);
    spawn.fixed_base = fixed_base;
    let mut config = config.clone();
    config.backend = kind;
    // A fixed base hangs in the air: the step response then sees no contact model at all.
    config.ground.enabled = !fixed_base;
    Ok(Scene::new(&SceneSpec {
        config,
        robots: vec![spawn],
    })?)
}

fn steps(seconds: f64, dt: f64) -> usize {
    (seconds / dt).round() as usize
}

fn step_response(
    model: &Arc<ArticulationSpec>,
    act: &Arc<Actuation>,
    config: &SimConfig,
    kind: BackendKind,
) -> Result<Value> {
    let mut scene = scene(model, act, config, kind, true)?;
    for _ in 0..steps(STEP_SETTLE_S, config.dt) {
        scene.physics_step()?;
    }
    let mut idx = Vec::new();
    let mut targets = act.default_pos.clone();
    for (name, delta) in STEP {
        let i = model
            .joint_index(name)
            .ok_or_else(|| format!("no joint {name}"))?;
        targets[i] += delta;
        idx.push(i);
    }
    scene.set_targets(0, &targets)?;
    // Sample 0 is the settled state at the moment of the step.
    let mut q: Vec<Vec<f64>> = vec![Vec::new(); idx.len()];
    let mut record = |scene: &Scene| -> Result<()> {
        let s = scene.robot_state(0)?;
        for (k, &i) in idx.iter().enumerate() {
            q[k].push(s.joint_pos[i]);
        }
        Ok(())
    };
    record(&scene)?;
    for _ in 0..steps(STEP_RECORD_S, config.dt) {
        scene.physics_step()?;
        record(&scene)?;
    }
    let q: BTreeMap<&str, Vec<f64>> = STEP.iter().map(|(n, _)| *n).zip(q).collect();
    Ok(json!({ "q": q }))
}

fn standing(
    model: &Arc<ArticulationSpec>,
    act: &Arc<Actuation>,
    config: &SimConfig,
    kind: BackendKind,
) -> Result<Value> {
    let mut scene = scene(model, act, config, kind, false)?;
    let z0 = scene.robot_state(0)?.root_pose.translation.z;
    let control_dt = config.control_dt();
    let total = steps(STAND_SETTLE_S, control_dt);
    let window = steps(STAND_AVERAGE_S, control_dt);
    let feet = scenes::h1_feet();
    let (mut feet_z, mut ground_z) = (vec![0.0; feet.len()], 0.0);
    for i in 0..total {
        scene.step()?;
        if i + window >= total {
            // Reports are means over the control step; average them over the window.
            let c = scene.contacts();
            for (sum, f) in feet_z.iter_mut().zip(&c.feet[0]) {
                *sum += f.z / window as f64;
            }
            ground_z += c.total_ground_force(0).z / window as f64;
        }
    }
    let feet: BTreeMap<&str, f64> = feet.iter().map(String::as_str).zip(feet_z).collect();
    Ok(json!({
        "pelvis_z0": z0,
        "pelvis_z": scene.robot_state(0)?.root_pose.translation.z,
        "feet_z": feet,
        "ground_z": ground_z,
    }))
}
