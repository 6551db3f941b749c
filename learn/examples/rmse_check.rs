//! Accuracy check for changes to the training loop or the backend: trains the default detector
//! ([`DetectorKind::BEST`], default [`TrainConfig`]) on a fixed dataset once per seed (default
//! 7) and prints its best validation RMSE, its test RMSE, the training rows/s and a checksum of
//! its predictions, then the mean and median over the seeds.
//!
//! `cargo run --release -p insideout-learn --example rmse_check -- DATASET_DIR [SEED,SEED,..]`
//!
//! The first run generates the dataset (`Dataset::generate(&EnvConfig::default(), 20, 1, 0, ..)`)
//! and saves it to DATASET_DIR, so that later runs train on the same frames even if the
//! simulator changes in between.
//!
//! The readings are classed by the robot's own [`Twin`] (default cell map), as in the
//! pipeline.

use std::time::Instant;

use insideout_env::{EnvConfig, Twin, TwinConfig};
use insideout_learn::prelude::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args()
        .nth(1)
        .ok_or("usage: rmse_check DATASET_DIR")?;
    let data = match Dataset::load(&dir) {
        Ok(d) => d,
        Err(_) => {
            let d = Dataset::generate(&EnvConfig::default(), 20, 1, 0, |_, _| {})?;
            d.save(&dir)?;
            eprintln!("generated {} frames into {dir}", d.len());
            d
        }
    };
    let seeds: Vec<u64> = std::env::args()
        .nth(2)
        .map(|a| a.split(',').filter_map(|v| v.parse().ok()).collect())
        .unwrap_or_else(|| vec![7]);
    let s = data.split(&SplitConfig::default())?;
    let env = &data.meta.env;
    let twin = Twin::of_env(env, &TwinConfig::default())?;
    let (lt, lv, lx) = (
        s.train.associate(&twin)?,
        s.val.associate(&twin)?,
        s.test.associate(&twin)?,
    );
    let (train, val, test_set) = (
        Classed::new(&s.train, &lt)?,
        Classed::new(&s.val, &lv)?,
        Classed::new(&s.test, &lx)?,
    );
    let fit = CircleFitConfig::default();
    let (mut vals, mut tests) = (Vec::new(), Vec::new());
    for &seed in &seeds {
        let started = Instant::now();
        let det = Detector::train(
            DetectorKind::BEST,
            &fit,
            train,
            val,
            &TrainConfig::default(),
            seed,
        )?;
        let wall = started.elapsed().as_secs_f64();
        let Detector::Network(n) = &det else {
            return Err("not a network".into());
        };
        let best_val = n
            .history
            .iter()
            .map(|h| h.val_rmse)
            .fold(f32::INFINITY, f32::min);
        let test = evaluate(&det, test_set)?.overall;
        let mut sum = 0.0f64;
        for p in det.predict_dataset(test_set)?.into_iter().flatten() {
            sum += (p[0] as f64) * 1.0 + (p[1] as f64) * 2.0;
        }
        println!(
            "seed {seed}: val_rmse {best_val:.5} m, test_rmse {:.5} m on {} frames, {:.0} samples/s, \
             train {wall:.1} s, prediction checksum {sum:.6}",
            test.rmse, test.frames, n.samples_per_second
        );
        vals.push(best_val as f64);
        tests.push(test.rmse as f64);
    }
    let stats = |v: &mut Vec<f64>| {
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        v.sort_by(f64::total_cmp);
        (mean, v[v.len() / 2])
    };
    let ((vm, vmed), (tm, tmed)) = (stats(&mut vals), stats(&mut tests));
    println!(
        "over {} seeds: val_rmse mean {vm:.5} median {vmed:.5}, test_rmse mean {tm:.5} median {tmed:.5}",
        seeds.len()
    );
    Ok(())
}
