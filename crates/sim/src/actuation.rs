//! Joint-space PD actuation (HOVER-style): targets = default pose + action_scale × action,
//! torque = kp (q* − q) − kd q̇ clamped to the joint's effort limit.
//!
//! The rapier backend integrates the unsaturated PD law *implicitly* (a joint spring `kp` with
//! rest position `q*` and a joint damper `kd` inside the articulated mass matrix, as MuJoCo's
//! implicit integrators do), which is what keeps stiff gains on light links stable at
//! dt = 5 ms. When the predicted torque exceeds the effort limit the joint is driven by the
//! constant saturated torque instead (see [`PdCommand`]).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::error::{SimError, check_vector};
use crate::spec::ArticulationSpec;

/// Per-joint actuation parameters of one robot, in the robot's joint order.
#[derive(Clone, Debug, PartialEq)]
pub struct Actuation {
    /// Proportional gains (N m / rad).
    pub kp: Vec<f64>,
    /// Derivative gains (N m s / rad).
    pub kd: Vec<f64>,
    /// Torque limits (N m), from the joints' effort limits unless overridden.
    pub effort: Vec<f64>,
    /// Default joint positions (rad): the target for a zero action.
    pub default_pos: Vec<f64>,
    /// Action scale per joint (rad per unit action).
    pub action_scale: Vec<f64>,
    /// Reflected rotor inertia added to each joint (kg m²).
    pub armature: Vec<f64>,
    /// Passive viscous joint damping (N m s / rad), on top of `kd`.
    pub damping: Vec<f64>,
}

/// Named per-joint tables from which an [`Actuation`] is built (e.g. read from a robot config).
///
/// `kp`, `kd` must name every joint; `default_pos`, `armature`, `damping`, `effort` and
/// `joint_action_scale` may omit joints (0, 0, 0, the model's effort limit and
/// `action_scale`). Unknown joint names are errors.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActuationTables {
    /// Proportional gains by joint name.
    pub kp: BTreeMap<String, f64>,
    /// Derivative gains by joint name.
    pub kd: BTreeMap<String, f64>,
    /// Default joint positions by joint name.
    pub default_pos: BTreeMap<String, f64>,
    /// Armature by joint name.
    pub armature: BTreeMap<String, f64>,
    /// Joint damping by joint name.
    pub damping: BTreeMap<String, f64>,
    /// Torque-limit overrides by joint name.
    pub effort: BTreeMap<String, f64>,
    /// Action scale (rad per unit action) of the joints `joint_action_scale` leaves out; 0.25
    /// if unset.
    pub action_scale: Option<f64>,
    /// Per-joint action scales by joint name.
    pub joint_action_scale: BTreeMap<String, f64>,
}

impl Actuation {
    /// Builds the per-joint vectors from named tables, checking names and values.
    pub fn from_tables(spec: &ArticulationSpec, t: &ActuationTables) -> Result<Self, SimError> {
        let kp = table(spec, "pd.kp", &t.kp, None)?;
        let kd = table(spec, "pd.kd", &t.kd, None)?;
        let default_pos = table(spec, "default_joint_pos", &t.default_pos, Some(0.0))?;
        let armature = table(spec, "armature", &t.armature, Some(0.0))?;
        let damping = table(spec, "damping", &t.damping, Some(0.0))?;
        let mut effort = table(spec, "effort", &t.effort, Some(f64::NAN))?;
        let action_scale = table(
            spec,
            "action_scale",
            &t.joint_action_scale,
            Some(t.action_scale.unwrap_or(0.25)),
        )?;
        for (e, j) in effort.iter_mut().zip(&spec.joints) {
            if e.is_nan() {
                *e = j.effort;
            }
        }
        let act = Actuation {
            kp,
            kd,
            effort,
            default_pos,
            action_scale,
            armature,
            damping,
        };
        act.validate(spec)?;
        Ok(act)
    }

    /// Checks lengths and signs: gains, armature and damping ≥ 0, effort > 0, all finite.
    pub fn validate(&self, spec: &ArticulationSpec) -> Result<(), SimError> {
        let n = spec.joints.len();
        let tables: [(&str, &[f64], bool); 7] = [
            ("pd.kp", &self.kp, false),
            ("pd.kd", &self.kd, false),
            ("effort", &self.effort, true),
            ("default_joint_pos", &self.default_pos, false),
            ("armature", &self.armature, false),
            ("damping", &self.damping, false),
            ("action_scale", &self.action_scale, false),
        ];
        for (name, values, strictly_positive) in tables {
            check_vector(name, values, n)?;
            let signed = name == "default_joint_pos";
            if let Some(i) = values
                .iter()
                .position(|&v| !signed && (v < 0.0 || (strictly_positive && v == 0.0)))
            {
                let msg = format!(
                    "{} for joint `{}` must be >= 0",
                    values[i], spec.joints[i].name
                );
                return Err(SimError::param(name, msg));
            }
        }
        Ok(())
    }

    /// Position targets for an action: `default_pos + action_scale × action`.
    /// A NaN/inf action or a wrong length is an error (the targets are left unchanged).
    pub fn targets_from_action(&self, action: &[f64], out: &mut [f64]) -> Result<(), SimError> {
        check_vector("action", action, self.kp.len())?;
        for (((o, &d), &s), &a) in out
            .iter_mut()
            .zip(&self.default_pos)
            .zip(&self.action_scale)
            .zip(action)
        {
            *o = d + s * a;
        }
        Ok(())
    }
}

