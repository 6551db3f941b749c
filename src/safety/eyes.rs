//! The eyes the controller can be given. [`SensingEyes`] see only the robot's own
//! [`Observation`] — through its [`SensorMonitor`], then its [`Twin`] (which readings are the
//! person), then the detector, then (for a tracker) the filter — and turn it into a [`Sight`].
//! The oracle is the one exception and is kept apart: [`oracle_sight`] is the only function
//! here that reads [`Info`], and the closed loop calls it only for the oracle row (the upper
//! bound). With `oracle_labels` the eyes are handed the truth labels in the twin's place, for
//! the row that measures what the twin's errors cost.
//!
//! No detection is not "nobody": a single-zone ranger that reports no return clears only its
//! own cone, so the detector-alone eyes report [`Sight::Unknown`] (the blind cell's speed)
//! whenever they have no detection. And a foreground return that the estimate does not
//! account for — classed as the person, but farther from the tracked (or detected) person than
//! its uncertainty, the body and the cone's width allow — is an obstacle at its point
//! ([`SensingEyes::obstacles`]), kept clear of as a person would be.

use insideout_env::{
    Association, Info, Label, Observation, SensorLayout, SensorMonitor, Status, Twin,
};
use insideout_learn::{CandidateConfig, Detector};
use insideout_track::{Estimate, FrameInput, MultiConfig, Tracker};
use serde::{Deserialize, Serialize};

use super::controller::Sight;
use crate::error::{Error, Result};
use crate::paper::{PaperConfig, association, build_trackers};
use crate::people::PeopleTracker;

/// Which eyes drive the controller, in table order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EyesKind {
    /// The true person state (position and velocity, no uncertainty): the upper bound.
    Oracle,
    /// The paper's particle filter on the detector.
    Pf,
    /// The constant-velocity Kalman filter on the detector.
    Kf,
    /// The particle filter on the raw rays (continuous-cone model).
    RayPf,
    /// The detector alone, frame by frame, no memory: a detection is the person (with the
    /// detector's validation RMSE as its spread); without one the person could be anywhere
    /// no cone covers, so the blind cell's speed.
    Detector,
    /// No sensing: the fixed speed at which `S_p` holds wherever the person may stand.
    Blind,
    /// The ray filter's sight, and everyone the multi-target tracker follows
    /// ([`crate::people::PeopleTracker`], on the same classes) kept clear of as an obstacle
    /// at its velocity with its position covariance: a second person whom no ray touches this frame
    /// is not forgotten. For cells with several people; not in the default table.
    People,
    /// The positive control, not in the default table: eyes that always report nobody, so the
    /// arm runs at full speed whatever happens. The scoring must count its violations and
    /// contacts (`eyes = ["nobody"]`).
    Nobody,
}

impl EyesKind {
    /// Every kind, in table order.
    pub const ALL: [EyesKind; 6] = [
        EyesKind::Oracle,
        EyesKind::Pf,
        EyesKind::Kf,
        EyesKind::RayPf,
        EyesKind::Detector,
        EyesKind::Blind,
    ];

    /// The name in the table and the JSON (`"ray_pf"`).
    pub fn name(self) -> &'static str {
        match self {
            EyesKind::Oracle => "oracle",
            EyesKind::Pf => "pf",
            EyesKind::Kf => "kf",
            EyesKind::RayPf => "ray_pf",
            EyesKind::Detector => "detector",
            EyesKind::Blind => "blind",
            EyesKind::Nobody => "nobody",
            EyesKind::People => "people",
        }
    }

    /// The tracker of [`build_trackers`] these eyes use, if any.
    fn tracker(self) -> Option<&'static str> {
        match self {
            EyesKind::Pf | EyesKind::Kf | EyesKind::RayPf => Some(self.name()),
            EyesKind::People => Some(EyesKind::RayPf.name()),
            _ => None,
        }
    }
}

/// The oracle's sight: the person's true floor state from the simulator's ground truth, with
/// no uncertainty. Only the oracle row of the experiment calls this.
pub fn oracle_sight(info: &Info) -> Sight {
    let h = &info.human;
    Sight::Person(Estimate {
        mean: [h.x, h.y, h.vx, h.vy],
        cov: [[0.0; 4]; 4],
    })
}

