//! `insideout generate`: simulates episodes of the scenario and writes a dataset directory
//! (`.npy` arrays + `meta.json`, see the `insideout-data` crate).

use std::path::PathBuf;
use std::time::Instant;

use insideout::data::Dataset;
use insideout::env::EnvConfig;

use super::progress::StageProgress;

/// Arguments of `insideout generate`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Output directory (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Episodes to simulate (each `episode.max_steps` + 1 frames; 60 s by default).
    #[arg(long, default_value_t = 80)]
    pub episodes: usize,
    /// Base seed: episode e is reset with seed + e.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Worker threads (0 = one per core). The data do not depend on it.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Env config file (.toml or .json); defaults are the paper's setup on the dynamic arm
    /// (`insideout paper` simulates the kinematic arm: `[robot] mode = "kinematic"`).
    #[arg(long)]
    pub config: Option<PathBuf>,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let cfg = match &args.config {
        Some(p) => EnvConfig::from_file(p)?,
        None => EnvConfig::default(),
    };
    let mut bar = StageProgress::new();
    let start = Instant::now();
    let data = Dataset::generate(
        &cfg,
        args.episodes,
        args.seed,
        args.threads,
        |done, total| bar.update("simulate", done, total),
    )?;
    bar.finish();
    let secs = start.elapsed().as_secs_f64();
    data.save(&args.out)?;
    let seen = data.human_returns.iter().filter(|&&k| k > 0).count();
    println!(
        "wrote {} frames ({} episodes) to {} in {secs:.1} s ({:.0} frames/s); {:.1}% of frames see the person",
        data.len(),
        args.episodes,
        args.out.display(),
        data.len() as f64 / secs.max(1e-9),
        100.0 * seen as f64 / data.len().max(1) as f64
    );
    Ok(())
}
