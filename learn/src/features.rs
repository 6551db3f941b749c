//! Feature layouts: how an [`Observation`] becomes the network's input vector, and the
//! standardisation statistics (from the training split) that travel with a model.
//!
//! | layout | per sensor | extra | dim (48 sensors, with joints) |
//! |---|---|---|---|
//! | [`Layout::Paper`] | distance if the return is human, else `max_range` | — | 48 + 6 = 54 |
//! | [`Layout::HitPoints`] | world hit point x, y, z and a valid flag (human return) | — | 192 + 6 = 198 |
//! | [`Layout::FloorHits`] | floor hit point x, y and a valid flag | — | 144 + 6 = 150 |
//! | [`Layout::Residual`] | hit x, y relative to the circle fit, z, ray x, y, valid flag | fit x, y; fit − pushed-out mean; count | 288 + 5 + 6 = 299 |
//!
//! Returns not classed as the person are masked out in every layout. The classes come with
//! the observation, one [`Label`] per reading: the robot's own association
//! ([`insideout_env::Twin`]), or the simulator's truth for the `--oracle-labels` baselines.
//! With `joints` the six joint angles (rad) follow.
//!
//! Per sensor means per reading: a multizone sensor's zones are readings. Past
//! [`MAX_SLOTS`] readings (an 8×8 grid gives 64 per sensor) the point layouts keep
//! [`MAX_SLOTS`] slots instead of one per reading, filled with the human returns nearest (on the
//! floor) to the pushed-out mean — for [`Layout::Residual`] relative to the circle fit — and
//! zeros after them: a narrow zone rarely sees the person, and a slot per zone would give the
//! network thousands of inputs that are almost always empty. The paper layout keeps one value
//! per reading.
//! For [`Layout::Residual`] the network predicts the fit's error, so the detector's output is
//! the fit plus the network's output; the other layouts predict the position itself.

use std::fmt;
use std::str::FromStr;

use insideout_env::{Label, NUM_JOINTS, Observation};
use serde::{Deserialize, Serialize};

use crate::circle_fit::{CircleFitConfig, FloorHit, fit_circle, floor_hits, pushed_out};
use crate::classed::Classed;
use crate::error::LearnError;

/// Which input vector the network sees; see the module docs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Layout {
    /// The paper's: one value per sensor (48 + 6 = 54).
    Paper,
    /// World hit points with a valid mask.
    HitPoints,
    /// Floor-projected hit points with a valid mask.
    FloorHits,
    /// Hit points relative to the circle fit; the network predicts the fit's residual.
    Residual,
}

impl Layout {
    /// Every layout, in table order.
    pub const ALL: [Layout; 4] = [
        Layout::Paper,
        Layout::HitPoints,
        Layout::FloorHits,
        Layout::Residual,
    ];

    /// The kebab-case name used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Layout::Paper => "paper",
            Layout::HitPoints => "hit-points",
            Layout::FloorHits => "floor-hits",
            Layout::Residual => "residual",
        }
    }

    fn per_sensor(self) -> usize {
        match self {
            Layout::Paper => 1,
            Layout::HitPoints => 4,
            Layout::FloorHits => 3,
            Layout::Residual => 6,
        }
    }

    fn extra(self) -> usize {
        match self {
            Layout::Residual => 5,
            _ => 0,
        }
    }
}

impl fmt::Display for Layout {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Layout {
    type Err = LearnError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Layout::ALL
            .into_iter()
            .find(|l| l.name() == s)
            .ok_or_else(|| {
                LearnError::config(
                    "layout",
                    s,
                    "expected paper, hit-points, floor-hits or residual",
                )
            })
    }
}

/// The most per-reading slots a point layout keeps (see the module docs).
pub const MAX_SLOTS: usize = 64;

/// Everything needed to turn an observation into features: the layout and the sensor setup it
/// assumes (checked against the data on use).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FeatureSpec {
    /// The layout.
    pub layout: Layout,
    /// Append the six joint angles. Default true (the paper's input).
    pub joints: bool,
    /// Number of sensors S the layout was built for.
    pub sensors: usize,
    /// The sensors' maximum range (m): the "no human return" value of [`Layout::Paper`].
    pub max_range: f32,
    /// The person's shape, for the circle fit of [`Layout::Residual`].
    pub fit: CircleFitConfig,
    /// Slots of the point layouts: 0 = one per reading (up to [`MAX_SLOTS`] readings), else
    /// that many, filled with the human returns nearest the pushed-out mean.
    #[serde(default)]
    pub slots: usize,
}

