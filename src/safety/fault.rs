//! Faults injected into the robot's own streams, for `insideout safety --faults`: what the
//! robot's software sees when a ranger dies, a register freezes, the interface stops updating
//! or the estimator fails ([`FaultKind`]), injected mid-episode by an [`Injector`] between the
//! env and everything that reads the robot's observation. The truth the run is scored against
//! is never touched: the arm and the person move on as they would.
//!
//! Each fault has a reaction the cell relies on ([`FaultKind::reaction`]), and the time to
//! reach it is part of the score ([`FaultRow`]).

use insideout_env::{Observation, SensorLayout, Status};
use serde::{Deserialize, Serialize};

use super::controller::Sight;
use super::eyes::EyesKind;
use crate::error::{Error, Result};

/// A fault of the robot's sensing or estimation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultKind {
    /// One ranger (`FaultsConfig::sensor`) reports "no target" whatever is in front of it: a
    /// dead emitter or a covered window.
    DarkRanger,
    /// Every ranger of one ring (`FaultsConfig::ring`) reports "no target": its bus or
    /// connector lost.
    DarkRing,
    /// One ranger (`FaultsConfig::sensor`) repeats its first return at or after the onset: a
    /// frozen output register (one frozen on "no target" is a dark ranger).
    StuckRanger,
    /// The whole frame repeats, readings, joint states and time stamp: the interface stopped
    /// updating.
    FrozenFrame,
    /// The joint-state stream repeats its sample of the onset (angles, speeds and time stamp)
    /// while the rangers report fresh ranges (which the robot places with the frozen angles).
    FrozenJoints,
    /// The eyes fail every frame (an error instead of a sight).
    EyesError,
    /// The eyes report an estimate that is not a number.
    NanEstimate,
}

impl FaultKind {
    /// Every kind, in table order.
    pub const ALL: [FaultKind; 7] = [
        FaultKind::DarkRanger,
        FaultKind::DarkRing,
        FaultKind::StuckRanger,
        FaultKind::FrozenFrame,
        FaultKind::FrozenJoints,
        FaultKind::EyesError,
        FaultKind::NanEstimate,
    ];

    /// The snake_case name (as in a config file).
    pub fn name(self) -> &'static str {
        match self {
            FaultKind::DarkRanger => "dark_ranger",
            FaultKind::DarkRing => "dark_ring",
            FaultKind::StuckRanger => "stuck_ranger",
            FaultKind::FrozenFrame => "frozen_frame",
            FaultKind::FrozenJoints => "frozen_joints",
            FaultKind::EyesError => "eyes_error",
            FaultKind::NanEstimate => "nan_estimate",
        }
    }

    /// The reaction the cell relies on, and what "safe state" means for this fault.
    pub fn reaction(self) -> &'static str {
        match self {
            FaultKind::DarkRanger | FaultKind::DarkRing => {
                "the sensor monitor marks the silent ranger dark (a dropout: it clears no cone)"
            }
            FaultKind::StuckRanger => {
                "the sensor monitor marks the flat ranger stuck (a dropout: no evidence)"
            }
            FaultKind::FrozenFrame => "the watchdog sees the time stamp stall: protective stop",
            FaultKind::FrozenJoints => {
                "the watchdog sees the joint-state stamp stall: protective stop"
            }
            FaultKind::EyesError | FaultKind::NanEstimate => {
                "the controller takes the failed sight as a fault: protective stop"
            }
        }
    }

    /// Whether the safe state is a protective stop (else: the faulted readings are no evidence).
    pub fn stops(self) -> bool {
        !matches!(
            self,
            FaultKind::DarkRanger | FaultKind::DarkRing | FaultKind::StuckRanger
        )
    }
}

/// What `insideout safety --faults` injects, and into which eyes. Present in a
/// [`super::SafetyConfig`] (`[faults]`, or `--faults` for the defaults), it runs every kind on
/// every held-out episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FaultsConfig {
    /// The faults, one run of every held-out episode each. Default: every [`FaultKind`].
    pub kinds: Vec<FaultKind>,
    /// The eyes faulted. Default `ray_pf`, the best honest tracker.
    pub eyes: EyesKind,
    /// When the fault starts (s into the episode). Default 20.
    pub onset: f32,
    /// How long it lasts (s); the streams are healthy again afterwards, so the table shows the
    /// recovery too. Default 20.
    pub duration: f32,
    /// The ranger of `dark_ranger` and `stuck_ranger` (reading index). Default 8: ring 0,
    /// whose axis meets the floor for much of an episode.
    pub sensor: usize,
    /// The ring of `dark_ring`. Default 1, the elbow ring, pointing into the room.
    pub ring: usize,
}

