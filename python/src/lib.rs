//! # insideout-py
//!
//! The Python binding, module `insideout._core` (built by maturin; the pure-Python package in
//! `pysrc/insideout` wraps it as `gymnasium.Env` / `gymnasium.vector.VectorEnv`). Only the hot
//! and the Rust-only parts live here: stepping with the GIL released, arrays built straight
//! from the env's buffers, config resolution and validation, dataset generation, rendering,
//! and the Rust-only timing loops of `bench.py`. Every Rust error is raised as an
//! `insideout.errors` exception carrying the Rust message, and every call is guarded so that a
//! panic becomes an `InsideoutError` instead of unwinding into Python.
//!
//! Files: `env.rs` (`CoreEnv`), `vec_env.rs` (`CoreVecEnv`), `arrays.rs` (observation and
//! info dicts: keys, dtypes, shapes), `spaces.rs` (observation bounds), `action.rs` (action
//! modes), `config.rs` (file + overrides → `EnvConfig`), `twin.rs` (the robot's own
//! association of an observation dict: the arrays in and out), `core_twin.rs` (`CoreTwin`, on
//! a config or a live env), `dataset.rs` (`generate`), `render.rs`,
//! `bench.rs`, `errors.rs`.
//!
//! Rust tests here call no Python (Cargo's test binary has no numpy to import); the binding is
//! tested from Python (`python/tests`).

mod action;
mod arrays;
mod bench;
mod config;
mod core_twin;
mod dataset;
mod env;
mod errors;
mod render;
mod spaces;
mod twin;
mod vec_env;

use insideout_env::{Label, Status};
use pyo3::prelude::*;

/// Panics on purpose inside [`errors::guarded`] with the GIL released: lets the tests check that a
/// panic reaches Python as `InsideoutError`, not as `PanicException`.
#[pyfunction]
fn _panic_for_tests(py: Python<'_>) -> PyResult<()> {
    py.detach(guarded_panic)
        .map_err(|p| p.into_py("_panic_for_tests"))
}

fn guarded_panic() -> Result<(), errors::Panicked> {
    errors::guarded(|| {
        let v: Vec<u8> = Vec::new();
        // An out-of-bounds index, as a bug would make it.
        let i = v.len() + 1;
        std::hint::black_box(v.get(i).copied()).expect("deliberate panic for the tests")
    })
    .map(|_| ())
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<env::CoreEnv>()?;
    m.add_class::<vec_env::CoreVecEnv>()?;
    m.add_class::<core_twin::CoreTwin>()?;
    m.add_function(wrap_pyfunction!(dataset::generate, m)?)?;
    m.add_function(wrap_pyfunction!(bench::time_env_steps, m)?)?;
    m.add_function(wrap_pyfunction!(bench::time_vec_steps, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_tests, m)?)?;
    m.add("OBS_KEYS", arrays::OBS_KEYS.to_vec())?;
    m.add("INFO_KEYS", arrays::INFO_KEYS.to_vec())?;
    m.add("DATASET_COLUMNS", dataset::COLUMNS.to_vec())?;
    m.add(
        "ACTION_MODES",
        action::ActionMode::ALL
            .iter()
            .map(|a| a.name())
            .collect::<Vec<_>>(),
    )?;
    let labels: Vec<(String, u8)> = Label::ALL
        .iter()
        .map(|l| (format!("{l:?}"), l.code()))
        .collect();
    m.add("LABELS", labels)?;
    let statuses: Vec<(String, u8)> = Status::ALL
        .iter()
        .map(|st| (format!("{st:?}"), st.code()))
        .collect();
    m.add("STATUSES", statuses)?;
    m.add("RENDER_SIZE_RANGE", render::PX_RANGE)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
