//! Equivalence of the articulated backend with independent numbers and with the rapier
//! backend (the reference): mass matrix, inverse dynamics, contact-free PD trajectories and
//! random-action episode statistics. Tolerances are stated at each assertion.
#![allow(clippy::unwrap_used, clippy::needless_range_loop)]

use std::sync::Arc;

use interplay_sim::scenes::{self, Layout};
use interplay_sim::*;
use nalgebra::{DMatrix, DVector, Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Random states of the embedded H1 (fixed-seed): the number the issue asks for.
const STATES: usize = 1000;

fn h1_spec(fixed_base: bool, backend: BackendKind) -> SceneSpec {
    let mut spec = scenes::h1_scene(Layout::One, SimConfig::default()).unwrap();
    spec.config.backend = backend;
    spec.config.ground.enabled = false;
    spec.robots[0].fixed_base = fixed_base;
    spec
}

fn random_state(rng: &mut ChaCha8Rng, model: &ArticulationSpec) -> RobotState {
    let mut u = || rng.random_range(-1.0..1.0);
    let axis = Vector3::new(u(), u(), u());
    let rot = UnitQuaternion::from_scaled_axis(axis * 1.5);
    let pose = Isometry3::from_parts(Translation3::new(u(), u(), 1.0 + 0.5 * u()), rot);
    let joint_pos = model
        .joints
        .iter()
        .map(|j| j.lower + (j.upper - j.lower) * 0.5 * (1.0 + rng.random_range(-1.0..1.0)))
        .collect();
    let joint_vel = (0..model.joints.len())
        .map(|_| rng.random_range(-2.0..2.0))
        .collect();
    let mut u = || rng.random_range(-1.0..1.0);
    RobotState {
        root_pose: pose,
        root_linvel: Vector3::new(u(), u(), u()),
        root_angvel: Vector3::new(u(), u(), u()),
        joint_pos,
        joint_vel,
    }
}

fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.iter().fold(0.0f64, |a, v| a.max(v.abs()))
}

#[test]
fn mass_matrix_matches_rapier_multibody_on_random_states() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for fixed in [false, true] {
        let mut ours = ArticulatedScene::new(&h1_spec(fixed, BackendKind::Articulated)).unwrap();
        let mut theirs = RapierScene::new(&h1_spec(fixed, BackendKind::Rapier)).unwrap();
        // rapier computes its bodies' mass properties (the Jacobians' COM points) at a step.
        theirs.physics_step().unwrap();
        let model = ours.model(0).unwrap().clone();
        let mut worst = 0.0f64;
        for _ in 0..STATES {
            let s = random_state(&mut rng, &model);
            ours.set_robot_state(0, &s).unwrap();
            theirs.set_robot_state(0, &s).unwrap();
            let a = ours.mass_matrix(0).unwrap();
            let b = theirs.mass_matrix(0).unwrap();
            assert_eq!(a.shape(), b.shape());
            let rel = max_abs(&(&a - &b)) / max_abs(&a);
            worst = worst.max(rel);
        }
        println!("fixed base {fixed}: worst max|ΔM| / max|M| = {worst:.2e}");
        // rapier's multibody runs in f32 (FK, Jacobians): 1e-5 of the largest entry is ~100
        // f32 ulps; a wrong inertia, axis or coordinate map gives errors of order 1.
        assert!(worst < 1e-5, "fixed base {fixed}: {worst}");
    }
}

/// Per link: (angular momentum about the world origin, linear momentum).
fn link_momenta(
    model: &ArticulationSpec,
    links: &[LinkState],
) -> Vec<(Vector3<f64>, Vector3<f64>)> {
    model
        .links
        .iter()
        .zip(links)
        .map(|(l, s)| {
            let r = s.pose.rotation.to_rotation_matrix();
            let c = (s.pose * Point3::from(l.com)).coords;
            let vc = s.linvel + s.angvel.cross(&(c - s.pose.translation.vector));
            let p = vc * l.mass;
            let inertia = r.matrix() * l.inertia * r.matrix().transpose();
            (inertia * s.angvel + c.cross(&p), p)
        })
        .collect()
}