impl FeatureSpec {
    /// The spec of `layout` for the sensors of `tof`, with the circle fit's body prior `fit`.
    pub fn new(
        layout: Layout,
        joints: bool,
        tof: &insideout_env::TofConfig,
        fit: CircleFitConfig,
    ) -> FeatureSpec {
        let sensors = tof.num_readings();
        FeatureSpec {
            layout,
            joints,
            sensors,
            max_range: tof.scan_range(),
            fit,
            slots: if sensors > MAX_SLOTS { MAX_SLOTS } else { 0 },
        }
    }

    /// How many per-reading blocks the feature vector has: the readings, or the slots.
    pub fn slot_count(&self) -> usize {
        match (self.layout, self.slots) {
            (Layout::Paper, _) | (_, 0) => self.sensors,
            (_, k) => k,
        }
    }

    /// Length of the feature vector.
    pub fn dim(&self) -> usize {
        self.slot_count() * self.layout.per_sensor()
            + self.layout.extra()
            + if self.joints { NUM_JOINTS } else { 0 }
    }

    /// The readings of `obs` that fill the slots, in slot order (`None`: an empty slot). One
    /// per reading when `slots` is 0 (a reading not among `hits`, the person's returns kept by
    /// [`floor_hits`], leaves its slot empty); else the kept returns nearest `centre` on the
    /// floor, `slots` at most.
    fn slot_readings(
        &self,
        obs: &Observation,
        hits: &[FloorHit],
        centre: [f32; 2],
        out: &mut Vec<Option<usize>>,
    ) {
        out.clear();
        if self.slots == 0 || self.layout == Layout::Paper {
            out.resize(obs.readings.len(), None);
            for h in hits {
                out[h.reading] = Some(h.reading);
            }
            return;
        }
        let d2 = |i: usize| {
            let p = obs.readings[i].point;
            (p[0] - centre[0]).powi(2) + (p[1] - centre[1]).powi(2)
        };
        out.extend(hits.iter().map(|h| Some(h.reading)));
        out.sort_by(|a, b| {
            let (a, b) = (a.unwrap_or(0), b.unwrap_or(0));
            d2(a).total_cmp(&d2(b)).then(a.cmp(&b))
        });
        out.truncate(self.slots);
        out.resize(self.slots, None);
    }

    /// Checks that `obs` has the sensor count this spec was built for, and `labels` one class
    /// per reading.
    pub fn check(&self, obs: &Observation, labels: &[Label]) -> Result<(), LearnError> {
        crate::classed::check_frame(obs, labels)?;
        if obs.readings.len() != self.sensors {
            return Err(LearnError::Layout {
                reason: format!(
                    "the observation has {} readings, the {} layout was built for {}",
                    obs.readings.len(),
                    self.layout,
                    self.sensors
                ),
            });
        }
        Ok(())
    }

    /// Appends the features of `obs`, its readings classed by `labels`, to `out` and returns
    /// the base the network's output is added to ([0, 0] except for [`Layout::Residual`],
    /// where it is the circle fit). `None` (and nothing appended) when no reading is classed
    /// as the person. `hits` is scratch space.
    pub fn extract(
        &self,
        obs: &Observation,
        labels: &[Label],
        out: &mut Vec<f32>,
        hits: &mut Vec<FloorHit>,
    ) -> Result<Option<[f32; 2]>, LearnError> {
        self.check(obs, labels)?;
        floor_hits(obs, labels, &self.fit, hits);
        let Some(start) = pushed_out(hits) else {
            return Ok(None);
        };
        let mut base = [0.0; 2];
        let fit = match self.layout {
            Layout::Residual => fit_circle(hits, start, &self.fit),
            _ => start,
        };
        let mut slots = Vec::new();
        self.slot_readings(obs, hits, fit, &mut slots);
        let slot = |k: &Option<usize>| k.map(|i| &obs.readings[i]);
        match self.layout {
            Layout::Paper => out.extend((slots.iter().zip(&obs.readings)).map(|(k, r)| {
                if k.is_some() {
                    r.distance
                } else {
                    self.max_range
                }
            })),
            Layout::HitPoints => {
                for k in &slots {
                    if let Some(r) = slot(k) {
                        out.extend_from_slice(&[r.point[0], r.point[1], r.point[2], 1.0]);
                    } else {
                        out.extend_from_slice(&[0.0; 4]);
                    }
                }
            }
            Layout::FloorHits => {
                for k in &slots {
                    if let Some(r) = slot(k) {
                        out.extend_from_slice(&[r.point[0], r.point[1], 1.0]);
                    } else {
                        out.extend_from_slice(&[0.0; 3]);
                    }
                }
            }
            Layout::Residual => {
                base = fit;
                for k in &slots {
                    if let Some(r) = slot(k) {
                        out.extend_from_slice(&[
                            r.point[0] - fit[0],
                            r.point[1] - fit[1],
                            r.point[2],
                            r.direction[0],
                            r.direction[1],
                            1.0,
                        ]);
                    } else {
                        out.extend_from_slice(&[0.0; 6]);
                    }
                }
                out.extend_from_slice(&[
                    fit[0],
                    fit[1],
                    fit[0] - start[0],
                    fit[1] - start[1],
                    hits.len() as f32,
                ]);
            }
        }
        if self.joints {
            out.extend_from_slice(&obs.joint_angles);
        }
        Ok(Some(base))
    }
}

