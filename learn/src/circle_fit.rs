//! Geometric detectors of the person's floor position from the human-labelled hit points.
//!
//! The person is a vertical capsule of known radius r, so the floor projections of points on
//! its side lie on a circle of radius r around the answer. Two estimators:
//! - [`pushed_out_mean`]: the mean hit point, pushed r along the mean ray direction (the paper's
//!   figure shows the bias this removes: the truth lies beyond the observed surface);
//! - [`circle_fit`]: least squares of `|p_i - c| - r_i` over the centre c (Gauss-Newton with a
//!   Levenberg damping, started from the pushed-out mean), where `r_i` shrinks for hits on the
//!   head's hemisphere. With one point (or collinear ones) the problem is underdetermined; a weak
//!   prior toward the start picks the solution on the far side of the points from the sensors.

use insideout_env::{Body, Label, Observation};
use serde::{Deserialize, Serialize};

use crate::error::LearnError;

/// The person's shape as the geometric detectors assume it (their own prior, not the
/// simulator's person: a detector deployed in a cell is not told who walks in), and the fit's
/// iteration limits.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CircleFitConfig {
    /// The body assumed: radius r and height (hits above `height - r` lie on the head's
    /// hemisphere). Default 0.2 m × 1.75 m, an average adult.
    pub body: Body,
    /// Maximum Gauss-Newton iterations, in 1..=1000. Default 20.
    pub iterations: usize,
    /// Weight of the prior pulling the centre toward the pushed-out start, relative to one
    /// point's squared residual. Default 10: the centre-ray points a single-zone sensor gives
    /// lie on the centre ray while the return may come from anywhere in the 25° cone, so they
    /// scatter off the circle and an unregularised fit is worse than its start. Chosen on the
    /// validation split (`cargo run --release -p insideout-learn --example fit_sweep`).
    pub prior_weight: f32,
    /// How far apart (m, on the floor) two of the returns classed as the person may lie and
    /// still be one person: when most of a frame's returns group within this distance of one
    /// of them, the others are left out ([`floor_hits`]). `inf` keeps every return. Default
    /// 1.0: a body's width (0.5 m at the prior's broadest) plus the spread of centre-ray
    /// points across a 25° cone at the person's range. Why: the twin classes a floor return
    /// whose noise lands beyond its margin as the person (224 of the paper run's 1.44 M
    /// held-out readings at a 3.5 σ margin, 7 at the default 4.5 σ), and one such point
    /// metres away drags the fit off the person.
    pub group_radius: f32,
}

impl Default for CircleFitConfig {
    fn default() -> Self {
        CircleFitConfig {
            body: Body::default(),
            iterations: 20,
            prior_weight: 10.0,
            group_radius: 1.0,
        }
    }
}

impl CircleFitConfig {
    /// The variant for exact hit points (an oracle sensor, `Dataset::with_true_hits`): the
    /// points lie on the body, so only a weak prior is needed to pick a side when they are
    /// collinear.
    pub fn for_true_hits(self) -> Self {
        CircleFitConfig {
            prior_weight: 0.01,
            ..self
        }
    }

    /// Checks that the values describe a capsule and a finite iteration count.
    pub fn validate(&self) -> Result<(), LearnError> {
        self.body.validate("circle_fit.body")?;
        if self.iterations == 0 || self.iterations > 1000 {
            return Err(LearnError::config(
                "circle_fit.iterations",
                self.iterations,
                "must be in 1..=1000",
            ));
        }
        if !(self.prior_weight.is_finite() && self.prior_weight >= 0.0) {
            return Err(LearnError::config(
                "circle_fit.prior_weight",
                self.prior_weight,
                "must be non-negative",
            ));
        }
        if self.group_radius.is_nan() || self.group_radius <= 0.0 {
            return Err(LearnError::config(
                "circle_fit.group_radius",
                self.group_radius,
                "must be > 0 (m; inf keeps every return)",
            ));
        }
        Ok(())
    }
}

/// A human-labelled hit, floor-projected: where it is, the horizontal radius of the body at its
/// height, and the horizontal direction the ray travelled.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FloorHit {
    /// Floor position of the hit point (m, world).
    pub point: [f32; 2],
    /// Body radius at the hit's height (m).
    pub radius: f32,
    /// Horizontal part of the ray's unit direction (not normalised; zero for a vertical ray).
    pub direction: [f32; 2],
    /// The reading it came from (index into the observation's readings).
    pub reading: usize,
}