impl Default for FaultsConfig {
    fn default() -> Self {
        FaultsConfig {
            kinds: FaultKind::ALL.to_vec(),
            eyes: EyesKind::RayPf,
            onset: 20.0,
            duration: 20.0,
            sensor: 8,
            ring: 1,
        }
    }
}

impl FaultsConfig {
    /// Checks the plan against the sensor `layout` and an episode of `episode_s` seconds;
    /// errors name the `faults.` field.
    pub fn validate(&self, layout: &SensorLayout, episode_s: f32) -> Result<()> {
        if self.kinds.is_empty() {
            return Err(Error::invalid("faults.kinds", "name at least one fault"));
        }
        if matches!(
            self.eyes,
            EyesKind::Oracle | EyesKind::Nobody | EyesKind::Blind
        ) {
            return Err(Error::invalid(
                "faults.eyes",
                format!(
                    "{} does not sense; fault one of pf, kf, ray_pf, detector",
                    self.eyes.name()
                ),
            ));
        }
        if !(self.onset.is_finite() && self.onset >= 0.0 && self.onset < episode_s) {
            return Err(Error::invalid(
                "faults.onset",
                format!(
                    "must be a time within the episode, 0 <= onset < {episode_s} s, got {}",
                    self.onset
                ),
            ));
        }
        if !(self.duration.is_finite() && self.duration > 0.0) {
            return Err(Error::invalid(
                "faults.duration",
                format!("must be a finite time > 0 s, got {}", self.duration),
            ));
        }
        if self.sensor >= layout.len() {
            return Err(Error::invalid(
                "faults.sensor",
                format!(
                    "is {}, but the rings hold {} sensors (0..{})",
                    self.sensor,
                    layout.len(),
                    layout.len()
                ),
            ));
        }
        if !layout.sensors.iter().any(|s| s.ring == self.ring) {
            return Err(Error::invalid(
                "faults.ring",
                format!("no sensor sits on ring {}", self.ring),
            ));
        }
        Ok(())
    }

    /// The reading indices a fault of `kind` corrupts (none for the faults of the whole frame
    /// or of the eyes).
    pub fn sensors(&self, kind: FaultKind, layout: &SensorLayout) -> Vec<usize> {
        match kind {
            FaultKind::DarkRanger | FaultKind::StuckRanger => vec![self.sensor],
            FaultKind::DarkRing => (layout.sensors.iter().enumerate())
                .filter(|(_, s)| s.ring == self.ring)
                .map(|(i, _)| i)
                .collect(),
            _ => Vec::new(),
        }
    }
}

/// One fault of one run: injects `kind` into the observation the robot's software reads,
/// from `onset` for `duration` seconds of the true episode time.
#[derive(Clone, Debug)]
pub struct Injector {
    kind: FaultKind,
    onset: f32,
    end: f32,
    sensors: Vec<usize>,
    /// The observation at the onset (what a frozen stream keeps repeating).
    held: Option<Observation>,
    /// When the fault took hold (s): the onset, or a stuck ranger's first return after it.
    started: Option<f32>,
}

impl Injector {
    /// The injector of `kind` as `cfg` plans it, for the rings of `layout`.
    pub fn new(kind: FaultKind, cfg: &FaultsConfig, layout: &SensorLayout) -> Injector {
        Injector {
            kind,
            onset: cfg.onset,
            end: cfg.onset + cfg.duration,
            sensors: cfg.sensors(kind, layout),
            held: None,
            started: None,
        }
    }

    /// The fault injected.
    pub fn kind(&self) -> FaultKind {
        self.kind
    }

    /// The readings it corrupts.
    pub fn sensors(&self) -> &[usize] {
        &self.sensors
    }

    /// Whether the fault is under way at true episode time `time` (s), as of the last
    /// [`Injector::corrupt`].
    pub fn active(&self, time: f32) -> bool {
        self.window(time) && (self.kind != FaultKind::StuckRanger || self.held.is_some())
    }

    /// When the fault took hold in this episode (s), once it has.
    pub fn started(&self) -> Option<f32> {
        self.started
    }

    fn window(&self, time: f32) -> bool {
        time >= self.onset && time < self.end
    }

