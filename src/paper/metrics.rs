//! How the paper's table is scored: RMSE (2-D Euclidean, metres) over three sets of held-out
//! frames, and how often each tracker's 95% region holds the truth.
//!
//! - *with input*: frames with at least one human return (the paper's comparison; the only
//!   frames where the detector has an output);
//! - *gap ≤ 1 s*: frames without input up to 1 s after the last frame with input (the short
//!   gaps a tracker imputes);
//! - *all*: every frame from the episode's first detection on (long blind stretches included).
//!
//! Calibration (`cover95`) is counted over the *all* set.

use serde::Serialize;

/// A tracker's output on one frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TrackPoint {
    /// Estimated floor position (m, world frame).
    pub mean: [f32; 2],
    /// Whether the truth lay inside the tracker's 95% region.
    pub inside95: bool,
}

/// One held-out frame as the evaluation sees it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Frame {
    /// Ground-truth floor position (m, world frame).
    pub truth: [f32; 2],
    /// Whether the frame has at least one human return.
    pub has_input: bool,
    /// The detector's output (`None` without input).
    pub detector: Option<[f32; 2]>,
    /// One output per tracker, in [`Scores::trackers`] order.
    pub tracks: Vec<TrackPoint>,
}

/// The frame sets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameSet {
    /// At least one human return.
    WithInput,
    /// No input, at most 1 s after the last input.
    Gap1s,
    /// From the episode's first input on.
    All,
}

/// Squared-error accumulator.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Rmse {
    /// Sum of squared errors (m²).
    pub sum_sq: f64,
    /// Frames counted.
    pub n: usize,
}

impl Rmse {
    fn add(&mut self, est: [f32; 2], truth: [f32; 2]) {
        let (dx, dy) = ((est[0] - truth[0]) as f64, (est[1] - truth[1]) as f64);
        self.sum_sq += dx * dx + dy * dy;
        self.n += 1;
    }

    /// The RMSE (m); NaN when no frame was counted (printed as such, never hidden).
    pub fn value(&self) -> f64 {
        if self.n == 0 {
            f64::NAN
        } else {
            (self.sum_sq / self.n as f64).sqrt()
        }
    }
}

/// Scores of the detector and every tracker on every frame set.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Scores {
    /// Tracker names, in frame order.
    pub trackers: Vec<String>,
    /// Detector on frames with input.
    pub detector: Rmse,
    /// Per tracker: [with input, gap ≤ 1 s, all].
    pub tracks: Vec<[Rmse; 3]>,
    /// Per tracker: frames of the *all* set whose truth lay in the 95% region.
    pub inside95: Vec<usize>,
    /// Frames evaluated.
    pub frames: usize,
    /// Frames with input.
    pub frames_with_input: usize,
}

impl Scores {
    /// Empty scores for these trackers.
    pub fn new(trackers: &[&str]) -> Scores {
        Scores {
            trackers: trackers.iter().map(|s| s.to_string()).collect(),
            tracks: vec![[Rmse::default(); 3]; trackers.len()],
            inside95: vec![0; trackers.len()],
            ..Scores::default()
        }
    }

    /// Adds one episode's frames, in time order, sampled every `period` seconds.
    pub fn add_episode(&mut self, frames: &[Frame], period: f32) {
        let mut last_input: Option<usize> = None;
        for (i, f) in frames.iter().enumerate() {
            self.frames += 1;
            if f.has_input {
                last_input = Some(i);
                self.frames_with_input += 1;
                if let Some(d) = f.detector {
                    self.detector.add(d, f.truth);
                }
            }
            let Some(last) = last_input else { continue };
            let gap = (i - last) as f32 * period;
            let sets: &[usize] = if f.has_input {
                &[0, 2]
            } else if gap <= 1.0 + 1e-6 {
                &[1, 2]
            } else {
                &[2]
            };
            for (k, t) in f.tracks.iter().enumerate() {
                for &s in sets {
                    self.tracks[k][s].add(t.mean, f.truth);
                }
                self.inside95[k] += t.inside95 as usize;
            }
        }
    }

    /// RMSE of tracker `k` on a frame set (m).
    pub fn rmse(&self, k: usize, set: FrameSet) -> f64 {
        self.tracks[k][set as usize].value()
    }

    /// Fraction of the *all* frames where tracker `k`'s 95% region held the truth.
    pub fn cover95(&self, k: usize) -> f64 {
        let n = self.tracks[k][FrameSet::All as usize].n;
        if n == 0 {
            f64::NAN
        } else {
            self.inside95[k] as f64 / n as f64
        }
    }

