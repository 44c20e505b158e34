//! Physical checks of both backends (rapier and articulated): PD sag, standing, pressing hands,
//! velocity semantics, collision filtering. Every test runs on each backend.
#![allow(clippy::unwrap_used)]

use std::collections::BTreeMap;
use std::sync::Arc;

use interplay_sim::scenes::{self, Layout};
use interplay_sim::*;
use nalgebra::{Isometry3, Matrix3, Vector3};

const BACKENDS: [BackendKind; 2] = [BackendKind::Rapier, BackendKind::Articulated];

/// A scene of `spec` on backend `kind`.
fn build(spec: &SceneSpec, kind: BackendKind) -> Scene {
    let mut spec = spec.clone();
    spec.config.backend = kind;
    Scene::new(&spec).unwrap()
}

/// A fixed base with one 1 kg arm (COM 0.5 m along +x) on a y hinge.
fn pendulum(kp: f64) -> SceneSpec {
    let link = |name: &str, com: Vector3<f64>| LinkSpec {
        name: name.into(),
        mass: 1.0,
        com,
        inertia: Matrix3::from_diagonal_element(0.001),
        shapes: vec![],
    };
    let model = Arc::new(ArticulationSpec {
        name: "pendulum".into(),
        links: vec![
            link("base", Vector3::zeros()),
            link("arm", Vector3::new(0.5, 0.0, 0.0)),
        ],
        joints: vec![JointSpec {
            name: "hinge".into(),
            parent: 0,
            child: 1,
            origin: Isometry3::translation(0.0, 0.0, 1.0),
            axis: Vector3::y_axis(),
            lower: -3.0,
            upper: 3.0,
            effort: 100.0,
            velocity: 10.0,
        }],
        contact_excludes: vec![],
    });
    let one = |v: f64| BTreeMap::from([("hinge".to_string(), v)]);
    let tables = ActuationTables {
        kp: one(kp),
        kd: one(2.0),
        ..Default::default()
    };
    let act = Arc::new(Actuation::from_tables(&model, &tables).unwrap());
    let mut spawn = RobotSpawn::at_default_pose(model, act, vec![], Isometry3::identity());
    spawn.fixed_base = true;
    let mut config = SimConfig::default();
    config.ground.enabled = false;
    SceneSpec {
        config,
        robots: vec![spawn],
    }
}

#[test]
fn pd_joint_sags_by_gravity_torque_over_kp() {
    for (kp, kind) in [100.0, 400.0]
        .into_iter()
        .flat_map(|k| BACKENDS.map(|b| (k, b)))
    {
        let mut scene = build(&pendulum(kp), kind);
        for _ in 0..100 {
            scene.step().unwrap();
        }
        let s = scene.robot_state(0).unwrap();
        // Gravity torque about +y of 1 kg at 0.5 m along +x: m g L = 4.905 N m (sags to +q).
        let expected = 1.0 * 9.81 * 0.5 / kp;
        let q = s.joint_pos[0];
        assert!(
            (q - expected).abs() < 0.05 * expected,
            "{kind:?} kp {kp}: sag {q}, expected {expected}"
        );
        let tau = scene.applied_torques(0).unwrap()[0];
        assert!(
            (tau + 4.905).abs() < 0.05 * 4.905,
            "{kind:?}: applied torque {tau}"
        );
    }
}

#[test]
fn saturated_joint_applies_exactly_the_effort_limit() {
    let mut spec = pendulum(100.0);
    let mut act = (*spec.robots[0].actuation).clone();
    act.effort = vec![2.0];
    spec.robots[0].actuation = Arc::new(act);
    for kind in BACKENDS {
        let mut scene = build(&spec, kind);
        for _ in 0..20 {
            scene.physics_step().unwrap();
        }
        // After a few steps of sagging the PD law asks for more than 2 N m.
        assert_eq!(scene.applied_torques(0).unwrap()[0], -2.0, "{kind:?}");
        // 2 N m cannot hold 4.9 N m: the arm falls.
        for _ in 0..25 {
            scene.step().unwrap();
        }
        assert!(scene.robot_state(0).unwrap().joint_pos[0] > 0.5, "{kind:?}");
    }
}

#[test]
fn joint_limits_stop_a_joint_driven_past_them() {
    for (limits, kind) in [true, false]
        .into_iter()
        .flat_map(|l| BACKENDS.map(|b| (l, b)))
    {
        let mut spec = pendulum(100.0);
        spec.config.joint_limits = limits;
        let mut model = (*spec.robots[0].model).clone();
        model.joints[0].upper = 0.3;
        spec.robots[0].model = Arc::new(model);
        let mut scene = build(&spec, kind);
        // The PD pushes ~30 N m into the limit (rapier's limit constraint is slightly soft).
        scene.set_targets(0, &[0.6]).unwrap();
        let mut max_q = f64::MIN;
        for _ in 0..50 {
            scene.step().unwrap();
            max_q = max_q.max(scene.robot_state(0).unwrap().joint_pos[0]);
        }
        if limits {
            assert!(max_q < 0.3 + 0.03, "{kind:?}: limit overshoot: {max_q}");
        } else {
            assert!(
                max_q > 0.55,
                "{kind:?}: without limits the joint reaches its target: {max_q}"
            );
        }
    }
}

