//! The pipeline: [`run`] simulates and trains the detectors ([`simulate_and_train`], which the
//! safety experiment shares), tracks the held-out episodes and scores them; [`estimate`] is
//! the part that estimates, and it sees only observations.

use std::path::Path;
use std::sync::Mutex;
use std::time::Instant;

use insideout_data::{Dataset, Splits};
use insideout_env::{Observation, SensorLayout, SensorMonitor};
use insideout_learn::{Classed, Detector, DetectorKind, Evaluation, Layout, evaluate};
use insideout_track::{Estimate, FrameInput};
use rayon::prelude::*;

use super::association::{self, AssociationScore};
use super::config::{PaperConfig, TrackSplit};
use super::figure;
use super::metrics::{Frame, Scores, TrackPoint};
use super::report::{DetectorRow, PaperReport, StageSeconds};
use super::trackers::build_trackers;
use crate::error::{Error, Result};

/// Progress callback: `(stage, done, total)`. `Send`, because the detectors train in parallel
/// and each reports when it is done, from whichever thread trained it. It is called with a
/// lock held, so it must not itself run rayon work: a stolen task could re-enter the lock.
pub type Progress<'a> = &'a mut (dyn FnMut(&str, usize, usize) + Send);

/// The paper's network read as "48 3-D observations + 6 joint angles" (its text also says each
/// lidar entry "is the 3D observation reported by a lidar").
const PAPER_POINTS: DetectorKind = DetectorKind::Network {
    layout: Layout::HitPoints,
    joints: true,
};

/// What [`simulate_and_train`] hands on: the episodes split for training, validation and the
/// held-out test, every detector's scores, and the detector the trackers get.
pub struct Trained {
    /// The simulated episodes, split by whole episodes (the oracle run's carry true hits).
    pub splits: Splits,
    /// The twin's association of the held-out readings, scored against the truth labels.
    pub association: AssociationScore,
    /// Every detector trained, scored on the held-out frames (`chosen` marks the best).
    pub detectors: Vec<DetectorRow>,
    /// The detector with the lowest validation RMSE (the oracle detector only in an oracle
    /// run): what the trackers are fed.
    pub best: Detector,
    /// Its evaluation on the held-out frames (overall and per number of human returns).
    pub best_eval: Evaluation,
    /// Its RMSE on the validation split (m).
    pub best_val_rmse: f32,
    /// Wall time of the simulation and of training and scoring the detectors (s).
    pub seconds: StageSeconds,
}

