//! The physics-backend trait: a scene of N robots on a ground plane, stepped at the control
//! rate, with state access, contact sensing, health and snapshots.

use std::sync::Arc;

use nalgebra::Isometry3;

use crate::actuation::Actuation;
use crate::config::SimConfig;
use crate::contacts::ContactReport;
use crate::error::SimError;
use crate::health::Health;
use crate::spec::ArticulationSpec;
use crate::state::{LinkState, RobotState};

/// One robot to place in a scene.
#[derive(Clone, Debug)]
pub struct RobotSpawn {
    /// Kinematics, inertials and collision shapes.
    pub model: Arc<ArticulationSpec>,
    /// PD gains, limits, default pose, action scale.
    pub actuation: Arc<Actuation>,
    /// Names of the links whose ground forces are reported as feet.
    pub feet: Vec<String>,
    /// Initial state (root pose, joint positions and velocities).
    pub initial: RobotState,
    /// Pin the root link in place (for tests and fixed-base setups).
    pub fixed_base: bool,
}

impl RobotSpawn {
    /// A robot standing at `root_pose` in its default joint pose, at rest.
    pub fn at_default_pose(
        model: Arc<ArticulationSpec>,
        actuation: Arc<Actuation>,
        feet: Vec<String>,
        root_pose: Isometry3<f64>,
    ) -> Self {
        let initial = RobotState::at_rest(root_pose, actuation.default_pos.clone());
        RobotSpawn {
            model,
            actuation,
            feet,
            initial,
            fixed_base: false,
        }
    }
}

/// A scene description: robots plus the simulation settings.
#[derive(Clone, Debug)]
pub struct SceneSpec {
    /// Simulation settings.
    pub config: SimConfig,
    /// Robots, in agent order.
    pub robots: Vec<RobotSpawn>,
}

/// A physics backend holding one scene.
///
/// Contract: [`Backend::step`] advances one control step (`decimation` physics steps) with the
/// current PD targets; it never panics on numeric trouble: an unhealthy scene stops advancing,
/// reports [`Health::Unhealthy`] and returns [`SimError::Unhealthy`] until [`Backend::reset`].
pub trait Backend: Send {
    /// A saved copy of the complete scene state.
    type Snapshot: Clone + Send;

    /// Builds the scene.
    fn new(spec: &SceneSpec) -> Result<Self, SimError>
    where
        Self: Sized;
    /// The settings the scene was built with (`robot_collision` as last set).
    fn config(&self) -> &SimConfig;
    /// Switches collisions between the robots on or off from the next physics step.
    /// The switch is a setting, not state: snapshots, `restore` and `reset` keep it.
    fn set_robot_collision(&mut self, on: bool);
    /// Number of robots.
    fn num_robots(&self) -> usize;
    /// The model of robot `robot`.
    fn model(&self, robot: usize) -> Result<&ArticulationSpec, SimError>;
    /// Sets PD targets from a policy action (`default + action_scale × action`).
    fn set_action(&mut self, robot: usize, action: &[f64]) -> Result<(), SimError>;
    /// Sets PD position targets directly (rad).
    fn set_targets(&mut self, robot: usize, targets: &[f64]) -> Result<(), SimError>;
    /// Current PD targets (rad).
    fn targets(&self, robot: usize) -> Result<&[f64], SimError>;
    /// Advances one control step.
    fn step(&mut self) -> Result<(), SimError>;
    /// Advances one physics step (contacts and torques then cover that step only).
    fn physics_step(&mut self) -> Result<(), SimError>;
    /// Simulated time since the last reset (s).
    fn time(&self) -> f64;
    /// Root and joint state of a robot.
    fn robot_state(&self, robot: usize) -> Result<RobotState, SimError>;
    /// Sets the full state of a robot (velocities included); contacts are recomputed at the
    /// next step.
    fn set_robot_state(&mut self, robot: usize, state: &RobotState) -> Result<(), SimError>;
    /// World poses and velocities of every link of a robot, in model link order.
    fn link_states(&self, robot: usize) -> Result<Vec<LinkState>, SimError>;
    /// Mean joint torques applied during the last (control or physics) step.
    fn applied_torques(&self, robot: usize) -> Result<&[f64], SimError>;
    /// Contact forces over the last (control or physics) step.
    fn contacts(&self) -> &ContactReport;
    /// Health after the last physics step.
    fn health(&self) -> &Health;
    /// Saves the complete state (bodies, joints, contact caches, targets, time).
    fn snapshot(&self) -> Self::Snapshot;
    /// Restores a snapshot; the trajectory that follows is bit-identical.
    fn restore(&mut self, snapshot: &Self::Snapshot) -> Result<(), SimError>;
    /// Returns the scene to its initial state and clears the health flag.
    fn reset(&mut self);
}
