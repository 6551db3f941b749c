//! [`MultiTracker`]: every person in the cell, one track each, from point measurements (the
//! person candidates of a frame), by global nearest neighbour.
//!
//! Each track is a constant-velocity Kalman filter on the floor (white-noise acceleration).
//! A frame predicts every track, gates each candidate by its Mahalanobis distance to each
//! track's predicted measurement, and assigns candidates to tracks by the Hungarian method on
//! `d² + ln det S` (the negative log-likelihood of the pair, up to a constant). An assigned
//! track is updated; a candidate no track takes starts a tentative track; a tentative track
//! becomes confirmed after `confirm_hits` updates and is dropped after `tentative_misses`
//! frames in a row without one; a confirmed track is dropped after `coast` seconds without
//! support. Two confirmed tracks closer than `merge` are one person: the younger is dropped.
//! Only confirmed tracks are reported.

use serde::{Deserialize, Serialize};

use crate::TrackError;
use crate::metrics::assign;

/// A point measurement of a person: a floor position (m, world) with a sigma per axis (m).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PointMeasurement {
    /// Floor position (m).
    pub position: [f32; 2],
    /// Sigma per axis (m).
    pub sigma: f32,
}

/// The multi-target tracker's settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MultiConfig {
    /// Gate on the squared Mahalanobis distance (2 degrees of freedom). Default 30, wider
    /// than a Gaussian's 99.7 % (11.8): a candidate's error is a cone's scatter, heavier-tailed.
    /// The defaults here and in `insideout_learn::CandidateConfig` were chosen together on
    /// validation seeds; the root crate's `people` module records the runs.
    pub gate: f32,
    /// White-noise acceleration density (m/s², per axis): how fast a walker may change
    /// velocity. Default 3 (a walker turns at up to 1 rad/√s at 1.5 m/s).
    pub accel: f32,
    /// Velocity sigma of a new track (m/s). Default 1.0.
    pub birth_speed: f32,
    /// Updates a tentative track needs to be confirmed. Default 3.
    pub confirm_hits: u32,
    /// Frames in a row without an update that drop a tentative track. Default 2.
    pub tentative_misses: u32,
    /// Seconds without support that drop a confirmed track. Default 0.9 (of 0.6, 0.9, 1.0
    /// and 1.5 s tried): a track coasting longer mostly goes false.
    pub coast: f32,
    /// Confirmed tracks closer than this (m) are one person. Default 0.7: one person's
    /// candidates (`insideout_learn::CandidateConfig::link`) lie this close.
    pub merge: f32,
    /// Most tracks held at once. Default 64.
    pub max_tracks: usize,
}

impl Default for MultiConfig {
    fn default() -> Self {
        MultiConfig {
            gate: 30.0,
            accel: 3.0,
            birth_speed: 1.0,
            confirm_hits: 3,
            tentative_misses: 2,
            coast: 0.9,
            merge: 0.7,
            max_tracks: 64,
        }
    }
}

impl MultiConfig {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), TrackError> {
        for (field, v, hi) in [
            ("multi.gate", self.gate, 1e3),
            ("multi.accel", self.accel, 100.0),
            ("multi.birth_speed", self.birth_speed, 10.0),
            ("multi.coast", self.coast, 60.0),
            ("multi.merge", self.merge, 10.0),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= hi) {
                return Err(TrackError::config(
                    field,
                    format!("{v} must be in (0, {hi}]"),
                ));
            }
        }
        if self.confirm_hits == 0 || self.confirm_hits > 1000 {
            return Err(TrackError::config(
                "multi.confirm_hits",
                "must be in 1..=1000",
            ));
        }
        if self.tentative_misses == 0 || self.tentative_misses > 1000 {
            return Err(TrackError::config(
                "multi.tentative_misses",
                "must be in 1..=1000",
            ));
        }
        if self.max_tracks == 0 || self.max_tracks > crate::metrics::MAX_OBJECTS {
            return Err(TrackError::config(
                "multi.max_tracks",
                format!("must be in 1..={}", crate::metrics::MAX_OBJECTS),
            ));
        }
        Ok(())
    }
}

/// A confirmed track as reported.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Track {
    /// Unique within the tracker's life.
    pub id: u64,
    /// Floor position (m).
    pub position: [f32; 2],
    /// Floor velocity (m/s).
    pub velocity: [f32; 2],
    /// Position covariance (m²).
    pub covariance: [[f32; 2]; 2],
}

