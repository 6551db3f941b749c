//! `insideout priors`: the mismatched-priors study. The paper pipeline runs once per person of
//! [`insideout::paper::persons::persons`] — adults of different size, speed and turning — with
//! the detectors and trackers on their own priors (never told who walks in), and prints per
//! tracker the RMSE with input, within 1 s gaps and on all frames, and how often its 95 %
//! region held the truth.

use std::path::PathBuf;

use insideout::paper::metrics::FrameSet;
use insideout::paper::persons::persons;
use insideout::paper::{self, PaperConfig};
use insideout::provenance::Provenance;
use serde_json::json;

use super::progress::StageProgress;

/// Arguments of `insideout priors`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Seed of every random draw.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Episodes simulated per person (a paper run each; 15 % of them are held out).
    #[arg(long, default_value_t = 40)]
    pub episodes: usize,
    /// Experiment config (.toml or .json) as for `insideout paper`; its person is replaced.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// The estimators are handed the simulator's truth labels instead of the robot's twin's
    /// classes (a perfect person/background classifier no robot has): the baseline row that
    /// shows what the twin's errors cost.
    #[arg(long)]
    pub oracle_labels: bool,
    /// Tell the detectors and trackers each person exactly (the comparison row).
    #[arg(long)]
    pub matched_priors: bool,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let base = match &args.config {
        Some(p) => PaperConfig::from_file(p)?,
        None => PaperConfig::default(),
    };
    let mut rows = Vec::new();
    let mut text = Vec::new();
    let started = std::time::Instant::now();
    for p in persons() {
        let mut cfg = base.clone();
        cfg.env.human = p.human.clone();
        cfg.episodes = args.episodes;
        cfg.paper_network = false;
        cfg.matched_priors |= args.matched_priors;
        cfg.oracle_labels |= args.oracle_labels;
        let mut bar = StageProgress::new();
        let r = paper::run(&cfg, args.seed, None, &mut |s, d, t| bar.update(s, d, t))?;
        bar.finish();
        let s = &r.scores;
        let mut trackers = Vec::new();
        for (k, name) in s.trackers.iter().enumerate() {
            let v = [
                s.rmse(k, FrameSet::WithInput),
                s.rmse(k, FrameSet::Gap1s),
                s.rmse(k, FrameSet::All),
                s.cover95(k),
            ];
            text.push(format!(
                "{:<42} {:<13} {:>8.4} {:>8.4} {:>8.4} {:>7.1}%",
                p.name,
                name,
                v[0],
                v[1],
                v[2],
                100.0 * v[3]
            ));
            trackers.push(json!({"tracker": name, "rmse": v[0], "rmse_gap1s": v[1],
                "rmse_all": v[2], "cover95": v[3]}));
        }
        rows.push(json!({"person": p.name, "radius": p.human.body.radius,
            "speed_mean": p.human.walk.speed_mean, "turn_sigma": p.human.walk.turn_sigma,
            "detector_rmse": s.detector.value(), "coverage": s.coverage(), "trackers": trackers}));
    }
    if args.json {
        let mut out = json!({"seconds": started.elapsed().as_secs_f64(),
            "matched_priors": base.matched_priors || args.matched_priors, "rows": rows});
        Provenance::of_this_process().stamp(&mut out);
        println!("{out}");
    } else {
        println!(
            "{:<42} {:<13} {:>8} {:>8} {:>8} {:>8}",
            "person", "tracker", "input", "gap<=1s", "all", "cover95"
        );
        for l in text {
            println!("{l}");
        }
    }
    Ok(())
}
