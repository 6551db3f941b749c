//! Speed and separation monitoring closed loop (ISO/TS 15066): the arm's speed override is
//! set each frame by an [`SsmController`] from what one of several eyes reports about the
//! person, and every run is scored against the ground truth.
//!
//! Files: `config.rs` ([`SafetyConfig`]), `controller.rs` (the controller: it sees the robot's
//! own [`Observation`](insideout_env::Observation) and a [`Sight`], never the truth),
//! `eyes.rs` (the oracle's sight, the one reader of the truth, and the [`SensingEyes`]: the
//! paper's trackers on its detector, the detector alone, the blind cell), `record.rs` (what a
//! run records: [`FrameRecord`], [`EyesRun`], [`EpisodeRuns`]), `run.rs` (the experiment:
//! [`run`], [`closed_loop`], [`score`]), `robot_side.rs` (one frame of the robot's side,
//! [`RobotSide`], which a replay runs too), `scorer.rs` (a frame judged against the truth,
//! [`Scorer`]), `report.rs` ([`SafetyReport`] and its JSON),
//! `figure.rs` (drawn from the records), `log.rs` (the records as per-frame CSV files:
//! [`write_log`]), `watchdog.rs` (the [`Watchdog`] over the robot's streams: stale frames,
//! frozen joint states), `fault.rs` (the faults `--faults` injects: [`FaultKind`],
//! [`Injector`], [`FaultRow`]).
//!
//! Seeds: `seed` as in [`crate::paper`] for the data and the detector (the held-out episodes
//! are re-run closed loop with their own reset seeds, so the person walks the same paths);
//! `seed + 2` seeds the trackers.

mod calibration;
mod config;
mod controller;
mod eyes;
mod fault;
pub mod figure;
mod log;
mod record;
mod report;
mod robot_side;
mod run;
mod scorer;
mod watchdog;

pub use calibration::{
    Calibration, CalibrationConfig, DEFAULT_COVERAGE, along_line_score, calibrate,
    conformal_quantile,
};
pub use config::{DEFAULT_EPISODES, SafetyConfig};
pub use controller::{ControllerConfig, Decision, Mode, Reason, Sight, SpeedBound, SsmController};
pub use eyes::{EyesKind, SensingEyes, oracle_sight};
pub use fault::{FaultKind, FaultRow, FaultsConfig, Injector};
pub use log::{LOG_COLUMNS, write_log};
pub use record::{EpisodeRuns, EyesRun, FrameRecord};
pub use report::{EyesRow, SafetyReport};
pub use robot_side::RobotSide;
pub use run::{
    FaultTrace, FrameView, calibrate_eyes, closed_loop, controller_for, fault_runs, run,
    run_episode, run_faulted, run_observed, score, score_fault,
};
pub use scorer::{FrameTruth, Scorer};
pub use watchdog::{StreamFault, Watchdog};
