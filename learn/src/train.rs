//! Training the network by hand (no `burn-train`): minibatch SGD with Nesterov momentum on the
//! RMSE loss, exponential learning-rate decay, Gaussian noise on inputs and targets, and the
//! epoch with the lowest validation RMSE kept.

mod heap;
mod nesterov;
pub mod plain;

use std::ops::Range;
use std::time::Instant;

use burn::module::Module;
use burn::optim::GradientsParams;
use burn::tensor::{Device, Tensor, TensorData};
use rand::rngs::{StdRng, Xoshiro256PlusPlus};
use rand::seq::SliceRandom;
use rand::{Rng, RngExt, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::LearnError;
use crate::features::{FeatureTable, Standardiser};
use crate::model::{Mlp, MlpConfig, rmse_loss, squared_error_sum};
pub use heap::retain_freed_memory;
use nesterov::Nesterov;
pub use plain::PlainMlp;

/// How to train. Defaults: the paper's optimiser and learning rate; epochs, batch size, decay
/// and noise levels are first choices, not yet tuned by a sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainConfig {
    /// The network's shape.
    pub mlp: MlpConfig,
    /// Passes over the training rows. Default 40.
    pub epochs: usize,
    /// Rows per SGD step. Default 128.
    pub batch_size: usize,
    /// Initial learning rate. Default 0.01 (the paper's).
    pub lr: f64,
    /// Learning-rate factor per epoch. Default 0.95.
    pub lr_decay: f64,
    /// Nesterov momentum (dampening 0, as in PyTorch). Default 0.9.
    pub momentum: f64,
    /// Gaussian noise added to standardised inputs (in standard deviations). Default 0.02.
    pub input_noise: f32,
    /// Gaussian noise added to targets (m). Default 0.005.
    pub target_noise: f32,
    /// Parts each batch is split into, each part's forward and backward pass on its own thread
    /// when the rayon pool has one, their gradients summed before the step. The trained
    /// weights depend on this number (it sets the order of the floating-point sums), never on
    /// the thread count. Default 1: burn's backward pass of the whole batch, so the figures
    /// trained before this option existed are kept bit for bit, and the training runs on one
    /// thread. Two shards on two threads train the PyTorch anchor's network at 167k–204k
    /// samples/s against 135k–157k for one (the README's training table); on one thread they
    /// cost 15 %.
    pub shards: usize,
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig {
            mlp: MlpConfig::default(),
            epochs: 40,
            batch_size: 128,
            lr: 0.01,
            lr_decay: 0.95,
            momentum: 0.9,
            input_noise: 0.02,
            target_noise: 0.005,
            shards: 1,
        }
    }
}

impl TrainConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), LearnError> {
        self.mlp.validate()?;
        if self.epochs == 0 || self.epochs > 100_000 {
            return Err(LearnError::config(
                "train.epochs",
                self.epochs,
                "must be in 1..=100000",
            ));
        }
        if self.batch_size == 0 || self.batch_size > 1 << 20 {
            return Err(LearnError::config(
                "train.batch_size",
                self.batch_size,
                "must be in 1..=1048576",
            ));
        }
        if !(self.lr.is_finite() && self.lr > 0.0 && self.lr <= 1.0) {
            return Err(LearnError::config("train.lr", self.lr, "must be in (0, 1]"));
        }
        if !(self.lr_decay.is_finite() && self.lr_decay > 0.0 && self.lr_decay <= 1.0) {
            return Err(LearnError::config(
                "train.lr_decay",
                self.lr_decay,
                "must be in (0, 1]",
            ));
        }
        if !(0.0..1.0).contains(&self.momentum) {
            return Err(LearnError::config(
                "train.momentum",
                self.momentum,
                "must be in [0, 1)",
            ));
        }
        if self.shards == 0 || self.shards > 1024 {
            return Err(LearnError::config(
                "train.shards",
                self.shards,
                "must be in 1..=1024",
            ));
        }
        for (f, v) in [
            ("train.input_noise", self.input_noise),
            ("train.target_noise", self.target_noise),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(LearnError::config(f, v, "must be non-negative"));
            }
        }
        Ok(())
    }
}

