//! [`SensorMonitor`]: the robot's own check of its readings before anything estimates from
//! them. A time-of-flight range always carries noise, so a sensor whose returns stay flatter
//! than its noise model allows, frame after frame, is stuck (a frozen output register, a
//! covered or failed part): its readings are then reported as [`Status::Dropout`] — no evidence
//! either way — until they vary again. Without it one stuck return in front of the background pins the detector,
//! and every tracker fed by it, to a phantom beside the sensor.

use crate::observation::Observation;
use crate::sensor::SensorLayout;
use crate::status::Status;

/// Frames of history the test looks at.
const WINDOW: usize = 10;

/// A return is too flat when the range's standard deviation over the window stays below this
/// fraction of the sensor's noise model. For honest Gaussian noise the sample variance of 10
/// readings falls below 0.2² of the true one with probability about 1e-5 (χ² with 9 degrees
/// of freedom below 0.36), before counting the motion of the arm and the person, which only
/// adds variation.
const FLAT: f32 = 0.2;

/// Per-sensor state of the stuck-output test.
#[derive(Clone, Debug, Default)]
struct History {
    /// Last `WINDOW` ranges of consecutive returns (ring buffer).
    ranges: [f32; WINDOW],
    /// Consecutive returns seen, capped at `WINDOW`.
    filled: usize,
    /// Next slot to write.
    next: usize,
}

/// Flags stuck sensors in a stream of observations. One per robot; [`SensorMonitor::reset`]
/// between episodes.
#[derive(Clone, Debug)]
pub struct SensorMonitor {
    layout: SensorLayout,
    history: Vec<History>,
    stuck: Vec<bool>,
}

impl SensorMonitor {
    /// A monitor for the sensors of `layout` (their noise models set what "too flat" means).
    pub fn new(layout: &SensorLayout) -> Self {
        SensorMonitor {
            layout: layout.clone(),
            history: vec![History::default(); layout.len()],
            stuck: vec![false; layout.len()],
        }
    }

    /// Forgets every sensor's history.
    pub fn reset(&mut self) {
        self.history.fill(History::default());
        self.stuck.fill(false);
    }

    /// Which sensors the last [`SensorMonitor::check`] found stuck, in reading order.
    pub fn stuck(&self) -> &[bool] {
        &self.stuck
    }

    /// Updates every sensor's history with `obs` and marks the readings of stuck sensors as
    /// [`Status::Dropout`] (distance `max_range`). Returns how many were marked. Readings
    /// beyond the layout's length are left alone.
    pub fn check(&mut self, obs: &mut Observation) -> usize {
        let mut marked = 0;
        for (i, r) in obs.readings.iter_mut().enumerate() {
            let (Some(h), Some(spec)) = (self.history.get_mut(i), self.layout.sensors.get(i))
            else {
                break;
            };
            if r.status != Status::Valid || !r.distance.is_finite() {
                // A dropout or no return breaks the run of returns.
                *h = History::default();
                self.stuck[i] = false;
                continue;
            }
            h.ranges[h.next] = r.distance;
            h.next = (h.next + 1) % WINDOW;
            h.filled = (h.filled + 1).min(WINDOW);
            self.stuck[i] = h.filled == WINDOW && {
                let mean = h.ranges.iter().sum::<f32>() / WINDOW as f32;
                let var =
                    h.ranges.iter().map(|d| (d - mean).powi(2)).sum::<f32>() / (WINDOW - 1) as f32;
                let sigma = spec.cone.noise_sigma(mean);
                var < (FLAT * sigma).powi(2)
            };
            if self.stuck[i] {
                r.status = Status::Dropout;
                r.distance = spec.cone.max_range;
                for k in 0..3 {
                    r.point[k] = r.origin[k] + r.distance * r.direction[k];
                }
                marked += 1;
            }
        }
        marked
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Action, Env, EnvConfig};

    #[test]
    fn a_frozen_return_is_flagged_and_honest_returns_are_not() {
        let mut env = Env::new(EnvConfig::default()).unwrap();
        env.reset(Some(4));
        let mut mon = SensorMonitor::new(env.sensor_layout());
        let (mut flagged_honest, mut frozen_flags, mut frames) = (0, 0, 0);
        for k in 0..3000 {
            let mut obs = env.step(&Action::Auto).unwrap().observation;
            if env.is_done() {
                env.reset(None);
            }
            // Sensor 7 freezes at 0.8 m, a valid return, from frame 100 on.
            if k >= 100 {
                let r = &mut obs.readings[7];
                r.distance = 0.8;
                r.status = Status::Valid;
            }
            let n = mon.check(&mut obs);
            let frozen = mon.stuck()[7];
            flagged_honest += n - frozen as usize;
            if k >= 100 + WINDOW {
                frozen_flags += frozen as usize;
                frames += 1;
                assert_eq!(obs.readings[7].status, Status::Dropout);
            }
        }
        assert_eq!(
            frozen_flags, frames,
            "the frozen sensor was not flagged on every frame"
        );
        // 47 honest sensors × 3000 frames: the false-alarm rate must be tiny.
        assert!(
            flagged_honest <= 3,
            "{flagged_honest} honest readings flagged"
        );
    }

    #[test]
    fn flagging_stops_when_the_sensor_varies_again() {
        let layout = EnvConfig::default().sensors.layout();
        let mut mon = SensorMonitor::new(&layout);
        let mut obs = Observation {
            readings: vec![crate::Reading::default(); layout.len()],
            ..Observation::default()
        };
        obs.readings[0].status = Status::Valid;
        for k in 0..12 {
            let mut o = obs.clone();
            o.readings[0].distance = 1.0;
            mon.check(&mut o);
            assert_eq!(mon.stuck()[0], k >= WINDOW - 1, "frame {k}");
        }
        // Noise-sized variation again: 1.5 % + 5 mm at 1 m is 2 cm.
        for k in 0..WINDOW {
            let mut o = obs.clone();
            o.readings[0].distance = 1.0 + 0.02 * if k % 2 == 0 { 1.0 } else { -1.0 };
            mon.check(&mut o);
        }
        assert!(!mon.stuck()[0]);
    }
}