/// The state reached after time `t` with constant generalized acceleration `qdd`
/// (second order in `t`; root rotation through the exponential map).
fn propagate(s: &RobotState, qdd: &[f64], t: f64) -> RobotState {
    let a = Vector3::new(qdd[0], qdd[1], qdd[2]);
    let wd = Vector3::new(qdd[3], qdd[4], qdd[5]);
    let mut out = s.clone();
    out.root_pose.translation.vector += s.root_linvel * t + a * (0.5 * t * t);
    out.root_pose.rotation =
        UnitQuaternion::from_scaled_axis(s.root_angvel * t + wd * (0.5 * t * t))
            * s.root_pose.rotation;
    out.root_linvel += a * t;
    out.root_angvel += wd * t;
    for j in 0..s.joint_pos.len() {
        out.joint_pos[j] += s.joint_vel[j] * t + qdd[6 + j] * 0.5 * t * t;
        out.joint_vel[j] += qdd[6 + j] * t;
    }
    out
}

/// Inverse dynamics against Newton–Euler on every link, computed only from the public link
/// states and the model's inertials: τ_i = Σ_l (ḣ_l − w_l) · V_l(e_i), with ḣ_l the central
/// difference of link l's spatial momentum along the motion, w_l its gravity wrench and
/// V_l(e_i) its spatial velocity under unit generalized velocity e_i (virtual power).
#[test]
fn inverse_dynamics_matches_newton_euler_from_link_momenta() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let mut scene = ArticulatedScene::new(&h1_spec(false, BackendKind::Articulated)).unwrap();
    let model = scene.model(0).unwrap().clone();
    let g = Vector3::from(scene.config().gravity);
    let nv = 6 + model.joints.len();
    let eps = 1e-5;
    let mut worst = 0.0f64;
    for _ in 0..STATES {
        let s = random_state(&mut rng, &model);
        let qdd: Vec<f64> = (0..nv).map(|_| rng.random_range(-5.0..5.0)).collect();
        scene.set_robot_state(0, &s).unwrap();
        let tau = scene.inverse_dynamics(0, &qdd).unwrap();
        let mut at = |t: f64| {
            scene.set_robot_state(0, &propagate(&s, &qdd, t)).unwrap();
            link_momenta(&model, &scene.link_states(0).unwrap())
        };
        let (plus, minus) = (at(eps), at(-eps));
        scene.set_robot_state(0, &s).unwrap();
        let nominal = scene.link_states(0).unwrap();
        // Net spatial force on each link (about the world origin).
        let wrench: Vec<(Vector3<f64>, Vector3<f64>)> = (0..model.links.len())
            .map(|l| {
                let dl = (plus[l].0 - minus[l].0) / (2.0 * eps);
                let dp = (plus[l].1 - minus[l].1) / (2.0 * eps);
                let c = (nominal[l].pose * Point3::from(model.links[l].com)).coords;
                let fg = g * model.links[l].mass;
                (dl - c.cross(&fg), dp - fg)
            })
            .collect();
        let mut expected = DVector::zeros(nv);
        for i in 0..nv {
            let mut e = s.clone();
            e.root_linvel = Vector3::zeros();
            e.root_angvel = Vector3::zeros();
            e.joint_vel.iter_mut().for_each(|v| *v = 0.0);
            match i {
                0..3 => e.root_linvel[i] = 1.0,
                3..6 => e.root_angvel[i - 3] = 1.0,
                _ => e.joint_vel[i - 6] = 1.0,
            }
            scene.set_robot_state(0, &e).unwrap();
            let unit = scene.link_states(0).unwrap();
            expected[i] = unit
                .iter()
                .zip(&wrench)
                .map(|(u, (n, f))| {
                    let v_origin = u.linvel - u.angvel.cross(&u.pose.translation.vector);
                    u.angvel.dot(n) + v_origin.dot(f)
                })
                .sum::<f64>();
        }
        let scale = expected.amax().max(1.0);
        worst = worst.max((&tau - &expected).amax() / scale);
    }
    println!("worst |τ_RNEA − τ_Newton–Euler| / max|τ| = {worst:.2e}");
    // Central differences with ε = 1e-5: truncation ~ε² and rounding ~1e-16/ε ≈ 1e-11.
    assert!(worst < 1e-6, "{worst}");
}

