//! # insideout-learn
//!
//! From the env's sensor readings, classed by the robot's own association
//! ([`insideout_env::Twin`]), to the person's floor position. The crate holds the
//! feature layouts (the paper's 54 values, world or floor hit
//! points, and hit points relative to a circle fit), geometric detectors (pushed-out mean,
//! known-radius circle fit), the paper's burn network trained by hand with Nesterov SGD, the
//! [`Detector`] that wraps them all behind `predict(&Observation, &[Label])`, and the
//! evaluation.
//!
//! The key choice: the default detector is not the paper's. The simulator knows every sensor's
//! pose, so each human return is a world point on the person's surface; a circle of the known
//! body radius through those points is already a strong estimate, and a small network only
//! corrects its residual ([`DetectorKind::BEST`]). The paper's network, which has to learn the
//! arm's forward kinematics from joint angles, is [`DetectorKind::PAPER`].
//!
//! It trains on `insideout-data`'s [`Dataset`]s. Layout:
//! `features.rs` (layouts, standardisation), `circle_fit.rs` (geometric detectors),
//! `model.rs` (the MLP), `train.rs` (the training loop), `detector.rs`, `eval.rs`.
//!
//! ```no_run
//! use insideout_learn::prelude::*;
//! use insideout_env::{Twin, TwinConfig};
//! let env = insideout_env::EnvConfig::default();
//! let data = Dataset::generate(&env, 20, 1, 0, |_, _| {})?;
//! let s = data.split(&SplitConfig::default())?;
//! // The robot's own association: its arm, its cell map, its sensors' noise model.
//! let twin = Twin::of_env(&env, &TwinConfig::default())?;
//! let (lt, lv, lx) = (s.train.associate(&twin)?, s.val.associate(&twin)?, s.test.associate(&twin)?);
//! let fit = CircleFitConfig::default();
//! let (train, val) = (Classed::new(&s.train, &lt)?, Classed::new(&s.val, &lv)?);
//! let det = Detector::train(DetectorKind::BEST, &fit, train, val, &TrainConfig::default(), 7)?;
//! let e = evaluate(&det, Classed::new(&s.test, &lx)?)?;
//! println!("RMSE {:.3} m on {} frames", e.overall.rmse, e.overall.frames);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

pub mod candidates;
pub mod circle_fit;
pub mod classed;
pub mod detector;
pub mod error;
pub mod eval;
pub mod features;
pub mod model;
pub mod train;

pub use candidates::{Candidate, CandidateConfig, candidates};
pub use circle_fit::CircleFitConfig;
pub use classed::Classed;
pub use detector::{Detector, DetectorKind, Network};
pub use error::LearnError;
pub use eval::{Evaluation, Rmse, evaluate, mean_baseline, score};
pub use features::{FeatureSpec, FeatureTable, Layout, Standardiser};
/// The datasets detectors train on (the `insideout-data` crate).
pub use insideout_data::{Dataset, DatasetMeta, SplitConfig, Splits};
pub use model::{Activation, Mlp, MlpConfig};
pub use train::{EpochStats, TrainConfig};

/// The names a training script needs.
pub mod prelude {
    pub use crate::{
        CircleFitConfig, Classed, Dataset, Detector, DetectorKind, Evaluation, Layout, SplitConfig,
        TrainConfig, evaluate,
    };
}
