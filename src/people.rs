//! Tracking everyone in a cell, one frame at a time: the robot's twin classes the readings,
//! [`insideout_learn::candidates()`] groups its person returns into one candidate a person, and
//! [`insideout_track::MultiTracker`] keeps one track a person. What `examples/cells.rs` scores
//! and `tests/cells.rs` guards; nothing here reads the simulator's truth.

use insideout_env::{Association, EnvConfig, Observation, Twin, TwinConfig};
use insideout_learn::circle_fit::FloorHit;
use insideout_learn::{Candidate, CandidateConfig, candidates};
use insideout_track::{MultiConfig, MultiTracker, PointMeasurement, Track};

use crate::Result;

/// The multi-person pipeline's state: the twin, the candidate settings, the tracker and their
/// buffers.
pub struct PeopleTracker {
    twin: Twin,
    candidate: CandidateConfig,
    tracker: MultiTracker,
    assoc: Association,
    hits: Vec<FloorHit>,
    candidates: Vec<Candidate>,
    measurements: Vec<PointMeasurement>,
}

impl PeopleTracker {
    /// The pipeline of the robot `env` describes (its sensors, arm and cell map: the twin's
    /// inputs) with the given settings.
    ///
    /// # Errors
    /// A config error naming the bad field of any of them.
    pub fn new(
        env: &EnvConfig,
        twin: &TwinConfig,
        candidate: CandidateConfig,
        multi: MultiConfig,
    ) -> Result<PeopleTracker> {
        candidate.validate()?;
        Ok(PeopleTracker {
            twin: Twin::of_env(env, twin)?,
            candidate,
            tracker: MultiTracker::new(multi)?,
            assoc: Association::default(),
            hits: Vec::new(),
            candidates: Vec::new(),
            measurements: Vec::new(),
        })
    }

    /// Drops every track, for a new episode.
    pub fn reset(&mut self) {
        self.tracker.reset();
    }

    /// Takes one frame `dt` (s) after the last; returns the confirmed tracks.
    ///
    /// # Errors
    /// A reading count that is not the layout's, or a time step the tracker refuses.
    pub fn step(&mut self, obs: &Observation, dt: f32) -> Result<&[Track]> {
        self.twin.associate(obs, &mut self.assoc)?;
        candidates(
            obs,
            &self.assoc.labels,
            &self.candidate,
            &mut self.hits,
            &mut self.candidates,
        );
        self.measurements.clear();
        self.measurements
            .extend(self.candidates.iter().map(|c| PointMeasurement {
                position: c.position,
                sigma: c.sigma,
            }));
        Ok(self.tracker.step(dt, &self.measurements)?)
    }

    /// The last frame's candidates.
    pub fn candidates(&self) -> &[Candidate] {
        &self.candidates
    }
}
