//! Training and inference speed of the burn MLP on the PyTorch anchor's job
//! (`shared/anchors/python/mlp_bench.py`): 100,000 random rows of 150 standard-normal inputs
//! and 2 targets, the anchor's network 150 → 256 (ReLU) → 128 (tanh) → 64 (ReLU) → dropout 0.1
//! → 2, RMSE loss, Nesterov SGD (lr 0.01, momentum 0.9), batch 256, shuffled every epoch.
//!
//! `cargo run --release -p insideout-learn --example mlp_bench -- [--threads 1,2] [--epochs 3]
//! [--batch 256] [--shards 2] [--noise] [--no-infer] [--default-heap]`
//!
//! Training goes through [`insideout_learn::train::train`], the loop the detector uses (with a
//! 1,000-row validation set, scored once per epoch, and the inputs' Gaussian noise off unless
//! `--noise` is given: the anchor adds none). Each thread count runs in its own rayon pool.
//! Inference times the plain-f32 path the detector uses ([`PlainMlp`], `"path":"plain"`) and
//! burn's forward on the CPU device (`"path":"burn"`) at batch 1 and 1024 on the trained
//! network. Prints one JSON line per figure.

use std::time::Instant;

use burn::tensor::{Tensor, TensorData};
use insideout_learn::features::{FeatureTable, Standardiser};
use insideout_learn::model::{Activation, MlpConfig};
use insideout_learn::train::{
    PlainMlp, TrainConfig, default_device, infer_plain, retain_freed_memory, train,
};
use rand::{RngExt, SeedableRng, rngs::StdRng};
use rand_distr::StandardNormal;

const ROWS: usize = 100_000;
const DIM: usize = 150;

fn table(rows: usize, seed: u64) -> FeatureTable {
    let mut rng = StdRng::seed_from_u64(seed);
    let x: Vec<f32> = (0..rows * DIM)
        .map(|_| rng.sample(StandardNormal))
        .collect();
    let y: Vec<f32> = (0..rows * 2).map(|_| rng.sample(StandardNormal)).collect();
    FeatureTable {
        x,
        y,
        base: vec![[0.0; 2]; rows],
        frame: (0..rows).collect(),
        dim: DIM,
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn loadavg() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "null".into())
}

fn arg<T: std::str::FromStr>(args: &[String], name: &str, default: T) -> T {
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    // As the insideout binary does; `--default-heap` keeps glibc's defaults, to measure it.
    if !args.iter().any(|a| a == "--default-heap") {
        retain_freed_memory();
    }
    let threads: Vec<usize> = args
        .iter()
        .position(|a| a == "--threads")
        .and_then(|i| args.get(i + 1))
        .map(|s| s.split(',').filter_map(|t| t.parse().ok()).collect())
        .unwrap_or_else(|| vec![2, 1]);
    let epochs: usize = arg(&args, "--epochs", 3);
    let batch: usize = arg(&args, "--batch", 256);
    let shards: usize = arg(&args, "--shards", TrainConfig::default().shards);
    let noise = args.iter().any(|a| a == "--noise");
    let no_infer = args.iter().any(|a| a == "--no-infer");
    let train_t = table(ROWS, 0);
    let val_t = table(1000, 1);
    let cfg = TrainConfig {
        mlp: MlpConfig {
            hidden: vec![256, 128, 64],
            activations: vec![Activation::Relu, Activation::Tanh, Activation::Relu],
            dropout: 0.1,
        },
        epochs,
        batch_size: batch,
        lr: 0.01,
        lr_decay: 1.0,
        momentum: 0.9,
        input_noise: if noise { 0.02 } else { 0.0 },
        target_noise: if noise { 0.005 } else { 0.0 },
        shards,
    };
    for &t in &threads {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .expect("thread pool");
        pool.install(|| {
            let started = Instant::now();
            let trained = train(&train_t, &val_t, &cfg, 0).expect("train");
            let wall = started.elapsed().as_secs_f64();
            println!(
                "{{\"kind\":\"rust_train\",\"threads\":{t},\"batch\":{batch},\"shards\":{shards},\"epochs\":{epochs},\
                 \"noise\":{noise},\"samples_per_s\":{:.0},\"wall_s\":{wall:.3},\
                 \"final_train_loss\":{:.4},\"loadavg\":{}}}",
                trained.samples_per_second,
                trained.history.last().map_or(f32::NAN, |h| h.train_loss),
                loadavg()
            );
            if no_infer {
                return;
            }
            let st: &Standardiser = &trained.standardiser;
            let plain = PlainMlp::from_mlp(&trained.model);
            let device = default_device();
            for (bs, runs) in [(1usize, 5000usize), (1024, 300)] {
                let x = &train_t.x[..bs * DIM];
                let plain_run = || {
                    std::hint::black_box(infer_plain(&plain, x, st));
                };
                let burn_run = || {
                    let t = Tensor::<2>::from_data(TensorData::new(x.to_vec(), [bs, DIM]), &device);
                    std::hint::black_box(trained.model.forward(t).into_data());
                };
                for (path, f) in [
                    ("plain", &plain_run as &dyn Fn()),
                    ("burn", &burn_run as &dyn Fn()),
                ] {
                    for _ in 0..50.min(runs) {
                        f();
                    }
                    let lat: Vec<f64> = (0..runs)
                        .map(|_| {
                            let s = Instant::now();
                            f();
                            s.elapsed().as_secs_f64()
                        })
                        .collect();
                    println!(
                        "{{\"kind\":\"rust_infer\",\"path\":\"{path}\",\"threads\":{t},\
                         \"batch\":{bs},\"runs\":{runs},\"median_us\":{:.2},\"loadavg\":{}}}",
                        median(lat) * 1e6,
                        loadavg()
                    );
                }
            }
        });
    }
}