/// One track's filter, in f64: state `[x, y, vx, vy]`.
#[derive(Clone, Debug)]
struct Filter {
    id: u64,
    x: [f64; 4],
    p: [[f64; 4]; 4],
    hits: u32,
    misses: u32,
    since_update: f64,
    confirmed: bool,
}

impl Filter {
    fn predict(&mut self, dt: f64, q: f64) {
        let x = &mut self.x;
        x[0] += dt * x[2];
        x[1] += dt * x[3];
        // P = F P Fᵀ + Q, F = [[I, dt I], [0, I]]: rows first (F P), then columns.
        let mut n = self.p;
        let [r0, r1, r2, r3] = &mut n;
        for (((a, b), c), d) in r0.iter_mut().zip(r1.iter_mut()).zip(&*r2).zip(&*r3) {
            *a += dt * c;
            *b += dt * d;
        }
        for row in &mut n {
            row[0] += dt * row[2];
            row[1] += dt * row[3];
        }
        let (q11, q12, q22) = (q * dt.powi(3) / 3.0, q * dt * dt / 2.0, q * dt);
        for a in 0..2 {
            n[a][a] += q11;
            n[a][a + 2] += q12;
            n[a + 2][a] += q12;
            n[a + 2][a + 2] += q22;
        }
        self.p = n;
        self.since_update += dt;
    }

    /// The innovation of `z` and its covariance's inverse and log-determinant.
    fn innovation(&self, z: &PointMeasurement) -> ([f64; 2], [[f64; 2]; 2], f64) {
        let r = f64::from(z.sigma).powi(2);
        let s = [
            [self.p[0][0] + r, self.p[0][1]],
            [self.p[1][0], self.p[1][1] + r],
        ];
        let det = s[0][0] * s[1][1] - s[0][1] * s[1][0];
        let inv = [
            [s[1][1] / det, -s[0][1] / det],
            [-s[1][0] / det, s[0][0] / det],
        ];
        let nu = [
            f64::from(z.position[0]) - self.x[0],
            f64::from(z.position[1]) - self.x[1],
        ];
        (nu, inv, det.ln())
    }

    fn mahalanobis(&self, z: &PointMeasurement) -> (f64, f64) {
        let (nu, inv, ln_det) = self.innovation(z);
        let d2 = nu[0] * (inv[0][0] * nu[0] + inv[0][1] * nu[1])
            + nu[1] * (inv[1][0] * nu[0] + inv[1][1] * nu[1]);
        (d2, ln_det)
    }

    fn update(&mut self, z: &PointMeasurement) {
        let (nu, inv, _) = self.innovation(z);
        // K = P Hᵀ S⁻¹ (4×2); x += K ν; P = (I − K H) P.
        let mut k = [[0.0; 2]; 4];
        for (r, row) in k.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                *v = self.p[r][0] * inv[0][c] + self.p[r][1] * inv[1][c];
            }
        }
        for (x, kr) in self.x.iter_mut().zip(&k) {
            *x += kr[0] * nu[0] + kr[1] * nu[1];
        }
        let p = self.p;
        for (row, kr) in self.p.iter_mut().zip(&k) {
            for (c, v) in row.iter_mut().enumerate() {
                *v -= kr[0] * p[0][c] + kr[1] * p[1][c];
            }
        }
        self.hits += 1;
        self.misses = 0;
        self.since_update = 0.0;
    }

    fn report(&self) -> Track {
        let f = |v: f64| v as f32;
        Track {
            id: self.id,
            position: [f(self.x[0]), f(self.x[1])],
            velocity: [f(self.x[2]), f(self.x[3])],
            covariance: [
                [f(self.p[0][0]), f(self.p[0][1])],
                [f(self.p[1][0]), f(self.p[1][1])],
            ],
        }
    }
}

/// Every person's track (module docs).
#[derive(Clone, Debug)]
pub struct MultiTracker {
    cfg: MultiConfig,
    filters: Vec<Filter>,
    next_id: u64,
    out: Vec<Track>,
}

impl MultiTracker {
    /// A tracker with no tracks.
    ///
    /// # Errors
    /// [`TrackError::InvalidConfig`] naming the bad field of `cfg`.
    pub fn new(cfg: MultiConfig) -> Result<MultiTracker, TrackError> {
        cfg.validate()?;
        Ok(MultiTracker {
            cfg,
            filters: Vec::new(),
            next_id: 0,
            out: Vec::new(),
        })
    }

