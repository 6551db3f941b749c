//! # insideout-data
//!
//! Datasets of simulated frames: every reading of every frame, the joint state, and the
//! ground truth beside them, generated with the env's [`insideout_env::VecEnv`] and stored as
//! `.npy` arrays plus a `meta.json` that NumPy alone can read. Its own crate because it is the
//! hand-off point between the simulator and everything that learns or scores — the detector
//! (`insideout-learn`), the paper pipeline, the Python binding — and needs neither burn nor
//! the filters.
//!
//! The key choice: one column table ([`Dataset`]'s fields, declared once in `dataset/mod.rs`)
//! drives every bulk operation (append, select, save, load, checks), and the truth columns are
//! apart from the observation columns as the env keeps `Info` apart from `Observation`.
//! Loading treats every file as untrusted: lengths, checksums (FNV-1a, [`checksum`]), shapes
//! and dtypes are compared with `meta.json` before a value is used.
//!
//! Layout: `dataset/` (the column table and frame access; `generate.rs`, `split.rs`,
//! `store.rs`), `npy.rs` (the `.npy` format), `checksum.rs`, `error.rs`.

#![warn(missing_docs)]

pub mod checksum;
mod dataset;
mod error;
pub mod npy;

pub use dataset::{
    ArrayMeta, Dataset, DatasetMeta, FORMAT_VERSION, MAX_FRAMES, NO_PERSON, SplitConfig, Splits,
};
pub use error::DataError;