fn standing_h1() -> SceneSpec {
    let model = scenes::h1_model().unwrap();
    // Straight legs, leaning 0.03 rad forward at the ankles so that the centre of mass stays over
    // the feet (at q = 0 it is 2 cm behind the ankles; compliance roughly doubles the lean).
    let zero: BTreeMap<String, f64> = model
        .joints
        .iter()
        .map(|j| {
            (
                j.name.clone(),
                if j.name.ends_with("ankle_joint") {
                    -0.03
                } else {
                    0.0
                },
            )
        })
        .collect();
    let act = Arc::new(scenes::h1_actuation(&model, zero, true).unwrap());
    let spawn = scenes::spawn_standing(&model, &act, 0.0, 0.0);
    SceneSpec {
        config: SimConfig::default(),
        robots: vec![spawn],
    }
}

#[test]
fn h1_stands_2s_and_feet_carry_its_weight() {
    let spec = standing_h1();
    for kind in BACKENDS {
        let mut scene = build(&spec, kind);
        let z0 = scene.robot_state(0).unwrap().root_pose.translation.z;
        let mut feet_z = Vec::new();
        for _ in 0..100 {
            scene.step().unwrap();
            feet_z.push(scene.contacts().feet[0].iter().map(|f| f.z).sum::<f64>());
        }
        let s = scene.robot_state(0).unwrap();
        let dz = s.root_pose.translation.z - z0;
        assert!(dz.abs() < 0.03, "{kind:?}: pelvis moved {dz} m");
        let weight = scene.model(0).unwrap().total_mass() * 9.81;
        let mean: f64 = feet_z[75..].iter().sum::<f64>() / 25.0;
        assert!(
            (mean - weight).abs() < 0.05 * weight,
            "{kind:?}: feet carry {mean} N, weight {weight} N"
        );
        let ground = scene.contacts().total_ground_force(0);
        assert!((ground.z - weight).abs() < 0.05 * weight);
    }
}

