//! The experiment: [`run`] trains the detector through the paper's pipeline
//! ([`crate::paper::simulate_and_train`]), runs every held-out episode closed loop once per
//! eyes ([`closed_loop`]: the arm's motion depends on the controller, so each eyes gets its
//! own simulation of the same episode — the person walks the same path, which does not react
//! to the arm), and scores each run against the ground truth ([`score`]).

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Instant;

use insideout_data::Dataset;
use insideout_env::{Action, Env, Info, Label, NUM_JOINTS, Observation, Step};
use insideout_learn::Detector;

use super::calibration::{Calibration, calibrate};
use super::config::SafetyConfig;
use super::controller::{Decision, Mode, Sight, SsmController};
use super::eyes::{EyesKind, SensingEyes};
use super::fault::{FaultKind, FaultRow, FaultsConfig, Injector};
use super::figure;
use super::record::{EpisodeRuns, EyesRun, FrameRecord};
use super::report::{EyesRow, SafetyReport};
use super::robot_side::RobotSide;
use super::scorer::{FrameTruth, Scorer};
use crate::error::{Error, Result};
use crate::paper::{Progress, StageSeconds, kind_name, simulate_and_train};

/// The eyes in table order, the oracle always first (the false stops compare against it).
fn eyes_order(cfg: &SafetyConfig) -> Vec<EyesKind> {
    let mut v = vec![EyesKind::Oracle];
    for &e in &cfg.eyes {
        if !v.contains(&e) {
            v.push(e);
        }
    }
    v
}

/// Runs the experiment; writes the figure (PNG and SVG) into `out` when given, and the
/// per-frame log of every run ([`super::write_log`]) into `log` when given.
pub fn run(
    cfg: &SafetyConfig,
    seed: u64,
    out: Option<&Path>,
    log: Option<&Path>,
    progress: Progress<'_>,
) -> Result<SafetyReport> {
    cfg.validate()?;
    let start = Instant::now();
    let trained = simulate_and_train(&cfg.paper, seed, &mut *progress)?;
    let detector_name = trained
        .detectors
        .iter()
        .find(|d| d.chosen)
        .map(|d| d.name.clone())
        .unwrap_or_else(|| kind_name(trained.best.kind()));
    let reset_seeds = trained.splits.test.meta.reset_seeds.clone();
    let calibration = if cfg.calibration.enabled {
        calibrate_eyes(
            cfg,
            &trained.best,
            trained.best_val_rmse,
            &trained.splits.val,
            seed.wrapping_add(2),
            &mut |d, t| progress("calibrate", d, t),
        )?
    } else {
        Vec::new()
    };
    let episodes = closed_loop(
        cfg,
        &calibration,
        &trained.best,
        trained.best_val_rmse,
        &reset_seeds,
        seed.wrapping_add(2),
        &mut |d, t| progress("closed loop", d, t),
    )?;
    let rows = score(cfg, &episodes);
    let faults = match &cfg.faults {
        Some(f) => fault_runs(
            cfg,
            f,
            &calibration,
            &trained.best,
            trained.best_val_rmse,
            &reset_seeds,
            seed.wrapping_add(2),
            &episodes,
            &mut |d, t| progress("faults", d, t),
        )?,
        None => Vec::new(),
    };
    if let Some(dir) = log {
        super::write_log(dir, &episodes)?;
    }
    let controller = controller_for(cfg, None, &[])?;
    let mut figures = Vec::new();
    if let Some(dir) = out {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let i = cfg.figure_episode.min(episodes.len().saturating_sub(1));
        if let Some(ep) = episodes.get(i) {
            let fig = figure::safety_figure(ep, i, seed);
            for ext in ["png", "svg"] {
                let p = dir.join(format!("safety.{ext}"));
                fig.save(&p)?;
                figures.push(p);
            }
        }
    }
    let seconds = start.elapsed().as_secs_f64();
    let s = trained.seconds;
    Ok(SafetyReport {
        seed,
        episodes: episodes.len(),
        frames: episodes
            .first()
            .and_then(|e| e.runs.first())
            .map_or(0, |r| r.frames.len())
            * episodes.len(),
        seconds,
        stages: StageSeconds {
            track: seconds - s.simulate - s.train,
            ..s
        },
        detector: detector_name,
        detector_rmse: trained.best_eval.overall.rmse,
        detector_val_rmse: trained.best_val_rmse,
        blind_scale: controller.blind_scale(),
        rows,
        calibration,
        faults,
        figures,
    })
}

