//! interplay-sim: physics scenes of robots, with two backends behind one trait.
//!
//! - [`ArticulationSpec`]: the simulator's validated view of a robot (links, inertials,
//!   primitive collision shapes, revolute joints), built from an `interplay_robot::RobotModel`.
//! - [`Actuation`]: per-joint PD gains, torque limits, default pose, action scale, armature and
//!   damping; targets = default pose + action_scale × action.
//! - [`Backend`]: a scene of N robots on a ground plane, with implicit PD, per-link contact
//!   sensing, health checks and bit-exact snapshots. [`Scene`] picks the implementation from
//!   `SimConfig::backend` (`sim.backend` in an experiment YAML):
//!   - [`RapierScene`] (`rapier`, the default and the reference): rapier3d multibodies
//!     (reduced coordinates, floating base); rapier builds and LU-factorizes dense articulated
//!     mass matrices every step.
//!   - [`ArticulatedScene`] (`articulated`): our own tree-sparse dynamics ([`articulated`]):
//!     CRBA mass matrix with a no-fill L^T D L factorization over the DoF tree, RNEA bias
//!     forces, contacts/friction/limits as soft constraints solved in joint space by PGS;
//!     collision detection stays rapier's (broad + narrow phase on the link shapes). Same PD
//!     semantics, contact report, groups and snapshots; 3–4× faster (`benchmarks/README.md`).
//!     It agrees with rapier's multibody mass matrix to f32 precision and follows the same
//!     PD trajectories to first order in dt (`tests/equivalence.rs`).
//! - [`scenes`]: the standard H1 benchmark/test scenes (one robot, two apart, two touching).
//!
//! Conventions: world z-up, SI units; public poses are nalgebra `Isometry3<f64>` (quaternion
//! stored i, j, k, w in memory; files use w, x, y, z). Default dt 0.005 s, decimation 4.

pub mod actuation;
pub mod articulated;
pub mod backend;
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
pub use config::{BackendKind, GroundConfig, HealthLimits, SimConfig, SolverConfig};
pub use contacts::{ContactReport, LinkPairContact};
pub use error::SimError;
pub use health::{Health, HealthIssue};
pub use rapier::{RapierScene, RapierSnapshot};
pub use scene::{Scene, SceneSnapshot};
pub use spec::{ArticulationSpec, JointSpec, LinkSpec, ShapeKind, ShapeSpec};
pub use state::{LinkState, RobotState};
