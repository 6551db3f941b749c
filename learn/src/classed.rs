//! [`Classed`]: a dataset with one class per reading — what a detector trains on, predicts and
//! is scored on. The classes are the robot's own association of the readings (the
//! [`insideout_env::Twin`]'s, from [`Dataset::associate`]) or, for the `--oracle-labels`
//! baselines, the simulator's truth ([`Dataset::truth_labels`]); the detector never reads the
//! dataset's label column itself.

use insideout_data::Dataset;
use insideout_env::{Label, Observation};

use crate::error::LearnError;

/// Checks that `labels` hold one class per reading of `obs`.
pub(crate) fn check_frame(obs: &Observation, labels: &[Label]) -> Result<(), LearnError> {
    if labels.len() != obs.readings.len() {
        return Err(LearnError::Layout {
            reason: format!(
                "{} classes for an observation of {} readings",
                labels.len(),
                obs.readings.len()
            ),
        });
    }
    Ok(())
}

/// A dataset and the classes of its readings (N·S, frame-major), their lengths checked on
/// construction ([`Classed::new`]), so that frame access cannot go out of range.
#[derive(Clone, Copy, Debug)]
pub struct Classed<'a> {
    data: &'a Dataset,
    labels: &'a [Label],
}

impl<'a> Classed<'a> {
    /// `data` with `labels`, checked to hold one class per reading.
    ///
    /// # Errors
    /// [`LearnError::Layout`] when `labels` is not `data.len() × data.sensors()` long.
    pub fn new(data: &'a Dataset, labels: &'a [Label]) -> Result<Classed<'a>, LearnError> {
        if labels.len() != data.len() * data.sensors() {
            return Err(LearnError::Layout {
                reason: format!(
                    "{} classes for {} frames of {} readings",
                    labels.len(),
                    data.len(),
                    data.sensors()
                ),
            });
        }
        Ok(Classed { data, labels })
    }

    /// The frames.
    pub fn data(&self) -> &'a Dataset {
        self.data
    }

    /// One class per reading of every frame, frame-major.
    pub fn labels(&self) -> &'a [Label] {
        self.labels
    }

    /// Frame `i`'s classes.
    pub fn frame(&self, i: usize) -> &'a [Label] {
        let s = self.data.sensors();
        &self.labels[i * s..(i + 1) * s]
    }

    /// Whether frame `i` has a reading classed as the person.
    pub fn sees_person(&self, i: usize) -> bool {
        self.frame(i).contains(&Label::Human)
    }
}
