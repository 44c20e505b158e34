//! Determinism across thread counts, snapshot round trips, bad input and health handling, on
//! both backends.
#![allow(clippy::unwrap_used)]

use interplay_sim::scenes::{self, Layout};
use interplay_sim::state::push_bytes;
use interplay_sim::*;
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const BACKENDS: [BackendKind; 2] = [BackendKind::Rapier, BackendKind::Articulated];

fn touching_on(backend: BackendKind) -> SceneSpec {
    let config = SimConfig {
        backend,
        ..SimConfig::default()
    };
    scenes::h1_scene(Layout::TwoTouching, config).unwrap()
}

/// Every number a scene exposes after a step, as bytes.
fn scene_bytes(scene: &Scene) -> Vec<u8> {
    let mut out = Vec::new();
    for r in 0..scene.num_robots() {
        push_bytes(&mut out, scene.robot_state(r).unwrap().to_flat());
        for l in scene.link_states(r).unwrap() {
            push_bytes(&mut out, l.pose.translation.vector.iter().copied());
            push_bytes(&mut out, l.linvel.iter().chain(l.angvel.iter()).copied());
        }
        push_bytes(&mut out, scene.applied_torques(r).unwrap().iter().copied());
    }
    let c = scene.contacts();
    for f in c.ground.iter().chain(&c.from_robots).flatten() {
        push_bytes(&mut out, f.iter().copied());
    }
    for p in &c.pairs {
        push_bytes(&mut out, p.force_on_a.iter().copied());
        out.extend([p.robot_a, p.link_a, p.robot_b, p.link_b].map(|v| v as u8));
    }
    out
}

/// Steps 3 scenes in parallel (one thread per scene and step, as the env does) with seeded
/// random actions; returns the bytes of every scene after every step.
fn run_batch(threads: usize, seed: u64, backend: BackendKind) -> Vec<u8> {
    use rayon::prelude::*;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let spec = touching_on(backend);
    let mut batch: Vec<Scene> = (0..3).map(|_| Scene::new(&spec).unwrap()).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::new();
    for _ in 0..5 {
        for scene in &mut batch {
            for r in 0..2 {
                let a: Vec<f64> = (0..19).map(|_| rng.random_range(-1.0..1.0)).collect();
                scene.set_action(r, &a).unwrap();
            }
        }
        pool.install(|| batch.par_iter_mut().for_each(|s| s.step().unwrap()));
        assert!(batch.iter().all(|s| s.health().is_healthy()));
        for scene in &batch {
            out.extend(scene_bytes(scene));
        }
    }
    out
}

#[test]
fn batches_are_bit_identical_for_1_and_2_threads_and_seed_dependent() {
    for kind in BACKENDS {
        let one = run_batch(1, 7, kind);
        assert_eq!(one, run_batch(2, 7, kind), "{kind:?}");
        assert_ne!(one, run_batch(1, 8, kind), "{kind:?}");
    }
}

#[test]
fn snapshot_restore_reproduces_the_trajectory_bit_exactly() {
    for kind in BACKENDS {
        let spec = touching_on(kind);
        let mut a = Scene::new(&spec).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let actions: Vec<Vec<f64>> = (0..12)
            .map(|_| (0..19).map(|_| rng.random_range(-1.0..1.0)).collect())
            .collect();
        let run = |scene: &mut Scene, range: std::ops::Range<usize>| {
            let mut out = Vec::new();
            for a in &actions[range] {
                scene.set_action(0, a).unwrap();
                scene.set_action(1, a).unwrap();
                scene.step().unwrap();
                out.extend(scene_bytes(scene));
            }
            out
        };
        run(&mut a, 0..4);
        let snap = a.snapshot();
        let continued = run(&mut a, 4..12);
        a.restore(&snap).unwrap();
        assert_eq!(run(&mut a, 4..12), continued, "restore into the same scene");
        let mut b = Scene::new(&spec).unwrap();
        b.restore(&snap).unwrap();
        assert_eq!(run(&mut b, 4..12), continued, "restore into a fresh scene");
        // reset() returns to the initial state: the first steps repeat too.
        let mut c = Scene::new(&spec).unwrap();
        let first = run(&mut c, 0..3);
        c.reset();
        assert_eq!(c.time(), 0.0);
        assert_eq!(run(&mut c, 0..3), first);
    }
}