    /// Drops every track (ids keep counting up).
    pub fn reset(&mut self) {
        self.filters.clear();
        self.out.clear();
    }

    /// Advances by `dt` (s) and takes the frame's `measurements`; returns the confirmed tracks.
    ///
    /// # Errors
    /// [`TrackError::InvalidTimeStep`] for a negative or non-finite `dt`;
    /// [`TrackError::InvalidInput`] for a non-finite measurement, a sigma not in (0, 10] m, or
    /// more than [`crate::metrics::MAX_OBJECTS`] measurements. The tracks are then unchanged.
    pub fn step(
        &mut self,
        dt: f32,
        measurements: &[PointMeasurement],
    ) -> Result<&[Track], TrackError> {
        if !(dt.is_finite() && dt >= 0.0) {
            return Err(TrackError::InvalidTimeStep(dt));
        }
        if measurements.len() > crate::metrics::MAX_OBJECTS {
            return Err(TrackError::input(format!(
                "{} measurements, at most {}",
                measurements.len(),
                crate::metrics::MAX_OBJECTS
            )));
        }
        if let Some(k) = measurements.iter().position(|m| {
            !(m.position[0].is_finite()
                && m.position[1].is_finite()
                && m.sigma > 0.0
                && m.sigma <= 10.0)
        }) {
            return Err(TrackError::input(format!(
                "measurement {k}: {:?} (a finite position, a sigma in (0, 10] m)",
                measurements[k]
            )));
        }
        let q = f64::from(self.cfg.accel).powi(2);
        for f in &mut self.filters {
            f.predict(f64::from(dt), q);
        }
        let gate = f64::from(self.cfg.gate);
        // A pair outside the gate costs more than all gated pairs together.
        let barred = 1e6;
        let m = measurements.len();
        // Each pair's squared Mahalanobis distance and innovation log-determinant, once.
        let pair: Vec<(f64, f64)> = (self.filters.iter())
            .flat_map(|f| measurements.iter().map(|z| f.mahalanobis(z)))
            .collect();
        let pairs = assign(self.filters.len(), m, |i, j| {
            let (d2, ln_det) = pair[i * m + j];
            // ln det S ≥ 4 ln(1 mm) keeps the cost non-negative once shifted by 30.
            if d2 < gate {
                (d2 + ln_det + 30.0).clamp(0.0, 1e4)
            } else {
                barred
            }
        });
        let mut taken = vec![false; m];
        for (i, j) in pairs.iter().enumerate() {
            match *j {
                Some(j) if pair[i * m + j].0 < gate => {
                    self.filters[i].update(&measurements[j]);
                    taken[j] = true;
                    if self.filters[i].hits >= self.cfg.confirm_hits {
                        self.filters[i].confirmed = true;
                    }
                }
                _ => self.filters[i].misses += 1,
            }
        }
        let (coast, misses) = (f64::from(self.cfg.coast), self.cfg.tentative_misses);
        self.filters.retain(|f| {
            if f.confirmed {
                f.since_update <= coast
            } else {
                f.misses < misses
            }
        });
        self.merge();
        let v = f64::from(self.cfg.birth_speed).powi(2);
        for (m, _) in measurements.iter().zip(&taken).filter(|(_, t)| !**t) {
            if self.filters.len() >= self.cfg.max_tracks {
                break;
            }
            let s = f64::from(m.sigma).powi(2);
            let mut p = [[0.0; 4]; 4];
            (p[0][0], p[1][1], p[2][2], p[3][3]) = (s, s, v, v);
            self.filters.push(Filter {
                id: self.next_id,
                x: [f64::from(m.position[0]), f64::from(m.position[1]), 0.0, 0.0],
                p,
                hits: 1,
                misses: 0,
                since_update: 0.0,
                confirmed: self.cfg.confirm_hits <= 1,
            });
            self.next_id += 1;
        }
        self.out.clear();
        self.out.extend(
            self.filters
                .iter()
                .filter(|f| f.confirmed)
                .map(Filter::report),
        );
        Ok(&self.out)
    }

    /// The confirmed tracks of the last step.
    pub fn tracks(&self) -> &[Track] {
        &self.out
    }