/// Calibrates Z_d's multiplier of every sensing eyes of `cfg` but the blind cell on the
/// validation episodes `val` ([`calibrate`]), one job per eyes.
pub fn calibrate_eyes(
    cfg: &SafetyConfig,
    detector: &Detector,
    detector_rmse: f32,
    val: &Dataset,
    seed: u64,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Vec<Calibration>> {
    let controller = controller_for(cfg, None, &[])?;
    let kinds: Vec<(usize, EyesKind)> = (eyes_order(cfg).into_iter().enumerate())
        .filter(|(_, k)| !matches!(k, EyesKind::Oracle | EyesKind::Nobody | EyesKind::Blind))
        .collect();
    par_map(cfg, &kinds, progress, |&(i, kind)| {
        calibrate(
            &cfg.paper,
            cfg.calibration.coverage,
            kind,
            &controller,
            detector,
            detector_rmse,
            val,
            tracker_seed(seed, CALIBRATION_EPISODE, i),
        )
    })
}

/// The episode index the calibration's tracker seeds are drawn for: past any held-out one.
const CALIBRATION_EPISODE: usize = 999;

/// The controller of `kind`: `cfg`'s, with Z_d's multiplier from `calibration` where it holds
/// one for `kind` (`None`: `cfg`'s own, for what does not depend on Z_d).
pub fn controller_for(
    cfg: &SafetyConfig,
    kind: Option<EyesKind>,
    calibration: &[Calibration],
) -> Result<SsmController> {
    let mut ssm = cfg.ssm.clone();
    let calibrated = kind.and_then(|k| calibration.iter().find(|c| c.eyes == k.name()));
    if let Some(c) = calibrated {
        ssm.position_uncertainty.k = c.k;
    }
    let env = &cfg.paper.env;
    SsmController::new(&ssm, &cfg.controller, &env.robot, &env.room)
}

/// Runs every fault of `faults` on every held-out episode (reset with `reset_seeds`) with
/// `faults.eyes`, seeded as that eyes' fault-free run in `clean` was (so each faulted run
/// matches it up to the onset), and scores them ([`score_fault`]).
#[allow(clippy::too_many_arguments)]
pub fn fault_runs(
    cfg: &SafetyConfig,
    faults: &FaultsConfig,
    calibration: &[Calibration],
    detector: &Detector,
    detector_rmse: f32,
    reset_seeds: &[u64],
    seed: u64,
    clean: &[EpisodeRuns],
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Vec<FaultRow>> {
    let k = eyes_order(cfg)
        .iter()
        .position(|&e| e == faults.eyes)
        .ok_or_else(|| {
            Error::invalid(
                "faults.eyes",
                format!(
                    "{} is not among the eyes run (`eyes`): its fault-free run is the reference",
                    faults.eyes.name()
                ),
            )
        })?;
    let env = &cfg.paper.env;
    let controller = controller_for(cfg, Some(faults.eyes), calibration)?;
    let layout = env.sensors.layout();
    let jobs: Vec<(FaultKind, usize)> = (faults.kinds.iter())
        .flat_map(|&kind| (0..reset_seeds.len()).map(move |e| (kind, e)))
        .collect();
    let runs = par_map(cfg, &jobs, progress, |&(kind, e)| {
        let (run, trace) = run_faulted(
            cfg,
            faults.eyes,
            &controller,
            detector,
            detector_rmse,
            reset_seeds[e],
            tracker_seed(seed, e, k),
            Some(Injector::new(kind, faults, &layout)),
        )?;
        Ok((run, trace.unwrap_or_default()))
    })?;
    let clean_path: f64 = (clean.iter())
        .filter_map(|ep| ep.runs.iter().find(|r| r.eyes == faults.eyes))
        .map(|r| r.path)
        .sum();
    // The jobs run kind by kind, every episode of one kind together.
    let n = reset_seeds.len();
    Ok((faults.kinds.iter().enumerate())
        .map(|(i, &kind)| score_fault(kind, faults, &runs[i * n..(i + 1) * n], clean_path))
        .collect())
}

/// Scores the runs of one fault (each with its trace) against the truth, and their path
/// against `clean_path` (rad), the same eyes' fault-free path over the same episodes.
pub fn score_fault(
    kind: FaultKind,
    faults: &FaultsConfig,
    runs: &[(EyesRun, FaultTrace)],
    clean_path: f64,
) -> FaultRow {
    let mut row = FaultRow {
        fault: kind.name().into(),
        eyes: faults.eyes.name().into(),
        reaction: kind.reaction().into(),
        episodes: runs.len(),
        onset: faults.onset,
        duration: faults.duration,
        violations: 0,
        violation_episodes: 0,
        contacts: 0,
        min_separation_moving: f32::INFINITY,
        time_to_safe_max: None,
        time_to_safe_median: None,
        never_safe: 0,
        evidence_share: None,
        productivity_vs_clean: 0.0,
        stopped_during_fault: 0.0,
    };
    let (mut times, mut path) = (Vec::new(), 0.0);
    let (mut readings, mut evidence, mut active_frames, mut stopped) = (0, 0, 0, 0);
    for (run, trace) in runs {
        path += run.path;
        let violations = run.frames.iter().filter(|f| f.violation()).count();
        row.violations += violations;
        row.violation_episodes += (violations > 0) as usize;
        row.contacts += run.frames.iter().filter(|f| f.contact()).count();
        for f in run.frames.iter().filter(|f| f.moving) {
            row.min_separation_moving = row.min_separation_moving.min(f.true_separation);
        }
        let during = || (run.frames.iter().zip(&trace.active)).filter(|(_, a)| **a);
        active_frames += during().count();
        stopped += during().filter(|(f, _)| f.mode == Mode::Stopped).count();
        let first_safe = (run.frames.iter().zip(trace.active.iter().zip(&trace.safe)))
            .find(|(_, (a, s))| **a && **s)
            .map(|(f, _)| f.time - trace.started.unwrap_or(faults.onset));
        match first_safe {
            Some(t) => times.push(t.max(0.0)),
            None if trace.active.iter().any(|a| *a) => row.never_safe += 1,
            None => {}
        }
        readings += trace.faulted_readings;
        evidence += trace.evidence;
    }
    times.sort_by(f32::total_cmp);
    row.time_to_safe_max = times.last().copied();
    row.time_to_safe_median = times.get(times.len() / 2).copied();
    if !kind.stops() && readings > 0 {
        row.evidence_share = Some(evidence as f64 / readings as f64);
    }
    row.productivity_vs_clean = if clean_path > 0.0 {
        path / clean_path
    } else {
        0.0
    };
    row.stopped_during_fault = stopped as f64 / active_frames.max(1) as f64;
    row
}

/// What one job of the closed loop computes.
enum Job {
    /// The unsupervised arm's path.
    Free,
    /// One eyes' closed-loop run.
    Eyes(EyesKind),
}

/// Runs the episodes reset with `reset_seeds` closed loop, once per eyes of `cfg` (the oracle
/// first) and once unsupervised, on `cfg.paper.threads` threads (0 = one per core; the result
/// does not depend on it). Sensing eyes get `detector` (whose validation RMSE is
/// `detector_rmse`, m) and trackers seeded from `seed`, reset per episode as `paper::estimate`
/// does. `progress(done, total)` per finished run.
pub fn closed_loop(
    cfg: &SafetyConfig,
    calibration: &[Calibration],
    detector: &Detector,
    detector_rmse: f32,
    reset_seeds: &[u64],
    seed: u64,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Vec<EpisodeRuns>> {
    cfg.validate()?;
    let eyes = eyes_order(cfg);
    let controllers: Vec<SsmController> = (eyes.iter())
        .map(|&k| controller_for(cfg, Some(k), calibration))
        .collect::<Result<_>>()?;
    // The slowest runs first (the ray filter's), so the threads finish together.
    let mut jobs: Vec<(usize, usize, Job)> = Vec::new();
    for (e, _) in reset_seeds.iter().enumerate() {
        for (k, kind) in eyes.iter().enumerate() {
            jobs.push((e, k, Job::Eyes(*kind)));
        }
        jobs.push((e, usize::MAX, Job::Free));
    }
    jobs.sort_by_key(|(e, _, j)| (!matches!(j, Job::Eyes(EyesKind::RayPf)), *e));
    let outcomes = par_map(cfg, &jobs, progress, |(e, k, job)| {
        let reset_seed = reset_seeds[*e];
        match job {
            Job::Free => free_run(cfg, reset_seed).map(|(p, g)| Outcome::Free(p, g)),
            Job::Eyes(kind) => run_episode(
                cfg,
                *kind,
                &controllers[*k],
                detector,
                detector_rmse,
                reset_seed,
                tracker_seed(seed, *e, *k),
            )
            .map(Outcome::Run),
        }
    })?;
    let mut episodes: Vec<EpisodeRuns> = reset_seeds
        .iter()
        .map(|&reset_seed| EpisodeRuns {
            reset_seed,
            free_path: 0.0,
            free_goals: 0,
            runs: Vec::with_capacity(eyes.len()),
        })
        .collect();
    let mut runs: Vec<Vec<Option<EyesRun>>> =
        vec![(0..eyes.len()).map(|_| None).collect(); reset_seeds.len()];
    for ((e, k, _), o) in jobs.iter().zip(outcomes) {
        match o {
            Outcome::Free(p, g) => (episodes[*e].free_path, episodes[*e].free_goals) = (p, g),
            Outcome::Run(r) => runs[*e][*k] = Some(r),
        }
    }
    for (ep, r) in episodes.iter_mut().zip(runs) {
        ep.runs = r.into_iter().flatten().collect();
    }
    Ok(episodes)
}

enum Outcome {
    Free(f64, usize),
    Run(EyesRun),
}

/// The trackers' seed of the `k`th eyes (in table order) on the `e`th held-out episode: a
/// faulted run of the same eyes gets the same one, so that it differs from the fault-free
/// run only from the fault's onset.
fn tracker_seed(seed: u64, e: usize, k: usize) -> u64 {
    seed.wrapping_add(1000 * e as u64 + k as u64)
}

/// `f` over `jobs` on `cfg.paper.threads` threads (0 = one per core), results in job order
/// (they do not depend on the thread count); `progress(done, total)` per finished job. The
/// first error stops the remaining jobs and is returned.
fn par_map<J: Sync, R: Send>(
    cfg: &SafetyConfig,
    jobs: &[J],
    progress: &mut dyn FnMut(usize, usize),
    f: impl Fn(&J) -> Result<R> + Sync,
) -> Result<Vec<R>> {
    let threads = match cfg.paper.threads {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        n => n,
    }
    .clamp(1, jobs.len().max(1));
    let next = AtomicUsize::new(0);
    let (tx, rx) = mpsc::channel::<(usize, Result<R>)>();
    let mut outcomes: Vec<Option<R>> = (0..jobs.len()).map(|_| None).collect();
    let mut first_error = None;
    std::thread::scope(|s| {
        for _ in 0..threads {
            let tx = tx.clone();
            let (next, f) = (&next, &f);
            s.spawn(move || {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(job) = jobs.get(i) else {
                        break;
                    };
                    if tx.send((i, f(job))).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        let mut done = 0;
        progress(0, jobs.len());
        for (i, r) in rx {
            match r {
                Ok(o) => outcomes[i] = Some(o),
                Err(e) => {
                    first_error.get_or_insert(e);
                    // Let the workers run out of jobs.
                    next.store(jobs.len(), Ordering::Relaxed);
                }
            }
            done += 1;
            progress(done, jobs.len());
        }
    });
    if let Some(e) = first_error {
        return Err(e);
    }
    Ok(outcomes.into_iter().flatten().collect())
}

/// The joint-space path of one step (rad): the Euclidean length of the joint-angle change.
fn step_path(a: &[f32; NUM_JOINTS], b: &[f32; NUM_JOINTS]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| ((x - y) as f64).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// The unsupervised arm's joint-space path over one episode (rad) and the goals it reached.
fn free_run(cfg: &SafetyConfig, reset_seed: u64) -> Result<(f64, usize)> {
    let mut env = Env::new(cfg.paper.env.clone())?;
    env.reset_in_place(Some(reset_seed));
    let mut q = env.observation().joint_angles;
    let mut goal = env.info().robot.goal;
    let mut step = Step::default();
    let (mut path, mut goals) = (0.0, 0);
    loop {
        env.step_into(&Action::Auto, &mut step)?;
        path += step_path(&q, &step.observation.joint_angles);
        q = step.observation.joint_angles;
        goals += (step.info.robot.goal != goal) as usize;
        goal = step.info.robot.goal;
        if step.terminated || step.truncated {
            return Ok((path, goals));
        }
    }
}

/// One episode closed loop: each frame the eyes look, the controller decides the speed
/// override from their sight and the robot's own observation, and the env steps at it. The
/// truth (`Info`) is read for the oracle's sight and for scoring only.
pub fn run_episode(
    cfg: &SafetyConfig,
    kind: EyesKind,
    controller: &SsmController,
    detector: &Detector,
    detector_rmse: f32,
    reset_seed: u64,
    tracker_seed: u64,
) -> Result<EyesRun> {
    let run = run_faulted(
        cfg,
        kind,
        controller,
        detector,
        detector_rmse,
        reset_seed,
        tracker_seed,
        None,
    )?;
    Ok(run.0)
}

/// What a faulted run recorded of its fault, one entry per frame of its [`EyesRun`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FaultTrace {
    /// Whether the fault was under way.
    pub active: Vec<bool>,
    /// Whether the fault's safe state held: the arm at a monitored standstill for a stopping
    /// fault, every faulted reading handed on as a dropout for a sensor fault.
    pub safe: Vec<bool>,
    /// Faulted readings during the fault, and how many of them the eyes took as evidence.
    pub faulted_readings: usize,
    /// See `faulted_readings`.
    pub evidence: usize,
    /// When the fault took hold (s; `None`: it never did).
    pub started: Option<f32>,
}

/// [`run_episode`] with `fault` injected into what the robot's software reads (the truth the
/// run is scored on is untouched); returns its [`FaultTrace`] beside the run when faulted.
/// Every run, faulted or not, passes each frame through the [`Watchdog`](super::Watchdog) before the eyes and
/// the controller read it.
#[allow(clippy::too_many_arguments)]
pub fn run_faulted(
    cfg: &SafetyConfig,
    kind: EyesKind,
    controller: &SsmController,
    detector: &Detector,
    detector_rmse: f32,
    reset_seed: u64,
    tracker_seed: u64,
    fault: Option<Injector>,
) -> Result<(EyesRun, Option<FaultTrace>)> {
    run_observed(
        cfg,
        kind,
        controller,
        detector,
        detector_rmse,
        reset_seed,
        tracker_seed,
        fault,
        &mut |_| Ok(()),
    )
}

/// One frame of a closed-loop run as it happened, for a recorder ([`run_observed`]).
pub struct FrameView<'a> {
    /// What the robot's software read this frame (after any injected fault).
    pub observation: &'a Observation,
    /// The simulator's truth of the frame (for the recording's truth topics).
    pub info: &'a Info,
    /// What the eyes saw.
    pub sight: &'a Sight,
    /// What the controller decided from it.
    pub decision: &'a Decision,
    /// The frame scored against the truth.
    pub record: &'a FrameRecord,
    /// The eyes (none for the oracle and the positive control).
    pub eyes: Option<&'a SensingEyes<'a>>,
}

/// [`run_faulted`], handing every frame to `observe` as it happens (a recorder); an error
/// from `observe` ends the run with it.
#[allow(clippy::too_many_arguments)]
pub fn run_observed(
    cfg: &SafetyConfig,
    kind: EyesKind,
    controller: &SsmController,
    detector: &Detector,
    detector_rmse: f32,
    reset_seed: u64,
    tracker_seed: u64,
    mut fault: Option<Injector>,
    observe: &mut dyn FnMut(&FrameView<'_>) -> Result<()>,
) -> Result<(EyesRun, Option<FaultTrace>)> {
    let env_cfg = &cfg.paper.env;
    let mut env = Env::new(env_cfg.clone())?;
    let layout = env.sensor_layout().clone();
    let dt = env_cfg.physics.sensor_period;
    let mut side = RobotSide::new(
        cfg,
        kind,
        controller,
        &layout,
        detector,
        detector_rmse,
        tracker_seed,
    )?;
    env.reset_in_place(Some(reset_seed));
    let mut step = Step::default();
    step.observation.copy_from(env.observation());
    step.info.copy_from(env.info());
    let mut frames = Vec::with_capacity(env_cfg.episode.max_steps as usize + 1);
    let mut trace = fault.as_ref().map(|_| FaultTrace::default());
    // What the robot's software reads this frame, when a fault is injected.
    let mut seen_buf = Observation::default();
    let mut path = 0.0;
    let (mut goal, mut goals) = (step.info.robot.goal, 0);
    let mut scorer = Scorer::new(
        env.robot_model().clone(),
        env_cfg.human.body,
        dt,
        &step.observation.joint_angles,
        step.info.robot.commanded,
    );
    loop {
        let (obs, info) = (&step.observation, &step.info);
        let seen = match &mut fault {
            Some(f) => {
                f.corrupt(obs, &layout, &mut seen_buf);
                &seen_buf
            }
            None => obs,
        };
        let (sight, decision) = side.frame(seen, Some(info), dt, fault.as_ref())?;
        // Scoring: the truth's S_p for the arm's actual joint speeds.
        let record = scorer.score(
            cfg,
            side.controller(),
            obs,
            &FrameTruth::of(info),
            &decision,
        );
        if let (Some(t), Some(f)) = (&mut trace, &fault) {
            let active = f.active(info.time);
            let safe = if f.kind().stops() {
                !record.moving
            } else {
                let labels = side.eyes().map_or(&[][..], |e| e.labels());
                let mut all = true;
                for &i in f.sensors() {
                    let dropout = labels.get(i) == Some(&Label::Dropout);
                    all &= dropout;
                    if active {
                        t.faulted_readings += 1;
                        t.evidence += !dropout as usize;
                    }
                }
                all
            };
            t.active.push(active);
            t.safe.push(safe);
        }
        observe(&FrameView {
            observation: seen,
            info,
            sight: &sight,
            decision: &decision,
            record: &record,
            eyes: side.eyes(),
        })?;
        frames.push(record);
        if step.terminated || step.truncated {
            break;
        }
        let q = obs.joint_angles;
        env.step_into(&Action::AutoScaled(decision.scale), &mut step)?;
        path += step_path(&q, &step.observation.joint_angles);
        goals += (step.info.robot.goal != goal) as usize;
        goal = step.info.robot.goal;
    }
    if let (Some(t), Some(f)) = (&mut trace, &fault) {
        t.started = f.started();
    }
    let run = EyesRun {
        eyes: kind,
        frames,
        path,
        goals,
    };
    Ok((run, trace))
}

/// Scores every eyes over `episodes` against the truth (see [`EyesRow`]).
pub fn score(cfg: &SafetyConfig, episodes: &[EpisodeRuns]) -> Vec<EyesRow> {
    let eyes = eyes_order(cfg);
    let free: f64 = episodes.iter().map(|e| e.free_path).sum();
    let free_goals: usize = episodes.iter().map(|e| e.free_goals).sum();
    let mut rows: Vec<EyesRow> = eyes.iter().map(|&k| EyesRow::new(k.name())).collect();
    for ep in episodes {
        let oracle = ep.runs.iter().find(|r| r.eyes == EyesKind::Oracle);
        for (row, run) in rows.iter_mut().zip(&ep.runs) {
            row.path += run.path;
            row.goals += run.goals;
            row.episodes += 1;
            let mut violated = false;
            for (i, f) in run.frames.iter().enumerate() {
                row.frames += 1;
                if f.violation() {
                    row.violations += 1;
                    violated = true;
                }
                row.contacts += f.contact() as usize;
                row.fault_frames += f.fault as usize;
                row.min_separation = row.min_separation.min(f.true_separation);
                if f.moving {
                    row.min_separation_moving = row.min_separation_moving.min(f.true_separation);
                    row.min_margin_moving = row.min_margin_moving.min(f.true_margin);
                }
                match f.mode {
                    Mode::Full => row.full_frames += 1,
                    Mode::Stopped => {
                        row.stopped_frames += 1;
                        let oracle_full = oracle
                            .and_then(|o| o.frames.get(i))
                            .is_some_and(|o| o.mode == Mode::Full);
                        row.false_stops += oracle_full as usize;
                    }
                    Mode::Reduced => {}
                }
                row.scale_sum += f.scale as f64;
            }
            row.violation_episodes += violated as usize;
        }
    }
    let (oracle_path, oracle_goals) = rows.first().map_or((0.0, 0), |r| (r.path, r.goals));
    for row in &mut rows {
        row.finish(free, oracle_path, free_goals, oracle_goals);
    }
    rows
}