/// Per-column mean and standard deviation of the inputs, and the targets' mean and one common
/// scale (one scale for both axes keeps the loss proportional to the Euclidean error).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Standardiser {
    /// Input column means.
    pub mean: Vec<f32>,
    /// Input column standard deviations (1 for constant columns).
    pub std: Vec<f32>,
    /// Target mean (m).
    pub target_mean: [f32; 2],
    /// Target scale (m).
    pub target_scale: f32,
}

impl Standardiser {
    /// Statistics of `x` (rows of `dim` values) and targets `y` (rows of 2).
    pub fn fit(x: &[f32], y: &[f32], dim: usize) -> Standardiser {
        let n = (x.len() / dim.max(1)).max(1) as f64;
        let mut mean = vec![0.0f64; dim];
        let mut sq = vec![0.0f64; dim];
        for row in x.chunks_exact(dim) {
            for (k, &v) in row.iter().enumerate() {
                mean[k] += v as f64;
                sq[k] += (v as f64) * (v as f64);
            }
        }
        let std = (0..dim)
            .map(|k| {
                let m = mean[k] / n;
                let var = (sq[k] / n - m * m).max(0.0);
                if var > 1e-12 { var.sqrt() as f32 } else { 1.0 }
            })
            .collect();
        let rows = (y.len() / 2).max(1) as f64;
        let (mut mx, mut my) = (0.0f64, 0.0f64);
        for t in y.chunks_exact(2) {
            mx += t[0] as f64;
            my += t[1] as f64;
        }
        let (mx, my) = (mx / rows, my / rows);
        let mut var = 0.0f64;
        for t in y.chunks_exact(2) {
            var += (t[0] as f64 - mx).powi(2) + (t[1] as f64 - my).powi(2);
        }
        let scale = (var / (2.0 * rows)).sqrt();
        Standardiser {
            mean: mean.iter().map(|m| (m / n) as f32).collect(),
            std,
            target_mean: [mx as f32, my as f32],
            target_scale: if scale > 1e-9 { scale as f32 } else { 1.0 },
        }
    }

    /// Standardises rows of inputs in place.
    pub fn apply(&self, x: &mut [f32]) {
        let d = self.mean.len();
        for row in x.chunks_exact_mut(d) {
            for (k, v) in row.iter_mut().enumerate() {
                *v = (*v - self.mean[k]) / self.std[k];
            }
        }
    }

    /// Standardises rows of targets in place.
    pub fn apply_targets(&self, y: &mut [f32]) {
        for t in y.chunks_exact_mut(2) {
            t[0] = (t[0] - self.target_mean[0]) / self.target_scale;
            t[1] = (t[1] - self.target_mean[1]) / self.target_scale;
        }
    }

    /// Maps one standardised output back to metres.
    pub fn unapply_target(&self, t: [f32; 2]) -> [f32; 2] {
        [
            t[0] * self.target_scale + self.target_mean[0],
            t[1] * self.target_scale + self.target_mean[1],
        ]
    }
}

/// A dataset turned into features: rows for the frames with at least one reading classed as
/// the person.
#[derive(Clone, Debug, Default)]
pub struct FeatureTable {
    /// Feature rows, `dim` values each (not standardised).
    pub x: Vec<f32>,
    /// Targets: the true position minus the base (m), 2 per row.
    pub y: Vec<f32>,
    /// The base each row's output is added to.
    pub base: Vec<[f32; 2]>,
    /// The dataset frame of each row.
    pub frame: Vec<usize>,
    /// Row length.
    pub dim: usize,
}