/// One epoch's record.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpochStats {
    /// Epoch, from 0.
    pub epoch: usize,
    /// Mean training loss (RMSE over both outputs, standardised units).
    pub train_loss: f32,
    /// Validation RMSE, 2-D Euclidean (m).
    pub val_rmse: f32,
    /// Learning rate used.
    pub lr: f64,
}

/// The outcome of [`train`]: the best epoch's network (on the inference device), the
/// statistics the inputs were standardised with, and the history.
#[derive(Debug)]
pub struct Trained {
    /// The network of the best validation epoch.
    pub model: Mlp,
    /// Input/target standardisation from the training rows.
    pub standardiser: Standardiser,
    /// Per-epoch statistics.
    pub history: Vec<EpochStats>,
    /// Training rows per second (forward, backward and update), over all epochs.
    pub samples_per_second: f64,
}

/// The device networks train on: burn's pure-Rust CPU backend, or CUDA with the `cuda` feature.
pub fn default_device() -> Device {
    #[cfg(feature = "cuda")]
    {
        Device::cuda(0)
    }
    #[cfg(not(feature = "cuda"))]
    {
        Device::flex()
    }
}

/// Trains a network on `train` rows, keeping the epoch with the lowest RMSE on `val` rows.
///
/// Each step gathers its rows (with their noise and dropout mask drawn from a generator seeded
/// by the seed, the epoch and the row's place in the epoch), runs burn's forward and backward
/// passes on the training device (the whole batch, or each of [`TrainConfig::shards`] parts on
/// a thread of its own), reads the loss back (a plain read on the CPU backend) and steps the
/// weights by Nesterov SGD. The same seed and config give the same weights whatever the thread
/// count.
///
/// With one shard the training runs on one thread of its own: burn's parallel products, the
/// only parallel work left then, cost more than they gain at these sizes (the anchor's job on
/// two threads: 131k–138k samples/s, on one 154k–160k). [`TrainConfig::shards`] is the way to
/// use more threads.
pub fn train(
    train: &FeatureTable,
    val: &FeatureTable,
    cfg: &TrainConfig,
    seed: u64,
) -> Result<Trained, LearnError> {
    if cfg.shards == 1
        && rayon::current_num_threads() > 1
        && let Ok(pool) = rayon::ThreadPoolBuilder::new().num_threads(1).build()
    {
        // Entered from a thread outside every pool, so that the caller only waits: a rayon
        // worker calling `install` would take up other work of its pool meanwhile, such as
        // more trainings, and run more of them at once than there are threads.
        return std::thread::scope(|s| {
            s.spawn(|| pool.install(|| train_here(train, val, cfg, seed)))
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
        });
    }
    train_here(train, val, cfg, seed)
}

