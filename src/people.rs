//! Tracking everyone in a cell, one frame at a time: the robot's twin classes the readings,
//! [`insideout_learn::candidates()`] groups its person returns into one candidate a person, and
//! [`insideout_track::MultiTracker`] keeps one track a person ([`PeopleTracker`]; it reads no
//! truth). [`run_scene`] scores it on a shipped scene against every person's truth with GOSPA
//! (c = 1 m, p = 2, its three parts) and CLEAR MOT (a match within 1 m), over everyone in the
//! cell and in the region within [`NEAR`] of the base (its truths and its tracks): what
//! `insideout cells` prints.
//!
//! The defaults of `CandidateConfig` and `MultiConfig` were chosen on validation seeds
//! (`insideout cells --episodes 2 --seed 8000`), MOTA over everyone in the paper / workbench /
//! shared-floor scenes (on the code before the scenes' kinematic walks changed in `9414590`);
//! each row changes the settings named from the row above:
//!
//! | link, split (m) | sigma (m) | gate | accel | coast (s) | merge (m) | MOTA |
//! |---|---|---|---|---|---|---|
//! | 0.5, 0.9 | 0.18 | 11.8 | 1.5 | 1.5 | 0.3 | 0.428 / 0.448 / 0.554 |
//! | 0.6, 1.3 | | | | | | 0.596 / 0.562 / 0.571 |
//! | | | | | 0.6 | | 0.756 / 0.618 / 0.697 |
//! | | 0.3 | 20 | | | 0.5 | 0.822 / 0.653 / 0.723 |
//! | | | 30 | 3 | | 0.6 | 0.853 / 0.642 / 0.723 |
//! | 0.7, 1.5 | 0.35 | | | | 0.7 | 0.921 / 0.685 / 0.718 |
//! | | | | | 0.9 | | **0.924 / 0.703 / 0.718** (the defaults) |
//! | 0.8, 1.7 | 0.4 | | | 0.6 | 0.8 | 0.941 / 0.691 / 0.698 |
//!
//! (Also tried: coast 1.0 s with accel 3 and sigma 0.25 on the second row, 0.724 / 0.608 /
//! 0.674; coast 0.9 s with four hits to confirm on the fifth, 0.839 / 0.629 / 0.717.)

use insideout_env::{
    Action, ArmMode, Association, Env, EnvConfig, Label, Observation, Scene, Step, Twin, TwinConfig,
};
use insideout_learn::circle_fit::FloorHit;
use insideout_learn::{Candidate, CandidateConfig, candidates};
use insideout_track::metrics::{ClearMot, gospa};
use insideout_track::{MultiConfig, MultiTracker, PointMeasurement, Track};
use serde::Serialize;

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
        let labels = std::mem::take(&mut self.assoc.labels);
        self.measure(obs, &labels);
        self.assoc.labels = labels;
        Ok(self.tracker.step(dt, &self.measurements)?)
    }

    /// [`PeopleTracker::step`] on readings already classed (`labels`, one per reading: the
    /// robot's own association, after its sensor monitor), for eyes that run the twin once
    /// for every estimator they feed.
    ///
    /// # Errors
    /// As [`PeopleTracker::step`].
    pub fn step_classed(
        &mut self,
        obs: &Observation,
        labels: &[Label],
        dt: f32,
    ) -> Result<&[Track]> {
        self.measure(obs, labels);
        Ok(self.tracker.step(dt, &self.measurements)?)
    }

    /// This frame's candidates and the tracker's measurements from them.
    fn measure(&mut self, obs: &Observation, labels: &[Label]) {
        candidates(
            obs,
            labels,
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
    }

    /// The last frame's candidates.
    pub fn candidates(&self) -> &[Candidate] {
        &self.candidates
    }
}

/// A person within this horizontal distance of the base (m) is within the rings' reach: the
/// arm reaches 1.3 m, a ranger 2 m beyond its link, but rarely both along the floor.
pub const NEAR: f32 = 2.0;

/// The scores of one truth set over a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct PeopleScore {
    /// Mean GOSPA over the frames (m).
    pub gospa: f64,
    /// Its mean localisation part (m²).
    pub gospa_localisation: f64,
    /// Its mean missed part (m²).
    pub gospa_missed: f64,
    /// Its mean false part (m²).
    pub gospa_false: f64,
    /// CLEAR MOT's MOTA.
    pub mota: f64,
    /// CLEAR MOT's MOTP (m).
    pub motp: f64,
    /// Identity switches.
    pub switches: usize,
    /// Identity switches a person-minute.
    pub switches_per_person_minute: f64,
    /// Truths no track matched.
    pub misses: usize,
    /// Tracks that matched no truth.
    pub false_tracks: usize,
    /// Truths over all frames.
    pub person_frames: usize,
}

