//! [`Tracker`]: the one contract every filter here keeps, so that an experiment (or a safety
//! function) loops over named `Box<dyn Tracker>` and a new filter is one file and one line.
//! Each frame the caller hands every tracker the same [`FrameInput`]; each takes what it can
//! use (a position tracker the detection, the ray filter the readings).

use insideout_env::{Label, Reading};

use crate::cloud::Particles;
use crate::error::TrackError;
use crate::estimate::Estimate;
use crate::update::{FilterStats, Update};

/// One frame's input: the time since the previous frame and whatever this frame offers.
#[derive(Clone, Copy, Debug)]
pub struct FrameInput<'a> {
    /// Time since the previous frame (s), finite and >= 0.
    pub dt: f32,
    /// A detector's floor position of the person (m, world frame), when it found one.
    pub detection: Option<[f32; 2]>,
    /// This frame's raw readings in sensor-layout order (empty: none arrived).
    pub readings: &'a [Reading],
    /// One class per reading: the robot's own association ([`insideout_env::Twin`]), or the
    /// simulator's truth for the `--oracle-labels` baselines.
    pub labels: &'a [Label],
}

impl<'a> FrameInput<'a> {
    /// A frame that offers only a detection (or nothing).
    pub fn detection(dt: f32, detection: Option<[f32; 2]>) -> Self {
        FrameInput {
            dt,
            detection,
            readings: &[],
            labels: &[],
        }
    }

    /// A frame that offers only readings, classed by `labels` (one per reading).
    pub fn readings(dt: f32, readings: &'a [Reading], labels: &'a [Label]) -> Self {
        FrameInput {
            dt,
            detection: None,
            readings,
            labels,
        }
    }
}

/// A filter that tracks the person's floor position frame by frame.
///
/// Randomness: a filter owns its generator, seeded at construction and by [`Tracker::reset`],
/// so the same seed gives the same run whatever the thread count, and trackers can be boxed
/// and stepped in any order.
pub trait Tracker: Send {
    /// Advances by `frame.dt` and corrects by what the frame offers (a position tracker uses
    /// `detection`, the ray filter `readings`).
    ///
    /// # Errors
    /// [`TrackError::InvalidTimeStep`] for a negative or non-finite `dt`;
    /// [`TrackError::ReadingCount`] when a readings-based tracker gets readings that do not
    /// match its sensor layout. The filter is unchanged after an error.
    fn step(&mut self, frame: &FrameInput<'_>) -> Result<Update, TrackError>;

    /// Mean and covariance of (x, y, vx, vy) after the last step (world frame, m and m/s).
    fn estimate(&self) -> Estimate;

    /// Whether a floor point lies in the current 95% region.
    fn contains95(&self, p: [f32; 2]) -> bool {
        self.estimate().contains95(p)
    }

    /// Back to the prior, reseeding the filter's own generator (a filter without randomness
    /// ignores the seed).
    fn reset(&mut self, seed: u64);

    /// Step outcome counts since construction or the last reset.
    fn stats(&self) -> FilterStats;

    /// Whether a measurement has locked the filter on since construction or the last reset.
    fn is_locked(&self) -> bool;

    /// The particles of a particle filter, for drawing the cloud (a recording's); `None`
    /// for a filter without them.
    fn particles(&self) -> Option<&Particles> {
        None
    }
}

/// Checks a step length.
pub(crate) fn check_dt(dt: f32) -> Result<(), TrackError> {
    if dt.is_finite() && dt >= 0.0 {
        Ok(())
    } else {
        Err(TrackError::InvalidTimeStep(dt))
    }
}
