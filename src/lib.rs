//! # insideout
//!
//! Inside-out human tracking for robot arms, after "Human position detection and tracking with
//! on-robot time-of-flight laser ranging sensors": a simulated UR10 with three rings of ToF
//! rangers ([`env`]), a neural detector of the person's floor position ([`learn`]), and the
//! particle and Kalman filters that track it through the gaps when no ray touches the person
//! ([`track`]). This facade re-exports the three crates, owns the `insideout` CLI, and holds
//! [`paper`]: the paper's experiment end to end (simulate, train, track, score, draw).

pub use insideout_env as env;
pub use insideout_learn as learn;
pub use insideout_track as track;

pub mod paper;
