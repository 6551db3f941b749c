//! [`RobotSide`]: the robot's side of one frame of the closed loop — the stream watchdog, the
//! eyes and the SSM controller, fed only what the robot's software read. The live loop
//! (`run.rs`) and a replay of a log (`crate::recording`) both run it, so that they decide
//! alike, to the bit.

use insideout_env::{Info, Observation, SensorLayout};
use insideout_learn::Detector;
use insideout_track::Estimate;

use super::config::SafetyConfig;
use super::controller::{Decision, Sight, SsmController};
use super::eyes::{EyesKind, SensingEyes, oracle_sight};
use super::fault::Injector;
use super::watchdog::Watchdog;
use crate::error::{Error, Result};

/// The robot's side of one frame, shared by the live loop and a replay so that both decide
/// alike: the [`Watchdog`] over the streams, the eyes (or the oracle's or the positive
/// control's sight) and the controller, all from what the robot's software read.
pub struct RobotSide<'a> {
    kind: EyesKind,
    watchdog: Watchdog,
    eyes: Option<SensingEyes<'a>>,
    controller: SsmController,
    /// The oracle's obstacles: everyone but person 0, as they truly are.
    others: Vec<Estimate>,
}

impl<'a> RobotSide<'a> {
    /// The eyes of `kind` (trackers seeded with `tracker_seed`) and a fresh copy of
    /// `controller`, for the sensors `layout`.
    pub fn new(
        cfg: &SafetyConfig,
        kind: EyesKind,
        controller: &SsmController,
        layout: &SensorLayout,
        detector: &'a Detector,
        detector_rmse: f32,
        tracker_seed: u64,
    ) -> Result<RobotSide<'a>> {
        let mut controller = controller.clone();
        controller.reset();
        let mut eyes = match kind {
            EyesKind::Oracle | EyesKind::Nobody => None,
            k => Some(SensingEyes::new(
                k,
                &cfg.paper,
                layout,
                detector,
                detector_rmse,
                tracker_seed,
            )?),
        };
        if let Some(e) = &mut eyes {
            e.reset(tracker_seed);
        }
        Ok(RobotSide {
            kind,
            watchdog: Watchdog::new(),
            eyes,
            controller,
            others: Vec::new(),
        })
    }

    /// The eyes, if these are sensing ones.
    pub fn eyes(&self) -> Option<&SensingEyes<'a>> {
        self.eyes.as_ref()
    }

    /// The controller (its arm model).
    pub fn controller(&self) -> &SsmController {
        &self.controller
    }

    /// One frame: `seen` is what the robot's software read, `dt` the nominal frame period.
    /// `truth` is read only by the oracle (its sight) and by eyes built with
    /// `oracle_labels` (its labels); `fault` may corrupt the eyes' sight.
    pub fn frame(
        &mut self,
        seen: &Observation,
        truth: Option<&Info>,
        dt: f32,
        fault: Option<&Injector>,
    ) -> Result<(Sight, Decision)> {
        let stream_fault = self.watchdog.check(seen, dt);
        let sight = match &mut self.eyes {
            // A frame not fit to decide from is a fault to a safe state; the eyes do not see
            // it (a stale frame is no new evidence).
            _ if stream_fault.is_some() => Sight::Fault,
            // The positive control: sees nobody, ever.
            None if self.kind == EyesKind::Nobody => Sight::Nobody,
            // The upper bound: the true person state. No other eyes reads the truth.
            None => match truth {
                Some(info) => oracle_sight(info),
                None => {
                    return Err(Error::invalid(
                        "eyes",
                        "the oracle's sight is the simulator's truth, which this run lacks",
                    ));
                }
            },
            // What the robot senses, and nothing else (the truth labels are read only by
            // the `oracle_labels` baseline's eyes). An eyes error is a fault to a safe state
            // (a protective stop), not an abort.
            Some(e) => {
                let labels = truth.map_or(&[][..], |i| &i.labels[..]);
                let sight = e.see(seen, labels, dt);
                match fault {
                    // The fault's clock is the episode's, not the (maybe frozen) frame's.
                    Some(f) => f.corrupt_sight(truth.map_or(seen.time, |i| i.time), sight),
                    None => sight,
                }
                .unwrap_or(Sight::Fault)
            }
        };
        self.others.clear();
        if self.kind == EyesKind::Oracle
            && let Some(info) = truth
        {
            let others = info.people.iter().filter(|p| p.id != 0);
            self.others.extend(others.map(|p| Estimate {
                mean: [p.pose.x, p.pose.y, p.pose.vx, p.pose.vy],
                cov: [[0.0; 4]; 4],
            }));
        }
        let obstacles = match &self.eyes {
            Some(e) => e.obstacles(),
            None => &self.others[..],
        };
        let decision = self
            .controller
            .decide_with_obstacles(seen, &sight, obstacles);
        Ok((sight, decision))
    }
}
