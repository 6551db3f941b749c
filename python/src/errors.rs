//! Rust errors as Python exceptions, and panics kept on the Rust side.
//!
//! The exception classes live in `insideout/errors.py` (so that they can inherit from both
//! `InsideoutError` and the builtin that fits: `ValueError` for a bad config or action,
//! `RuntimeError` for a call out of order or a failed simulation); this file only raises them,
//! with the Rust message unchanged.

use std::panic::{AssertUnwindSafe, catch_unwind};

use insideout_data::DataError;
use insideout_env::{ConfigError as EnvConfigError, EnvError};
use pyo3::PyErr;

pyo3::import_exception!(insideout.errors, InsideoutError);
pyo3::import_exception!(insideout.errors, ConfigError);
pyo3::import_exception!(insideout.errors, ActionError);
pyo3::import_exception!(insideout.errors, ResetNeeded);
pyo3::import_exception!(insideout.errors, SimulationError);
pyo3::import_exception!(insideout.errors, ObservationError);

/// A rejected configuration: `ConfigError` (a `ValueError`) with the message naming the field.
pub fn config_err(e: &EnvConfigError) -> PyErr {
    ConfigError::new_err(e.to_string())
}

/// An env error as the exception that fits it.
pub fn env_err(e: &EnvError) -> PyErr {
    let msg = e.to_string();
    match e {
        EnvError::Config(_) => ConfigError::new_err(msg),
        EnvError::Action { .. } | EnvError::ActionCount { .. } => ActionError::new_err(msg),
        EnvError::NeedsReset => ResetNeeded::new_err(msg),
        EnvError::Diverged { .. } => SimulationError::new_err(msg),
        _ => InsideoutError::new_err(msg),
    }
}

/// A dataset error as the exception that fits it.
pub fn data_err(e: &DataError) -> PyErr {
    match e {
        DataError::Env(e) => env_err(e),
        DataError::Config { .. } => ConfigError::new_err(e.to_string()),
        _ => InsideoutError::new_err(e.to_string()),
    }
}

/// Runs `f`, turning a panic into an `Err` with its message, so that no panic unwinds into
/// Python (pyo3 would raise `PanicException`, a `BaseException` that `except Exception` misses).
/// The default hook has already printed the panic to stderr.
pub fn guarded<T>(f: impl FnOnce() -> T) -> Result<T, Panicked> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|p| {
        let msg = p
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| p.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic payload".into());
        Panicked(msg)
    })
}

/// A panic caught by [`guarded`].
#[derive(Debug)]
pub struct Panicked(pub String);

impl Panicked {
    /// `InsideoutError` naming the call and the panic: a bug in insideout, never expected.
    pub fn into_py(self, call: &str) -> PyErr {
        InsideoutError::new_err(format!(
            "internal error in {call}: {} (a bug in insideout: please report it; call reset() before stepping again)",
            self.0
        ))
    }
}
