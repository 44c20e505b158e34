//! interplay-sim: physics scenes of robots in rapier3d.
//!
//! - [`ArticulationSpec`]: the simulator's validated view of a robot (links, inertials,
//!   primitive collision shapes, revolute joints), built from an `interplay_robot::RobotModel`.
//! - [`Actuation`]: per-joint PD gains, torque limits, default pose, action scale, armature and
//!   damping; targets = default pose + action_scale × action.
//! - [`Backend`]: a scene of N robots on a ground plane; [`RapierScene`] implements it with
//!   rapier3d multibodies (reduced coordinates, floating base), implicit PD, per-link contact
//!   sensing, health checks and bit-exact snapshots.
//! - [`SceneBatch`]: M independent scenes stepped with rayon, deterministic for any thread count.
//! - [`scenes`]: the standard H1 benchmark/test scenes (one robot, two apart, two touching).
//!
//! Conventions: world z-up, SI units; public poses are nalgebra `Isometry3<f64>` (quaternion
//! stored i, j, k, w in memory; files use w, x, y, z). Default dt 0.005 s, decimation 4.

pub mod actuation;
pub mod articulated;
pub mod backend;
pub mod batch;
pub mod bench;
pub mod config;
pub mod contacts;
pub mod error;
pub mod health;
pub mod rapier;
mod robot_adapter;
pub mod scene;
pub mod scenes;
pub mod spec;
pub mod state;

pub use actuation::{Actuation, ActuationTables};
pub use articulated::{ArticulatedScene, ArticulatedSnapshot};
pub use backend::{Backend, RobotSpawn, SceneSpec};
pub use batch::SceneBatch;
pub use config::{BackendKind, GroundConfig, HealthLimits, SimConfig, SolverConfig};
pub use contacts::{ContactReport, LinkPairContact};
pub use error::SimError;
pub use health::{Health, HealthIssue};
pub use rapier::{RapierScene, RapierSnapshot};
pub use scene::{Scene, SceneSnapshot};
pub use spec::{ArticulationSpec, JointSpec, LinkSpec, ShapeKind, ShapeSpec};
pub use state::{LinkState, RobotState};
