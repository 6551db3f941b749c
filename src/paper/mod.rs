//! The paper's experiment end to end: simulate, train the detectors, run the trackers over the
//! held-out episodes frame by frame, score them, and draw the trajectory figure.
//!
//! Files: `config.rs` ([`PaperConfig`], everything the experiment depends on),
//! `association.rs` (every reading classed by the robot's twin, and the twin scored), `trackers.rs`
//! (the named trackers compared: adding one is one line), `run.rs` (the pipeline: [`run`],
//! and [`estimate`], the part that sees only observations), `report.rs` ([`PaperReport`]
//! and its JSON), `metrics.rs` (frame sets and scores against the truth), `figure.rs`,
//! `persons.rs` (the adults of the mismatched-priors study).
//!
//! Seeds: `seed` generates the data (episode `e` is reset with `seed + e`), `seed + 1` trains the
//! networks, `seed + 2` drives the particle filters; another seed changes every random draw.

pub mod association;
mod config;
pub mod figure;
pub mod metrics;
pub mod persons;
mod report;
mod run;
mod trackers;

pub use config::{PaperConfig, TrackSplit};
pub use report::{DetectorRow, PaperReport, StageSeconds};
pub use run::{
    EstimatedEpisode, EstimatedFrame, Progress, Trained, estimate, kind_name, monitored, run,
    simulate_and_train,
};
pub use trackers::{build_trackers, tracker_fixtures, tracker_room};