/// The first half of the experiment, shared by [`run`] and the safety experiment: simulates
/// `cfg.episodes` episodes (episode `e` reset with `seed + e`), splits them, trains every
/// detector (seed `seed + 1`), scores each on the held-out frames and chooses the one with
/// the lowest validation RMSE. Progress stages `simulate` and `train`.
pub fn simulate_and_train(cfg: &PaperConfig, seed: u64, progress: Progress<'_>) -> Result<Trained> {
    cfg.validate()?;
    let start = Instant::now();
    let data = Dataset::generate(&cfg.env, cfg.episodes, seed, cfg.threads, |d, t| {
        progress("simulate", d, t)
    })?;
    // The oracle run hands every consumer the truth column's hit points (see
    // `Dataset::with_true_hits`); otherwise only the oracle detector row sees them.
    let data = if cfg.oracle_hits {
        data.with_true_hits()
    } else {
        data
    };
    let splits = data.split(&cfg.split)?;
    if splits.test.is_empty() {
        return Err(Error::invalid(
            "split",
            "the split left no test episodes: raise episodes or lower split shares",
        ));
    }
    // Association: the robot's twin classes every reading (the truth only for
    // `oracle_labels`); the twin is scored on the held-out frames either way.
    let twin = association::twin(cfg, &cfg.env.sensors.layout())?;
    let twin_test = splits.test.associate(&twin)?;
    let assoc_score = AssociationScore::new(&splits.test.truth_labels(), &twin_test);
    let classes = |d: &Dataset| association::classes(cfg, d, &twin);
    let (l_train, l_val) = (classes(&splits.train)?, classes(&splits.val)?);
    let l_test = if cfg.oracle_labels {
        association::oracle_labels(&splits.test)
    } else {
        twin_test
    };
    let train_set = Classed::new(&splits.train, &l_train)?;
    let val_set = Classed::new(&splits.val, &l_val)?;
    let test_set = Classed::new(&splits.test, &l_test)?;
    let simulated = start.elapsed().as_secs_f64();

    let mut kinds = vec![DetectorKind::BEST];
    if cfg.paper_network {
        kinds.extend([DetectorKind::PAPER, PAPER_POINTS]);
    }
    kinds.extend([
        DetectorKind::CircleFit,
        DetectorKind::PushedOut,
        DetectorKind::OracleCircleFit,
    ]);
    let fit = cfg.detector_fit();
    // The oracle detector is scored on oracle data in every run: it fits exact hit points.
    let (oracle_val, oracle_test) = if cfg.oracle_hits {
        (None, None)
    } else {
        (
            Some(splits.val.with_true_hits()),
            Some(splits.test.with_true_hits()),
        )
    };
    // The detectors train in parallel: each network's training barely gains from a second
    // thread (its products are small), so two networks side by side finish in about half the
    // time of one after the other. Each result is the same whatever the thread count.
    progress("train", 0, kinds.len());
    let reporter = Mutex::new((&mut *progress, 0usize));
    let mut detectors = kinds
        .par_iter()
        .map(|kind| {
            let det = Detector::train(
                *kind,
                &fit,
                train_set,
                val_set,
                &cfg.train,
                seed.wrapping_add(1),
            )?;
            // The oracle detector's frames carry the true hits; their readings, and so their
            // classes, are the same frames'.
            let (val, test) = match (kind, &oracle_val, &oracle_test) {
                (DetectorKind::OracleCircleFit, Some(v), Some(t)) => {
                    (Classed::new(v, &l_val)?, Classed::new(t, &l_test)?)
                }
                _ => (val_set, test_set),
            };
            let val = evaluate(&det, val)?.overall.rmse;
            let test = evaluate(&det, test)?;
            if let Ok(mut r) = reporter.lock() {
                let (report, done) = &mut *r;
                *done += 1;
                report("train", *done, kinds.len());
            }
            Ok((*kind, det, val, test))
        })
        .collect::<Result<Vec<_>>>()?;
    let trained = start.elapsed().as_secs_f64();
    // The trackers get the detector with the lowest validation error (test frames stay unseen);
    // the oracle competes only when the run is an oracle run.
    let eligible = |k: DetectorKind| cfg.oracle_hits || k != DetectorKind::OracleCircleFit;
    let chosen = (0..detectors.len())
        .filter(|&i| eligible(detectors[i].0) && detectors[i].2.is_finite())
        .min_by(|&a, &b| detectors[a].2.total_cmp(&detectors[b].2))
        .unwrap_or(0);
    let rows = detectors
        .iter()
        .enumerate()
        .map(|(i, (kind, _, val, test))| DetectorRow {
            id: kind.to_string().replace('-', "_"),
            name: kind_name(*kind),
            rmse: test.overall.rmse,
            val_rmse: *val,
            frames: test.overall.frames,
            chosen: i == chosen,
        })
        .collect();
    let (_, best, best_val_rmse, best_eval) = detectors.swap_remove(chosen);
    Ok(Trained {
        splits,
        association: assoc_score,
        detectors: rows,
        best,
        best_eval,
        best_val_rmse,
        seconds: StageSeconds {
            simulate: simulated,
            train: trained - simulated,
            track: 0.0,
        },
    })
}