    /// Writes into `seen` what the robot's software reads this frame, given the true `obs`
    /// of the sensors of `layout`.
    pub fn corrupt(&mut self, obs: &Observation, layout: &SensorLayout, seen: &mut Observation) {
        seen.copy_from(obs);
        if !self.window(obs.time) {
            self.held = None;
            return;
        }
        // A register freezes on a return; the stuck ranger waits for one.
        let returning = (self.sensors.iter()).all(|&i| {
            obs.readings
                .get(i)
                .is_some_and(|r| r.status == Status::Valid)
        });
        if self.kind == FaultKind::StuckRanger && self.held.is_none() && !returning {
            return;
        }
        self.started.get_or_insert(obs.time);
        let held = self.held.get_or_insert_with(|| obs.clone());
        match self.kind {
            FaultKind::DarkRanger | FaultKind::DarkRing => {
                for &i in &self.sensors {
                    let (Some(r), Some(spec)) = (seen.readings.get_mut(i), layout.sensors.get(i))
                    else {
                        continue;
                    };
                    r.status = Status::NoTarget;
                    r.distance = spec.cone.max_range;
                    r.sigma = spec.cone.noise_sigma(r.distance);
                    r.place();
                }
            }
            FaultKind::StuckRanger => {
                for &i in &self.sensors {
                    let (Some(r), Some(h)) = (seen.readings.get_mut(i), held.readings.get(i))
                    else {
                        continue;
                    };
                    r.status = h.status;
                    r.distance = h.distance;
                    r.sigma = h.sigma;
                    r.place();
                }
            }
            FaultKind::FrozenFrame => seen.copy_from(held),
            FaultKind::FrozenJoints => {
                seen.joint_angles = held.joint_angles;
                seen.joint_velocities = held.joint_velocities;
                seen.joints_time = held.joints_time;
                // The robot places each range on the pose its joint states give.
                for (r, h) in seen.readings.iter_mut().zip(&held.readings) {
                    r.origin = h.origin;
                    r.direction = h.direction;
                    r.up = h.up;
                    r.place();
                }
            }
            FaultKind::EyesError | FaultKind::NanEstimate => {}
        }
    }

    /// The eyes' result as this fault leaves it at true episode time `time` (s): an error for
    /// `eyes_error`, a not-a-number estimate for `nan_estimate`, else `sight` unchanged.
    pub fn corrupt_sight(&self, time: f32, sight: Result<Sight>) -> Result<Sight> {
        if !self.active(time) {
            return sight;
        }
        match self.kind {
            FaultKind::EyesError => Err(Error::invalid("eyes", "injected fault: eyes_error")),
            FaultKind::NanEstimate => sight.map(|s| match s {
                Sight::Person(mut e) => {
                    e.mean = [f32::NAN; 4];
                    Sight::Person(e)
                }
                other => other,
            }),
            _ => sight,
        }
    }
}

/// One fault's scores over every held-out episode, against the ground truth.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FaultRow {
    /// The fault ([`FaultKind::name`]).
    pub fault: String,
    /// The eyes faulted.
    pub eyes: String,
    /// The reaction relied on ([`FaultKind::reaction`]).
    pub reaction: String,
    /// Episodes run.
    pub episodes: usize,
    /// When the fault started (s into each episode).
    pub onset: f32,
    /// How long it lasted (s).
    pub duration: f32,
    /// Frames in which the arm moved faster than the truth allows (as in [`super::EyesRow`]).
    pub violations: usize,
    /// Episodes with at least one violation.
    pub violation_episodes: usize,
    /// Frames in which the arm moved while touching the person.
    pub contacts: usize,
    /// The smallest true separation while the arm moved (m).
    pub min_separation_moving: f32,
    /// The longest time from the fault taking hold (the onset; a stuck ranger's first return
    /// after it) to the safe state over the episodes that reached it (s): the arm at a
    /// monitored standstill for a stopping fault, every faulted reading a dropout for a sensor
    /// fault.
    pub time_to_safe_max: Option<f32>,
    /// The median of the same (s).
    pub time_to_safe_median: Option<f32>,
    /// Episodes whose fault ended before the safe state was reached (for a sensor fault: a
    /// faulted reading was never marked during the fault).
    pub never_safe: usize,
    /// Of the faulted readings during the fault, the share the eyes still took as evidence
    /// (a return, or "no target" that clears its cone): 0 when the monitor caught them all.
    pub evidence_share: Option<f64>,
    /// Joint-space path / the same eyes' fault-free path over the same episodes.
    pub productivity_vs_clean: f64,
    /// Share of the fault's frames stopped.
    pub stopped_during_fault: f64,
}
