//! # insideout
//!
//! Inside-out human tracking for robot arms, after "Human position detection and tracking with
//! on-robot time-of-flight laser ranging sensors": a simulated UR10 carries three rings of
//! time-of-flight rangers; from their sparse returns and its own joint angles it tells the
//! person's returns from the background, finds the person on the floor, tracks them through
//! the gaps when no ray touches them, and slows or stops the arm (ISO/TS 15066 speed and
//! separation monitoring).
//!
//! ## Where to start
//!
//! - **The guide**, `docs/guide.md` in the repository: the environment, its sensors, its
//!   configuration and the whole command line; `README.md` has the first two commands and the
//!   headline figures, `ARCHITECTURE.md` which file holds each stage.
//! - **The environment from Rust**: [`env::Env`] with [`env::EnvConfig`] (the paper's scene by
//!   default), stepped with [`env::Action`]; [`env::prelude`] has what a loop needs.
//!
//! ## The crates, in data-flow order
//!
//! world → readings → observation → association → features → detector → tracker → decision:
//!
//! 1. [`env`](mod@env) (`insideout-env`): the simulated cell — the rapier UR10, the walking
//!    person, the rangers — up to the robot's [`Observation`](env::Observation), and the
//!    robot's own association of its readings ([`env::Twin`]); the truth beside it in
//!    [`Info`](env::Info).
//! 2. [`data`] (`insideout-data`): datasets of frames (`.npy` + `meta.json`), generated on the
//!    vector env, split by whole episodes.
//! 3. [`learn`] (`insideout-learn`): feature layouts and the detectors, geometric and burn
//!    networks: a frame in, the person's floor position out ([`learn::Detector`]).
//! 4. [`track`] (`insideout-track`): the trackers behind one [`track::Tracker`] trait (the
//!    paper's particle filter, a Kalman filter, a particle filter on the raw rays) and the
//!    protective separation distance ([`track::ssm`]).
//!
//! This facade wires them: [`paper`] runs the paper's experiment end to end (simulate, train,
//! track, score, draw), [`people`] tracks everyone in a cell, [`safety`] closes the loop from the tracks to the arm's speed and
//! scores it against the truth, [`study`] runs the pipeline over a grid of sensor layouts,
//! [`report`] renders the docs' tables from the runs' JSON (each recording its
//! [`provenance`]), and the `insideout` binary is the command line. Library errors are one
//! typed [`Error`].

pub use insideout_data as data;
pub use insideout_env as env;
pub use insideout_learn as learn;
pub use insideout_track as track;

mod config_file;
mod error;
pub mod paper;
pub mod people;
pub mod provenance;
pub mod recording;
pub mod report;
pub mod safety;
pub mod study;

pub use error::{Error, Result};

// README.md's Rust snippet is compiled and run as a doctest, so the landing page cannot show
// code that no longer builds.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