/// [`train`] on the current rayon pool.
fn train_here(
    train: &FeatureTable,
    val: &FeatureTable,
    cfg: &TrainConfig,
    seed: u64,
) -> Result<Trained, LearnError> {
    cfg.validate()?;
    if train.is_empty() || val.is_empty() {
        return Err(LearnError::Training {
            reason: format!(
                "no frames with a human return to learn from ({} training, {} validation rows)",
                train.len(),
                val.len()
            ),
        });
    }
    let dim = train.dim;
    let st = Standardiser::fit(&train.x, &train.y, dim);
    let (mut xt, mut yt) = (train.x.clone(), train.y.clone());
    st.apply(&mut xt);
    st.apply_targets(&mut yt);
    let mut xv = val.x.clone();
    st.apply(&mut xv);

    let device = default_device().autodiff();
    let mut model = cfg.mlp.init_seeded(dim, &device, seed ^ 0x1A17_5EED);
    let mut optim = Nesterov::new(cfg.momentum);
    let mut rng = StdRng::seed_from_u64(seed ^ 0x5EED_7EA1);
    let mut order: Vec<usize> = (0..train.len()).collect();
    let mut best: Option<(f32, Mlp)> = None;
    let mut history = Vec::with_capacity(cfg.epochs);
    let noise = Noise {
        input: cfg.input_noise,
        target: cfg.target_noise / st.target_scale,
        drop: cfg.mlp.dropout as f32,
        width: model.last_hidden_width(),
    };
    let started = Instant::now();
    for epoch in 0..cfg.epochs {
        let lr = cfg.lr * cfg.lr_decay.powi(epoch as i32);
        order.shuffle(&mut rng);
        let epoch_seed = rng.next_u64();
        let (mut loss_sum, mut batches) = (0.0f64, 0usize);
        for (k, chunk) in order.chunks(cfg.batch_size).enumerate() {
            let tensors = |r: Range<usize>| {
                let first = k * cfg.batch_size + r.start;
                let batch = gather(&xt, &yt, dim, &chunk[r], &noise, epoch_seed, first);
                let b = batch.y.len() / 2;
                let x = Tensor::<2>::from_data(TensorData::new(batch.x, [b, dim]), &device);
                let y = Tensor::<2>::from_data(TensorData::new(batch.y, [b, 2]), &device);
                let keep = batch
                    .keep
                    .map(|m| Tensor::<2>::from_data(TensorData::new(m, [b, noise.width]), &device));
                (x, y, keep)
            };
            let ranges: Vec<_> = shard_ranges(chunk.len(), cfg.shards).collect();
            let (value, scale, grads) = if let [whole] = ranges.as_slice() {
                // One shard: burn's own backward pass of the RMSE.
                let (x, y, keep) = tensors(whole.clone());
                let loss = rmse_loss(model.forward_with_keep(x, keep), y);
                let value = loss.clone().into_scalar::<f32>();
                let grads = if value.is_finite() {
                    vec![GradientsParams::from_grads(loss.backward(), &model)]
                } else {
                    Vec::new()
                };
                // A scale of 1 is exact: the step is burn's Sgd on burn's gradient, bit for bit.
                (value, 1.0, grads)
            } else {
                // Each shard gathers its own rows and runs forward and backward on a fork of the
                // network: its parameters are fresh leaves of an autodiff graph of its own, so
                // the shards' graphs never merge (burn locks a graph for the whole of its
                // backward pass) and can run on separate threads. A fork keeps the parameter
                // ids, so the shards' gradients add up under them.
                let passes: Vec<(f32, GradientsParams)> = ranges
                    .into_par_iter()
                    .map(|r| {
                        let (x, y, keep) = tensors(r);
                        let replica = model.clone().fork(&device);
                        let sq = squared_error_sum(replica.forward_with_keep(x, keep), y);
                        let s = sq.clone().into_scalar::<f32>();
                        (s, GradientsParams::from_grads(sq.backward(), &replica))
                    })
                    .collect();
                // The batch's RMSE, L = sqrt(S / n + 1e-8) over its n = 2 rows values, from
                // the shards' sums of squares S_k; its gradient is the shards' dS_k summed,
                // times 1 / (2 L n), which the optimizer applies.
                let n = 2.0 * chunk.len() as f64;
                let rmse = (passes.iter().map(|(s, _)| *s as f64).sum::<f64>() / n + 1e-8).sqrt();
                let grads = passes.into_iter().map(|(_, g)| g).collect();
                (rmse as f32, (0.5 / (rmse * n)) as f32, grads)
            };
            if !value.is_finite() {
                return Err(LearnError::Training {
                    reason: format!(
                        "loss became {value} in epoch {epoch}; lower the learning rate"
                    ),
                });
            }
            model = optim.step(lr, scale, model, grads);
            loss_sum += value as f64;
            batches += 1;
        }
        let inference = model.valid();
        let val_rmse = rmse_metres(&PlainMlp::from_mlp(&inference), &xv, val, &st);
        history.push(EpochStats {
            epoch,
            train_loss: (loss_sum / batches as f64) as f32,
            val_rmse,
            lr,
        });
        if best.as_ref().is_none_or(|(b, _)| val_rmse < *b) {
            best = Some((val_rmse, inference));
        }
    }
    let seconds = started.elapsed().as_secs_f64();
    let (_, model) = best.ok_or_else(|| LearnError::Training {
        reason: "no epoch ran".into(),
    })?;
    Ok(Trained {
        model,
        standardiser: st,
        history,
        samples_per_second: (train.len() * cfg.epochs) as f64 / seconds.max(1e-9),
    })
}

