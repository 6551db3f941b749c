//! # insideout
//!
//! Inside-out human tracking for robot arms, after "Human position detection and tracking with
//! on-robot time-of-flight laser ranging sensors": a simulated UR10 with three rings of ToF
//! rangers ([`env`](mod@env)), datasets of its frames ([`data`]), a neural detector of the person's
//! floor position ([`learn`]), and the particle and Kalman filters that track it through the
//! gaps when no ray touches the person ([`track`]). This facade re-exports the four crates,
//! owns the `insideout` CLI, and holds [`paper`]: the paper's experiment end to end
//! (simulate, train, track, score, draw), and [`safety`]: ISO/TS 15066 speed and separation
//! monitoring closed loop on those trackers, scored against the truth. Library errors are one
//! typed [`Error`].

pub use insideout_data as data;
pub use insideout_env as env;
pub use insideout_learn as learn;
pub use insideout_track as track;

mod config_file;
mod error;
pub mod paper;
pub mod provenance;
pub mod report;
pub mod safety;
pub mod study;

pub use error::{Error, Result};
