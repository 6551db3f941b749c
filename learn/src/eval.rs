//! Evaluation: the 2-D Euclidean RMSE (m) of a detector on the frames where at least one
//! reading returned from the person, overall and by the number of human returns.

use serde::{Deserialize, Serialize};

use crate::classed::Classed;
use crate::detector::Detector;
use crate::error::LearnError;
use insideout_data::Dataset;

/// The largest return count with its own row; frames with more are pooled in the last row.
pub const POOLED_RETURNS: usize = 6;

/// RMSE over a set of frames.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Rmse {
    /// Root of the mean squared 2-D error (m); NaN for no frames.
    pub rmse: f32,
    /// Frames counted.
    pub frames: usize,
}

/// A detector's scores on a dataset.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// What was evaluated.
    pub detector: String,
    /// Frames with at least one human return.
    pub overall: Rmse,
    /// `by_returns[k - 1]`: frames with exactly k human returns, the last row k >= [`POOLED_RETURNS`].
    pub by_returns: Vec<Rmse>,
    /// All frames of the dataset.
    pub frames: usize,
    /// Frames with a human return where the detector gave no output: with the twin's classes,
    /// frames in which the person truly gave a return but no reading was classed as the person.
    pub missed: usize,
}

impl Evaluation {
    /// Share of all frames that have a human return.
    pub fn coverage(&self) -> f32 {
        self.overall.frames as f32 / self.frames.max(1) as f32
    }
}

/// Scores `predictions` (one per frame of `data`, as from [`Detector::predict_dataset`]).
pub fn score(
    name: &str,
    data: &Dataset,
    predictions: &[Option<[f32; 2]>],
) -> Result<Evaluation, LearnError> {
    if predictions.len() != data.len() {
        return Err(LearnError::Layout {
            reason: format!(
                "{} predictions for {} frames",
                predictions.len(),
                data.len()
            ),
        });
    }
    let mut sums = vec![(0.0f64, 0usize); POOLED_RETURNS];
    let (mut total, mut n, mut missed) = (0.0f64, 0usize, 0usize);
    for (i, p) in predictions.iter().enumerate() {
        let k = data.human_returns[i] as usize;
        if k == 0 {
            continue;
        }
        let Some(p) = p else {
            missed += 1;
            continue;
        };
        let t = data.truth(i);
        let e = ((p[0] - t[0]) as f64).powi(2) + ((p[1] - t[1]) as f64).powi(2);
        total += e;
        n += 1;
        let b = &mut sums[k.min(POOLED_RETURNS) - 1];
        b.0 += e;
        b.1 += 1;
    }
    let rmse = |s: f64, c: usize| Rmse {
        rmse: if c == 0 {
            f32::NAN
        } else {
            (s / c as f64).sqrt() as f32
        },
        frames: c,
    };
    Ok(Evaluation {
        detector: name.to_string(),
        overall: rmse(total, n),
        by_returns: sums.into_iter().map(|(s, c)| rmse(s, c)).collect(),
        frames: data.len(),
        missed,
    })
}

/// Runs `detector` over `classed` and scores it on the frames where the person truly gave a
/// return (the truth's frame set, whatever the classes).
pub fn evaluate(detector: &Detector, classed: Classed<'_>) -> Result<Evaluation, LearnError> {
    let p = detector.predict_dataset(classed)?;
    score(&detector.kind().to_string(), classed.data(), &p)
}

/// The RMSE (m) of always answering the training targets' mean position: the floor any
/// detector must beat.
pub fn mean_baseline(train: &Dataset, test: &Dataset) -> Result<Evaluation, LearnError> {
    let (mut sx, mut sy, mut c) = (0.0f64, 0.0f64, 0usize);
    for i in 0..train.len() {
        if train.human_returns[i] > 0 {
            let t = train.truth(i);
            sx += t[0] as f64;
            sy += t[1] as f64;
            c += 1;
        }
    }
    let m = [(sx / c.max(1) as f64) as f32, (sy / c.max(1) as f64) as f32];
    let p: Vec<_> = (0..test.len()).map(|_| Some(m)).collect();
    score("mean", test, &p)
}
