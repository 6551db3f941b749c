//! Sweeps the circle fit's prior weight on a dataset's validation split (how the default is
//! chosen: the test split stays held out for the final table):
//! `cargo run --release -p insideout-learn --example fit_sweep -- DATASET_DIR`.
//!
//! The fit sees the readings as the pipeline's detectors do, classed by the robot's own
//! [`Twin`] (default cell map); it is scored on the frames where the person truly gave a
//! return and the twin classed at least one reading as the person.

use insideout_env::{Twin, TwinConfig};
use insideout_learn::circle_fit::{CircleFitConfig, fit_circle, floor_hits, pushed_out};
use insideout_learn::{Classed, Dataset, SplitConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args()
        .nth(1)
        .ok_or("usage: fit_sweep DATASET_DIR")?;
    let data = Dataset::load(dir)?;
    let val = data.split(&SplitConfig::default())?.val;
    let env = &val.meta.env;
    let twin = Twin::of_env(env, &TwinConfig::default())?;
    let labels = val.associate(&twin)?;
    let classed = Classed::new(&val, &labels)?;
    let base = CircleFitConfig::default();
    for w in [0.0, 0.01, 0.1, 0.3, 1.0, 3.0, 10.0] {
        let cfg = CircleFitConfig {
            prior_weight: w,
            ..base
        };
        let (mut sq, mut n) = (0.0f64, 0usize);
        let mut hits = Vec::new();
        for i in 0..val.len() {
            if val.human_returns[i] == 0 {
                continue;
            }
            floor_hits(&val.observation(i), classed.frame(i), &cfg, &mut hits);
            let Some(s) = pushed_out(&hits) else { continue };
            let c = fit_circle(&hits, s, &cfg);
            let t = val.truth(i);
            sq += ((c[0] - t[0]).powi(2) + (c[1] - t[1]).powi(2)) as f64;
            n += 1;
        }
        println!(
            "prior_weight {w:5}: RMSE {:.4} m on {n} frames",
            (sq / n as f64).sqrt()
        );
    }
    Ok(())
}
