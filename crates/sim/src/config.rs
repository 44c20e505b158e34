//! Scene configuration: time stepping, solver, ground, collision filtering, health limits.
//!
//! Every field has a default (dt 0.005 s, decimation 4, one solver substep with 4 PGS
//! iterations, ground friction 1, self-collision off). Unknown keys are errors when the config
//! is deserialized.

use serde::{Deserialize, Serialize};

use crate::error::SimError;

/// Which physics backend simulates a scene.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BackendKind {
    /// rapier3d's reduced-coordinate multibodies (the reference the articulated backend is
    /// tested against; the backend of every `-v0` benchmark task).
    Rapier,
    /// Our tree-sparse articulated dynamics with parry's contact generation (the default:
    /// about 7× faster than `rapier` on two touching H1, `benchmarks/README.md`).
    #[default]
    Articulated,
}

/// Configuration of one scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimConfig {
    /// Physics backend (`articulated` | `rapier`).
    pub backend: BackendKind,
    /// Physics time step (s).
    pub dt: f64,
    /// Physics steps per control step.
    pub decimation: usize,
    /// Gravity (m/s², world frame, z up).
    pub gravity: [f64; 3],
    /// Constraint-solver settings.
    pub solver: SolverConfig,
    /// The ground plane.
    pub ground: GroundConfig,
    /// Friction coefficient of robot colliders (robot–robot contacts use it directly).
    pub robot_friction: f64,
    /// Collisions between links of the same robot (pairs joined by a joint never collide).
    pub self_collision: bool,
    /// Collisions between different robots (off: each robot moves as if alone, e.g. to train
    /// single-robot baselines on a pair's motions).
    pub robot_collision: bool,
    /// Enforce joint position limits as unilateral constraints.
    pub joint_limits: bool,
    /// Bounds beyond which a scene is reported unhealthy.
    pub health: HealthLimits,
}

/// rapier solver settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverConfig {
    /// rapier substeps per physics step (`num_solver_iterations`); each rebuilds and
    /// factorizes the articulated mass matrices, so this dominates the cost.
    pub substeps: usize,
    /// PGS iterations per substep (`num_internal_pgs_iterations`; contacts and limits only).
    pub pgs_iterations: usize,
    /// Stabilization (position-bias) iterations per substep.
    pub stabilization_iterations: usize,
    /// Natural frequency of contact constraints (Hz).
    pub contact_natural_frequency: f64,
    /// Damping ratio of contact constraints.
    pub contact_damping_ratio: f64,
    /// Natural frequency of contacts with fixed bodies, i.e. the ground (Hz).
    pub ground_contact_natural_frequency: f64,
    /// Damping ratio of contacts with fixed bodies.
    pub ground_contact_damping_ratio: f64,
    /// Maximum speed at which penetrations are pushed out (m/s).
    pub max_corrective_velocity: f64,
    /// Distance below which predictive contacts are created (m).
    pub prediction_distance: f64,
    /// Reuse contact points of pairs that barely moved since the last full narrow phase.
    pub contact_recycling: bool,
}

/// The ground plane z = `height`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GroundConfig {
    /// Whether the scene has a ground.
    pub enabled: bool,
    /// Height of the ground surface (m).
    pub height: f64,
    /// Friction coefficient of robot–ground contacts.
    pub friction: f64,
    /// Restitution coefficient of robot–ground contacts.
    pub restitution: f64,
}

/// Health bounds; exceeding one marks the scene unhealthy.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HealthLimits {
    /// Largest allowed link linear speed (m/s).
    pub max_linear_speed: f64,
    /// Largest allowed link angular speed (rad/s).
    pub max_angular_speed: f64,
    /// Largest allowed contact penetration depth (m).
    pub max_penetration: f64,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            backend: BackendKind::Articulated,
            dt: 0.005,
            decimation: 4,
            gravity: [0.0, 0.0, -9.81],
            solver: SolverConfig::default(),
            ground: GroundConfig::default(),
            robot_friction: 1.0,
            self_collision: false,
            robot_collision: true,
            joint_limits: true,
            health: HealthLimits::default(),
        }
    }
}

impl Default for SolverConfig {
    fn default() -> Self {
        SolverConfig {
            substeps: 1,
            pgs_iterations: 4,
            stabilization_iterations: 1,
            contact_natural_frequency: 30.0,
            contact_damping_ratio: 10.0,
            ground_contact_natural_frequency: 60.0,
            ground_contact_damping_ratio: 10.0,
            max_corrective_velocity: 3.0,
            prediction_distance: 0.02,
            contact_recycling: true,
        }
    }
}

