//! interplay-core: the shared foundation of interplay.
//!
//! - [`io`]: atomic file writes (temp file + rename).
//! - [`config`]: YAML configuration with `extends:`, JSON-Merge-Patch layering,
//!   `--set` overrides, typed deserialization with file/key/line errors, stable hashing.
//! - [`env`]: the vectorized multi-agent env trait learners train against.
//! - [`spaces`]: Box observation/action spaces.
//! - [`smpl`]: SMPL joint names shared by the human side and robot configs.
//! - [`optim`]: Adam, shared by the retargeting fits and PPO.
//!
//! Conventions used across the workspace: world frame z-up, x forward, SI units;
//! quaternions are stored `w, x, y, z` in every file.

pub mod config;
pub mod env;
pub mod io;
pub mod optim;
pub mod smpl;
pub mod spaces;