/// What a step adds to its rows: Gaussian noise on the standardised inputs and targets (in
/// their standard deviations) and the dropout mask over the last hidden layer.
struct Noise {
    input: f32,
    target: f32,
    drop: f32,
    width: usize,
}

/// `rows` split into at most `shards` consecutive ranges whose lengths differ by at most one
/// (the longer first).
fn shard_ranges(rows: usize, shards: usize) -> impl Iterator<Item = Range<usize>> {
    let n = shards.clamp(1, rows.max(1));
    let (base, extra) = (rows / n, rows % n);
    (0..n).map(move |i| {
        let start = i * base + i.min(extra);
        start..start + base + usize::from(i < extra)
    })
}

/// One shard's rows, ready to become tensors.
struct Batch {
    x: Vec<f32>,
    y: Vec<f32>,
    /// Per row and unit of the last hidden layer: 0 or 1 / (1 - p). `None` without dropout.
    keep: Option<Vec<f32>>,
}

/// Rows per parallel task when gathering a batch.
const GATHER_ROWS: usize = 32;

/// How many rows ahead [`gather`] prefetches.
const PREFETCH_AHEAD: usize = 4;

/// Hints the CPU to load `row` into its caches (a no-op off x86-64).
#[inline(always)]
fn prefetch(row: &[f32]) {
    #[cfg(target_arch = "x86_64")]
    for line in row.chunks(16) {
        // SAFETY: prefetching is only a hint and cannot fault; the pointer is in bounds.
        unsafe {
            std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(
                line.as_ptr().cast(),
            )
        };
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = row;
}

/// Copies the rows `chunk` of the standardised table into a batch, adding the noise and drawing
/// the dropout mask. Row `first + r` of the epoch draws from its own generator, seeded from
/// `epoch_seed` and that position, so rows can be filled on any number of threads.
fn gather(
    xt: &[f32],
    yt: &[f32],
    dim: usize,
    chunk: &[usize],
    noise: &Noise,
    epoch_seed: u64,
    first: usize,
) -> Batch {
    let b = chunk.len();
    let mut x = vec![0.0f32; b * dim];
    let mut y = vec![0.0f32; b * 2];
    let width = noise.width;
    let mut keep = (noise.drop > 0.0).then(|| vec![0.0f32; b * width]);
    let kept = 1.0 / (1.0 - noise.drop);
    let fill = |r0: usize, xs: &mut [f32], ys: &mut [f32], ks: Option<&mut [f32]>| {
        let rows = ys.len() / 2;
        let mut ks = ks;
        for r in 0..rows {
            // The rows are scattered over the whole table, so each copy waits on memory: ask
            // for a row a few places ahead while this one is copied.
            if let Some(&ahead) = chunk.get(r0 + r + PREFETCH_AHEAD) {
                prefetch(&xt[ahead * dim..(ahead + 1) * dim]);
            }
            let i = chunk[r0 + r];
            let xr = &mut xs[r * dim..(r + 1) * dim];
            let yr = &mut ys[r * 2..r * 2 + 2];
            xr.copy_from_slice(&xt[i * dim..(i + 1) * dim]);
            yr.copy_from_slice(&yt[i * 2..i * 2 + 2]);
            let needs_rng = noise.input > 0.0 || noise.target > 0.0 || ks.is_some();
            if !needs_rng {
                continue;
            }
            let pos = (first + r0 + r) as u64;
            let mut g = Xoshiro256PlusPlus::seed_from_u64(
                epoch_seed ^ pos.wrapping_mul(0x9E37_79B9_7F4A_7C15),
            );
            if noise.input > 0.0 {
                for v in xr.iter_mut() {
                    let n: f32 = StandardNormal.sample(&mut g);
                    *v += noise.input * n;
                }
            }
            if noise.target > 0.0 {
                for v in yr.iter_mut() {
                    let n: f32 = StandardNormal.sample(&mut g);
                    *v += noise.target * n;
                }
            }
            if let Some(ks) = ks.as_deref_mut() {
                for k in &mut ks[r * width..(r + 1) * width] {
                    *k = if g.random::<f32>() < noise.drop {
                        0.0
                    } else {
                        kept
                    };
                }
            }
        }
    };
    match keep.as_mut() {
        Some(k) => x
            .par_chunks_mut(GATHER_ROWS * dim)
            .zip(y.par_chunks_mut(GATHER_ROWS * 2))
            .zip(k.par_chunks_mut(GATHER_ROWS * width))
            .enumerate()
            .for_each(|(c, ((xs, ys), ks))| fill(c * GATHER_ROWS, xs, ys, Some(ks))),
        None => x
            .par_chunks_mut(GATHER_ROWS * dim)
            .zip(y.par_chunks_mut(GATHER_ROWS * 2))
            .enumerate()
            .for_each(|(c, (xs, ys))| fill(c * GATHER_ROWS, xs, ys, None)),
    }
    Batch { x, y, keep }
}

/// Runs `model` on standardised rows `x` (`dim` values each) and returns the outputs in metres
/// (targets, before the base is added), through the plain-f32 copy of the network
/// ([`PlainMlp`]; build one with [`PlainMlp::from_mlp`] and call [`infer_plain`] when running
/// the same network many times).
pub fn infer(model: &Mlp, x: &[f32], dim: usize, st: &Standardiser) -> Vec<[f32; 2]> {
    let plain = PlainMlp::from_mlp(model);
    assert_eq!(plain.inputs(), dim, "row length");
    infer_plain(&plain, x, st)
}

/// [`infer`] on an already extracted network.
pub fn infer_plain(plain: &PlainMlp, x: &[f32], st: &Standardiser) -> Vec<[f32; 2]> {
    plain
        .forward_rows(x)
        .into_iter()
        .map(|p| st.unapply_target(p))
        .collect()
}

/// 2-D RMSE (m) of the model on standardised rows against the table's targets.
fn rmse_metres(model: &PlainMlp, x: &[f32], table: &FeatureTable, st: &Standardiser) -> f32 {
    let pred = infer_plain(model, x, st);
    let sq: f64 = pred
        .iter()
        .zip(table.y.chunks_exact(2))
        .map(|(p, t)| ((p[0] - t[0]).powi(2) + (p[1] - t[1]).powi(2)) as f64)
        .sum();
    (sq / pred.len().max(1) as f64).sqrt() as f32
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Activation;

    /// `rows` rows of `dim` inputs whose two targets depend on the first inputs.
    fn table(rows: usize, dim: usize, seed: u64) -> FeatureTable {
        let mut g = StdRng::seed_from_u64(seed);
        let x: Vec<f32> = (0..rows * dim)
            .map(|_| StandardNormal.sample(&mut g))
            .collect();
        let y = (0..rows)
            .flat_map(|r| {
                let v = &x[r * dim..];
                [v[0] + 0.5 * v[1].tanh(), v[2] * v[3]]
            })
            .collect();
        FeatureTable {
            x,
            y,
            base: vec![[0.0; 2]; rows],
            frame: (0..rows).collect(),
            dim,
        }
    }

    /// `epochs` epochs of batch `batch_size` in `shards` on a ReLU-then-tanh network of
    /// `hidden` widths, the other settings the defaults.
    fn relu_tanh(
        hidden: [usize; 2],
        dropout: f64,
        epochs: usize,
        batch_size: usize,
        shards: usize,
    ) -> TrainConfig {
        TrainConfig {
            mlp: MlpConfig {
                hidden: hidden.to_vec(),
                activations: vec![Activation::Relu, Activation::Tanh],
                dropout,
            },
            epochs,
            batch_size,
            shards,
            ..TrainConfig::default()
        }
    }

    /// Every weight and bias, as bits.
    fn weights(t: &Trained) -> Vec<u32> {
        let mut w = Vec::new();
        for (l, _) in t.model.layers() {
            let mut take = |d: burn::tensor::TensorData| {
                w.extend(d.try_to_vec::<f32>().unwrap().into_iter().map(f32::to_bits))
            };
            take(l.weight.val().into_data());
            if let Some(b) = &l.bias {
                take(b.val().into_data());
            }
        }
        w
    }

    /// Same seed, same weights and history, on one thread or two, whole batches (large enough
    /// that burn splits the first products across threads) or two shards (then on a thread
    /// each); another seed differs.
    #[test]
    fn the_same_seed_gives_the_same_weights_whatever_the_thread_count() {
        let (t, v) = (table(700, 150, 1), table(100, 150, 2));
        for shards in [1, 2] {
            let cfg = relu_tanh([256, 128], 0.1, 2, 256, shards);
            let run = |threads: usize, seed: u64| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap()
                    .install(|| train(&t, &v, &cfg, seed).unwrap())
            };
            let (a, b, c) = (run(1, 5), run(2, 5), run(2, 6));
            assert_eq!(weights(&a), weights(&b), "{shards} shards");
            assert_eq!(a.history, b.history, "{shards} shards");
            assert_ne!(weights(&a), weights(&c), "{shards} shards");
        }
    }

    /// A batch split into shards has the whole batch's loss and gradient: one and three shards
    /// (one shard of 86 rows, two of 85) give the same losses and weights to rounding, not to
    /// the bit (the sums run in another order). A wrong share of the loss (say each shard's
    /// own RMSE) would move the first step's weights by a third of its size.
    #[test]
    fn shards_give_the_whole_batchs_step_up_to_rounding() {
        let (t, v) = (table(512, 12, 7), table(64, 12, 8));
        let cfg = |shards| relu_tanh([24, 16], 0.1, 2, 256, shards);
        let (one, three) = (
            train(&t, &v, &cfg(1), 3).unwrap(),
            train(&t, &v, &cfg(3), 3).unwrap(),
        );
        let (a, b) = (weights(&one), weights(&three));
        assert_ne!(a, b, "three shards sum in another order");
        let worst = a
            .iter()
            .zip(&b)
            .map(|(&x, &y)| (f32::from_bits(x) - f32::from_bits(y)).abs())
            .fold(0.0f32, f32::max);
        assert!(worst < 1e-5, "weights differ by {worst:e}");
        for (x, y) in one.history.iter().zip(&three.history) {
            assert!((x.train_loss - y.train_loss).abs() < 1e-5 * x.train_loss);
        }
        let bad = TrainConfig {
            shards: 0,
            ..TrainConfig::default()
        };
        assert!(
            bad.validate()
                .unwrap_err()
                .to_string()
                .contains("train.shards")
        );
    }

    /// Without noise and dropout nothing is drawn per row, and training still learns.
    #[test]
    fn training_without_noise_or_dropout_learns() {
        let (t, v) = (table(2000, 8, 3), table(300, 8, 4));
        let cfg = TrainConfig {
            input_noise: 0.0,
            target_noise: 0.0,
            ..relu_tanh([32, 16], 0.0, 30, 32, 1)
        };
        let h = train(&t, &v, &cfg, 1).unwrap().history;
        let (first, last) = (
            h[0].val_rmse,
            h.iter().map(|e| e.val_rmse).fold(f32::MAX, f32::min),
        );
        assert!(last < 0.7 * first, "validation RMSE {first} -> {last}");
    }
}