impl FeatureTable {
    /// Extracts the frames of `data` with a reading classed as the person.
    pub fn build(spec: &FeatureSpec, classed: Classed<'_>) -> Result<FeatureTable, LearnError> {
        let data = classed.data();
        let mut t = FeatureTable {
            dim: spec.dim(),
            ..FeatureTable::default()
        };
        if data.sensors() != spec.sensors {
            return Err(LearnError::Layout {
                reason: format!(
                    "the dataset has {} sensors, the {} layout was built for {}",
                    data.sensors(),
                    spec.layout,
                    spec.sensors
                ),
            });
        }
        let mut obs = Observation::default();
        let mut hits = Vec::new();
        for i in 0..data.len() {
            let frame = classed.frame(i);
            if !frame.contains(&Label::Human) {
                continue;
            }
            data.observation_into(i, &mut obs);
            if let Some(base) = spec.extract(&obs, frame, &mut t.x, &mut hits)? {
                let truth = data.truth(i);
                t.y.extend_from_slice(&[truth[0] - base[0], truth[1] - base[1]]);
                t.base.push(base);
                t.frame.push(i);
            }
        }
        Ok(t)
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.frame.len()
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.frame.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use insideout_env::{EnvConfig, Label, Reading};

    /// 48 readings, those at `human` returns from the person, with their classes (one per
    /// reading: the hand-made truth, `NoReturn` elsewhere).
    fn obs(human: &[usize]) -> (Observation, Vec<Label>) {
        let mut labels = vec![Label::NoReturn; 48];
        let mut o = Observation {
            readings: vec![
                Reading {
                    distance: 2.0,
                    ..Reading::default()
                };
                48
            ],
            joint_angles: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6],
            ..Observation::default()
        };
        for (k, &i) in human.iter().enumerate() {
            labels[i] = Label::Human;
            o.readings[i] = Reading {
                distance: 0.5 + k as f32 * 0.1,
                origin: [0.0, 0.0, 1.0],
                direction: [1.0, 0.0, 0.0],
                up: [0.0, 0.0, 1.0],
                point: [0.5 + k as f32 * 0.1, 0.05 * k as f32, 1.0],
                ..Reading::default()
            };
        }
        (o, labels)
    }

    #[test]
    fn dims_match_the_table_and_extract_fills_them() {
        let env = EnvConfig::default();
        let fit = CircleFitConfig::default();
        let want = [54, 198, 150, 299];
        let mut hits = Vec::new();
        for (layout, &d) in Layout::ALL.iter().zip(&want) {
            let spec = FeatureSpec::new(*layout, true, &env.sensors, fit);
            assert_eq!(spec.dim(), d, "{layout}");
            let mut out = Vec::new();
            let (o, l) = obs(&[3, 4]);
            let base = spec.extract(&o, &l, &mut out, &mut hits).unwrap();
            assert_eq!(out.len(), d);
            assert_eq!(&out[d - 6..], &[0.1, 0.2, 0.3, 0.4, 0.5, 0.6]);
            assert_eq!(
                base.is_some_and(|b| b != [0.0; 2]),
                *layout == Layout::Residual
            );
            let no = FeatureSpec::new(*layout, false, &env.sensors, fit);
            assert_eq!(no.dim(), d - 6);
            // No human return: no features.
            out.clear();
            let (o, l) = obs(&[]);
            assert_eq!(no.extract(&o, &l, &mut out, &mut hits).unwrap(), None);
            assert!(out.is_empty());
            // The person's returns classed as the background: no features either.
            let (o, _) = obs(&[3, 4]);
            let background = vec![Label::Static; 48];
            assert_eq!(
                no.extract(&o, &background, &mut out, &mut hits).unwrap(),
                None
            );
            assert!(out.is_empty());
        }
        // The paper layout masks the non-human readings to max_range.
        let spec = FeatureSpec::new(Layout::Paper, true, &env.sensors, fit);
        let mut out = Vec::new();
        let (o, l) = obs(&[3]);
        spec.extract(&o, &l, &mut out, &mut hits).unwrap();
        assert_eq!(out[3], 0.5);
        assert_eq!(out[0], 2.0);
        assert_eq!("floor-hits".parse::<Layout>().unwrap(), Layout::FloorHits);
        assert!("cubes".parse::<Layout>().is_err());
    }

