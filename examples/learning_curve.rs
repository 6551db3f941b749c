//! The paper's network against the amount of training data: RMSE on the held-out episodes for
//! 10 % … 100 % of the training episodes, and one larger run, for both readings of the paper's
//! input (48 distances + 6 joint angles; 48 3-D points + 6 joint angles). Says whether more data
//! would bring the paper's layout to the paper's 0.1196 m. Validation drives early stopping;
//! the test split is only scored. The readings are classed by the robot's own twin, as
//! `insideout paper` does; `ORACLE_LABELS=1` hands the networks the simulator's truth labels
//! instead (as `paper --oracle-labels`: the paper's own data association).
//!
//! `cargo run --release --example learning_curve -- [EPISODES] [LARGER_EPISODES] [SEED]`
//! (defaults 100, 300, 1: the paper run's data, then three times as much).

use std::time::Instant;

use insideout::data::{Dataset, SplitConfig};
use insideout::env::{EnvConfig, Label, Twin};
use insideout::learn::{
    CircleFitConfig, Classed, Detector, DetectorKind, Layout, TrainConfig, evaluate,
};
use insideout::paper::association::{dataset_twin, oracle_labels};

/// The classes the networks get for every reading of `data`: the twin's, or the truth's.
fn classes(
    data: &Dataset,
    twin: &Twin,
    oracle: bool,
) -> Result<Vec<Label>, Box<dyn std::error::Error>> {
    Ok(if oracle {
        oracle_labels(data)
    } else {
        data.associate(twin)?
    })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arg = |i: usize, d: u64| -> Result<u64, Box<dyn std::error::Error>> {
        Ok(std::env::args().nth(i).map_or(Ok(d), |s| s.parse())?)
    };
    let (episodes, larger, seed) = (arg(1, 100)? as usize, arg(2, 300)? as usize, arg(3, 1)?);
    let env = EnvConfig::default();
    let kinds = [
        ("54 values: 48 distances + 6 joints", DetectorKind::PAPER),
        (
            "3-D points: 48 points + 6 joints",
            DetectorKind::Network {
                layout: Layout::HitPoints,
                joints: true,
            },
        ),
    ];
    let fit = CircleFitConfig::default();
    let train_cfg = TrainConfig::default();
    // One simulation: the first `episodes` are split as the paper run splits them (so the
    // validation and test episodes are the paper's), the rest only add training episodes.
    let data = Dataset::generate(&env, larger.max(episodes), seed, 0, |_, _| {})?;
    let first = data.select(&data.episode_ids()[..episodes]);
    let s = first.split(&SplitConfig::default())?;
    let oracle = std::env::var("ORACLE_LABELS").is_ok();
    let twin = dataset_twin(&data)?;
    let (lv, lx) = (
        classes(&s.val, &twin, oracle)?,
        classes(&s.test, &twin, oracle)?,
    );
    let (val, test) = (Classed::new(&s.val, &lv)?, Classed::new(&s.test, &lx)?);
    let pool: Vec<u32> = s
        .train
        .episode_ids()
        .into_iter()
        .chain(episodes as u32..larger as u32)
        .collect();
    let n_paper = s.train.episode_ids().len();
    println!(
        "reading                              train episodes  train frames   RMSE (m)  seconds"
    );
    let sizes = [0.1, 0.2, 0.3, 0.5, 0.7, 1.0]
        .map(|f| ((n_paper as f64 * f).round() as usize).max(1))
        .into_iter()
        .chain((pool.len() > n_paper).then_some(pool.len()));
    for n in sizes {
        let train = data.select(&pool[..n]);
        let lt = classes(&train, &twin, oracle)?;
        for (name, kind) in kinds {
            let t = Instant::now();
            let classed = Classed::new(&train, &lt)?;
            let det = Detector::train(kind, &fit, classed, val, &train_cfg, seed + 1)?;
            let e = evaluate(&det, test)?;
            println!(
                "{name:<36} {n:>14} {:>13} {:>10.4} {:>8.0}",
                train.len(),
                e.overall.rmse,
                t.elapsed().as_secs_f64()
            );
        }
    }
    Ok(())
}
