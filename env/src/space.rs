//! Gymnasium-style `Box` spaces: shapes and bounds of observations and actions.

use rand::rngs::StdRng;
use serde::{Deserialize, Serialize};

use crate::robot::uniform;

/// A box in R^n: every element `i` lies in `[low[i], high[i]]`; `names[i]` says what it is.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BoxSpace {
    /// Lower bounds.
    pub low: Vec<f32>,
    /// Upper bounds.
    pub high: Vec<f32>,
    /// What each element is, with its unit (e.g. `"sensor[3].distance (m)"`).
    pub names: Vec<String>,
}

impl BoxSpace {
    /// Number of elements (the shape is `[len]`).
    pub fn len(&self) -> usize {
        self.low.len()
    }

    /// Whether the space has no elements.
    pub fn is_empty(&self) -> bool {
        self.low.is_empty()
    }

    /// Gymnasium's `shape`.
    pub fn shape(&self) -> [usize; 1] {
        [self.len()]
    }

    /// Whether `x` has the right length and every element is finite and within bounds.
    pub fn contains(&self, x: &[f32]) -> bool {
        x.len() == self.len()
            && x.iter()
                .zip(self.low.iter().zip(&self.high))
                .all(|(v, (lo, hi))| v.is_finite() && v >= lo && v <= hi)
    }

    /// A uniform sample from the box.
    pub fn sample(&self, rng: &mut StdRng) -> Vec<f32> {
        self.low
            .iter()
            .zip(&self.high)
            .map(|(lo, hi)| uniform(rng, *lo, *hi))
            .collect()
    }
}
