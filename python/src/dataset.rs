//! `insideout.generate(...)`: a dataset in memory, the columns `insideout generate` writes, from
//! [`Dataset::generate`] (the same code, so the same frames for the same config and seed).

use std::path::PathBuf;

use insideout_data::Dataset;
use insideout_env::NUM_JOINTS;
use numpy::IntoPyArray;
use numpy::ndarray::ArrayD;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::config;
use crate::errors::{InsideoutError, data_err, guarded};

/// The column names, as the `.npy` files `Dataset::save` writes are named (without `.npy`).
pub const COLUMNS: [&str; 16] = [
    "distances",
    "labels",
    "points",
    "origins",
    "directions",
    "ups",
    "statuses",
    "sigmas",
    "joint_angles",
    "joint_velocities",
    "human_returns",
    "episodes",
    "times",
    "poses",
    "true_hits",
    "hit_person",
];

fn put<'py, T: numpy::Element>(
    d: &Bound<'py, PyDict>,
    key: &str,
    shape: &[usize],
    v: Vec<T>,
) -> PyResult<()> {
    let a = ArrayD::from_shape_vec(numpy::IxDyn(shape), v)
        .map_err(|e| InsideoutError::new_err(format!("column {key}: {e}")))?;
    d.set_item(key, a.into_pyarray(d.py()))
}

/// Simulates `episodes` episodes (episode `e` reset with `seed + e`) on `threads` threads
/// (0 = one per core) and returns `(columns, meta_json)`: a dict of numpy arrays (no copy: each
/// takes over its Rust buffer) and `meta.json`'s contents.
#[pyfunction]
#[pyo3(signature = (episodes, seed=0, threads=0, path=None, overrides=None))]
pub fn generate<'py>(
    py: Python<'py>,
    episodes: usize,
    seed: u64,
    threads: usize,
    path: Option<PathBuf>,
    overrides: Option<&Bound<'py, PyDict>>,
) -> PyResult<(Bound<'py, PyDict>, String)> {
    let cfg = config::build(path, overrides, None)?;
    let ds = py
        .detach(|| guarded(|| Dataset::generate(&cfg, episodes, seed, threads, |_, _| {})))
        .map_err(|p| p.into_py("generate"))?
        .map_err(|e| data_err(&e))?;
    let meta =
        serde_json::to_string(&ds.meta).map_err(|e| InsideoutError::new_err(e.to_string()))?;
    let (n, s) = (ds.len(), ds.sensors());
    // Destructured without `..`: a column added to the dataset is a compile error here.
    let Dataset {
        meta: _,
        distances,
        labels,
        points,
        origins,
        directions,
        ups,
        statuses,
        sigmas,
        joint_angles,
        joint_velocities,
        human_returns,
        episodes,
        times,
        poses,
        true_hits,
        hit_person,
    } = ds;
    let d = PyDict::new(py);
    put(&d, COLUMNS[0], &[n, s], distances)?;
    put(&d, COLUMNS[1], &[n, s], labels)?;
    put(&d, COLUMNS[2], &[n, s, 3], points)?;
    put(&d, COLUMNS[3], &[n, s, 3], origins)?;
    put(&d, COLUMNS[4], &[n, s, 3], directions)?;
    put(&d, COLUMNS[5], &[n, s, 3], ups)?;
    put(&d, COLUMNS[6], &[n, s], statuses)?;
    put(&d, COLUMNS[7], &[n, s], sigmas)?;
    put(&d, COLUMNS[8], &[n, NUM_JOINTS], joint_angles)?;
    put(&d, COLUMNS[9], &[n, NUM_JOINTS], joint_velocities)?;
    put(&d, COLUMNS[10], &[n], human_returns)?;
    put(&d, COLUMNS[11], &[n], episodes)?;
    put(&d, COLUMNS[12], &[n], times)?;
    put(&d, COLUMNS[13], &[n, 5], poses)?;
    put(&d, COLUMNS[14], &[n, s, 3], true_hits)?;
    put(&d, COLUMNS[15], &[n, s], hit_person)?;
    Ok((d, meta))
}

#[cfg(test)]
mod tests {
    use super::*;
    use insideout_env::EnvConfig;

    /// The names Python sees are the files the CLI writes (no Python needed for this test).
    #[test]
    fn columns_are_the_files_the_cli_writes() {
        let mut cfg = EnvConfig::default();
        cfg.episode.max_steps = 2;
        let ds = Dataset::generate(&cfg, 1, 0, 1, |_, _| {}).unwrap();
        let dir = std::env::temp_dir().join(format!("insideout-py-cols-{}", std::process::id()));
        ds.save(&dir).unwrap();
        let mut files: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok()?.file_name().into_string().ok())
            .filter_map(|f| f.strip_suffix(".npy").map(str::to_string))
            .collect();
        std::fs::remove_dir_all(&dir).unwrap();
        files.sort();
        let mut want: Vec<String> = COLUMNS.iter().map(|c| c.to_string()).collect();
        want.sort();
        assert_eq!(files, want);
    }
}