fn table(
    spec: &ArticulationSpec,
    name: &str,
    values: &BTreeMap<String, f64>,
    fallback: Option<f64>,
) -> Result<Vec<f64>, SimError> {
    if let Some(unknown) = values.keys().find(|k| spec.joint_index(k).is_none()) {
        return Err(SimError::UnknownJoint {
            robot: spec.name.clone(),
            table: name.to_string(),
            joint: unknown.clone(),
        });
    }
    spec.joints
        .iter()
        .map(|j| match (values.get(&j.name), fallback) {
            (Some(&v), _) => Ok(v),
            (None, Some(f)) => Ok(f),
            (None, None) => Err(SimError::MissingJoint {
                robot: spec.name.clone(),
                table: name.to_string(),
                joint: j.name.clone(),
            }),
        })
        .collect()
}

/// The explicit PD torque `clamp(kp (q* − q) − kd q̇, ±effort)`.
pub fn pd_torque(kp: f64, kd: f64, effort: f64, target: f64, q: f64, qd: f64) -> f64 {
    (kp * (target - q) - kd * qd).clamp(-effort, effort)
}

/// How one joint is driven during the next physics step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PdCommand {
    /// Implicit spring `kp` towards `target` plus damper `kd` (the torque stays within limits).
    Implicit {
        /// Spring stiffness (N m / rad).
        kp: f64,
        /// Damper (N m s / rad).
        kd: f64,
        /// Spring rest position (rad).
        target: f64,
    },
    /// The predicted torque exceeds the limit: apply this constant (saturated) torque.
    Saturated(f64),
}

/// Chooses the drive for one joint from its state at the start of a physics step.
pub fn pd_command(kp: f64, kd: f64, effort: f64, target: f64, q: f64, qd: f64) -> PdCommand {
    let tau = kp * (target - q) - kd * qd;
    if tau.abs() <= effort {
        PdCommand::Implicit { kp, kd, target }
    } else {
        PdCommand::Saturated(tau.clamp(-effort, effort))
    }
}

/// The torque an implicit drive applied over a step of length `h`, from the start position
/// `q0` and the end velocity `v1` (backward Euler: `kp (q* − q0) − (kd + kp h) v1`).
pub fn implicit_torque(cmd: PdCommand, h: f64, q0: f64, v1: f64) -> f64 {
    match cmd {
        PdCommand::Implicit { kp, kd, target } => kp * (target - q0) - (kd + kp * h) * v1,
        PdCommand::Saturated(tau) => tau,
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::spec::tests::pendulum;

    fn tables() -> ActuationTables {
        let one = |v: f64| BTreeMap::from([("hinge".to_string(), v)]);
        ActuationTables {
            kp: one(100.0),
            kd: one(2.0),
            default_pos: one(0.3),
            action_scale: Some(0.5),
            ..Default::default()
        }
    }

    #[test]
    fn pd_law_matches_hand_numbers() {
        // 100 (0.5 - 0.2) - 2 * 1.5 = 27
        assert_eq!(pd_torque(100.0, 2.0, 50.0, 0.5, 0.2, 1.5), 27.0);
        assert_eq!(pd_torque(100.0, 2.0, 20.0, 0.5, 0.2, 1.5), 20.0);
        assert_eq!(pd_torque(100.0, 2.0, 20.0, -0.5, 0.2, 1.5), -20.0);
        assert_eq!(
            pd_command(100.0, 2.0, 20.0, 0.5, 0.2, 1.5),
            PdCommand::Saturated(20.0)
        );
        let cmd = pd_command(100.0, 2.0, 50.0, 0.5, 0.2, 1.5);
        assert_eq!(
            cmd,
            PdCommand::Implicit {
                kp: 100.0,
                kd: 2.0,
                target: 0.5
            }
        );
        // 100 * 0.3 - (2 + 100 * 0.01) * 1.0 = 27
        assert!((implicit_torque(cmd, 0.01, 0.2, 1.0) - 27.0).abs() < 1e-12);
    }

    #[test]
    fn targets_are_default_plus_scaled_action() {
        let spec = pendulum();
        let act = Actuation::from_tables(&spec, &tables()).unwrap();
        assert_eq!(act.effort, vec![100.0]);
        let mut out = [0.0];
        act.targets_from_action(&[0.4], &mut out).unwrap();
        assert!((out[0] - 0.5).abs() < 1e-12);
    }

    #[test]
    fn nan_action_is_rejected_and_targets_untouched() {
        let act = Actuation::from_tables(&pendulum(), &tables()).unwrap();
        let mut out = [7.0];
        let err = act.targets_from_action(&[f64::NAN], &mut out).unwrap_err();
        assert!(matches!(err, SimError::NonFinite { index: 0, .. }), "{err}");
        assert_eq!(out[0], 7.0);
        assert!(act.targets_from_action(&[0.0, 1.0], &mut out).is_err());
    }

    #[test]
    fn unknown_and_missing_joint_names_are_errors() {
        let spec = pendulum();
        let mut t = tables();
        t.kp.insert("elbow_joint".into(), 1.0);
        let err = Actuation::from_tables(&spec, &t).unwrap_err();
        assert_eq!(
            err.to_string(),
            "robot `pendulum`: pd.kp: unknown joint `elbow_joint`"
        );
        let mut t = tables();
        t.kd.clear();
        let err = Actuation::from_tables(&spec, &t).unwrap_err();
        assert!(matches!(err, SimError::MissingJoint { .. }), "{err}");
        let mut t = tables();
        t.kp.insert("hinge".into(), -1.0);
        assert!(Actuation::from_tables(&spec, &t).is_err());
    }
}
