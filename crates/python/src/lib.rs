//! The native module `interplay._core`. It is the only crate that depends on pyo3.
//!
//! - [`vecenv::VecEnv`]: the vectorized two-agent env, numpy in and out, GIL released while
//!   stepping;
//! - [`train`]: whole runs, evaluation, grids, and a per-iteration `Trainer`;
//! - `cli_main(argv)`: the `interplay` command line (the console script);
//! - [`bundle`]: the experiment YAMLs and robot assets embedded at build time;
//! - [`errors`]: `InterplayError` and its subclasses, carrying the Rust messages.

mod benchmark;
mod bundle;
mod errors;
mod render;
mod train;
mod vecenv;

use pyo3::prelude::*;

/// The version of the native module; equals the Rust workspace version.
#[pyfunction]
fn version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

/// Runs the `interplay` command line with `argv` (program name first); returns the exit code.
/// The GIL is released while the command runs.
#[pyfunction]
fn cli_main(py: Python<'_>, argv: Vec<String>) -> i32 {
    py.detach(|| {
        let code = interplay_cli::run_from(argv);
        // Rust's stdout is line-buffered and is not flushed when the Python process exits.
        let _ = std::io::Write::flush(&mut std::io::stdout());
        i32::from(code)
    })
}

/// The native module `interplay._core`.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(version, m)?)?;
    m.add_function(wrap_pyfunction!(cli_main, m)?)?;
    m.add_function(wrap_pyfunction!(train::train, m)?)?;
    m.add_function(wrap_pyfunction!(train::evaluate_run, m)?)?;
    m.add_function(wrap_pyfunction!(train::grid_local, m)?)?;
    m.add_function(wrap_pyfunction!(train::grid_cells, m)?)?;
    m.add_function(wrap_pyfunction!(bundle::bundled_files, m)?)?;
    m.add_function(wrap_pyfunction!(bundle::bundle_hash, m)?)?;
    m.add_class::<vecenv::VecEnv>()?;
    m.add_class::<benchmark::ProtocolRun>()?;
    m.add_function(wrap_pyfunction!(benchmark::benchmark_tasks, m)?)?;
    m.add_class::<train::Trainer>()?;
    errors::register(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