    /// Fraction of frames with input.
    pub fn coverage(&self) -> f64 {
        self.frames_with_input as f64 / self.frames.max(1) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(truth: f32, input: bool, est: f32) -> Frame {
        Frame {
            truth: [truth, 0.0],
            has_input: input,
            detector: input.then_some([truth + 0.1, 0.0]),
            tracks: vec![TrackPoint {
                mean: [est, 0.0],
                inside95: (est - truth).abs() < 0.5,
            }],
        }
    }

    #[test]
    fn frames_fall_into_the_right_sets() {
        // 0.5 s period: frame 0 without input (before the first detection, not counted),
        // 1 with input, 2-3 within 1 s of it, 4 beyond.
        let frames = vec![
            frame(0.0, false, 9.0),
            frame(0.0, true, 0.3),
            frame(0.0, false, 0.4),
            frame(0.0, false, 0.4),
            frame(0.0, false, 1.0),
        ];
        let mut s = Scores::new(&["pf"]);
        s.add_episode(&frames, 0.5);
        assert_eq!(s.frames, 5);
        assert!((s.detector.value() - 0.1).abs() < 1e-6);
        assert!((s.rmse(0, FrameSet::WithInput) - 0.3).abs() < 1e-6);
        assert!((s.rmse(0, FrameSet::Gap1s) - 0.4).abs() < 1e-6);
        assert_eq!(s.tracks[0][FrameSet::All as usize].n, 4);
        let all = ((0.09 + 0.16 + 0.16 + 1.0) / 4.0f64).sqrt();
        assert!((s.rmse(0, FrameSet::All) - all).abs() < 1e-6);
        assert!((s.cover95(0) - 0.75).abs() < 1e-9);
        assert!((s.coverage() - 0.2).abs() < 1e-9);
    }

    #[test]
    fn rmse_is_the_2d_euclidean_error_and_nan_when_empty() {
        let mut r = Rmse::default();
        assert!(r.value().is_nan());
        r.add([3.0, -4.0], [0.0, 0.0]);
        assert!((r.value() - 5.0).abs() < 1e-9);
        r.add([1.0, 2.0], [1.0, 2.0]);
        assert!((r.value() - 12.5f64.sqrt()).abs() < 1e-9);
        let s = Scores::new(&["pf"]);
        assert!(s.cover95(0).is_nan() && s.rmse(0, FrameSet::All).is_nan());
        assert_eq!(s.coverage(), 0.0);
    }

    #[test]
    fn a_gap_of_exactly_one_second_counts_and_truth_before_the_first_input_does_not() {
        // Truth at the origin, every error along y.
        let at = |y: f32, input: bool, inside: bool| Frame {
            truth: [0.0, 0.0],
            has_input: input,
            detector: input.then_some([0.0, y]),
            tracks: vec![TrackPoint {
                mean: [0.0, y],
                inside95: inside,
            }],
        };
        // 0.25 s period: a frame before any input (its region holds the truth, but it is not
        // scored), input at 1, gaps of 0.25, 0.5, 0.75 and exactly 1 s (frames 2-5, in the
        // gap set), 1.25 s (frame 6, only in all); input at 7 without a detection.
        let frames = vec![
            at(0.0, false, true),
            at(0.3, true, true),
            at(0.1, false, false),
            at(0.1, false, false),
            at(0.1, false, false),
            at(0.1, false, false),
            at(2.0, false, true),
            Frame {
                detector: None,
                ..at(0.4, true, true)
            },
        ];
        let mut s = Scores::new(&["pf"]);
        s.add_episode(&frames, 0.25);
        assert_eq!(s.detector.n, 1);
        assert!((s.detector.value() - 0.3).abs() < 1e-6);
        assert_eq!(s.tracks[0][FrameSet::WithInput as usize].n, 2);
        assert!((s.rmse(0, FrameSet::WithInput) - 0.125f64.sqrt()).abs() < 1e-6);
        assert_eq!(s.tracks[0][FrameSet::Gap1s as usize].n, 4);
        assert!((s.rmse(0, FrameSet::Gap1s) - 0.1).abs() < 1e-6);
        assert_eq!(s.tracks[0][FrameSet::All as usize].n, 7);
        assert!((s.cover95(0) - 3.0 / 7.0).abs() < 1e-9);
        assert_eq!((s.frames, s.frames_with_input), (8, 2));
        assert!((s.coverage() - 0.25).abs() < 1e-9);
    }
}
