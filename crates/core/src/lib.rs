//! interplay-core: the shared foundation of interplay.
//!
//! - [`io`]: atomic file writes (temp file + rename).
//! - [`config`]: YAML configuration with `extends:`, JSON-Merge-Patch layering,
//!   `--set` overrides, typed deserialization with file/key/line errors, stable hashing.
//! - [`env`]: the vectorized multi-agent env trait learners train against.
//! - [`spaces`]: Box observation/action spaces.
//!
//! Conventions used across the workspace: world frame z-up, x forward, SI units;
//! quaternions are stored `w, x, y, z` in every file.

pub mod config;
pub mod env;
pub mod io;
pub mod spaces;
