//! Numeric health of a scene: NaN/inf, exploding velocities, deep penetrations.

use std::fmt;

/// Why a scene is unhealthy.
#[derive(Clone, Debug, PartialEq)]
pub enum HealthIssue {
    /// A pose or velocity became NaN or infinite.
    NonFinite {
        /// Robot index.
        robot: usize,
        /// Link index.
        link: usize,
    },
    /// A link moves faster than the configured bound.
    ExplodingVelocity {
        /// Robot index.
        robot: usize,
        /// Link index.
        link: usize,
        /// Linear speed (m/s).
        linear: f64,
        /// Angular speed (rad/s).
        angular: f64,
    },
    /// Two colliders interpenetrate deeper than the configured bound.
    Penetration {
        /// Penetration depth (m).
        depth: f64,
    },
}

/// Health of a scene after its last physics step.
#[derive(Clone, Debug, PartialEq, Default)]
pub enum Health {
    /// Everything finite and within bounds.
    #[default]
    Healthy,
    /// The first issue found, and the physics step (since the last reset) at which it appeared.
    Unhealthy {
        /// What went wrong.
        issue: HealthIssue,
        /// Physics step count when detected.
        step: u64,
    },
}

impl Health {
    /// True when the scene can keep stepping.
    pub fn is_healthy(&self) -> bool {
        matches!(self, Health::Healthy)
    }
}

impl fmt::Display for Health {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Health::Healthy => write!(f, "healthy"),
            Health::Unhealthy { issue, step } => write!(f, "{issue:?} at physics step {step}"),
        }
    }
}
