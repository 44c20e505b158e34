//! interplay-core: the shared foundation of interplay.
//!
//! - [`config`]: YAML configuration with `extends:`, JSON-Merge-Patch layering,
//!   `--set` overrides, typed deserialization with file/key/line errors, stable hashing.
//!
//! Conventions used across the workspace: world frame z-up, x forward, SI units;
//! quaternions are stored `w, x, y, z` in every file.

pub mod config;
