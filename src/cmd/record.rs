//! `insideout record`: closed-loop episodes written as MCAP files (ROS 2 messages, Foxglove's
//! scene), each with the live run's report.

use std::path::PathBuf;

use insideout::provenance::Provenance;
use insideout::recording::{self, RecordingConfig};
use insideout::safety::EyesKind;
use serde_json::json;

/// Arguments of `insideout record`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Directory of the recordings (episode_00.mcap, ... and replay.json).
    #[arg(long)]
    pub out: PathBuf,
    /// A shipped scene (paper, workbench, shared-floor): its room, fixtures and people.
    #[arg(long)]
    pub scene: Option<insideout::env::Scene>,
    /// Episodes to record.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=10_000))]
    pub episodes: u64,
    /// Frames an episode (30 ms each; default the config's episode length).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub steps: Option<u32>,
    /// The eyes that drive the controller (ray_pf, pf, kf, detector, people, blind, nobody).
    #[arg(long)]
    pub eyes: Option<String>,
    /// A trained detector's directory (`insideout train`) for the pf, kf and detector eyes;
    /// default the circle fit (the ray filter reads the rays).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Recording config (.toml or .json; as the replay.json a recording writes): eyes,
    /// detector, topics, [safety]. Left-out parts keep the defaults.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Reset seed of the first episode (episode e is reset with seed + e).
    #[arg(long, default_value_t = 9000)]
    pub seed: u64,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mut cfg = match &args.config {
        Some(p) => RecordingConfig::from_file(p)?,
        None => RecordingConfig::default(),
    };
    if let Some(scene) = args.scene {
        scene.apply(&mut cfg.safety.paper.env)?;
    }
    if let Some(n) = args.steps {
        cfg.safety.paper.env.episode.max_steps = n;
    }
    if let Some(e) = &args.eyes {
        cfg.eyes = serde_json::from_value::<EyesKind>(json!(e)).map_err(|_| {
            anyhow::anyhow!(
                "--eyes: unknown eyes {e:?}; use ray_pf, pf, kf, detector, people, blind or nobody"
            )
        })?;
    }
    if let Some(m) = &args.model {
        cfg.detector = m.display().to_string();
    }
    let started = std::time::Instant::now();
    let done = recording::record(
        &cfg,
        &args.out,
        args.episodes as usize,
        args.seed,
        &mut |_, _| {},
    )?;
    let seconds = started.elapsed().as_secs_f64();
    let bytes: u64 = done.iter().map(|r| r.bytes).sum();
    let minutes: f64 = done.iter().map(|r| r.seconds).sum::<f64>() / 60.0;
    let mb_per_minute = bytes as f64 / 1e6 / minutes.max(1e-9);
    if args.json {
        let rows: Vec<_> = done.iter().map(|r| &r.summary).collect();
        let mut out = json!({
            "seconds": seconds,
            "seed": args.seed,
            "episodes": rows,
            "bytes": bytes,
            "episode_minutes": minutes,
            "mb_per_minute": mb_per_minute,
        });
        Provenance::of_this_process().stamp(&mut out);
        println!("{out}");
        return Ok(());
    }
    let rows: Vec<_> = done.iter().map(|r| r.summary.clone()).collect();
    print!("{}", recording::table(&rows));
    println!(
        "{} file(s) in {}: {:.2} MB for {:.2} min of episode ({:.2} MB/min), recorded in {:.1} s",
        done.len(),
        args.out.display(),
        bytes as f64 / 1e6,
        minutes,
        mb_per_minute,
        seconds
    );
    Ok(())
}
