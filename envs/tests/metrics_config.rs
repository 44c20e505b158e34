//! Evaluation metrics against hand-computed values, and the env config's YAML shape.

use approx::assert_relative_eq;
use nalgebra::Vector3;

use interplay_envs::metrics::{
    ContactCounts, EpisodeRecord, EvalReport, accel_error, g_mpjpe, mpjpe, vel_error,
};
use interplay_envs::{ClipSelection, EnvConfig};

type V = Vector3<f64>;

fn traj(f: impl Fn(f64) -> [V; 2], n: usize) -> Vec<Vec<V>> {
    (0..n).map(|t| f(t as f64).to_vec()).collect()
}

#[test]
fn position_metrics() {
    let gt = traj(|t| [V::new(0.0, 0.0, 1.0), V::new(t * 0.01, 0.2, 1.0)], 5);
    let offset = V::new(0.003, 0.004, 0.0); // 5 mm
    let shifted: Vec<Vec<V>> = gt
        .iter()
        .map(|f| f.iter().map(|p| p + offset).collect())
        .collect();
    assert_relative_eq!(g_mpjpe(&shifted, &gt), 5.0, epsilon = 1e-9);
    // Root-relative error removes a common offset.
    assert_relative_eq!(mpjpe(&shifted, &gt, 0), 0.0, epsilon = 1e-9);
    assert_relative_eq!(vel_error(&shifted, &gt), 0.0, epsilon = 1e-9);
    assert_eq!(g_mpjpe(&gt, &gt), 0.0);
    // Joint 1 only off by 10 mm: g-MPJPE is the mean over joints = 5 mm, MPJPE the same.
    let mut one = gt.clone();
    one.iter_mut().for_each(|f| f[1].x += 0.01);
    assert_relative_eq!(g_mpjpe(&one, &gt), 5.0, epsilon = 1e-9);
    assert_relative_eq!(mpjpe(&one, &gt, 0), 5.0, epsilon = 1e-9);
}

#[test]
fn velocity_and_acceleration_metrics() {
    let gt = traj(|_| [V::zeros(), V::zeros()], 6);
    // Linear drift 2 mm/frame on both joints: E_vel 2, E_acc 0.
    let drift = traj(|t| [V::new(0.002 * t, 0.0, 0.0); 2], 6);
    assert_relative_eq!(vel_error(&drift, &gt), 2.0, epsilon = 1e-9);
    assert_relative_eq!(accel_error(&drift, &gt), 0.0, epsilon = 1e-9);
    // Quadratic p = ½ a t² with a = 1 mm/frame²: second difference = a.
    let quad = traj(|t| [V::new(0.0005 * t * t, 0.0, 0.0); 2], 6);
    assert_relative_eq!(accel_error(&quad, &gt), 1.0, epsilon = 1e-9);
    assert!(
        accel_error(&quad[..2], &gt[..2]).is_nan(),
        "no interior frame"
    );
}

#[test]
fn contact_f1_counts() {
    let gt = vec![vec![true, true, false], vec![false, true, false]];
    let pred = vec![vec![true, false, true], vec![false, true, false]];
    let mut c = ContactCounts::default();
    c.add(&pred, &gt);
    assert_eq!((c.tp, c.fp, c.fn_), (2, 1, 1));
    assert_relative_eq!(c.f1().expect("defined"), 4.0 / 6.0);
    let none = vec![vec![false; 3]; 2];
    let mut c = ContactCounts::default();
    c.add(&none, &none);
    assert_eq!(
        c.f1(),
        None,
        "no expected and no predicted contact: undefined"
    );
}

fn record(cat: &str, err: f64, terminated: [bool; 2], contact: bool) -> EpisodeRecord {
    let mut r = EpisodeRecord::new("c", cat, 2);
    for a in 0..2 {
        r.gt[a] = traj(|_| [V::zeros(), V::new(0.0, 0.0, 1.0)], 4);
        r.pred[a] = traj(|_| [V::new(err, 0.0, 0.0), V::new(err, 0.0, 1.0)], 4);
        r.ref_contact[a] = vec![vec![contact, false]; 4];
        r.pred_contact[a] = vec![vec![contact, false]; 4];
    }
    r.terminated = terminated.to_vec();
    r
}