/// One scene's run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SceneScore {
    /// The scene's name.
    pub scene: String,
    /// Episodes and frames each.
    pub episodes: u64,
    /// Frames an episode.
    pub steps: u32,
    /// Candidates a frame, on average.
    pub candidates_per_frame: f64,
    /// Over everyone in the cell.
    pub everyone: PeopleScore,
    /// In the region within [`NEAR`] of the base.
    pub near: PeopleScore,
}

/// GOSPA's running sums and the CLEAR MOT state of one truth set.
struct Scorer {
    sums: [f64; 4],
    frames: usize,
    mot: ClearMot,
}

impl Scorer {
    fn new() -> Scorer {
        Scorer {
            sums: [0.0; 4],
            frames: 0,
            mot: ClearMot::new(1.0).expect("a valid threshold"),
        }
    }

    fn frame(&mut self, truth: &[(u64, [f64; 2])], tracks: &[(u64, [f64; 2])]) -> Result<()> {
        let t: Vec<[f64; 2]> = truth.iter().map(|x| x.1).collect();
        let e: Vec<[f64; 2]> = tracks.iter().map(|x| x.1).collect();
        let g = gospa(&t, &e, 1.0, 2.0)?;
        for (acc, v) in
            self.sums
                .iter_mut()
                .zip([g.distance, g.localisation, g.missed, g.false_tracks])
        {
            *acc += v;
        }
        self.frames += 1;
        self.mot.frame(truth, tracks)?;
        Ok(())
    }

    fn score(&self, dt: f64) -> PeopleScore {
        let n = self.frames.max(1) as f64;
        let s = self.mot.summary();
        let person_minutes = s.objects as f64 * dt / 60.0;
        PeopleScore {
            gospa: self.sums[0] / n,
            gospa_localisation: self.sums[1] / n,
            gospa_missed: self.sums[2] / n,
            gospa_false: self.sums[3] / n,
            mota: s.mota,
            motp: s.motp,
            switches: s.switches,
            switches_per_person_minute: s.switches as f64 / person_minutes.max(1e-9),
            misses: s.misses,
            false_tracks: s.false_positives,
            person_frames: s.objects,
        }
    }
}

/// Runs `scene` with the kinematic arm for `episodes` episodes of `steps` frames (reset seeds
/// `seed + e`) through a [`PeopleTracker`] of the default settings, and scores it.
///
/// # Errors
/// A config error (an absurd `steps`), or an env or tracker error.
pub fn run_scene(scene: Scene, episodes: u64, steps: u32, seed: u64) -> Result<SceneScore> {
    let mut cfg = EnvConfig::default();
    cfg.robot.mode = ArmMode::Kinematic;
    cfg.episode.max_steps = steps;
    scene.apply(&mut cfg)?;
    let dt = cfg.physics.sensor_period;
    let mut people = PeopleTracker::new(
        &cfg,
        &TwinConfig::default(),
        CandidateConfig::default(),
        MultiConfig::default(),
    )?;
    let mut env = Env::new(cfg)?;
    let mut step = Step::default();
    let (mut all, mut near) = (Scorer::new(), Scorer::new());
    let mut seen = 0usize;
    let within = |p: &[f64; 2]| p[0].hypot(p[1]) <= f64::from(NEAR);
    for e in 0..episodes {
        env.reset(Some(seed.wrapping_add(e)));
        people.reset();
        // Ids across episodes must not collide in the scorer: each episode's are apart.
        let base = e * 1000;
        while !env.is_done() {
            env.step_into(&Action::Auto, &mut step)?;
            let tracks: Vec<(u64, [f64; 2])> = people
                .step(&step.observation, dt)?
                .iter()
                .map(|t| (t.id, t.position.map(f64::from)))
                .collect();
            seen += people.candidates().len();
            let truth: Vec<(u64, [f64; 2])> = (step.info.people.iter())
                .map(|p| {
                    let at = [f64::from(p.pose.x), f64::from(p.pose.y)];
                    (base + u64::from(p.id), at)
                })
                .collect();
            all.frame(&truth, &tracks)?;
            let inside = |v: &[(u64, [f64; 2])]| -> Vec<(u64, [f64; 2])> {
                v.iter().copied().filter(|(_, p)| within(p)).collect()
            };
            near.frame(&inside(&truth), &inside(&tracks))?;
        }
    }
    Ok(SceneScore {
        scene: scene.name().to_string(),
        episodes,
        steps,
        candidates_per_frame: seen as f64 / all.frames.max(1) as f64,
        everyone: all.score(f64::from(dt)),
        near: near.score(f64::from(dt)),
    })
}