    /// Drops the younger of two confirmed tracks closer than `merge`.
    fn merge(&mut self) {
        let m2 = f64::from(self.cfg.merge).powi(2);
        let mut drop = vec![false; self.filters.len()];
        for i in 0..self.filters.len() {
            for j in i + 1..self.filters.len() {
                let (a, b) = (&self.filters[i], &self.filters[j]);
                if !(a.confirmed && b.confirmed) || drop[i] || drop[j] {
                    continue;
                }
                if (a.x[0] - b.x[0]).powi(2) + (a.x[1] - b.x[1]).powi(2) < m2 {
                    drop[if a.id < b.id { j } else { i }] = true;
                }
            }
        }
        let mut k = 0;
        self.filters.retain(|_| {
            k += 1;
            !drop[k - 1]
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(x: f32, y: f32) -> PointMeasurement {
        PointMeasurement {
            position: [x, y],
            sigma: 0.1,
        }
    }

    #[test]
    fn two_walkers_keep_their_ids_through_a_gap_and_past_each_other() {
        let mut t = MultiTracker::new(MultiConfig::default()).unwrap();
        let dt = 0.03;
        let mut ids = Vec::new();
        // A walks +x at 1 m/s along y = 0.5, B walks −x along y = −0.5: they pass at t = 1 s,
        // 1 m apart. Neither is measured from 0.6 to 0.9 s.
        for k in 0..70 {
            let time = k as f32 * dt;
            let (a, b) = (m(-1.0 + time, 0.5), m(1.0 - time, -0.5));
            let frame = if (0.6..0.9).contains(&time) {
                vec![]
            } else {
                vec![a, b]
            };
            let tracks = t.step(dt, &frame).unwrap().to_vec();
            if k >= 2 {
                assert_eq!(tracks.len(), 2, "frame {k}: {tracks:?}");
            }
            if k == 5 || k == 69 {
                let mut by_y: Vec<Track> = tracks.clone();
                by_y.sort_by(|p, q| q.position[1].total_cmp(&p.position[1]));
                ids.push((by_y[0].id, by_y[1].id));
                // The velocity is learnt: A moving +x, B −x.
                if k == 69 {
                    assert!((by_y[0].velocity[0] - 1.0).abs() < 0.1, "{by_y:?}");
                    assert!((by_y[1].velocity[0] + 1.0).abs() < 0.1, "{by_y:?}");
                    let e = (by_y[0].position[0] - (-1.0 + time)).abs();
                    assert!(e < 0.05, "A off by {e} m");
                }
            }
        }
        assert_eq!(ids[0], ids[1], "ids changed");
        // A confirmed track with no support for longer than `coast` is dropped.
        for _ in 0..40 {
            t.step(dt, &[]).unwrap();
        }
        assert!(t.tracks().is_empty());
    }

    #[test]
    fn a_lone_outlier_is_never_confirmed_and_a_duplicate_merges() {
        let mut t = MultiTracker::new(MultiConfig::default()).unwrap();
        // Person at the origin every frame; a clutter point at a new place each frame.
        for k in 0..30 {
            let clutter = m(2.0 + 0.7 * (k % 3) as f32, -1.5 + 1.1 * (k % 4) as f32);
            let tracks = t.step(0.03, &[m(0.0, 0.0), clutter]).unwrap();
            if k >= 2 {
                assert_eq!(tracks.len(), 1, "frame {k}: {tracks:?}");
            }
        }
        // Two measurements 0.2 m apart (a body seen as two): confirmed as two, merged into
        // one by the next step.
        let mut t = MultiTracker::new(MultiConfig {
            confirm_hits: 1,
            ..MultiConfig::default()
        })
        .unwrap();
        let n = t.step(0.03, &[m(0.0, 0.0), m(0.2, 0.0)]).unwrap().len();
        assert_eq!(n, 2);
        assert_eq!(t.step(0.03, &[m(0.0, 0.0), m(0.2, 0.0)]).unwrap().len(), 1);
    }

    #[test]
    fn bad_input_is_an_error_and_changes_nothing() {
        let mut t = MultiTracker::new(MultiConfig::default()).unwrap();
        assert!(matches!(
            t.step(-0.1, &[]),
            Err(TrackError::InvalidTimeStep(_))
        ));
        let e = t.step(0.03, &[m(f32::NAN, 0.0)]).unwrap_err().to_string();
        assert!(e.contains("measurement 0"), "{e}");
        let bad = MultiConfig {
            gate: 0.0,
            ..MultiConfig::default()
        };
        assert_eq!(
            MultiTracker::new(bad).unwrap_err().field(),
            Some("multi.gate")
        );
    }
}
