//! The experiment YAMLs and robot assets embedded at build time (see `build.rs`): one source
//! of truth in the repository, carried by the wheel inside the native module.

use pyo3::prelude::*;

include!(concat!(env!("OUT_DIR"), "/bundle.rs"));

/// `[(path, text), ...]` of the embedded files, paths relative to the repository root
/// (`experiments/...`, `assets/robots/...`).
#[pyfunction]
pub fn bundled_files() -> Vec<(&'static str, &'static str)> {
    FILES.to_vec()
}

/// A content hash of the embedded files (names the directory they are written out to).
#[pyfunction]
pub fn bundle_hash() -> &'static str {
    HASH
}
