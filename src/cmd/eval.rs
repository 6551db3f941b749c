//! `insideout eval`: RMSE of a saved detector on a dataset's test split, overall and by the
//! number of human returns.

use std::path::PathBuf;

use insideout::learn::eval::POOLED_RETURNS;
use insideout::learn::{
    CircleFitConfig, Classed, Dataset, Detector, DetectorKind, Evaluation, SplitConfig,
    TrainConfig, evaluate, mean_baseline,
};

/// Arguments of `insideout eval`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Dataset directory (from `insideout generate`); its test split is scored.
    #[arg(long)]
    pub data: PathBuf,
    /// Model directory (from `insideout train`).
    #[arg(long)]
    pub model: PathBuf,
    /// Also score the geometric baselines and the predict-the-mean floor.
    #[arg(long)]
    pub baselines: bool,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let det = Detector::load(&args.model)?;
    let data = Dataset::load(&args.data)?;
    let s = data.split(&SplitConfig::default())?;
    drop(data);
    // The readings classed by the robot's own twin, as `insideout paper` does.
    let twin = insideout::paper::association::dataset_twin(&s.test)?;
    let lx = s.test.associate(&twin)?;
    let test = Classed::new(&s.test, &lx)?;
    let mut rows = vec![evaluate(&det, test)?];
    if args.baselines {
        let (lt, lv) = (s.train.associate(&twin)?, s.val.associate(&twin)?);
        let (train, val) = (Classed::new(&s.train, &lt)?, Classed::new(&s.val, &lv)?);
        for kind in [DetectorKind::CircleFit, DetectorKind::PushedOut] {
            let fit = CircleFitConfig::default();
            let g = Detector::train(kind, &fit, train, val, &TrainConfig::default(), 0)?;
            rows.push(evaluate(&g, test)?);
        }
        rows.push(mean_baseline(&s.train, &s.test)?);
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(());
    }
    print_table(&rows);
    Ok(())
}

fn print_table(rows: &[Evaluation]) {
    let first = &rows[0];
    println!(
        "test split: {} frames, {} with a human return ({:.1}%)",
        first.frames,
        first.overall.frames,
        100.0 * first.coverage()
    );
    let mut head = format!("{:<22} {:>10}", "detector", "RMSE (m)");
    for k in 1..=POOLED_RETURNS {
        let label = if k == POOLED_RETURNS {
            format!("k>={k}")
        } else {
            format!("k={k}")
        };
        head.push_str(&format!(" {label:>8}"));
    }
    println!("{head}");
    for r in rows {
        let mut line = format!("{:<22} {:>10.4}", r.detector, r.overall.rmse);
        for b in &r.by_returns {
            line.push_str(&format!(" {:>8.4}", b.rmse));
        }
        println!("{line}");
    }
    let mut counts = format!("{:<22} {:>10}", "frames", first.overall.frames);
    for b in &first.by_returns {
        counts.push_str(&format!(" {:>8}", b.frames));
    }
    println!("{counts}");
}
