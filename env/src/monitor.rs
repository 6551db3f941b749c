//! [`SensorMonitor`]: the robot's own check of its readings before anything estimates from
//! them. A time-of-flight range always carries noise, so a sensor whose returns stay flatter
//! than its noise model allows, frame after frame, is stuck (a frozen output register, a
//! covered or failed part): its readings are then reported as [`Status::Dropout`] — no evidence
//! either way — until they vary again. Without it one stuck return in front of the background
//! pins the detector, and every tracker fed by it, to a phantom beside the sensor.
//!
//! A sensor can also go dark: report "no target" whatever is in front of it (a dead emitter,
//! a covered window). Its "no target" would tell a ray filter that nobody stands in its cone,
//! so a dead sensor would clear its own cone. [`SensorMonitor::check_dark`] compares each
//! "no target" with the twin's prediction ([`crate::Association::axis_background`]): a sensor
//! that reports nothing for [`DARK_FRAMES`] frames in which its axis met a static surface well
//! inside its range is dark, and its "no target" readings are dropouts until it ranges
//! something again.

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

/// Frames of "no target" with a static surface on the sensor's axis well within range after
/// which the sensor is dark; the frame that reaches the count is already marked. One: no
/// honest sensor of the paper's rings reported "no target" with the floor on its axis inside
/// 1.8 m in 3,000 frames (`a_dark_sensor_is_flagged_and_honest_ones_are_not`), so a dead
/// sensor clears its cone only while its axis meets nothing within range.
pub const DARK_FRAMES: u32 = 1;

/// How far inside the sensor's range the static surface on its axis must lie (m) for a "no
/// target" to count toward darkness: a working sensor may miss a surface at its range's end.
const DARK_MARGIN: f32 = 0.2;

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
    /// Per sensor: "no target" frames in front of an expected surface since its last return.
    silent: Vec<u32>,
    dark: Vec<bool>,
}

impl SensorMonitor {
    /// A monitor for the sensors of `layout` (their noise models set what "too flat" means).
    pub fn new(layout: &SensorLayout) -> Self {
        SensorMonitor {
            layout: layout.clone(),
            history: vec![History::default(); layout.len()],
            stuck: vec![false; layout.len()],
            silent: vec![0; layout.len()],
            dark: vec![false; layout.len()],
        }
    }

    /// Forgets every sensor's history.
    pub fn reset(&mut self) {
        self.history.fill(History::default());
        self.stuck.fill(false);
        self.silent.fill(0);
        self.dark.fill(false);
    }

    /// Which sensors the last [`SensorMonitor::check_dark`] found dark, in reading order.
    pub fn dark(&self) -> &[bool] {
        &self.dark
    }

    /// The dark-sensor test, after [`SensorMonitor::check`], with the twin's
    /// [`crate::Association::axis_background`] for each reading (m; infinite where the axis
    /// meets no static surface). A "no target" where that surface lies more than 0.2 m inside
    /// the sensor's range counts
    /// toward darkness; after [`DARK_FRAMES`] of them without a return in between the sensor
    /// is dark, and every "no target" it reports is marked [`Status::Dropout`] until it
    /// returns a target again. Returns how many readings were marked. Readings beyond the
    /// layout's or `background`'s length are left alone.
    pub fn check_dark(&mut self, obs: &mut Observation, background: &[f32]) -> usize {
        let mut marked = 0;
        for (i, r) in obs.readings.iter_mut().enumerate() {
            let (Some(spec), Some(bg)) = (self.layout.sensors.get(i), background.get(i)) else {
                break;
            };
            match r.status {
                Status::Valid => {
                    self.silent[i] = 0;
                    self.dark[i] = false;
                }
                Status::NoTarget => {
                    if *bg < spec.cone.max_range - DARK_MARGIN {
                        self.silent[i] = self.silent[i].saturating_add(1);
                    }
                    self.dark[i] |= self.silent[i] >= DARK_FRAMES;
                    if self.dark[i] {
                        r.status = Status::Dropout;
                        marked += 1;
                    }
                }
                // No measurement says nothing about the emitter.
                Status::Invalid | Status::Dropout => {}
            }
        }
        marked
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
                r.place();
                marked += 1;
            }
        }
        marked
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Action, Association, Env, EnvConfig, Twin, TwinConfig};

    #[test]
    fn a_dark_sensor_is_flagged_and_honest_ones_are_not() {
        let cfg = EnvConfig::default();
        let mut env = Env::new(cfg.clone()).unwrap();
        env.reset(Some(5));
        let layout = env.sensor_layout().clone();
        let twin = Twin::of_env(&cfg, &TwinConfig::default()).unwrap();
        let mut assoc = Association::default();
        let mut mon = SensorMonitor::new(&layout);
        let (mut honest_marks, mut expected, mut caught, mut late) = (0, 0, 0, 0);
        let mut silent = 0;
        for k in 0..3000 {
            let mut obs = env.step(&Action::Auto).unwrap().observation;
            if env.is_done() {
                env.reset(None);
            }
            // Sensor 3 (ring 0, pointing down and out) goes dark from frame 100 on.
            if k >= 100 {
                obs.readings[3].status = Status::NoTarget;
            }
            mon.check(&mut obs);
            twin.associate(&obs, &mut assoc).unwrap();
            let n = mon.check_dark(&mut obs, &assoc.axis_background);
            let dead = k >= 100 && obs.readings[3].status == Status::Dropout;
            honest_marks += n - dead as usize;
            if k >= 100 {
                if assoc.axis_background[3] < layout.sensors[3].cone.max_range - 0.2 {
                    silent += 1;
                    expected += 1;
                    if silent >= DARK_FRAMES {
                        caught += dead as usize;
                        late += !dead as usize;
                    }
                } else if mon.dark()[3] {
                    // Once dark it stays dark, wherever it points.
                    caught += dead as usize;
                }
            }
        }
        assert!(
            expected > 100,
            "the dead sensor rarely faced the floor: {expected}"
        );
        assert_eq!(late, 0, "frames the dark sensor still cleared its cone");
        assert!(
            caught + DARK_FRAMES as usize > expected,
            "{caught} of {expected}"
        );
        // 47 honest sensors × 3000 frames.
        assert!(
            honest_marks <= 30,
            "{honest_marks} honest readings marked dark"
        );
        println!("dark: {caught} caught of {expected} expected; honest marks {honest_marks}");
    }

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