/// The hits of `obs` that `labels` (one per reading) class as the person, floor-projected, in
/// reading order; of those, only the frame's one group when its other hits lie apart from it
/// (`cfg.group_radius`): the hit with the most others within the radius, where no hit outside
/// its reach has as many, keeps those within the radius of it, and the rest are left out.
pub fn floor_hits(
    obs: &Observation,
    labels: &[Label],
    cfg: &CircleFitConfig,
    out: &mut Vec<FloorHit>,
) {
    out.clear();
    out.extend(
        obs.readings
            .iter()
            .zip(labels)
            .enumerate()
            .filter(|(_, (_, l))| **l == Label::Human)
            .map(|(i, (r, _))| FloorHit {
                point: [r.point[0], r.point[1]],
                radius: cfg.body.radius_at(r.point[2]),
                direction: [r.direction[0], r.direction[1]],
                reading: i,
            }),
    );
    keep_group(out, cfg.group_radius);
}

/// Leaves in `hits` the group of [`floor_hits`]: unchanged when every hit is within `radius`
/// of the best-connected one, or another hit out of its reach is as well connected.
fn keep_group(hits: &mut Vec<FloorHit>, radius: f32) {
    let n = hits.len();
    if n < 3 || !radius.is_finite() {
        return;
    }
    let r2 = radius * radius;
    let near = |a: &FloorHit, b: &FloorHit| {
        (a.point[0] - b.point[0]).powi(2) + (a.point[1] - b.point[1]).powi(2) <= r2
    };
    let degree = |i: usize| hits.iter().filter(|h| near(&hits[i], h)).count();
    let (mut seed, mut best) = (0, 0);
    for i in 0..n {
        let d = degree(i);
        if d > best {
            (seed, best) = (i, d);
        }
    }
    if best == n || (0..n).any(|j| !near(&hits[seed], &hits[j]) && degree(j) == best) {
        return;
    }
    let centre = hits[seed];
    hits.retain(|h| near(&centre, h));
}

/// The mean hit point pushed out by the body radius along the mean horizontal ray direction;
/// `None` without hits.
pub fn pushed_out(hits: &[FloorHit]) -> Option<[f32; 2]> {
    if hits.is_empty() {
        return None;
    }
    let n = hits.len() as f32;
    let (mut m, mut d, mut r) = ([0.0f32; 2], [0.0f32; 2], 0.0);
    for h in hits {
        for k in 0..2 {
            m[k] += h.point[k] / n;
            d[k] += h.direction[k] / n;
        }
        r += h.radius / n;
    }
    let norm = (d[0] * d[0] + d[1] * d[1]).sqrt();
    if norm < 1e-6 {
        return Some(m);
    }
    Some([m[0] + r * d[0] / norm, m[1] + r * d[1] / norm])
}