/// M e_i = ID(q, 0, e_i) − ID(q, 0, 0) (CRBA against RNEA), and ½ vᵀ M v equals the kinetic
/// energy summed over the links from their FK velocities.
#[test]
fn mass_matrix_matches_inverse_dynamics_columns_and_link_kinetic_energy() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let mut scene = ArticulatedScene::new(&h1_spec(false, BackendKind::Articulated)).unwrap();
    let model = scene.model(0).unwrap().clone();
    let nv = 6 + model.joints.len();
    let (mut worst_col, mut worst_ke) = (0.0f64, 0.0f64);
    for _ in 0..STATES {
        let s = random_state(&mut rng, &model);
        scene.set_robot_state(0, &s).unwrap();
        let m = scene.mass_matrix(0).unwrap();
        let links = scene.link_states(0).unwrap();
        let mut ke = 0.0;
        for (l, st) in model.links.iter().zip(&links) {
            let r = st.pose.rotation.to_rotation_matrix();
            let c = (st.pose * Point3::from(l.com)).coords;
            let vc = st.linvel + st.angvel.cross(&(c - st.pose.translation.vector));
            let inertia = r.matrix() * l.inertia * r.matrix().transpose();
            ke += 0.5 * l.mass * vc.norm_squared() + 0.5 * st.angvel.dot(&(inertia * st.angvel));
        }
        let v = DVector::from_iterator(
            nv,
            s.root_linvel
                .iter()
                .chain(s.root_angvel.iter())
                .chain(&s.joint_vel)
                .copied(),
        );
        worst_ke = worst_ke.max((0.5 * v.dot(&(&m * &v)) - ke).abs() / ke);
        let mut rest = s.clone();
        rest.root_linvel = Vector3::zeros();
        rest.root_angvel = Vector3::zeros();
        rest.joint_vel.iter_mut().for_each(|v| *v = 0.0);
        scene.set_robot_state(0, &rest).unwrap();
        let zero = scene.inverse_dynamics(0, &vec![0.0; nv]).unwrap();
        for i in 0..nv {
            let mut e = vec![0.0; nv];
            e[i] = 1.0;
            let col = scene.inverse_dynamics(0, &e).unwrap() - &zero;
            worst_col = worst_col.max((col - m.column(i)).amax() / max_abs(&m));
        }
    }
    println!("worst column error {worst_col:.2e}, worst relative KE error {worst_ke:.2e}");
    // Both are exact identities in exact arithmetic: f64 rounding only.
    assert!(worst_col < 1e-10, "{worst_col}");
    assert!(worst_ke < 1e-10, "{worst_ke}");
}

/// Fixed-base H1 in the air, PD towards random targets (re-drawn every 0.2 s inside the middle
/// 60% of each joint's range; joint limits off so that only dynamics and PD are compared) for
/// 1 s: the largest joint-position gap between the backends, the largest applied-torque gap
/// (fraction of the effort limit) and the largest joint travel.
fn trajectory_gap(dt: f64) -> (f64, f64, f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let spec = |kind| {
        let mut s = h1_spec(true, kind);
        s.config.joint_limits = false;
        s.config.dt = dt;
        s.config.decimation = (0.02 / dt).round() as usize;
        s
    };
    let mut a = Scene::new(&spec(BackendKind::Articulated)).unwrap();
    let mut b = Scene::new(&spec(BackendKind::Rapier)).unwrap();
    let model = a.model(0).unwrap().clone();
    let (mut worst_q, mut worst_tau, mut travel) = (0.0f64, 0.0f64, 0.0f64);
    let start = a.robot_state(0).unwrap().joint_pos;
    for step in 0..50 {
        if step % 10 == 0 {
            let targets: Vec<f64> = model
                .joints
                .iter()
                .map(|j| {
                    let mid = 0.5 * (j.lower + j.upper);
                    mid + 0.3 * (j.upper - j.lower) * rng.random_range(-1.0..1.0)
                })
                .collect();
            a.set_targets(0, &targets).unwrap();
            b.set_targets(0, &targets).unwrap();
        }
        a.step().unwrap();
        b.step().unwrap();
        let (qa, qb) = (a.robot_state(0).unwrap(), b.robot_state(0).unwrap());
        for j in 0..model.joints.len() {
            worst_q = worst_q.max((qa.joint_pos[j] - qb.joint_pos[j]).abs());
            travel = travel.max((qa.joint_pos[j] - start[j]).abs());
            let (ta, tb) = (
                a.applied_torques(0).unwrap()[j],
                b.applied_torques(0).unwrap()[j],
            );
            worst_tau = worst_tau.max((ta - tb).abs() / model.joints[j].effort);
        }
    }
    (worst_q, worst_tau, travel)
}