#[test]
fn pressing_hands_forces_are_equal_and_opposite_and_balanced_by_the_feet() {
    let mut spec = scenes::h1_scene(Layout::TwoTouching, SimConfig::default()).unwrap();
    let model = spec.robots[0].model.clone();
    let mut pose = scenes::stand_pose(&model);
    pose.values_mut().for_each(|v| *v = 0.0);
    for side in ["left", "right"] {
        pose.insert(format!("{side}_shoulder_pitch_joint"), -1.2);
        pose.insert(format!("{side}_elbow_joint"), 0.3);
    }
    let act = Arc::new(scenes::h1_actuation(&model, pose, true).unwrap());
    spec.robots = vec![
        scenes::spawn_standing(&model, &act, -0.36, 0.0),
        scenes::spawn_standing(&model, &act, 0.36, std::f64::consts::PI),
    ];
    for kind in BACKENDS {
        let mut scene = build(&spec, kind);
        let (mut on0, mut on1, mut ground0) =
            (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
        for i in 0..100 {
            scene.step().unwrap();
            if i >= 75 {
                let c = scene.contacts();
                on0 += c.from_robots[0].iter().sum::<Vector3<f64>>();
                on1 += c.from_robots[1].iter().sum::<Vector3<f64>>();
                ground0 += c.total_ground_force(0);
            }
        }
        let c = scene.contacts();
        assert!(!c.touches_of(0).is_empty(), "the robots do not touch");
        assert!(on0.norm() > 1.0, "pressing force too small: {on0:?}");
        assert!(
            (on0 + on1).norm() < 1e-9 * on0.norm().max(1.0),
            "{on0:?} vs {on1:?}"
        );
        // Quasi-static: ground + other robot = weight (friction signs included).
        let weight = Vector3::new(0.0, 0.0, model.total_mass() * 9.81);
        let residual = (ground0 + on0) / 25.0 - weight;
        assert!(
            residual.x.abs() < 1.0,
            "x: ground {} vs push {}",
            ground0.x,
            on0.x
        );
        assert!(
            residual.norm() < 0.02 * weight.z,
            "force balance residual {residual:?}"
        );
        for (own, other, _, f) in c.touches_of(1) {
            assert_eq!(other, 0);
            assert!(f.norm() >= 0.0 && own < model.links.len());
        }
    }
}

#[test]
fn link_velocities_match_finite_differences_of_poses() {
    let mut spec = standing_h1();
    spec.config.ground.enabled = false;
    for kind in BACKENDS {
        let mut scene = build(&spec, kind);
        let mut s = scene.robot_state(0).unwrap();
        s.root_linvel = Vector3::new(0.3, -0.2, 0.1);
        s.root_angvel = Vector3::new(0.4, 0.5, -0.6);
        s.joint_vel
            .iter_mut()
            .enumerate()
            .for_each(|(i, v)| *v = 0.1 * (i as f64 - 9.0));
        scene.set_robot_state(0, &s).unwrap();
        let back = scene.robot_state(0).unwrap();
        assert!((back.root_linvel - s.root_linvel).norm() < 1e-5);
        assert!((back.root_angvel - s.root_angvel).norm() < 1e-5);
        for (a, b) in back.joint_vel.iter().zip(&s.joint_vel) {
            assert!((a - b).abs() < 1e-6);
        }
        let before = scene.link_states(0).unwrap();
        scene.physics_step().unwrap();
        let after = scene.link_states(0).unwrap();
        let dt = scene.config().dt;
        for (l, (a, b)) in before.iter().zip(&after).enumerate() {
            let fd = (b.pose.translation.vector - a.pose.translation.vector) / dt;
            // Semi-implicit Euler: positions advance with the end-of-step velocity.
            assert!(
                (fd - b.linvel).norm() < 0.01,
                "link {l}: fd {fd:?} vs {:?}",
                b.linvel
            );
        }
    }
}

#[test]
fn self_collision_is_off_by_default_and_reported_when_on() {
    let model = scenes::h1_model().unwrap();
    let mut pose: BTreeMap<String, f64> =
        model.joints.iter().map(|j| (j.name.clone(), 0.0)).collect();
    // Swing both forearms inward so that they cross in front of the torso.
    pose.insert("left_shoulder_yaw_joint".into(), -1.2);
    pose.insert("right_shoulder_yaw_joint".into(), 1.2);
    let act = Arc::new(scenes::h1_actuation(&model, pose, true).unwrap());
    let mut spawn = scenes::spawn_standing(&model, &act, 0.0, 0.0);
    spawn.fixed_base = true;
    for (self_collision, backend) in [false, true]
        .into_iter()
        .flat_map(|c| BACKENDS.map(|b| (c, b)))
    {
        let config = SimConfig {
            backend,
            self_collision,
            ..Default::default()
        };
        let spec = SceneSpec {
            config,
            robots: vec![spawn.clone()],
        };
        let mut scene = Scene::new(&spec).unwrap();
        let mut self_pairs = 0;
        for _ in 0..25 {
            scene.step().unwrap();
            self_pairs += scene
                .contacts()
                .pairs
                .iter()
                .filter(|p| p.robot_a == p.robot_b)
                .count();
        }
        assert_eq!(
            self_pairs > 0,
            self_collision,
            "{backend:?}: self-collision {self_collision}"
        );
    }
}

#[test]
fn robots_pass_through_each_other_without_robot_collision() {
    let touching = |robot_collision: bool, backend: BackendKind| {
        let config = SimConfig {
            backend,
            robot_collision,
            ..SimConfig::default()
        };
        let spec = scenes::h1_scene(Layout::TwoTouching, config).unwrap();
        let mut scene = Scene::new(&spec).unwrap();
        (0..20).for_each(|_| scene.step().unwrap());
        let c = scene.contacts();
        (c.touches_of(0).len(), c.total_ground_force(0).z)
    };
    for kind in BACKENDS {
        let (with, _) = touching(true, kind);
        let (without, ground) = touching(false, kind);
        assert!(with > 0, "{kind:?}: the default scene touches");
        assert_eq!(without, 0, "{kind:?}");
        assert!(
            ground > 100.0,
            "{kind:?}: the ground still carries the robot: {ground} N"
        );
    }
}

#[test]
fn robot_collision_switches_during_a_run_and_survives_reset() {
    let touches = |scene: &mut Scene, steps: usize| {
        (0..steps)
            .map(|_| {
                scene.step().unwrap();
                scene.contacts().touches_of(0).len()
            })
            .sum::<usize>()
    };
    for backend in BACKENDS {
        let built = |robot_collision: bool| {
            let config = SimConfig {
                backend,
                robot_collision,
                ..SimConfig::default()
            };
            Scene::new(&scenes::h1_scene(Layout::TwoTouching, config).unwrap()).unwrap()
        };
        let mut scene = built(false);
        assert_eq!(touches(&mut scene, 10), 0, "{backend:?}: built off");
        scene.set_robot_collision(true);
        assert!(scene.config().robot_collision);
        assert!(touches(&mut scene, 10) > 0, "{backend:?}: switched on");
        // The switch is a setting: a reset returns the state, not the setting.
        scene.reset();
        assert!(touches(&mut scene, 10) > 0, "{backend:?}: on after reset");
        scene.set_robot_collision(false);
        scene.reset();
        assert_eq!(touches(&mut scene, 10), 0, "{backend:?}: off after reset");

        // Switched on before the first step, a scene built without robot collision runs
        // exactly like one built with it.
        let mut on = built(true);
        let mut switched = built(false);
        switched.set_robot_collision(true);
        for _ in 0..30 {
            on.step().unwrap();
            switched.step().unwrap();
        }
        for r in 0..2 {
            let (a, b) = (on.robot_state(r).unwrap(), switched.robot_state(r).unwrap());
            assert_eq!(
                format!("{:?}", a),
                format!("{:?}", b),
                "{backend:?}: robot {r}"
            );
        }
    }
}