    #[test]
    fn many_readings_fill_slots_with_the_nearest_human_returns() {
        let mut env = EnvConfig::default();
        env.sensors.kind = insideout_env::SensorKind::Multizone;
        env.sensors.sensors_per_ring = 2;
        // Every return kept, however far apart (the default leaves out a stray, below).
        let fit = CircleFitConfig {
            group_radius: f32::INFINITY,
            ..CircleFitConfig::default()
        };
        let spec = FeatureSpec::new(Layout::Residual, false, &env.sensors, fit);
        assert_eq!(spec.sensors, 3 * 2 * 64);
        assert_eq!(spec.slots, MAX_SLOTS);
        assert_eq!(spec.dim(), MAX_SLOTS * 6 + 5);
        let (mut o, mut labels) = obs(&[3, 4]);
        o.readings.resize(spec.sensors, o.readings[0]);
        labels.resize(spec.sensors, labels[0]);
        // A far human return beyond the nearer ones is kept too: two returns fill two slots.
        labels[300] = Label::Human;
        o.readings[300] = Reading {
            point: [3.0, 0.0, 1.0],
            direction: [1.0, 0.0, 0.0],
            ..Reading::default()
        };
        let (mut out, mut hits) = (Vec::new(), Vec::new());
        spec.extract(&o, &labels, &mut out, &mut hits)
            .unwrap()
            .unwrap();
        assert_eq!(out.len(), spec.dim());
        let valid: Vec<f32> = out.chunks(6).take(MAX_SLOTS).map(|c| c[5]).collect();
        assert_eq!(valid.iter().filter(|&&v| v == 1.0).count(), 3);
        // Filled slots first, nearest the fit first: the far return is the last filled.
        assert_eq!(&valid[..3], &[1.0; 3]);
        assert!(
            out[2 * 6] > out[0] && out[2 * 6] > out[6],
            "{:?}",
            &out[..18]
        );
        // With the default grouping the return 3 m from the other two is a stray: two slots.
        let grouped = FeatureSpec::new(
            Layout::Residual,
            false,
            &env.sensors,
            CircleFitConfig::default(),
        );
        out.clear();
        grouped.extract(&o, &labels, &mut out, &mut hits).unwrap();
        let valid = out
            .chunks(6)
            .take(MAX_SLOTS)
            .filter(|c| c[5] == 1.0)
            .count();
        assert_eq!(valid, 2);
        // The default 48 readings keep one slot per reading.
        let d = FeatureSpec::new(Layout::Residual, true, &EnvConfig::default().sensors, fit);
        assert_eq!((d.slots, d.slot_count()), (0, 48));
    }

    #[test]
    fn wrong_sensor_count_is_a_layout_error() {
        let spec = FeatureSpec::new(
            Layout::Paper,
            true,
            &EnvConfig::default().sensors,
            CircleFitConfig::default(),
        );
        let (mut o, mut labels) = obs(&[1]);
        o.readings.truncate(16);
        labels.truncate(16);
        let err = spec
            .extract(&o, &labels, &mut Vec::new(), &mut Vec::new())
            .unwrap_err();
        assert!(matches!(err, LearnError::Layout { .. }), "{err}");
        assert!(err.to_string().contains("has 16 readings"), "{err}");
        // Classes that are not one per reading are a layout error too.
        let (o, labels) = obs(&[1]);
        let err = spec
            .extract(&o, &labels[..47], &mut Vec::new(), &mut Vec::new())
            .unwrap_err();
        assert!(matches!(err, LearnError::Layout { .. }), "{err}");
        assert!(
            err.to_string()
                .contains("47 classes for an observation of 48 readings"),
            "{err}"
        );
    }

    #[test]
    fn standardiser_centres_and_scales() {
        let x = [1.0, 5.0, 3.0, 5.0];
        let y = [1.0, 0.0, 3.0, 0.0];
        let s = Standardiser::fit(&x, &y, 2);
        assert_eq!(s.mean, vec![2.0, 5.0]);
        assert_eq!(s.std, vec![1.0, 1.0]);
        let mut z = x;
        s.apply(&mut z);
        assert_eq!(z, [-1.0, 0.0, 1.0, 0.0]);
        assert_eq!(s.target_mean, [2.0, 0.0]);
        // Variance 1 in x, 0 in y: the common scale is sqrt(1/2).
        assert!((s.target_scale - 0.5f32.sqrt()).abs() < 1e-6);
        let mut t = y;
        s.apply_targets(&mut t);
        assert!((s.unapply_target([t[0], t[1]])[0] - 1.0).abs() < 1e-6);
    }
}