#[test]
fn eval_report_success_and_categories() {
    let recs = [
        record("hug", 0.01, [false, false], true),
        record("hug", 0.03, [true, false], false),
        record("wave", 0.02, [false, false], false),
    ];
    let rep = EvalReport::from_records(&recs);
    assert_eq!(rep.all.episodes, 3);
    assert_relative_eq!(rep.all.success_rate, 2.0 / 3.0);
    assert_relative_eq!(rep.all.robot_success_rate, 5.0 / 6.0);
    assert_relative_eq!(rep.all.g_mpjpe_mm, 20.0, epsilon = 1e-9);
    assert_relative_eq!(rep.all.mpjpe_mm, 0.0, epsilon = 1e-9);
    assert_eq!(
        rep.all.contact_f1,
        Some(1.0),
        "only the sequence with contacts has an F1"
    );
    let hug = &rep.per_category["hug"];
    assert_relative_eq!(hug.success_rate, 0.5);
    assert_relative_eq!(hug.g_mpjpe_mm, 20.0, epsilon = 1e-9);
    assert_eq!(rep.per_category["wave"].contact_f1, None);
}

#[test]
fn env_config_from_yaml_map() {
    let yaml = r#"
task: interaction_tracking
clips: {category: handshake}
episode_s: 4.0
observations:
  policy: [base_ang_vel, {term: joint_vel, noise: 0.5}, partner_summary]
  critic: [base_lin_vel, agent_id]
rewards:
  joint_vel: {fn: track_joint_vel_exp, weight: 1.0, sigma: 1.0}
  interaction: {fn: interaction_exp, weight: 2.0, group: interaction, sigma_iw: 0.2}
  action_rate: {fn: action_rate_l2, weight: -0.1}
  contact: null
curriculum: {proficiency: 0.7}
terminations: {mean_body_distance: 0.5, ground_contact: null}
sim: {decimation: 4}
"#;
    let cfg: EnvConfig = serde_saphyr::from_str(yaml).expect("parses");
    assert_eq!(cfg.clips, ClipSelection::Category("handshake".into()));
    assert_eq!(cfg.rewards.len(), 4);
    assert!(cfg.rewards["contact"].is_none());
    assert_eq!(cfg.terminations.ground_contact, None);
    cfg.validate().expect("valid");
    let json = serde_json::to_value(&cfg).expect("serializes");
    assert_eq!(json["rewards"]["interaction"]["fn"], "interaction_exp");
    assert_eq!(json["rewards"]["interaction"]["sigma_iw"], 0.2);
    let back: EnvConfig = serde_json::from_value(json).expect("round trip");
    assert_eq!(back, cfg);

    let bad: Result<EnvConfig, _> = serde_saphyr::from_str("episode_s: 1.0\nepisodes: 2\n");
    assert!(bad.is_err(), "unknown top-level key");
    let cfg: EnvConfig =
        serde_saphyr::from_str("rewards:\n  x: {fn: interaction_exp, weight: 1.0, sharpness: 2}\n")
            .expect("parses");
    let err = cfg.validate().expect_err("unknown param").to_string();
    assert!(
        err.contains("rewards.x") && err.contains("sharpness"),
        "{err}"
    );
    EnvConfig::default().validate().expect("defaults are valid");
}

#[test]
fn clip_keys_are_read_checked_and_kept_out_of_default_definitions() {
    let default = serde_json::to_value(EnvConfig::default()).expect("serializes");
    assert!(default.get("action").is_none(), "{}", default["action"]);
    assert!(default["observations"].get("clip").is_none());
    let cfg: EnvConfig =
        serde_saphyr::from_str("action: {clip: 2.0}\nobservations: {clip: 5.0}\n").expect("parses");
    assert_eq!((cfg.action.clip, cfg.observations.clip), (2.0, 5.0));
    cfg.validate().expect("valid");
    let json = serde_json::to_value(&cfg).expect("serializes");
    assert_eq!(
        (
            json["action"]["clip"].as_f64(),
            json["observations"]["clip"].as_f64()
        ),
        (Some(2.0), Some(5.0))
    );
    assert_eq!(
        serde_json::from_value::<EnvConfig>(json).expect("round trip"),
        cfg
    );
    let bad: EnvConfig = serde_saphyr::from_str("observations: {clip: 0.0}\n").expect("parses");
    let err = bad.validate().expect_err("zero clip").to_string();
    assert!(err.contains("observations.clip"), "{err}");
}

#[test]
fn episode_outcome_names_the_termination_and_when() {
    use interplay_envs::terminations::TerminationReason;
    let mut r = record("hug", 0.01, [true, false], false);
    r.reasons = vec![Some(TerminationReason::AnchorHeight), None];
    let o = r.outcome(0.02);
    assert_eq!(o.clip, "c");
    // 4 recorded frames (the reset frame included) are 3 control steps.
    assert_eq!(o.agents[0].termination.as_deref(), Some("anchor_height"));
    assert_eq!(o.agents[0].steps, 3);
    assert!((o.agents[0].seconds - 0.06).abs() < 1e-12);
    assert_eq!(o.agents[1].termination, None);
}