/// What sensing eyes do with the monitored observation.
enum Sensing<'a> {
    Tracker {
        detector: &'a Detector,
        tracker: Box<dyn Tracker>,
    },
    Detector {
        detector: &'a Detector,
        sigma: f32,
    },
    Blind,
}

/// Eyes that see only what the robot senses: the [`Observation`] of each frame.
pub struct SensingEyes<'a> {
    monitor: SensorMonitor,
    /// The robot's association; `None`: the truth labels are handed in (`oracle_labels`).
    twin: Option<Twin>,
    assoc: Association,
    sensing: Sensing<'a>,
    obs: Observation,
    /// Each reading's cone half-angle (rad), for the lateral reach of a return.
    half_angles: Vec<f32>,
    /// The last frame's unexplained foreground returns (and, for the `people` eyes, tracks).
    obstacles: Vec<Estimate>,
    /// The multi-target tracker of the `people` eyes.
    people: Option<PeopleTracker>,
}

impl<'a> SensingEyes<'a> {
    /// The eyes of `kind` (not the oracle) for the robot's sensor `layout`: trackers as the
    /// paper builds them from `paper` (seeded from `seed`), fed by `detector`, whose
    /// validation RMSE `detector_rmse` (m) is the detector-alone eyes' spread per axis.
    pub fn new(
        kind: EyesKind,
        paper: &PaperConfig,
        layout: &SensorLayout,
        detector: &'a Detector,
        detector_rmse: f32,
        seed: u64,
    ) -> Result<SensingEyes<'a>> {
        let sensing = match kind {
            EyesKind::Oracle | EyesKind::Nobody => {
                return Err(Error::invalid(
                    "eyes",
                    format!(
                        "{} does not sense: the closed loop gives its sight",
                        kind.name()
                    ),
                ));
            }
            EyesKind::Blind => Sensing::Blind,
            EyesKind::Detector => Sensing::Detector {
                detector,
                sigma: detector_rmse,
            },
            _ => {
                let name = kind.tracker().unwrap_or_default();
                let tracker = build_trackers(paper, layout, seed)?
                    .into_iter()
                    .find(|(n, _)| *n == name)
                    .map(|(_, t)| t)
                    .ok_or_else(|| {
                        Error::invalid("eyes", format!("no tracker named {name} in the paper's"))
                    })?;
                Sensing::Tracker { detector, tracker }
            }
        };
        let twin = if paper.oracle_labels {
            None
        } else {
            Some(association::twin(paper, layout)?)
        };
        Ok(SensingEyes {
            monitor: SensorMonitor::new(layout),
            twin,
            assoc: Association::default(),
            sensing,
            obs: Observation::default(),
            half_angles: layout.sensors.iter().map(|s| s.cone.half_angle).collect(),
            obstacles: Vec::new(),
            people: match kind {
                EyesKind::People => Some(PeopleTracker::new(
                    &paper.env,
                    &paper.twin,
                    CandidateConfig::default(),
                    MultiConfig::default(),
                )?),
                _ => None,
            },
        })
    }

    /// The last frame's foreground returns that its sight does not account for, each as a
    /// still floor point with the reading's range sigma: for
    /// [`super::SsmController::decide_with_obstacles`].
    pub fn obstacles(&self) -> &[Estimate] {
        &self.obstacles
    }

    /// The tracker's particles after the last frame, if it is a particle filter (for a
    /// recording's drawing of the cloud).
    pub fn particles(&self) -> Option<&insideout_track::Particles> {
        match &self.sensing {
            Sensing::Tracker { tracker, .. } => tracker.particles(),
            _ => None,
        }
    }

    /// The last frame's class of each reading, as the trackers were handed it: the twin's
    /// (or with `oracle_labels` the truth's), with the readings of stuck and dark sensors as
    /// [`Label::Dropout`].
    pub fn labels(&self) -> &[Label] {
        &self.assoc.labels
    }

    /// Fills `obstacles` with the readings classed as the person that lie farther from `est`
    /// (the tracked or detected person; none: every such reading) than three of its standard
    /// deviations, the broadest body (0.25 m) and the cone's half-width at the reading's range.
    fn unexplained(&mut self, est: Option<&Estimate>) {
        self.obstacles.clear();
        let (centre, spread) = match est {
            Some(e) => {
                let c = e.position_cov();
                (
                    Some(e.position()),
                    3.0 * c[0][0].max(c[1][1]).max(0.0).sqrt(),
                )
            }
            None => (None, 0.0),
        };
        let readings = self.obs.readings.iter().zip(&self.assoc.labels);
        for ((r, l), half) in readings.zip(&self.half_angles) {
            if *l != Label::Human || !r.point.iter().all(|v| v.is_finite()) {
                continue;
            }
            let p = [r.point[0], r.point[1]];
            let gate = spread + 0.25 + r.distance * half.tan();
            let explained = centre.is_some_and(|c| (p[0] - c[0]).hypot(p[1] - c[1]) <= gate);
            if !explained {
                let var = r.sigma * r.sigma;
                let mut cov = [[0.0; 4]; 4];
                cov[0][0] = var;
                cov[1][1] = var;
                self.obstacles.push(Estimate {
                    mean: [p[0], p[1], 0.0, 0.0],
                    cov,
                });
            }
        }
    }

    /// Back to the start of an episode (the tracker reseeded with `seed`).
    pub fn reset(&mut self, seed: u64) {
        self.obstacles.clear();
        self.monitor.reset();
        if let Some(p) = &mut self.people {
            p.reset();
        }
        if let Sensing::Tracker { tracker, .. } = &mut self.sensing {
            tracker.reset(seed);
        }
    }

    /// This frame's sight from the robot's observation alone, `dt` seconds after the last.
    /// `truth_labels` is read only by eyes built with `oracle_labels` (the baseline row);
    /// every other eyes classes the readings with its own twin.
    pub fn see(&mut self, obs: &Observation, truth_labels: &[Label], dt: f32) -> Result<Sight> {
        if matches!(self.sensing, Sensing::Blind) {
            self.obstacles.clear();
            return Ok(Sight::Unknown);
        }
        // Stuck sensors become dropouts before anything estimates from them, and so do dark
        // ones once the twin has said where their axes point.
        self.obs.copy_from(obs);
        self.monitor.check(&mut self.obs);
        match &self.twin {
            Some(twin) => {
                twin.associate(&self.obs, &mut self.assoc)?;
                // A sensor that is silent where its axis must meet a surface is dark: its
                // "no target" is no evidence, so it cannot clear its cone.
                if self
                    .monitor
                    .check_dark(&mut self.obs, &self.assoc.axis_background)
                    > 0
                {
                    for (l, r) in self.assoc.labels.iter_mut().zip(&self.obs.readings) {
                        if *l == Label::NoReturn && r.status == Status::Dropout {
                            *l = Label::Dropout;
                        }
                    }
                }
            }
            None => {
                self.assoc.labels.clear();
                let truth = truth_labels.iter().zip(&self.obs.readings);
                (self.assoc.labels)
                    .extend(truth.map(|(l, r)| association::oracle_label(*l, r.status)));
            }
        }
        let labels = &self.assoc.labels;
        let sight = match &mut self.sensing {
            Sensing::Tracker { detector, tracker } => {
                let input = FrameInput {
                    dt,
                    detection: detector.predict(&self.obs, labels),
                    readings: &self.obs.readings,
                    labels,
                };
                tracker.step(&input)?;
                Sight::Person(tracker.estimate())
            }
            Sensing::Detector { detector, sigma } => match detector.predict(&self.obs, labels) {
                Some([x, y]) => {
                    let mut cov = [[0.0; 4]; 4];
                    cov[0][0] = *sigma * *sigma;
                    cov[1][1] = *sigma * *sigma;
                    Sight::Person(Estimate {
                        mean: [x, y, 0.0, 0.0],
                        cov,
                    })
                }
                None => Sight::Unknown,
            },
            Sensing::Blind => Sight::Unknown,
        };
        match &sight {
            Sight::Person(est) => self.unexplained(Some(est)),
            _ => self.unexplained(None),
        }
        if let Some(people) = &mut self.people {
            let tracks = people.step_classed(&self.obs, &self.assoc.labels, dt)?;
            self.obstacles.extend(tracks.iter().map(|t| {
                let mut cov = [[0.0; 4]; 4];
                for (i, row) in t.covariance.iter().enumerate() {
                    cov[i][..2].copy_from_slice(row);
                }
                Estimate {
                    mean: [t.position[0], t.position[1], t.velocity[0], t.velocity[1]],
                    cov,
                }
            }));
        }
        Ok(sight)
    }
}