/// Runs the experiment; writes the figure (PNG and SVG) into `out` when given.
pub fn run(
    cfg: &PaperConfig,
    seed: u64,
    out: Option<&Path>,
    progress: Progress<'_>,
) -> Result<PaperReport> {
    let start = Instant::now();
    let Trained {
        splits,
        association,
        detectors: rows,
        best,
        best_eval,
        best_val_rmse,
        seconds: stages,
    } = simulate_and_train(cfg, seed, &mut *progress)?;
    // The trackers' settings, with the detector-fed filters' noise fitted to the chosen
    // detector's validation error when the config asks for it.
    let cfg = &cfg.for_detector(best_val_rmse);
    let trained = stages.simulate + stages.train;
    let train_samples_per_s = match &best {
        Detector::Network(n) => n.samples_per_second,
        _ => f64::NAN,
    };

    let layout = cfg.env.sensors.layout();
    let dt = cfg.env.physics.sensor_period;
    let tracked = match cfg.track_split {
        TrackSplit::Test => &splits.test,
        TrackSplit::Validation => &splits.val,
    };
    let estimates = estimate(
        cfg,
        tracked,
        &best,
        &layout,
        seed.wrapping_add(2),
        &mut |e, n| progress("track", e, n),
    )?;
    let mut names = Vec::new();
    build_trackers(cfg, &layout, 0)?
        .iter()
        .for_each(|(n, _)| names.push(*n));
    let mut scores = Scores::new(&names);
    let mut figure_episode: Option<Vec<Frame>> = None;
    for ((_, range), episode) in tracked.episode_ranges().into_iter().zip(&estimates) {
        let frames: Vec<Frame> = range
            .zip(&episode.frames)
            .map(|(i, f)| {
                let truth = tracked.truth(i);
                Frame {
                    truth,
                    has_input: tracked.human_returns[i] > 0,
                    detector: f.detection,
                    tracks: f
                        .estimates
                        .iter()
                        .map(|e| TrackPoint {
                            mean: e.position(),
                            inside95: e.contains95(truth),
                        })
                        .collect(),
                }
            })
            .collect();
        scores.add_episode(&frames, dt);
        if figure_episode.is_none() {
            figure_episode = Some(frames);
        }
    }
    let mut figures = Vec::new();
    if let (Some(dir), Some(frames)) = (out, figure_episode) {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        // Start at the first detection, as the trackers' scores do; 20 s keep the paths readable.
        let first = frames.iter().position(|f| f.has_input).unwrap_or(0);
        let last = (first + (20.0 / dt).round() as usize).min(frames.len());
        let labels: Vec<String> = [
            "particle filter",
            "Kalman filter",
            "ray PF",
            "ray PF, exact cone rays",
        ]
        .map(String::from)
        .to_vec();
        let title = format!(
            "first {} episode, {:.0} s from the first detection, seed {seed}",
            cfg.track_split.describe(),
            (last - first) as f32 * dt
        );
        let fig =
            figure::trajectory_figure(&frames[first..last], &labels, cfg.env.room.half, &title);
        for ext in ["png", "svg"] {
            let p = dir.join(format!("trajectory.{ext}"));
            fig.save(&p)?;
            figures.push(p);
        }
    }
    let seconds = start.elapsed().as_secs_f64();
    Ok(PaperReport {
        scores,
        association,
        oracle_labels: cfg.oracle_labels,
        detectors: rows,
        best: best_eval,
        test_episodes: estimates.len(),
        track_split: cfg.track_split,
        meas_sigma: cfg.pf.meas_sigma,
        train_samples_per_s,
        seconds,
        stages: StageSeconds {
            track: seconds - trained,
            ..stages
        },
        figures,
    })
}

/// One held-out frame as the estimators produced it.
#[derive(Clone, Debug, PartialEq)]
pub struct EstimatedFrame {
    /// The detector's output (`None` without a human return).
    pub detection: Option<[f32; 2]>,
    /// Each tracker's estimate after the frame, in [`build_trackers`] order.
    pub estimates: Vec<Estimate>,
}

/// One held-out episode's frames, in time order.
#[derive(Clone, Debug, PartialEq)]
pub struct EstimatedEpisode {
    /// The frames.
    pub frames: Vec<EstimatedFrame>,
}

