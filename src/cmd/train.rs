//! `insideout train`: trains (or, for geometric kinds, configures) a detector on a dataset's
//! training split and saves it.

use std::path::PathBuf;
use std::time::Instant;

use insideout::learn::{
    CircleFitConfig, Classed, Dataset, Detector, DetectorKind, SplitConfig, TrainConfig, evaluate,
};

/// Arguments of `insideout train`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Dataset directory (from `insideout generate`).
    #[arg(long)]
    pub data: PathBuf,
    /// Output model directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Detector: residual (default, best), paper, hit-points, floor-hits, circle-fit, pushed-out;
    /// network kinds may end in -no-joints.
    #[arg(long, default_value = "residual")]
    pub kind: String,
    /// Epochs (default from TrainConfig).
    #[arg(long)]
    pub epochs: Option<usize>,
    /// Minibatch size.
    #[arg(long)]
    pub batch_size: Option<usize>,
    /// Initial learning rate.
    #[arg(long)]
    pub lr: Option<f64>,
    /// Parts each batch is split into, each on a thread of its own (default 1: the whole
    /// batch; 2 trains faster on two threads, to weights that differ from one part's in
    /// rounding).
    #[arg(long)]
    pub shards: Option<usize>,
    /// Hidden layer widths, comma-separated (e.g. 256,128,64).
    #[arg(long, value_delimiter = ',')]
    pub hidden: Option<Vec<usize>>,
    /// Training seed (weights, shuffling, noise).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let kind: DetectorKind = args.kind.parse()?;
    let mut cfg = TrainConfig::default();
    if let Some(e) = args.epochs {
        cfg.epochs = e;
    }
    if let Some(b) = args.batch_size {
        cfg.batch_size = b;
    }
    if let Some(lr) = args.lr {
        cfg.lr = lr;
    }
    if let Some(n) = args.shards {
        cfg.shards = n;
    }
    if let Some(h) = args.hidden {
        cfg.mlp.activations = (0..h.len())
            .map(|i| {
                if i + 1 == h.len() {
                    insideout::learn::Activation::Tanh
                } else {
                    insideout::learn::Activation::Relu
                }
            })
            .collect();
        cfg.mlp.hidden = h;
    }
    cfg.validate()?;
    let data = Dataset::load(&args.data)?;
    let s = data.split(&SplitConfig::default())?;
    drop(data);
    let start = Instant::now();
    let fit = CircleFitConfig::default();
    // The readings classed by the robot's own twin, as `insideout paper` does.
    let twin = insideout::paper::association::dataset_twin(&s.train)?;
    let (lt, lv) = (s.train.associate(&twin)?, s.val.associate(&twin)?);
    let (train, val) = (Classed::new(&s.train, &lt)?, Classed::new(&s.val, &lv)?);
    let det = Detector::train(kind, &fit, train, val, &cfg, args.seed)?;
    let secs = start.elapsed().as_secs_f64();
    det.save(&args.out)?;
    let val = evaluate(&det, val)?;
    if let Detector::Network(n) = &det {
        for e in &n.history {
            println!(
                "epoch {:3}  lr {:.5}  train loss {:.4}  val RMSE {:.4} m",
                e.epoch, e.lr, e.train_loss, e.val_rmse
            );
        }
        println!("{:.0} training samples/s", n.samples_per_second);
    }
    println!(
        "{kind}: trained in {secs:.1} s; validation RMSE {:.4} m on {} frames; saved to {}",
        val.overall.rmse,
        val.overall.frames,
        args.out.display()
    );
    Ok(())
}