#[test]
fn set_state_round_trips_and_rejects_bad_values() {
    for kind in BACKENDS {
        let mut scene = Scene::new(&touching_on(kind)).unwrap();
        let mut s = scene.robot_state(1).unwrap();
        s.root_pose.translation.vector += Vector3::new(0.1, 0.2, 0.05);
        s.joint_pos[3] = 0.5;
        s.joint_vel[7] = -1.5;
        scene.set_robot_state(1, &s).unwrap();
        let back = scene.robot_state(1).unwrap();
        for (x, y) in back.to_flat().iter().zip(s.to_flat()) {
            assert!((x - y).abs() < 1e-5, "{x} vs {y}");
        }
        let mut bad = s.clone();
        bad.joint_pos[2] = f64::NAN;
        let err = scene.set_robot_state(1, &bad).unwrap_err();
        assert!(err.to_string().contains("state.joint_pos"), "{err}");
        bad.joint_pos.pop();
        assert!(matches!(
            scene.set_robot_state(1, &bad),
            Err(SimError::WrongLength { .. })
        ));
        assert!(matches!(
            scene.robot_state(2),
            Err(SimError::NoSuchRobot { .. })
        ));
    }
}

#[test]
fn nan_action_is_an_error_and_leaves_targets_unchanged() {
    for kind in BACKENDS {
        let mut scene = Scene::new(&touching_on(kind)).unwrap();
        let before = scene.targets(0).unwrap().to_vec();
        let mut a = vec![0.1; 19];
        a[5] = f64::NAN;
        let err = scene.set_action(0, &a).unwrap_err();
        assert!(matches!(err, SimError::NonFinite { index: 5, .. }), "{err}");
        assert_eq!(scene.targets(0).unwrap(), &before[..]);
        assert!(scene.set_action(0, &[0.0; 3]).is_err());
        scene.step().unwrap();
    }
}

#[test]
fn negative_mass_and_unknown_gain_names_fail_at_build() {
    for kind in BACKENDS {
        let mut spec = touching_on(kind);
        let mut model = (*spec.robots[0].model).clone();
        model.links[4].mass = -2.0;
        spec.robots[0].model = model.into();
        let err = Scene::new(&spec).err().unwrap();
        assert!(
            err.to_string().contains("links.left_knee_link.mass"),
            "{err}"
        );

        let model = scenes::h1_model().unwrap();
        let mut tables = ActuationTables::from_robot(&scenes::h1_robot());
        tables.kp.insert("left_wrist_joint".into(), 10.0);
        let err = Actuation::from_tables(&model, &tables).unwrap_err();
        assert!(
            err.to_string().contains("unknown joint `left_wrist_joint`"),
            "{err}"
        );
    }
}

#[test]
fn exploding_state_is_reported_and_the_scene_resets() {
    for kind in BACKENDS {
        let mut scene = Scene::new(&touching_on(kind)).unwrap();
        let mut s = scene.robot_state(0).unwrap();
        s.root_linvel = Vector3::new(0.0, 0.0, 500.0);
        scene.set_robot_state(0, &s).unwrap();
        assert!(matches!(scene.step(), Err(SimError::Unhealthy(_))));
        match scene.health() {
            Health::Unhealthy {
                issue: HealthIssue::ExplodingVelocity { robot: 0, .. },
                step,
            } => {
                assert_eq!(*step, 1)
            }
            other => panic!("unexpected health {other:?}"),
        }
        // Stepping an unhealthy scene is refused without advancing time.
        let t = scene.time();
        assert!(scene.step().is_err());
        assert_eq!(scene.time(), t);
        scene.reset();
        assert!(scene.health().is_healthy());
        scene.step().unwrap();
    }
}