/// Runs the robot's sensor monitor, its twin (the association), `detector` and every tracker
/// of [`build_trackers`] over each episode of `data`, frame by frame, from the observation
/// columns alone: no truth column is read (a test scrambles them, the labels included, and
/// checks the output is bit-identical), except the truth labels with `cfg.oracle_labels`. Trackers are reset
/// at each episode start with a seed derived from `seed` and the episode's position, so the
/// episodes are tracked in parallel and the output is the same on any number of threads.
/// `progress(done, total)` as episodes finish.
pub fn estimate(
    cfg: &PaperConfig,
    data: &Dataset,
    detector: &Detector,
    layout: &SensorLayout,
    seed: u64,
    progress: &mut (dyn FnMut(usize, usize) + Send),
) -> Result<Vec<EstimatedEpisode>> {
    let data = &monitored(data, layout);
    let labels = association::classes(cfg, data, &association::twin(cfg, layout)?)?;
    let classed = Classed::new(data, &labels)?;
    let detections = detector.predict_dataset(classed)?;
    // Fail on a bad tracker config before any work is spread over threads.
    build_trackers(cfg, layout, seed)?;
    let episodes = data.episode_ranges();
    // Episodes are independent (each tracker is reset at its start), so they are tracked in
    // parallel; each reports when it is done.
    progress(0, episodes.len());
    let reporter = Mutex::new((progress, 0usize));
    episodes
        .par_iter()
        .enumerate()
        .map(|(e, (_, range))| {
            let mut trackers = build_trackers(cfg, layout, seed)?;
            for (k, (_, t)) in trackers.iter_mut().enumerate() {
                t.reset(seed.wrapping_add(1000 * e as u64 + k as u64));
            }
            let episode = track_episode(cfg, classed, &detections, range.clone(), &mut trackers)?;
            if let Ok(mut r) = reporter.lock() {
                let (report, done) = &mut *r;
                *done += 1;
                report(*done, episodes.len());
            }
            Ok(episode)
        })
        .collect()
}

/// Steps every tracker through the frames `range` of `classed`, fed `detections`.
fn track_episode(
    cfg: &PaperConfig,
    classed: Classed<'_>,
    detections: &[Option<[f32; 2]>],
    range: std::ops::Range<usize>,
    trackers: &mut [(&'static str, Box<dyn insideout_track::Tracker>)],
) -> Result<EstimatedEpisode> {
    let dt = cfg.env.physics.sensor_period;
    let mut obs = Observation::default();
    let mut frames = Vec::with_capacity(range.len());
    for i in range {
        classed.data().observation_into(i, &mut obs);
        let input = FrameInput {
            dt,
            detection: detections[i],
            readings: &obs.readings,
            labels: classed.frame(i),
        };
        let mut estimates = Vec::with_capacity(trackers.len());
        for (_, t) in trackers.iter_mut() {
            t.step(&input)?;
            estimates.push(t.estimate());
        }
        frames.push(EstimatedFrame {
            detection: detections[i],
            estimates,
        });
    }
    Ok(EstimatedEpisode { frames })
}

/// `data` as the robot's [`SensorMonitor`] passes it on: each episode in time order, stuck
/// sensors' readings turned into dropouts (status, distance and point; the truth columns are
/// left as they were).
pub fn monitored(data: &Dataset, layout: &SensorLayout) -> Dataset {
    let mut out = data.clone();
    let mut monitor = SensorMonitor::new(layout);
    let s = data.sensors();
    let mut obs = Observation::default();
    for (_, range) in data.episode_ranges() {
        monitor.reset();
        for i in range {
            data.observation_into(i, &mut obs);
            if monitor.check(&mut obs) == 0 {
                continue;
            }
            for (k, r) in obs.readings.iter().enumerate() {
                let j = i * s + k;
                out.statuses[j] = r.status.code();
                out.distances[j] = r.distance;
                out.points[3 * j..3 * j + 3].copy_from_slice(&r.point);
            }
        }
    }
    out
}

/// A short name for a detector kind, with the paper sentence its input follows where it is
/// the paper's network.
pub fn kind_name(kind: DetectorKind) -> String {
    match kind {
        DetectorKind::PushedOut => "pushed-out mean".into(),
        DetectorKind::CircleFit => "circle fit".into(),
        DetectorKind::OracleCircleFit => "circle fit on true hit points (simulation oracle)".into(),
        DetectorKind::PAPER => "paper network, \"size 54\": 48 distances + 6 joint angles".into(),
        PAPER_POINTS => {
            "paper network, \"the 3D observation reported by a lidar\": 48 points + 6 joint angles"
                .into()
        }
        DetectorKind::Network { layout, joints } => {
            format!(
                "network ({}{})",
                layout.name(),
                if joints { ", joints" } else { "" }
            )
        }
    }
}