/// The backends integrate the same continuous dynamics with different first-order schemes
/// (rapier adds linearized Coriolis terms to its implicit mass matrix and runs in f32): their
/// gap is small at dt = 5 ms and halves with the step.
#[test]
fn fixed_base_pd_trajectories_match_rapier() {
    let (q1, tau1, travel) = trajectory_gap(0.005);
    let (q2, tau2, _) = trajectory_gap(0.0025);
    println!(
        "200 steps of 5 ms: worst |Δq| {q1:.2e} rad, |Δτ|/effort {tau1:.2e} (travel {travel:.2} rad); \
         400 of 2.5 ms: {q2:.2e} rad, {tau2:.2e}"
    );
    assert!(travel > 0.5, "the targets must move the joints");
    // Measured 8.7e-2 rad at 5 ms (peak joint speeds ~14 rad/s, 1.8 rad travel), 4.7e-2 at 2.5 ms.
    assert!(q1 < 0.12, "joint trajectories diverge: {q1} rad");
    assert!(tau1 < 0.15, "applied torques diverge: {tau1}");
    assert!(
        q2 < 0.65 * q1,
        "the gap does not shrink with dt: {q1} -> {q2}"
    );
}

/// Statistics of random-action episodes on one backend.
struct EpisodeStats {
    falls: usize,
    /// Mean control steps survived per episode.
    survived: f64,
    /// Mean over episodes and control steps of the ground force magnitude on each link of
    /// robot 0 (N).
    ground: Vec<f64>,
    /// Mean robot–robot force magnitude on each link of robot 0 (N).
    touch: Vec<f64>,
}

/// Random actions (uniform in [−1, 1] per joint and control step, seeded) on the touching
/// scene; `stiff`: the stiff-leg PD statue (stands; the hands interact), otherwise the HOVER
/// gains (a passive H1 cannot balance on them and falls within about 2 s). A fall is an
/// unhealthy step or the pelvis below 0.6 m.
fn random_episodes(kind: BackendKind, stiff: bool, episodes: usize, steps: usize) -> EpisodeStats {
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    let config = SimConfig {
        backend: kind,
        ..SimConfig::default()
    };
    let model = scenes::h1_model().unwrap();
    let mut spec = scenes::h1_scene(Layout::TwoTouching, config).unwrap();
    if stiff {
        let mut pose = scenes::stand_pose(&model);
        for side in ["left", "right"] {
            pose.insert(format!("{side}_shoulder_pitch_joint"), -1.2);
            pose.insert(format!("{side}_elbow_joint"), 0.3);
        }
        let act = Arc::new(scenes::h1_actuation(&model, pose, true).unwrap());
        for r in &mut spec.robots {
            r.actuation = act.clone();
        }
    }
    let mut scene = Scene::new(&spec).unwrap();
    let n = model.links.len();
    let mut stats = EpisodeStats {
        falls: 0,
        survived: 0.0,
        ground: vec![0.0; n],
        touch: vec![0.0; n],
    };
    let mut samples = 0usize;
    for _ in 0..episodes {
        scene.reset();
        for _ in 0..steps {
            for r in 0..2 {
                let a: Vec<f64> = (0..model.joints.len())
                    .map(|_| rng.random_range(-1.0..1.0))
                    .collect();
                scene.set_action(r, &a).unwrap();
            }
            let ok = scene.step().is_ok();
            let z = scene.robot_state(0).unwrap().root_pose.translation.z;
            if !ok || z < 0.6 {
                stats.falls += 1;
                break;
            }
            let c = scene.contacts();
            for l in 0..n {
                stats.ground[l] += c.ground[0][l].norm();
                stats.touch[l] += c.from_robots[0][l].norm();
            }
            samples += 1;
        }
    }
    stats.survived = samples as f64 / episodes as f64;
    let inv = 1.0 / samples.max(1) as f64;
    stats.ground.iter_mut().for_each(|v| *v *= inv);
    stats.touch.iter_mut().for_each(|v| *v *= inv);
    stats
}

