//! Detector inference speed, the same jobs as the criterion bench `benches/detector.rs` at the
//! workspace root but runnable from this crate alone: `Detector::predict` at batch 1 (default
//! residual network and the circle fit it corrects; features, circle fit and network all
//! included) and `Detector::predict_dataset` on 1024 frames with returns. The readings are
//! classed by the robot's own [`Twin`] (default cell map), as in the pipeline; "with returns"
//! means frames where it classes at least one reading as the person.
//!
//! `cargo run --release -p insideout-learn --example detector_bench`

use std::time::Instant;

use insideout_env::{EnvConfig, Twin, TwinConfig};
use insideout_learn::prelude::*;

fn median_us(runs: usize, mut f: impl FnMut()) -> f64 {
    for _ in 0..runs / 10 {
        f();
    }
    let mut v: Vec<f64> = (0..runs)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_secs_f64() * 1e6
        })
        .collect();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    insideout_learn::train::retain_freed_memory();
    let mut cfg = EnvConfig::default();
    cfg.episode.max_steps = 400;
    let data = Dataset::generate(&cfg, 6, 0, 0, |_, _| {})?;
    let s = data.split(&SplitConfig::default())?;
    let one_epoch = TrainConfig {
        epochs: 1,
        ..TrainConfig::default()
    };
    let fit = CircleFitConfig::default();
    let twin = Twin::of_env(&cfg, &TwinConfig::default())?;
    let (lt, lv) = (s.train.associate(&twin)?, s.val.associate(&twin)?);
    let (train, val) = (Classed::new(&s.train, &lt)?, Classed::new(&s.val, &lv)?);
    let det = Detector::train(DetectorKind::BEST, &fit, train, val, &one_epoch, 0)?;
    let circle = Detector::train(DetectorKind::CircleFit, &fit, train, val, &one_epoch, 0)?;
    let frames: Vec<usize> = (0..s.train.len())
        .filter(|&i| train.sees_person(i))
        .collect();
    let obs: Vec<_> = frames
        .iter()
        .take(64)
        .map(|&i| (s.train.observation(i), train.frame(i)))
        .collect();
    let mut k = 0;
    let residual = median_us(20_000, || {
        let (o, l) = &obs[k % obs.len()];
        std::hint::black_box(det.predict(o, l));
        k += 1;
    });
    let circle_us = median_us(20_000, || {
        let (o, l) = &obs[k % obs.len()];
        std::hint::black_box(circle.predict(o, l));
        k += 1;
    });
    // Whole episodes until 1024 frames with a return classed as the person.
    let mut n = 0;
    let mut take = Vec::new();
    for e in s.train.episode_ids() {
        take.push(e);
        n += (0..s.train.len())
            .filter(|&i| s.train.episodes[i] == e && train.sees_person(i))
            .count();
        if n >= 1024 {
            break;
        }
    }
    let batch = s.train.select(&take);
    let lb = batch.associate(&twin)?;
    let batch = Classed::new(&batch, &lb)?;
    debug_assert_eq!(
        (0..batch.data().len())
            .filter(|&i| batch.sees_person(i))
            .count(),
        n
    );
    let batch_us = median_us(200, || {
        std::hint::black_box(det.predict_dataset(batch).expect("predict"));
    });
    println!(
        "{{\"kind\":\"detector_infer\",\"predict_batch1_residual_us\":{residual:.2},\
         \"predict_batch1_circle_fit_us\":{circle_us:.2},\"predict_dataset_frames\":{n},\
         \"predict_dataset_us\":{batch_us:.1},\"predict_dataset_us_per_frame\":{:.3},\
         \"threads\":{}}}",
        batch_us / n as f64,
        rayon::current_num_threads()
    );
    Ok(())
}
