//! What reward terms and observation terms read: every agent's simulated and reference state
//! at one control step.

use nalgebra::Vector3;

use crate::bodies::BodySets;
use crate::reference::BodyFrame;

/// One agent's view of a step.
#[derive(Clone, Copy, Debug)]
pub struct AgentStep<'a> {
    /// This agent's robot's body sets (agents may be different robots).
    pub sets: &'a BodySets,
    /// This agent's robot's joint limits and default pose.
    pub limits: &'a JointLimits,
    /// Simulated state after the physics of this step.
    pub sim: &'a BodyFrame,
    /// Reference state the step is compared with.
    pub reference: &'a BodyFrame,
    /// Reference contact mask of this agent (per link).
    pub ref_contact: &'a [bool],
    /// Mean ground force on each link over the step (N, world).
    pub ground_force: &'a [Vector3<f64>],
    /// Mean total force of the other robots on each link over the step (N, world).
    pub robot_force: &'a [Vector3<f64>],
    /// Mean applied joint torques (N m).
    pub torques: &'a [f64],
    /// Action of this step.
    pub action: &'a [f64],
    /// Action of the previous step (zeros after a reset).
    pub last_action: &'a [f64],
    /// The agent terminated on this step (not a time-out).
    pub terminated: bool,
}

/// Joint limits of the robot (joint order).
#[derive(Clone, Debug, PartialEq)]
pub struct JointLimits {
    /// Lower position limits (rad).
    pub lower: Vec<f64>,
    /// Upper position limits (rad).
    pub upper: Vec<f64>,
    /// Torque limits (N m).
    pub effort: Vec<f64>,
    /// Default joint positions (rad).
    pub default_q: Vec<f64>,
}

/// Everything a reward term sees for one env on one step.
#[derive(Clone, Copy, Debug)]
pub struct StepContext<'a> {
    /// Every agent, in agent order (`humanoid_0` first); a term writes one value per entry.
    /// Each carries its own robot's body sets and joint limits.
    pub agents: &'a [AgentStep<'a>],
    /// Control period (s).
    pub dt: f64,
}