fn print_stats(name: &str, a: &EpisodeStats, b: &EpisodeStats, episodes: usize) {
    let model = scenes::h1_model().unwrap();
    println!(
        "{name}: falls articulated {} rapier {} of {episodes}; survived {:.1} vs {:.1} steps",
        a.falls, b.falls, a.survived, b.survived
    );
    for l in 0..model.links.len() {
        if a.ground[l] + b.ground[l] + a.touch[l] + b.touch[l] > 0.5 {
            println!(
                "  {:<26} ground {:7.1} {:7.1}  touch {:6.2} {:6.2}",
                model.links[l].name, a.ground[l], b.ground[l], a.touch[l], b.touch[l]
            );
        }
    }
}

/// The stiff-leg statue under random arm and leg actions: 12 one-second episodes per backend.
#[test]
fn random_action_contact_forces_agree() {
    let (episodes, steps) = (12, 50);
    let a = random_episodes(BackendKind::Articulated, true, episodes, steps);
    let b = random_episodes(BackendKind::Rapier, true, episodes, steps);
    print_stats("stiff legs", &a, &b, episodes);
    assert_eq!((a.falls, b.falls), (0, 0), "the statue stands on both");
    let model = scenes::h1_model().unwrap();
    let weight = model.total_mass() * 9.81;
    for l in 0..model.links.len() {
        // Feet: each carries about half the weight; the backends agree within 5% of the weight.
        assert!(
            (a.ground[l] - b.ground[l]).abs() < 0.05 * weight,
            "{}: ground {} vs {}",
            model.links[l].name,
            a.ground[l],
            b.ground[l]
        );
    }
    // Robot–robot: the mean contact force summed over links agrees within a factor 1.5, and
    // every link that carries > 5 N mean in one backend carries > 1/3 of it in the other.
    let (ta, tb): (f64, f64) = (a.touch.iter().sum(), b.touch.iter().sum());
    assert!(ta > 5.0 && tb > 5.0, "the hands must touch: {ta} {tb}");
    assert!(
        ta / tb < 1.5 && tb / ta < 1.5,
        "robot–robot force {ta} vs {tb}"
    );
    for l in 0..model.links.len() {
        let (x, y) = (a.touch[l], b.touch[l]);
        if x.max(y) > 5.0 {
            assert!(
                x.min(y) > x.max(y) / 3.0,
                "{}: {x} vs {y}",
                model.links[l].name
            );
        }
    }
}

/// HOVER gains (the robots cannot balance without a policy): 12 two-second episodes of random
/// actions per backend fall alike.
#[test]
fn random_action_falls_agree() {
    let (episodes, steps) = (12, 100);
    let a = random_episodes(BackendKind::Articulated, false, episodes, steps);
    let b = random_episodes(BackendKind::Rapier, false, episodes, steps);
    print_stats("HOVER gains", &a, &b, episodes);
    assert!(
        a.falls.abs_diff(b.falls) <= 3,
        "falls {} vs {}",
        a.falls,
        b.falls
    );
    assert!(
        (a.survived - b.survived).abs() < 0.2 * b.survived,
        "steps survived {} vs {}",
        a.survived,
        b.survived
    );
}
