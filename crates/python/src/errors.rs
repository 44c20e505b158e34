//! The Python exception hierarchy: every Rust error reaches Python as a subclass of
//! `interplay.InterplayError`, carrying the Rust message unchanged (file, key path, line).

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(
    interplay,
    InterplayError,
    PyException,
    "Base class of every error raised by interplay."
);
create_exception!(
    interplay,
    ConfigError,
    InterplayError,
    "An experiment or grid file (or an override) is invalid: the message names the file, key path and line."
);
create_exception!(
    interplay,
    EnvError,
    InterplayError,
    "The environment rejected an input (action shape, non-finite value) or failed while stepping."
);
create_exception!(
    interplay,
    TrainError,
    InterplayError,
    "Training, evaluation or a grid run failed (I/O, checkpoints, learner errors)."
);
create_exception!(
    interplay,
    RenderError,
    InterplayError,
    "Rendering a frame failed."
);

/// Registers the exception classes on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("InterplayError", py.get_type::<InterplayError>())?;
    m.add("ConfigError", py.get_type::<ConfigError>())?;
    m.add("EnvError", py.get_type::<EnvError>())?;
    m.add("TrainError", py.get_type::<TrainError>())?;
    m.add("RenderError", py.get_type::<RenderError>())?;
    Ok(())
}

/// A config error with the Rust message.
pub fn config(e: impl std::fmt::Display) -> PyErr {
    ConfigError::new_err(e.to_string())
}

/// An env error with the Rust message.
pub fn env(e: impl std::fmt::Display) -> PyErr {
    EnvError::new_err(e.to_string())
}

/// A training / run error with the Rust message.
pub fn train(e: impl std::fmt::Display) -> PyErr {
    TrainError::new_err(e.to_string())
}

/// A render error with the Rust message.
pub fn render(e: impl std::fmt::Display) -> PyErr {
    RenderError::new_err(e.to_string())
}
