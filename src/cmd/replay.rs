//! `insideout replay`: the robot's side of the loop (watchdog, association, detector,
//! tracker, SSM controller) run again on an MCAP log, with the live run's report, scored where
//! the log holds the truth, and compared with the live run's decisions where it holds them.

use std::path::PathBuf;

use insideout::provenance::Provenance;
use insideout::recording::{self, RecordingConfig};
use serde_json::json;

/// Arguments of `insideout replay`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The MCAP files.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// The recording config (a recording's replay.json, or one written for a robot's own
    /// log); default the file's own metadata.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Pose the readings from the joint states with the robot's model even where the file
    /// holds the live run's poses (a ROS 2 bag of a real cell has only the joint states).
    #[arg(long)]
    pub kinematics: bool,
    /// Fail unless every frame with a recorded decision replays identical to it (the round
    /// trip CI runs).
    #[arg(long)]
    pub check: bool,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let cfg = match &args.config {
        Some(p) => Some(RecordingConfig::from_file(p)?),
        None => None,
    };
    let mut rows = Vec::new();
    for f in &args.files {
        let log = recording::read(f, cfg.clone(), args.kinematics)?;
        rows.push(recording::replay(&log, f)?);
    }
    let check = || -> anyhow::Result<()> {
        for r in &rows {
            let c = &r.live;
            if args.check && (c.recorded == 0 || c.identical != c.recorded) {
                anyhow::bail!(
                    "--check: {} replays {}/{} recorded decisions identical{}",
                    r.summary.file,
                    c.identical,
                    c.recorded,
                    c.first_difference.map_or(String::new(), |t| format!(
                        " (first difference at {t:.3} s)"
                    ))
                );
            }
        }
        Ok(())
    };
    if args.json {
        let mut out = json!({ "replays": rows });
        Provenance::of_this_process().stamp(&mut out);
        println!("{out}");
        return check();
    }
    let summaries: Vec<_> = rows.iter().map(|r| r.summary.clone()).collect();
    print!("{}", recording::table(&summaries));
    for r in &rows {
        let c = &r.live;
        let versus = if c.recorded == 0 {
            "no live decisions recorded".to_string()
        } else {
            format!(
                "{}/{} recorded frames identical to the live run{} (largest position difference {:.3e} m)",
                c.identical,
                c.recorded,
                c.first_difference
                    .map_or(String::new(), |t| format!(", first difference at {t:.3} s")),
                c.max_position_difference
            )
        };
        println!(
            "{}: poses {}, {versus}; {:.0} frames/s",
            r.summary.file, r.poses, r.frames_per_second
        );
    }
    check()
}
