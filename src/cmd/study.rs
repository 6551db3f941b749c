//! `insideout study`: the layout study. Every layout of the grid (a config's, or the built-in
//! one) runs through the paper pipeline; one table row per layout: its sensors and cost, the
//! frames with a human return, the detector, and its best tracker on three frame sets.

use std::path::PathBuf;

use insideout::provenance::Provenance;
use insideout::study::{self, StudyConfig, StudyReport};

use super::progress::StageProgress;

/// Arguments of `insideout study`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Seed of every random draw (each layout's data, training and filters).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Study config (.toml or .json): `[[layouts]]` (name, sensors, sensor_period) replacing
    /// the built-in grid, `episode_seconds`, and a `[paper]` section as for `insideout paper`;
    /// left-out parts keep the defaults.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Where the figure (study.png, study.svg) and study.json go.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Episodes simulated per layout (overrides the config).
    #[arg(long)]
    pub episodes: Option<usize>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// The estimators are handed the simulator's truth labels instead of the robot's twin's
    /// classes (a perfect person/background classifier no robot has): the baseline row that
    /// shows what the twin's errors cost.
    #[arg(long)]
    pub oracle_labels: bool,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mut cfg = match &args.config {
        Some(p) => StudyConfig::from_file(p)?,
        None => StudyConfig::default(),
    };
    if let Some(e) = args.episodes {
        cfg.paper.episodes = e;
    }
    cfg.paper.oracle_labels |= args.oracle_labels;
    let mut bar = StageProgress::new();
    let report = study::run(&cfg, args.seed, Some(&args.out), &mut |s, d, t| {
        bar.update(s, d, t)
    })?;
    bar.finish();
    let mut json = report.to_json();
    Provenance::of_this_process().stamp(&mut json);
    let json_path = args.out.join("study.json");
    std::fs::write(&json_path, serde_json::to_string_pretty(&json)? + "\n")
        .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", json_path.display()))?;
    if args.json {
        println!("{}", serde_json::to_string(&json)?);
    } else {
        print_table(&report, &cfg);
    }
    Ok(())
}

fn print_table(r: &StudyReport, cfg: &StudyConfig) {
    let f = |x: f64| {
        if x.is_finite() {
            format!("{x:.4}")
        } else {
            "-".into()
        }
    };
    let pct = |x: f64| {
        if x.is_finite() {
            format!("{:.1}%", 100.0 * x)
        } else {
            "-".into()
        }
    };
    println!(
        "insideout study: {} layouts, {} episodes x {:.0} s each, {:.0} s",
        r.layouts.len(),
        cfg.paper.episodes,
        cfg.episode_seconds,
        r.seconds
    );
    println!();
    println!(
        "{:<20} {:<11} {:>5} {:>7} {:>9} {:>8} {:>8}  {:<13} {:>8} {:>8} {:>8} {:>7} {:>9}",
        "layout",
        "kind",
        "zones",
        "sensors",
        "rays/frm",
        "coverage",
        "detector",
        "best tracker",
        "input",
        "gap<=1s",
        "all",
        "cover95",
        "frames/s"
    );
    for l in &r.layouts {
        println!(
            "{:<20} {:<11} {:>5} {:>7} {:>9} {:>8} {:>8}  {:<13} {:>8} {:>8} {:>8} {:>7} {:>9.0}",
            l.name,
            l.kind,
            l.zones,
            l.sensors,
            l.rays_per_frame,
            pct(l.coverage),
            f(l.detector_rmse),
            l.best_tracker,
            f(l.tracker_rmse),
            f(l.tracker_rmse_gap1s),
            f(l.tracker_rmse_all),
            pct(l.cover95),
            l.frames_per_s
        );
    }
    println!(
        "(RMSE in m on held-out frames: detector and `input` on frames with a human return, \
         `gap<=1s` within 1 s after one, `all` after the first detection; best tracker = lowest \
         `all`{})",
        if cfg.exclude_from_best.is_empty() {
            String::new()
        } else {
            format!(", not counting {}", cfg.exclude_from_best.join(", "))
        }
    );
    for p in &r.figures {
        println!("wrote {}", p.display());
    }
}