impl Default for GroundConfig {
    fn default() -> Self {
        GroundConfig {
            enabled: true,
            height: 0.0,
            friction: 1.0,
            restitution: 0.0,
        }
    }
}

impl Default for HealthLimits {
    fn default() -> Self {
        HealthLimits {
            max_linear_speed: 50.0,
            max_angular_speed: 200.0,
            max_penetration: 0.05,
        }
    }
}

/// The largest gravity magnitude accepted, m/s² (about 10 g: beyond it every episode ends
/// in its first step and training learns nothing).
pub const MAX_GRAVITY: f64 = 100.0;

impl SimConfig {
    /// Checks ranges; names the offending key.
    pub fn validate(&self) -> Result<(), SimError> {
        let positive = |key: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(SimError::param(
                    key,
                    format!("must be finite and > 0, got {v}"),
                ))
            }
        };
        let non_negative = |key: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(SimError::param(
                    key,
                    format!("must be finite and >= 0, got {v}"),
                ))
            }
        };
        positive("sim.dt", self.dt)?;
        let counts = [
            ("sim.decimation", self.decimation),
            ("sim.solver.substeps", self.solver.substeps),
            ("sim.solver.pgs_iterations", self.solver.pgs_iterations),
        ];
        for (key, v) in counts {
            if v == 0 {
                return Err(SimError::param(key, "must be >= 1"));
            }
        }
        let g = self.gravity.iter().map(|g| g * g).sum::<f64>().sqrt();
        if !(self.gravity.iter().all(|g| g.is_finite()) && g <= MAX_GRAVITY) {
            return Err(SimError::param(
                "sim.gravity",
                format!(
                    "must be finite with a magnitude of at most {MAX_GRAVITY} m/s², got {:?}",
                    self.gravity
                ),
            ));
        }
        positive(
            "sim.solver.contact_natural_frequency",
            self.solver.contact_natural_frequency,
        )?;
        non_negative(
            "sim.solver.contact_damping_ratio",
            self.solver.contact_damping_ratio,
        )?;
        positive(
            "sim.solver.ground_contact_natural_frequency",
            self.solver.ground_contact_natural_frequency,
        )?;
        non_negative(
            "sim.solver.ground_contact_damping_ratio",
            self.solver.ground_contact_damping_ratio,
        )?;
        positive(
            "sim.solver.max_corrective_velocity",
            self.solver.max_corrective_velocity,
        )?;
        non_negative(
            "sim.solver.prediction_distance",
            self.solver.prediction_distance,
        )?;
        non_negative("sim.robot_friction", self.robot_friction)?;
        non_negative("sim.ground.friction", self.ground.friction)?;
        non_negative("sim.ground.restitution", self.ground.restitution)?;
        if !self.ground.height.is_finite() {
            return Err(SimError::param("sim.ground.height", "must be finite"));
        }
        positive("sim.health.max_linear_speed", self.health.max_linear_speed)?;
        positive(
            "sim.health.max_angular_speed",
            self.health.max_angular_speed,
        )?;
        positive("sim.health.max_penetration", self.health.max_penetration)?;
        Ok(())
    }

    /// Control period `dt × decimation` (s).
    pub fn control_dt(&self) -> f64 {
        self.dt * self.decimation as f64
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_paper_settings_and_valid() {
        let c = SimConfig::default();
        assert_eq!((c.dt, c.decimation), (0.005, 4));
        assert!((c.control_dt() - 0.02).abs() < 1e-15);
        assert!(!c.self_collision);
        c.validate().unwrap();
    }

    #[test]
    fn bad_values_name_their_key() {
        let c = SimConfig {
            dt: -0.1,
            ..Default::default()
        };
        assert!(c.validate().unwrap_err().to_string().starts_with("sim.dt"));
        let c = SimConfig {
            decimation: 0,
            ..Default::default()
        };
        assert!(
            c.validate()
                .unwrap_err()
                .to_string()
                .starts_with("sim.decimation")
        );
        let mut c = SimConfig::default();
        c.ground.friction = f64::NAN;
        assert!(
            c.validate()
                .unwrap_err()
                .to_string()
                .contains("ground.friction")
        );
    }

    #[test]
    fn yaml_overrides_merge_with_defaults_and_unknown_keys_fail() {
        let c: SimConfig =
            serde_saphyr::from_str("decimation: 2\nground:\n  friction: 0.7\n").unwrap();
        assert_eq!(c.decimation, 2);
        assert_eq!(c.ground.friction, 0.7);
        assert_eq!(c.dt, 0.005);
        let bad: Result<SimConfig, _> = serde_saphyr::from_str("dtt: 0.01\n");
        assert!(bad.is_err());
    }
}
