//! The backend dispatcher: one scene type for either backend, chosen by `sim.backend`.

use crate::articulated::{ArticulatedScene, ArticulatedSnapshot};
use crate::backend::{Backend, SceneSpec};
use crate::config::{BackendKind, SimConfig};
use crate::contacts::ContactReport;
use crate::error::SimError;
use crate::health::Health;
use crate::rapier::{RapierScene, RapierSnapshot};
use crate::spec::ArticulationSpec;
use crate::state::{LinkState, RobotState};

/// A scene simulated by the backend its config names.
#[allow(clippy::large_enum_variant)] // One scene per env; boxing would only add a hop.
pub enum Scene {
    /// rapier3d multibodies.
    Rapier(RapierScene),
    /// Tree-sparse articulated dynamics.
    Articulated(ArticulatedScene),
}

/// A snapshot of a [`Scene`].
#[derive(Clone)]
pub enum SceneSnapshot {
    /// Of a rapier scene (boxed, like the other: rapier's sets are large).
    Rapier(Box<RapierSnapshot>),
    /// Of an articulated scene.
    Articulated(Box<ArticulatedSnapshot>),
}

macro_rules! dispatch {
    ($self:expr, $s:ident => $e:expr) => {
        match $self {
            Scene::Rapier($s) => $e,
            Scene::Articulated($s) => $e,
        }
    };
}

impl Scene {
    /// Which backend this scene runs on.
    pub fn kind(&self) -> BackendKind {
        match self {
            Scene::Rapier(_) => BackendKind::Rapier,
            Scene::Articulated(_) => BackendKind::Articulated,
        }
    }
}

impl Backend for Scene {
    type Snapshot = SceneSnapshot;

    fn new(spec: &SceneSpec) -> Result<Self, SimError> {
        Ok(match spec.config.backend {
            BackendKind::Rapier => Scene::Rapier(RapierScene::new(spec)?),
            BackendKind::Articulated => Scene::Articulated(ArticulatedScene::new(spec)?),
        })
    }

    fn config(&self) -> &SimConfig {
        dispatch!(self, s => s.config())
    }

    fn set_robot_collision(&mut self, on: bool) {
        dispatch!(self, s => s.set_robot_collision(on))
    }

    fn num_robots(&self) -> usize {
        dispatch!(self, s => s.num_robots())
    }

    fn model(&self, robot: usize) -> Result<&ArticulationSpec, SimError> {
        dispatch!(self, s => s.model(robot))
    }

    fn set_action(&mut self, robot: usize, action: &[f64]) -> Result<(), SimError> {
        dispatch!(self, s => s.set_action(robot, action))
    }

    fn set_targets(&mut self, robot: usize, targets: &[f64]) -> Result<(), SimError> {
        dispatch!(self, s => s.set_targets(robot, targets))
    }

    fn targets(&self, robot: usize) -> Result<&[f64], SimError> {
        dispatch!(self, s => s.targets(robot))
    }

    fn step(&mut self) -> Result<(), SimError> {
        dispatch!(self, s => s.step())
    }

    fn physics_step(&mut self) -> Result<(), SimError> {
        dispatch!(self, s => s.physics_step())
    }

    fn time(&self) -> f64 {
        dispatch!(self, s => s.time())
    }

    fn robot_state(&self, robot: usize) -> Result<RobotState, SimError> {
        dispatch!(self, s => s.robot_state(robot))
    }

    fn set_robot_state(&mut self, robot: usize, state: &RobotState) -> Result<(), SimError> {
        dispatch!(self, s => s.set_robot_state(robot, state))
    }

    fn link_states(&self, robot: usize) -> Result<Vec<LinkState>, SimError> {
        dispatch!(self, s => s.link_states(robot))
    }

    fn applied_torques(&self, robot: usize) -> Result<&[f64], SimError> {
        dispatch!(self, s => s.applied_torques(robot))
    }

    fn contacts(&self) -> &ContactReport {
        dispatch!(self, s => s.contacts())
    }

    fn health(&self) -> &Health {
        dispatch!(self, s => s.health())
    }

    fn snapshot(&self) -> SceneSnapshot {
        match self {
            Scene::Rapier(s) => SceneSnapshot::Rapier(Box::new(s.snapshot())),
            Scene::Articulated(s) => SceneSnapshot::Articulated(Box::new(s.snapshot())),
        }
    }

    fn restore(&mut self, snapshot: &SceneSnapshot) -> Result<(), SimError> {
        match (self, snapshot) {
            (Scene::Rapier(s), SceneSnapshot::Rapier(snap)) => s.restore(snap),
            (Scene::Articulated(s), SceneSnapshot::Articulated(snap)) => s.restore(snap),
            _ => Err(SimError::SnapshotMismatch(
                "snapshot of the other backend".into(),
            )),
        }
    }

    fn reset(&mut self) {
        dispatch!(self, s => s.reset())
    }
}