/// Least-squares centre of circles of radius `hit.radius` through the hits, from `start`, with a
/// prior of weight `prior_weight` toward `start`. Returns `start` when the iteration cannot
/// improve on it (one hit exactly r from the start, or a singular system).
pub fn fit_circle(hits: &[FloorHit], start: [f32; 2], cfg: &CircleFitConfig) -> [f32; 2] {
    let (mut cx, mut cy) = (start[0] as f64, start[1] as f64);
    let w = cfg.prior_weight as f64;
    let cost = |cx: f64, cy: f64| {
        let mut c = w * ((cx - start[0] as f64).powi(2) + (cy - start[1] as f64).powi(2));
        for h in hits {
            let d = ((h.point[0] as f64 - cx).hypot(h.point[1] as f64 - cy)) - h.radius as f64;
            c += d * d;
        }
        c
    };
    let mut lambda = 1e-3;
    let mut current = cost(cx, cy);
    for _ in 0..cfg.iterations {
        // Normal equations of the residuals |p - c| - r (Jacobian -(p - c)/|p - c|) plus the prior.
        let (mut a11, mut a12, mut a22, mut b1, mut b2) = (w, 0.0, w, 0.0, 0.0);
        b1 -= w * (cx - start[0] as f64);
        b2 -= w * (cy - start[1] as f64);
        for h in hits {
            let (dx, dy) = (cx - h.point[0] as f64, cy - h.point[1] as f64);
            let dist = dx.hypot(dy).max(1e-9);
            let (jx, jy) = (dx / dist, dy / dist);
            let res = dist - h.radius as f64;
            a11 += jx * jx;
            a12 += jx * jy;
            a22 += jy * jy;
            b1 -= jx * res;
            b2 -= jy * res;
        }
        let mut improved = false;
        for _ in 0..8 {
            let (m11, m22) = (a11 + lambda * (a11 + 1e-9), a22 + lambda * (a22 + 1e-9));
            let det = m11 * m22 - a12 * a12;
            if det.abs() < 1e-18 {
                break;
            }
            let sx = (b1 * m22 - b2 * a12) / det;
            let sy = (m11 * b2 - a12 * b1) / det;
            let c = cost(cx + sx, cy + sy);
            if c <= current {
                cx += sx;
                cy += sy;
                let step = sx.hypot(sy);
                current = c;
                lambda = (lambda * 0.3).max(1e-9);
                improved = step > 1e-7;
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    [cx as f32, cy as f32]
}

/// The circle-fit detector on an observation classed by `labels`: `None` without a reading
/// classed as the person.
pub fn circle_fit(obs: &Observation, labels: &[Label], cfg: &CircleFitConfig) -> Option<[f32; 2]> {
    let mut hits = Vec::new();
    floor_hits(obs, labels, cfg, &mut hits);
    let start = pushed_out(&hits)?;
    Some(fit_circle(&hits, start, cfg))
}

/// The pushed-out-mean detector on an observation classed by `labels`: `None` without a
/// reading classed as the person.
pub fn pushed_out_mean(
    obs: &Observation,
    labels: &[Label],
    cfg: &CircleFitConfig,
) -> Option<[f32; 2]> {
    let mut hits = Vec::new();
    floor_hits(obs, labels, cfg, &mut hits);
    pushed_out(&hits)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng, rngs::StdRng};
    use rand_distr::{Distribution, Normal};

    /// Hits on the side of a circle of radius 0.2 around `c`, seen from `eye` (points on the
    /// near half only, as rays from one side see them).
    fn arc(c: [f32; 2], eye: [f32; 2], n: usize, spread: f32) -> Vec<FloorHit> {
        let to_eye = (eye[1] - c[1]).atan2(eye[0] - c[0]);
        (0..n)
            .map(|k| {
                let a = to_eye + spread * (k as f32 / (n.max(2) - 1) as f32 - 0.5);
                let p = [c[0] + 0.2 * a.cos(), c[1] + 0.2 * a.sin()];
                let (dx, dy) = (p[0] - eye[0], p[1] - eye[1]);
                let l = dx.hypot(dy);
                FloorHit {
                    point: p,
                    radius: 0.2,
                    direction: [dx / l, dy / l],
                    reading: 0,
                }
            })
            .collect()
    }

    #[test]
    fn recovers_a_known_circle_exactly_without_noise() {
        let cfg = CircleFitConfig {
            prior_weight: 0.0,
            ..CircleFitConfig::default()
        };
        for (c, eye) in [([1.3, -0.4], [0.0, 0.0]), ([-0.8, 1.7], [0.3, 0.2])] {
            let hits = arc(c, eye, 5, 1.6);
            let start = pushed_out(&hits).unwrap();
            // The pushed-out mean is biased outward-inward by the arc's curvature...
            let e0 = (start[0] - c[0]).hypot(start[1] - c[1]);
            assert!(e0 > 0.005, "start error {e0}");
            // ...which the fit removes.
            let fit = fit_circle(&hits, start, &cfg);
            let e = (fit[0] - c[0]).hypot(fit[1] - c[1]);
            assert!(e < 1e-4, "fit error {e} m from {start:?}");
        }
    }

    #[test]
    fn stays_within_tolerance_under_range_noise() {
        let cfg = CircleFitConfig {
            prior_weight: 0.01,
            ..CircleFitConfig::default()
        };
        let mut rng = StdRng::seed_from_u64(7);
        let noise = Normal::new(0.0f32, 0.01).unwrap();
        let mut sq = 0.0;
        let trials = 200;
        for _ in 0..trials {
            let c = [
                rng.random_range(0.8..1.8f32),
                rng.random_range(-1.0..1.0f32),
            ];
            let mut hits = arc(c, [0.0, 0.0], 4, 1.4);
            for h in &mut hits {
                let e = noise.sample(&mut rng);
                h.point[0] += e * h.direction[0];
                h.point[1] += e * h.direction[1];
            }
            let fit = fit_circle(&hits, pushed_out(&hits).unwrap(), &cfg);
            sq += (fit[0] - c[0]).powi(2) + (fit[1] - c[1]).powi(2);
        }
        let rmse = (sq / trials as f32).sqrt();
        // 1 cm range noise on 4 points spanning 80 degrees: the centre moves by a few cm.
        assert!(rmse < 0.03, "rmse {rmse}");
        assert!(rmse > 0.001, "noise had no effect: {rmse}");
    }

    #[test]
    fn one_point_and_degenerate_inputs_stay_finite() {
        let cfg = CircleFitConfig::default();
        let one = arc([1.0, 0.0], [0.0, 0.0], 1, 0.0);
        let start = pushed_out(&one).unwrap();
        // One point: the centre is r beyond it along the ray.
        assert!((start[0] - 1.0).abs() < 1e-5 && start[1].abs() < 1e-5);
        assert_eq!(fit_circle(&one, start, &cfg), start);
        // Two coincident points and a vertical ray: no direction, no push, still finite.
        let h = FloorHit {
            point: [0.5, 0.5],
            radius: 0.2,
            direction: [0.0, 0.0],
            reading: 0,
        };
        let p = pushed_out(&[h, h]).unwrap();
        assert_eq!(p, [0.5, 0.5]);
        // At the points themselves the residuals' gradient vanishes (a saddle of the cost):
        // the documented answer is the start, unchanged.
        assert_eq!(fit_circle(&[h, h], p, &cfg), p);
        assert!(pushed_out(&[]).is_none());
    }

    #[test]
    fn the_prior_weighted_optimum_matches_a_brute_force_search() {
        // Two hits 0.2 m apart seen along +y: the start is their mean pushed r along +y. The
        // cost is symmetric in x, so the optimum lies on x = 0.5; find it on a fine grid.
        let cfg = CircleFitConfig::default();
        let hit = |x: f32| FloorHit {
            point: [x, 0.5],
            radius: 0.2,
            direction: [0.0, 1.0],
            reading: 0,
        };
        let hits = [hit(0.4), hit(0.6)];
        let start = pushed_out(&hits).unwrap();
        assert!((start[0] - 0.5).abs() < 1e-6 && (start[1] - 0.7).abs() < 1e-6);
        let w = cfg.prior_weight as f64;
        let cost = |y: f64| {
            let d = (0.01 + (y - 0.5).powi(2)).sqrt() - 0.2;
            w * (y - 0.7).powi(2) + 2.0 * d * d
        };
        let best = (0..=400_000)
            .map(|k| 0.5 + k as f64 * 1e-6 * 0.5)
            .min_by(|a, b| cost(*a).total_cmp(&cost(*b)))
            .unwrap();
        let f = fit_circle(&hits, start, &cfg);
        assert!((f[0] - 0.5).abs() < 1e-5, "{f:?}");
        assert!(
            (f[1] as f64 - best).abs() < 1e-4,
            "fit {f:?}, grid optimum y = {best}"
        );
        // The prior really pulls: the unregularised circle through both points is at
        // y = 0.5 + sqrt(0.03) = 0.673, the regularised optimum lies between it and 0.7.
        assert!(best > 0.6733 && best < 0.7, "{best}");
    }

    /// Fit problems for the walk tests: (centre, eye, hits, angular spread) for [`arc`].
    const ARCS: [([f32; 2], [f32; 2], usize, f32); 4] = [
        ([1.0, 0.5], [0.0, 0.0], 4, 1.2),
        ([-0.6, 1.2], [0.2, -0.1], 4, 1.2),
        ([0.3, -1.4], [0.0, 0.0], 3, 0.8),
        ([-1.2, -0.7], [0.1, 0.3], 6, 2.4),
    ];

    /// The fit's cost, written out independently: prior plus squared radial residuals.
    fn cost(hits: &[FloorHit], start: [f32; 2], w: f64, c: [f64; 2]) -> f64 {
        let prior = (c[0] - start[0] as f64).powi(2) + (c[1] - start[1] as f64).powi(2);
        let fit: f64 = hits
            .iter()
            .map(|h| {
                let d = (h.point[0] as f64 - c[0]).hypot(h.point[1] as f64 - c[1]);
                (d - h.radius as f64).powi(2)
            })
            .sum();
        w * prior + fit
    }

    #[test]
    fn from_a_far_start_it_reaches_the_grid_optimum_of_the_prior_weighted_cost() {
        // Five hits on an arc, a start 0.42 m off the circle's centre, a prior of weight 1:
        // the optimum is a compromise the iteration must walk to, checked on a 1 mm grid.
        let hits = arc([1.0, 0.5], [0.0, 0.0], 5, 1.6);
        let start = [1.3f32, 0.2];
        let cfg = CircleFitConfig {
            prior_weight: 1.0,
            ..CircleFitConfig::default()
        };
        let f = fit_circle(&hits, start, &cfg);
        let f = [f[0] as f64, f[1] as f64];
        let mut best = ([0.0; 2], f64::INFINITY);
        for i in 0..=800 {
            for j in 0..=800 {
                let c = [0.7 + i as f64 * 1e-3, 0.0 + j as f64 * 1e-3];
                let v = cost(&hits, start, 1.0, c);
                if v < best.1 {
                    best = (c, v);
                }
            }
        }
        let (g, gv) = best;
        assert!(
            g[0] > 0.705 && g[0] < 1.495 && g[1] > 0.005 && g[1] < 0.795,
            "{g:?}"
        );
        let fv = cost(&hits, start, 1.0, f);
        assert!(fv <= gv + 1e-9, "fit {f:?} costs {fv}, grid {g:?} {gv}");
        assert!(
            (f[0] - g[0]).hypot(f[1] - g[1]) < 2e-3,
            "fit {f:?}, grid {g:?}"
        );
        // Neither the start nor the circle's centre: the prior and the hits both pull.
        assert!((f[0] - 1.3).hypot(f[1] - 0.2) > 0.05 && (f[0] - 1.0).hypot(f[1] - 0.5) > 0.05);
    }

    #[test]
    fn the_fit_never_ends_costlier_than_its_start() {
        // Levenberg-Marquardt only takes steps that lower the cost: from any start, on arcs
        // seen from two eyes, the fit's cost (written out independently) is at most the
        // start's, and from most starts strictly lower. Starts near the hits, where the
        // Gauss-Newton step overshoots, are where the step test earns its keep.
        let mut rng = StdRng::seed_from_u64(3);
        let (mut lower, mut n) = (0, 0);
        for (c, eye, k, spread) in ARCS {
            let hits = arc(c, eye, k, spread);
            for w in [0.0, 0.3, 1.0, 10.0] {
                let cfg = CircleFitConfig {
                    prior_weight: w as f32,
                    ..CircleFitConfig::default()
                };
                for i in 0..1000 {
                    // Half the starts anywhere near the body, half within 5 cm of a hit.
                    let (at, reach) = if i % 2 == 0 {
                        (c, 0.4)
                    } else {
                        (hits[i / 2 % hits.len()].point, 0.05)
                    };
                    let start = [
                        at[0] + rng.random_range(-reach..reach),
                        at[1] + rng.random_range(-reach..reach),
                    ];
                    let s = [start[0] as f64, start[1] as f64];
                    let f = fit_circle(&hits, start, &cfg);
                    let (cs, cf) = (
                        cost(&hits, start, w, s),
                        cost(&hits, start, w, [f[0] as f64, f[1] as f64]),
                    );
                    assert!(cf <= cs + 1e-9, "from {start:?}: {cs} -> {cf} at {f:?}");
                    lower += (cf < 0.99 * cs) as usize;
                    n += 1;
                }
            }
        }
        assert!(lower as f32 > 0.9 * n as f32, "{lower} of {n}");
    }

    #[test]
    fn the_damping_schedule_finds_the_centre_from_near_a_hit() {
        // Starts within 5 cm of a hit, where a plain Gauss-Newton step overshoots and the
        // Levenberg-Marquardt damping decides where the walk goes; five iterations, no prior.
        // Measured (seeded, so deterministic): 2,026 of 4,000 starts end within 1 mm of the
        // true centre (the others in the mirror-image local minimum on the eye's side). A
        // damping that fell back too slowly, rose additively or had its sign flipped reached
        // 1,566-1,771. A change to the test's random stream or to the fit's float order moves
        // the count a little: re-measure it then rather than widen the bound.
        let mut rng = StdRng::seed_from_u64(5);
        let cfg = CircleFitConfig {
            prior_weight: 0.0,
            iterations: 5,
            ..CircleFitConfig::default()
        };
        let mut found = 0;
        for (c, eye, k, spread) in ARCS {
            let hits = arc(c, eye, k, spread);
            for i in 0..1000 {
                let at = hits[i % hits.len()].point;
                let start = [
                    at[0] + rng.random_range(-0.05..0.05f32),
                    at[1] + rng.random_range(-0.05..0.05f32),
                ];
                let f = fit_circle(&hits, start, &cfg);
                found += ((f[0] - c[0]).hypot(f[1] - c[1]) < 1e-3) as usize;
            }
        }
        assert!(found >= 1950, "{found} of 4000 starts found the centre");
    }

    /// The length of the gradient of [`cost`] at `c`, written out:
    /// `|2w(c - s) + Σ 2(|c - p| - r)(c - p)/|c - p||`.
    fn cost_gradient_norm(hits: &[FloorHit], start: [f32; 2], w: f64, c: [f32; 2]) -> f64 {
        let c = [c[0] as f64, c[1] as f64];
        let mut g = [
            2.0 * w * (c[0] - start[0] as f64),
            2.0 * w * (c[1] - start[1] as f64),
        ];
        for h in hits {
            let (dx, dy) = (c[0] - h.point[0] as f64, c[1] - h.point[1] as f64);
            let d = dx.hypot(dy);
            let res = d - h.radius as f64;
            g[0] += 2.0 * res * dx / d;
            g[1] += 2.0 * res * dy / d;
        }
        g[0].hypot(g[1])
    }

    #[test]
    fn at_the_default_prior_the_fit_ends_where_its_cost_is_flat() {
        // The step test must judge steps by the cost the normal equations descend, prior
        // included: from 4,000 starts within 0.4 m of the centre, at the default weight 10,
        // the fit ends where the gradient of that cost (written out independently) is shorter than
        // 1e-4. Measured: 7 of 4,000 do not, each still walking when the 20 iterations run
        // out. A step test that scored the prior as dx² - dy² or dx²·dy² stopped short of the
        // optimum from over 2,000.
        let cfg = CircleFitConfig::default();
        let w = cfg.prior_weight as f64;
        let mut rng = StdRng::seed_from_u64(11);
        let mut unfinished = 0;
        for (c, eye, k, spread) in ARCS {
            let hits = arc(c, eye, k, spread);
            for _ in 0..1000 {
                let start = [
                    c[0] + rng.random_range(-0.4..0.4f32),
                    c[1] + rng.random_range(-0.4..0.4f32),
                ];
                let f = fit_circle(&hits, start, &cfg);
                unfinished += (cost_gradient_norm(&hits, start, w, f) > 1e-4) as usize;
            }
        }
        assert!(
            unfinished <= 40,
            "{unfinished} of 4000 fits stopped on a slope"
        );
    }

    #[test]
    fn the_damping_scales_with_each_axis_so_the_weak_one_still_steps() {
        // Four hits on 23° of arc, the view of one sensor: along the arc's tangent the normal
        // matrix is about 45 times weaker than along the ray (Σ sin² of the hits' angles
        // against Σ cos²). Marquardt's damping λ·diag(A) shortens both axes' steps by about
        // the same factor 1/(1 + λ), so from 2 cm off along the tangent, no prior, two
        // iterations land within 4.5e-7 m (measured). A damping that did not scale with the
        // axis (λ/a) held the weak axis back and ended 5.5e-5 m off. Seen along x and along
        // y, so each axis is once the weak one.
        let cfg = CircleFitConfig {
            prior_weight: 0.0,
            iterations: 2,
            ..CircleFitConfig::default()
        };
        let c = [0.5f32, -0.3];
        for (eye, off) in [([-1.5, -0.3], [0.0, 0.02]), ([0.5, -1.8], [0.02, 0.0])] {
            let hits = arc(c, eye, 4, 0.4);
            let f = fit_circle(&hits, [c[0] + off[0], c[1] + off[1]], &cfg);
            let e = (f[0] - c[0]).hypot(f[1] - c[1]);
            assert!(
                e < 5e-6,
                "seen from {eye:?}: {e} m off after two iterations"
            );
        }
    }

    #[test]
    fn gauss_newton_converges_in_a_few_iterations() {
        // Hits on 290° of a circle (uneven, so the normal matrix has off-diagonal terms), no
        // prior, a start 5 cm off: the residuals are nearly linear in the centre there
        // (measured: 1.8e-3 m after one Gauss-Newton step, 6.4e-7 m after two).
        let c = [0.4f32, -0.9];
        let hits: Vec<FloorHit> = (0..10)
            .map(|k| {
                let a = k as f32 * 0.56 + 0.3;
                FloorHit {
                    point: [c[0] + 0.2 * a.cos(), c[1] + 0.2 * a.sin()],
                    radius: 0.2,
                    direction: [-a.cos(), -a.sin()],
                    reading: 0,
                }
            })
            .collect();
        for (iterations, bound) in [(1, 3e-3), (2, 1e-5)] {
            let cfg = CircleFitConfig {
                prior_weight: 0.0,
                iterations,
                ..CircleFitConfig::default()
            };
            let f = fit_circle(&hits, [0.43, -0.86], &cfg);
            let e = (f[0] - c[0]).hypot(f[1] - c[1]);
            assert!(e < bound, "{iterations} iterations: {e} m");
        }
    }

    #[test]
    fn bad_configs_name_the_field() {
        let cfg = CircleFitConfig::default();
        let mut bad = cfg;
        bad.body.radius = -1.0;
        let e = bad.validate().unwrap_err().to_string();
        assert!(e.contains("circle_fit.body.radius"), "{e}");
        let e = CircleFitConfig {
            iterations: 0,
            ..cfg
        }
        .validate()
        .unwrap_err()
        .to_string();
        assert!(e.contains("circle_fit.iterations"), "{e}");
    }

    #[test]
    fn the_true_hits_variant_trusts_exact_points_the_default_does_not() {
        // Exact points on the near side of a 0.2 m body at (1.2, 0.8), seen from the origin:
        // with the weak prior the fit lands on the centre; the default's prior (made for the
        // scatter of centre-ray points) holds it back toward the pushed-out start.
        let (c, r) = ([1.2f32, 0.8f32], 0.2f32);
        let bearing = c[1].atan2(c[0]) + std::f32::consts::PI;
        let hits: Vec<FloorHit> = [-0.5f32, -0.2, 0.1, 0.4]
            .iter()
            .map(|a| {
                let t = bearing + a;
                let p = [c[0] + r * t.cos(), c[1] + r * t.sin()];
                let n = p[0].hypot(p[1]);
                FloorHit {
                    point: p,
                    radius: r,
                    direction: [p[0] / n, p[1] / n],
                    reading: 0,
                }
            })
            .collect();
        let start = pushed_out(&hits).unwrap();
        let err = |p: [f32; 2]| (p[0] - c[0]).hypot(p[1] - c[1]);
        let exact = CircleFitConfig::default().for_true_hits();
        assert!(exact.prior_weight < CircleFitConfig::default().prior_weight);
        assert_eq!(exact.body, CircleFitConfig::default().body);
        let (e_true, e_default) = (
            err(fit_circle(&hits, start, &exact)),
            err(fit_circle(&hits, start, &CircleFitConfig::default())),
        );
        assert!(e_true < 0.002, "true-hits variant: {e_true} m");
        assert!(
            e_default > 2.0 * e_true + 0.002,
            "default {e_default} vs {e_true}"
        );
    }

    #[test]
    fn config_limits_are_where_the_docs_say() {
        let ok = CircleFitConfig::default();
        assert!(ok.validate().is_ok());
        let with = |iterations: usize, prior_weight: f32| CircleFitConfig {
            iterations,
            prior_weight,
            ..ok
        };
        assert!(with(1000, 0.0).validate().is_ok());
        assert!(with(1, 10.0).validate().is_ok());
        for (bad, field) in [
            (with(1001, 10.0), "circle_fit.iterations"),
            (with(0, 10.0), "circle_fit.iterations"),
            (with(20, -0.1), "circle_fit.prior_weight"),
            (with(20, f32::NAN), "circle_fit.prior_weight"),
            (with(20, f32::INFINITY), "circle_fit.prior_weight"),
            (
                CircleFitConfig {
                    group_radius: 0.0,
                    ..ok
                },
                "circle_fit.group_radius",
            ),
            (
                CircleFitConfig {
                    group_radius: f32::NAN,
                    ..ok
                },
                "circle_fit.group_radius",
            ),
        ] {
            let e = bad.validate().unwrap_err().to_string();
            assert!(e.contains(field), "{bad:?}: {e}");
        }
    }

    #[test]
    fn floor_hits_keep_only_human_returns_with_their_height_radius() {
        use insideout_env::{Label, Reading, Status};
        let reading = |point: [f32; 3], direction: [f32; 3]| Reading {
            distance: 1.0,
            origin: [0.0, 0.0, 1.0],
            direction,
            up: [0.0, 0.0, 1.0],
            point,
            status: Status::Valid,
            sigma: 0.01,
        };
        let obs = Observation {
            readings: vec![
                reading([0.5, 0.0, 1.0], [1.0, 0.0, 0.0]),
                reading([1.0, 0.5, 1.0], [0.8, 0.6, 0.0]),
                // On the head's hemisphere (top 1.75 m, radius 0.2: centre at 1.55 m), 0.1 m
                // above its equator: radius sqrt(0.2² - 0.1²).
                reading([1.1, 0.4, 1.65], [0.6, 0.0, 0.8]),
                reading([2.0, 0.0, 1.0], [1.0, 0.0, 0.0]),
            ],
            ..Observation::default()
        };
        // The hand-made returns' classes, one per reading.
        let labels = [Label::Robot, Label::Human, Label::Human, Label::NoReturn];
        let mut hits = vec![FloorHit {
            point: [9.0, 9.0],
            radius: 9.0,
            direction: [9.0, 9.0],
            reading: 0,
        }];
        floor_hits(&obs, &labels, &CircleFitConfig::default(), &mut hits);
        assert_eq!(hits.len(), 2, "{hits:?}");
        assert_eq!(hits[0].point, [1.0, 0.5]);
        assert_eq!(hits[0].direction, [0.8, 0.6]);
        assert!((hits[0].radius - 0.2).abs() < 1e-6);
        assert_eq!(hits[1].point, [1.1, 0.4]);
        assert_eq!(hits[1].direction, [0.6, 0.0]);
        assert!(
            (hits[1].radius - 0.03f32.sqrt()).abs() < 1e-5,
            "{}",
            hits[1].radius
        );
    }

    #[test]
    fn a_return_apart_from_the_frames_group_is_left_out_unless_groups_tie() {
        let hit = |x: f32, y: f32, reading: usize| FloorHit {
            point: [x, y],
            radius: 0.2,
            direction: [1.0, 0.0],
            reading,
        };
        let kept = |hits: &[FloorHit], radius: f32| {
            let mut h = hits.to_vec();
            keep_group(&mut h, radius);
            h.iter().map(|h| h.reading).collect::<Vec<_>>()
        };
        // Three returns within 0.4 m of one another and one 2 m away: the stray goes.
        let frame = [
            hit(1.0, 0.0, 3),
            hit(1.2, 0.2, 7),
            hit(3.0, 0.0, 9),
            hit(1.1, -0.2, 20),
        ];
        assert_eq!(kept(&frame, 1.0), vec![3, 7, 20]);
        // Within the radius of the group's best-connected return, it stays.
        assert_eq!(kept(&frame, 2.0), vec![3, 7, 9, 20]);
        assert_eq!(kept(&frame, f32::INFINITY), vec![3, 7, 9, 20]);
        // Two returns apart, or two groups as large as each other: nothing to choose by.
        assert_eq!(kept(&frame[..2], 0.1), vec![3, 7]);
        let two = [
            hit(1.0, 0.0, 0),
            hit(1.1, 0.0, 1),
            hit(-1.0, 0.0, 2),
            hit(-1.1, 0.0, 3),
        ];
        assert_eq!(kept(&two, 1.0), vec![0, 1, 2, 3]);
        // A chain: the middle return reaches both ends, the ends not each other: all kept.
        let chain = [hit(0.0, 0.0, 0), hit(0.9, 0.0, 1), hit(1.8, 0.0, 2)];
        assert_eq!(kept(&chain, 1.0), vec![0, 1, 2]);
    }

    #[test]
    fn pushed_out_moves_the_mean_point_one_radius_along_the_mean_direction() {
        // Directions (1, 0) and (0, 1): their mean (0.5, 0.5) has norm 0.707, and the push is
        // along its unit vector.
        let hit = |point, direction| FloorHit {
            point,
            radius: 0.2,
            direction,
            reading: 0,
        };
        let p = pushed_out(&[hit([1.0, 0.0], [1.0, 0.0]), hit([0.0, 1.0], [0.0, 1.0])]).unwrap();
        let want = 0.5 + 0.2 * std::f32::consts::FRAC_1_SQRT_2;
        assert!(
            (p[0] - want).abs() < 1e-6 && (p[1] - want).abs() < 1e-6,
            "{p:?}"
        );
        assert_eq!(pushed_out(&[]), None);
    }

    #[test]
    fn the_detectors_on_an_observation_find_the_body() {
        use insideout_env::{Label, Reading, Status};
        let (c, r) = ([1.2f32, 0.8f32], 0.2f32);
        let bearing = c[1].atan2(c[0]) + std::f32::consts::PI;
        let reading = |a: f32| {
            let t = bearing + a;
            let p = [c[0] + r * t.cos(), c[1] + r * t.sin(), 1.0];
            let n = (p[0] * p[0] + p[1] * p[1] + (p[2] - 1.0).powi(2)).sqrt();
            Reading {
                distance: n,
                origin: [0.0, 0.0, 1.0],
                direction: [p[0] / n, p[1] / n, 0.0],
                up: [0.0, 0.0, 1.0],
                point: p,
                status: Status::Valid,
                sigma: 0.01,
            }
        };
        let seen = Observation {
            readings: [-0.5f32, -0.2, 0.1, 0.4]
                .iter()
                .map(|a| reading(*a))
                .collect(),
            ..Observation::default()
        };
        let person = [Label::Human; 4];
        let err = |p: [f32; 2]| (p[0] - c[0]).hypot(p[1] - c[1]);
        let exact = CircleFitConfig::default().for_true_hits();
        let fit = circle_fit(&seen, &person, &exact).unwrap();
        let push = pushed_out_mean(&seen, &person, &exact).unwrap();
        assert!(err(fit) < 0.002, "circle fit {fit:?}");
        // The pushed-out mean sits near the body but not on its centre (the arc's mean point
        // lies inside the circle).
        assert!(err(push) > 0.005 && err(push) < 0.05, "pushed out {push:?}");
        let unseen = Observation {
            readings: vec![reading(0.0)],
            ..Observation::default()
        };
        assert_eq!(circle_fit(&unseen, &[Label::Static], &exact), None);
        assert_eq!(pushed_out_mean(&unseen, &[Label::Static], &exact), None);
        // The same returns classed as anything but the person give no detection either.
        for l in [Label::Robot, Label::Static, Label::NoReturn, Label::Dropout] {
            assert_eq!(circle_fit(&seen, &[l; 4], &exact), None, "{l:?}");
        }
    }
}
