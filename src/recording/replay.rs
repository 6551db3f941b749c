//! [`replay`]: a log's frames through the robot's side of the loop — the watchdog, the
//! association, the detector, the tracker and the SSM controller ([`RobotSide`], the very
//! code the live loop runs) — scored against the truth where the log has it, and compared
//! frame by frame with the live run's recorded decisions.

use std::path::Path;
use std::time::Instant;

use insideout_env::RobotModel;
use serde::Serialize;

use super::reader::{LiveDecision, Log, PoseSource};
use super::summary::{EpisodeSummary, SummaryBuilder};
use crate::error::Result;
use crate::safety::{Decision, RobotSide, Scorer, Sight, controller_for};

/// How a replay compares with the live run it was recorded from.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Comparison {
    /// Decisions the file holds.
    pub recorded: usize,
    /// Frames replayed with a recorded decision (fewer than `recorded`: frames were lost).
    pub frames: usize,
    /// Of them, frames whose estimate and decision equal the live run's to the last bit.
    pub identical: usize,
    /// The first frame that differs (its time, s).
    pub first_difference: Option<f32>,
    /// The largest difference of the estimate's position from the live run's (m).
    pub max_position_difference: f32,
}

/// A replay's result.
#[derive(Clone, Debug, Serialize)]
pub struct Replayed {
    /// The run's report, as the live run's.
    pub summary: EpisodeSummary,
    /// The comparison with the recorded decisions (none recorded: `frames` 0).
    pub live: Comparison,
    /// `recorded` (the live run's sensor poses) or `kinematics` (from the joint states).
    pub poses: &'static str,
    /// Frames replayed per second (wall clock of the replay alone, not the file's reading).
    pub frames_per_second: f64,
}

/// Replays `log` (read from `file`, for the report).
pub fn replay(log: &Log, file: &Path) -> Result<Replayed> {
    let cfg = &log.config;
    let safety = &cfg.safety;
    let env = &safety.paper.env;
    let detector = cfg.build_detector()?;
    let layout = env.sensors.layout();
    let controller = controller_for(safety, Some(cfg.eyes), &[])?;
    let mut side = RobotSide::new(
        safety,
        cfg.eyes,
        &controller,
        &layout,
        &detector,
        cfg.detector_rmse,
        cfg.tracker_seed,
    )?;
    let dt = env.physics.sensor_period;
    let name = file
        .file_name()
        .map_or(String::new(), |n| n.to_string_lossy().into_owned());
    let mut summary = SummaryBuilder::new(name, cfg.eyes.name());
    let mut scorer = match log.frames.first() {
        Some(f) => f.truth.as_ref().map(|t| {
            RobotModel::from_config(&env.robot).map(|model| {
                Scorer::new(
                    model,
                    env.human.body,
                    dt,
                    &f.observation.joint_angles,
                    t.commanded,
                )
            })
        }),
        None => None,
    }
    .transpose()?;
    let mut live = Comparison {
        recorded: log.decisions,
        ..Comparison::default()
    };
    let start = Instant::now();
    for f in &log.frames {
        let (sight, decision) = side.frame(&f.observation, None, dt, None)?;
        let scored = match (&mut scorer, &f.truth) {
            (Some(s), Some(t)) => {
                let r = s.score(safety, side.controller(), &f.observation, t, &decision);
                Some((r, [t.human[0], t.human[1]]))
            }
            _ => None,
        };
        summary.frame(&sight, &decision, scored.as_ref().map(|(r, p)| (r, *p)));
        if let Some(l) = &f.live {
            live.frames += 1;
            let (same, dp) = compare(l, &sight, &decision);
            live.identical += same as usize;
            live.max_position_difference = live.max_position_difference.max(dp);
            if !same && live.first_difference.is_none() {
                live.first_difference = Some(f.observation.time);
            }
        }
    }
    let seconds = start.elapsed().as_secs_f64();
    Ok(Replayed {
        summary: summary.finish(),
        live,
        poses: match log.poses {
            PoseSource::Recorded => "recorded",
            PoseSource::Kinematics => "kinematics",
        },
        frames_per_second: log.frames.len() as f64 / seconds.max(1e-9),
    })
}

/// Whether the replay's frame equals the live one bit for bit, and how far apart the two
/// estimates' positions are (m; 0 when either has none).
fn compare(l: &LiveDecision, sight: &Sight, d: &Decision) -> (bool, f32) {
    let bits = |a: Option<f32>, b: Option<f32>| a.map(f32::to_bits) == b.map(f32::to_bits);
    let (kind, est) = match sight {
        Sight::Person(e) => ("person", Some(e)),
        Sight::Unknown => ("unknown", None),
        Sight::Nobody => ("nobody", None),
        Sight::Fault => ("fault", None),
    };
    let mut same = l.sight == kind
        && l.scale.to_bits() == d.scale.to_bits()
        && l.mode == d.mode
        && l.reason == d.reason.name()
        && bits(l.separation, d.separation)
        && bits(l.protective_distance, d.protective_distance);
    let mut dp = 0.0;
    match (est, l.mean, l.cov) {
        (Some(e), Some(m), Some(c)) => {
            same &= (e.mean.iter().zip(&m)).all(|(a, b)| a.to_bits() == b.to_bits());
            same &= (e.cov.iter().flatten().zip(c.iter().flatten()))
                .all(|(a, b)| a.to_bits() == b.to_bits());
            dp = (e.mean[0] - m[0]).hypot(e.mean[1] - m[1]);
        }
        (None, None, _) => {}
        _ => same = false,
    }
    (same, dp)
}
