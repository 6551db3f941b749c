//! The particle cloud: states stored as a structure of arrays (one `Vec<f32>` per component)
//! so the per-particle loops vectorise, log-weights kept max-shifted (no weight underflows to
//! zero), and the passes the SIR core is made of — initialise, move and weigh, normalise (with
//! the moments), resample. Work is split into [`CHUNK`]-sized chunks, each with its own
//! generator, so results do not depend on the thread count.

use insideout_env::{Footprints, Room};
use rand::RngExt;

use crate::chunk::{CHUNK, chunk_rng, map_chunks};
use crate::error::TrackError;
use crate::estimate::Estimate;
use crate::fast_math;
use crate::likelihood::{Likelihood, ParticleView};
use crate::moments::{ChunkMoments, LANES, chunk_moments, combine_moments};
use crate::motion::MotionStep;
use crate::normal;
use crate::resampling::{Resampling, resample_into};
use crate::room::{keep_clear, reflect};

/// Particle states, structure of arrays, world frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Particles {
    /// Position x (m).
    pub x: Vec<f32>,
    /// Position y (m).
    pub y: Vec<f32>,
    /// Velocity x (m/s).
    pub vx: Vec<f32>,
    /// Velocity y (m/s).
    pub vy: Vec<f32>,
    /// Body radius (m), a static state of models that estimate the person's size (the ray
    /// filter); 0 where the model does not.
    pub radius: Vec<f32>,
}

impl Particles {
    fn zeros(n: usize) -> Self {
        Particles {
            x: vec![0.0; n],
            y: vec![0.0; n],
            vx: vec![0.0; n],
            vy: vec![0.0; n],
            radius: vec![0.0; n],
        }
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }
}

/// The prior of the per-particle body radius and how it moves: drawn uniformly from
/// `[min, max]` (m) when the cloud is initialised (kept through a restart of a locked
/// filter), a random walk of `jitter` m/√s mirrored into the range each step, and after each
/// resampling the Liu–West kernel that re-spreads duplicated copies while keeping the cloud's
/// spread (at least `spread_min`), so resampling cannot collapse the radius to one value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RadiusPrior {
    /// Smallest radius (m).
    pub min: f32,
    /// Largest radius (m).
    pub max: f32,
    /// Random-walk intensity (m/√s).
    pub jitter: f32,
    /// Smallest spread (m) the resampling kernel keeps; 0 = no kernel.
    pub spread_min: f32,
}

/// What one move-and-weigh pass found.
pub(crate) struct Weighing {
    /// Largest gate statistic over all particles (`-inf` without a likelihood).
    pub gate_max: f32,
    /// Largest log-weight (NaN or `-inf` when the weights are degenerate).
    pub logw_max: f32,
    /// Without a likelihood the weights do not change, so the pass also takes the moved
    /// cloud's moments: its estimate. `None` with a likelihood (see [`Cloud::normalise`]).
    pub estimate: Option<Estimate>,
}

/// The cloud, its weights and scratch buffers (reused across steps, so a step does not
/// allocate beyond rayon's per-chunk bookkeeping and the likelihood's own scratch).
#[derive(Clone, Debug)]
pub(crate) struct Cloud {
    pub p: Particles,
    /// Scratch for the normal draws, and the target of resampling.
    spare: Particles,
    /// Log-weights, shifted so the largest is 0 after each correction.
    pub logw: Vec<f32>,
    /// Unnormalised weights `exp(logw)`, with sum `wsum`.
    pub w: Vec<f32>,
    wsum: f64,
    idx: Vec<u32>,
    cum: Vec<f64>,
    room: Room,
    /// The cell's fixtures, which no particle may stand in (empty by default).
    fixtures: Footprints,
    radius: Option<RadiusPrior>,
}

struct ChunkMut<'a> {
    x: &'a mut [f32],
    y: &'a mut [f32],
    vx: &'a mut [f32],
    vy: &'a mut [f32],
    r: &'a mut [f32],
    logw: &'a mut [f32],
    w: &'a [f32],
    /// Scratch for the normal draws (the spare arrays, free outside resampling).
    n: [&'a mut [f32]; 5],
}

impl Cloud {
    /// `n` particles at the origin with equal weights; initialise before use.
    pub fn new(n: usize, room: Room, radius: Option<RadiusPrior>) -> Self {
        Cloud {
            p: Particles::zeros(n),
            spare: Particles::zeros(n),
            logw: vec![0.0; n],
            w: vec![1.0; n],
            wsum: n as f64,
            idx: vec![0; n],
            cum: Vec::with_capacity(n),
            room,
            fixtures: Footprints::default(),
            radius,
        }
    }

    /// Confines the cloud to the floor clear of `fixtures` too; takes effect at the next
    /// initialisation and move.
    pub fn set_fixtures(&mut self, fixtures: Footprints) {
        self.fixtures = fixtures;
    }

    pub fn len(&self) -> usize {
        self.p.len()
    }

    pub fn room(&self) -> &Room {
        &self.room
    }

    fn chunks(&mut self) -> Vec<ChunkMut<'_>> {
        let p = &mut self.p;
        let s = &mut self.spare;
        p.x.chunks_mut(CHUNK)
            .zip(p.y.chunks_mut(CHUNK))
            .zip(p.vx.chunks_mut(CHUNK))
            .zip(p.vy.chunks_mut(CHUNK))
            .zip(p.radius.chunks_mut(CHUNK))
            .zip(self.logw.chunks_mut(CHUNK))
            .zip(self.w.chunks(CHUNK))
            .zip(s.x.chunks_mut(CHUNK))
            .zip(s.y.chunks_mut(CHUNK))
            .zip(s.vx.chunks_mut(CHUNK))
            .zip(s.vy.chunks_mut(CHUNK))
            .zip(s.radius.chunks_mut(CHUNK))
            .map(
                |(((((((((((x, y), vx), vy), r), logw), w), n0), n1), n2), n3), n4)| ChunkMut {
                    x,
                    y,
                    vx,
                    vy,
                    r,
                    logw,
                    w,
                    n: [n0, n1, n2, n3, n4],
                },
            )
            .collect()
    }

    fn reset_weights(&mut self) {
        self.logw.fill(0.0);
        self.w.fill(1.0);
        self.wsum = self.len() as f64;
    }

    /// Gaussian cloud around `centre` (m) with zero-mean velocities of spread `vel_sigma`
    /// (m/s), folded into the room; radii from their prior, or, with `keep_radius`, as they
    /// were (a restart after losing the position need not forget the person's size).
    pub fn init_gaussian(
        &mut self,
        centre: [f32; 2],
        pos_sigma: f32,
        vel_sigma: f32,
        keep_radius: bool,
        seed: u64,
    ) {
        let (room, radius) = (self.room, self.radius);
        // Moved out for the chunks' closure, which borrows the particles; put back below.
        let fixtures = std::mem::take(&mut self.fixtures);
        map_chunks(self.chunks(), |c, ch| {
            let mut rng = chunk_rng(seed, c);
            normal::fill_pairs(&mut rng, ch.x, ch.y);
            normal::fill_pairs(&mut rng, ch.vx, ch.vy);
            for i in 0..ch.x.len() {
                ch.x[i] = centre[0] + pos_sigma * ch.x[i];
                ch.y[i] = centre[1] + pos_sigma * ch.y[i];
                ch.vx[i] *= vel_sigma;
                ch.vy[i] *= vel_sigma;
            }
            reflect(&room, ch.x, ch.y, ch.vx, ch.vy);
            keep_clear(&fixtures, ch.x, ch.y, ch.vx, ch.vy);
            if !keep_radius {
                init_radius(radius, &mut rng, ch.r);
            }
        });
        self.fixtures = fixtures;
        self.reset_weights();
    }

    /// The prior: uniform over the room, zero-mean Gaussian velocities, radii from their
    /// prior.
    pub fn init_uniform(&mut self, vel_sigma: f32, seed: u64) {
        let (room, radius) = (self.room, self.radius);
        let fixtures = std::mem::take(&mut self.fixtures);
        map_chunks(self.chunks(), |c, ch| {
            let mut rng = chunk_rng(seed, c);
            normal::fill_pairs(&mut rng, ch.vx, ch.vy);
            let h = room.half;
            for i in 0..ch.x.len() {
                let mut p = [0.0f32; 2];
                // Rejection from the square; the disc covers under 10% of it by default.
                for _ in 0..64 {
                    p = [rng.random_range(-h..=h), rng.random_range(-h..=h)];
                    if room.contains(p) && fixtures.contains(p) {
                        break;
                    }
                }
                let p = room.project(fixtures.project(p));
                ch.x[i] = p[0];
                ch.y[i] = p[1];
                ch.vx[i] *= vel_sigma;
                ch.vy[i] *= vel_sigma;
            }
            init_radius(radius, &mut rng, ch.r);
        });
        self.fixtures = fixtures;
        self.reset_weights();
    }

    /// Moves every particle by `motion` over `dt` seconds (none: weigh where they are),
    /// reflects it at the room's edges, diffuses its radius, and adds the log-likelihood (if
    /// any) to its log-weight.
    pub fn predict_weigh<L: Likelihood>(
        &mut self,
        motion: Option<&MotionStep>,
        dt: f32,
        seed: u64,
        ll: Option<&L>,
    ) -> Weighing {
        let room = self.room;
        let fixtures = std::mem::take(&mut self.fixtures);
        let jitter = self
            .radius
            .filter(|r| r.jitter > 0.0 && dt > 0.0 && motion.is_some())
            .map(|r| (r, r.jitter * dt.sqrt()));
        // Reference for the moments: particle 0 before the move, a few cm from after it.
        let p = &self.p;
        let r = [p.x[0], p.y[0], p.vx[0], p.vy[0]];
        let parts = map_chunks(self.chunks(), |c, ch| {
            let mut rng = chunk_rng(seed, c);
            let [n0, n1, n2, n3, n4] = ch.n;
            if let Some(m) = motion {
                m.propagate(
                    &mut rng,
                    ch.x,
                    ch.y,
                    ch.vx,
                    ch.vy,
                    [&mut *n0, &mut *n1, &mut *n2, &mut *n3],
                );
                reflect(&room, ch.x, ch.y, ch.vx, ch.vy);
                keep_clear(&fixtures, ch.x, ch.y, ch.vx, ch.vy);
            }
            if let Some((prior, sd)) = jitter {
                let k = ch.r.len();
                normal::fill_pairs(&mut rng, &mut n4[..k], &mut n0[..k]);
                diffuse_radius(prior, sd, ch.r, &n4[..k]);
            }
            let view = ParticleView {
                x: ch.x,
                y: ch.y,
                vx: ch.vx,
                vy: ch.vy,
                radius: ch.r,
            };
            let (gate, moments) = match ll {
                Some(l) => (l.add(view, ch.logw), None),
                None => (
                    f32::NEG_INFINITY,
                    Some(chunk_moments(ch.x, ch.y, ch.vx, ch.vy, ch.w, r)),
                ),
            };
            let (lmax, nan) = max_and_nan(ch.logw);
            (gate, if nan { f32::NAN } else { lmax }, moments)
        });
        self.fixtures = fixtures;
        let estimate = ll
            .is_none()
            .then(|| combine_moments(parts.iter().filter_map(|p| p.2.as_ref()), r, self.wsum));
        let (gate_max, logw_max) = parts.iter().fold(
            (f32::NEG_INFINITY, f32::NEG_INFINITY),
            |(ga, la), &(g, l, _)| {
                let l = if l.is_nan() || la.is_nan() {
                    f32::NAN
                } else {
                    la.max(l)
                };
                (ga.max(g), l)
            },
        );
        Weighing {
            gate_max,
            logw_max,
            estimate,
        }
    }

    /// Undoes a weighing whose measurement was set aside: the log-weights again those of the
    /// weights (which only [`Cloud::normalise`] changes).
    pub fn unweigh(&mut self) {
        for (l, w) in self.logw.iter_mut().zip(&self.w) {
            *l = w.ln();
        }
    }

    /// Turns log-weights into weights shifted by `logw_max` and, in the same pass, takes the
    /// weighted moments (the estimate is read before any resampling, which would only add
    /// noise to it). Returns the effective sample size `1 / sum(w_n^2)` of the normalised
    /// weights and the estimate, or `None` when the weights are degenerate.
    pub fn normalise(&mut self, logw_max: f32) -> Option<(f32, Estimate)> {
        if !logw_max.is_finite() {
            return None;
        }
        let p = &self.p;
        let r = [p.x[0], p.y[0], p.vx[0], p.vy[0]];
        let items: Vec<_> = self
            .logw
            .chunks_mut(CHUNK)
            .zip(self.w.chunks_mut(CHUNK))
            .zip(p.x.chunks(CHUNK))
            .zip(p.y.chunks(CHUNK))
            .zip(p.vx.chunks(CHUNK))
            .zip(p.vy.chunks(CHUNK))
            .collect();
        let parts = map_chunks(items, |_, (((((lw, w), x), y), vx), vy)| {
            for (l, wi) in lw.iter_mut().zip(w.iter_mut()) {
                *l -= logw_max;
                *wi = fast_math::exp(*l);
            }
            let (mut s1, mut s2) = ([0.0f32; LANES], [0.0f32; LANES]);
            let blocks = w.chunks_exact(LANES);
            let tail = blocks.remainder();
            for b in blocks {
                for l in 0..LANES {
                    s1[l] += b[l];
                    s2[l] += b[l] * b[l];
                }
            }
            let s1 = s1.iter().sum::<f32>() + tail.iter().sum::<f32>();
            let s2 = s2.iter().sum::<f32>() + tail.iter().map(|e| e * e).sum::<f32>();
            (s1 as f64, s2 as f64, chunk_moments(x, y, vx, vy, w, r))
        });
        let (s1, s2) = parts.iter().fold((0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
        if !(s1.is_finite() && s1 > 0.0 && s2 > 0.0) {
            return None;
        }
        self.wsum = s1;
        let est = combine_moments(parts.iter().map(|p| &p.2), r, s1);
        Some(((s1 * s1 / s2) as f32, est))
    }

    /// Draws a new equally weighted cloud by `scheme`.
    pub fn resample(&mut self, scheme: Resampling, seed: u64) -> Result<(), TrackError> {
        resample_into(scheme, &self.w, seed, &mut self.cum, &mut self.idx)?;
        let src = &self.p;
        let s = &mut self.spare;
        let items: Vec<_> =
            s.x.chunks_mut(CHUNK)
                .zip(s.y.chunks_mut(CHUNK))
                .zip(s.vx.chunks_mut(CHUNK))
                .zip(s.vy.chunks_mut(CHUNK))
                .zip(s.radius.chunks_mut(CHUNK))
                .zip(self.idx.chunks(CHUNK))
                .collect();
        map_chunks(items, |_, (((((x, y), vx), vy), r), idx)| {
            for (j, &i) in idx.iter().enumerate() {
                let i = i as usize;
                x[j] = src.x[i];
                y[j] = src.y[i];
                vx[j] = src.vx[i];
                vy[j] = src.vy[i];
                r[j] = src.radius[i];
            }
        });
        std::mem::swap(&mut self.p, &mut self.spare);
        self.reset_weights();
        self.regularise_radius(seed);
        Ok(())
    }

    /// The Liu–West kernel on the radius after resampling (Liu & West 2001): every copy is
    /// pulled toward the cloud's mean radius by `1 - a` and jittered by `√(1 - a²)` times its
    /// spread, which keeps the cloud's mean and spread (so a static state is neither forgotten
    /// nor collapsed onto the few values that survived), with the spread held at least
    /// `spread_min`.
    fn regularise_radius(&mut self, seed: u64) {
        const A: f32 = KERNEL_A;
        let Some(prior) = self.radius.filter(|p| p.spread_min > 0.0 && p.max > p.min) else {
            return;
        };
        let r = &mut self.p.radius;
        let n = r.len() as f64;
        let m = r.iter().map(|&v| v as f64).sum::<f64>() / n;
        let var = r.iter().map(|&v| (v as f64 - m).powi(2)).sum::<f64>() / n;
        let sd = (var.sqrt() as f32).max(prior.spread_min);
        let (m, k) = ((1.0 - A) * m as f32, (1.0 - A * A).sqrt() * sd);
        let noise = &mut self.spare.x;
        let items: Vec<_> = r.chunks_mut(CHUNK).zip(noise.chunks_mut(CHUNK)).collect();
        let seed = crate::chunk::stage_seed(seed, 17);
        map_chunks(items, |c, (r, nz)| {
            let mut rng = chunk_rng(seed, c);
            let half = nz.len() / 2;
            let (a, b) = nz.split_at_mut(half);
            normal::fill_pairs(&mut rng, a, &mut b[..half]);
            if nz.len() % 2 == 1 {
                let last = nz.len() - 1;
                let (a, b) = nz.split_at_mut(last);
                normal::fill_pairs(&mut rng, &mut a[..1], b);
            }
            for (ri, &ni) in r.iter_mut().zip(nz.iter()) {
                *ri = A * *ri + m + k * ni;
            }
            mirror(prior, r);
        });
    }

    /// Weighted mean and covariance of the cloud.
    pub fn estimate(&self) -> Estimate {
        let p = &self.p;
        let r = [p.x[0], p.y[0], p.vx[0], p.vy[0]];
        let items: Vec<_> =
            p.x.chunks(CHUNK)
                .zip(p.y.chunks(CHUNK))
                .zip(p.vx.chunks(CHUNK))
                .zip(p.vy.chunks(CHUNK))
                .zip(self.w.chunks(CHUNK))
                .collect();
        let parts: Vec<ChunkMoments> = map_chunks(items, |_, ((((x, y), vx), vy), w)| {
            chunk_moments(x, y, vx, vy, w, r)
        });
        combine_moments(parts.iter(), r, self.wsum)
    }

    /// Weighted mean of the radius state (m).
    pub fn mean_radius(&self) -> f32 {
        let s: f64 = self
            .p
            .radius
            .iter()
            .zip(&self.w)
            .map(|(&r, &w)| r as f64 * w as f64)
            .sum();
        (s / self.wsum) as f32
    }

    /// Read access to one chunk for the tests of this crate.
    #[cfg(test)]
    pub fn view(&self) -> ParticleView<'_> {
        ParticleView {
            x: &self.p.x,
            y: &self.p.y,
            vx: &self.p.vx,
            vy: &self.p.vy,
            radius: &self.p.radius,
        }
    }
}

/// Radii drawn uniformly from the prior (0 without one).
fn init_radius<R: rand::Rng>(prior: Option<RadiusPrior>, rng: &mut R, r: &mut [f32]) {
    match prior {
        Some(p) if p.max > p.min => r
            .iter_mut()
            .for_each(|v| *v = rng.random_range(p.min..p.max)),
        Some(p) => r.fill(p.min),
        None => r.fill(0.0),
    }
}

/// The Liu–West kernel's shrinkage `a` (Liu & West 2001 suggest 0.95–0.99): each
/// resampling moves a copy 5% of the way to the mean, which re-spreads duplicated radii within
/// a few resamplings.
const KERNEL_A: f32 = 0.95;

/// One random-walk step of the radii (`sd` m per step, standard normals `n`), mirrored at the
/// prior's bounds.
fn diffuse_radius(prior: RadiusPrior, sd: f32, r: &mut [f32], n: &[f32]) {
    for (ri, &ni) in r.iter_mut().zip(n) {
        *ri += sd * ni;
    }
    mirror(prior, r);
}

/// Mirrors the radii into the prior's range.
fn mirror(prior: RadiusPrior, r: &mut [f32]) {
    let (lo, hi) = (prior.min, prior.max);
    for ri in r.iter_mut() {
        let v = *ri;
        let v = if v < lo { 2.0 * lo - v } else { v };
        let v = if v > hi { 2.0 * hi - v } else { v };
        *ri = v.clamp(lo, hi);
    }
}

/// The largest value and whether any is NaN (NaN is not ordered, so it is looked for
/// explicitly: one NaN particle poisons the weight sum).
fn max_and_nan(v: &[f32]) -> (f32, bool) {
    let mut m = [f32::NEG_INFINITY; LANES];
    let mut nan = [false; LANES];
    let blocks = v.chunks_exact(LANES);
    let tail = blocks.remainder();
    for b in blocks {
        for l in 0..LANES {
            m[l] = if b[l] > m[l] { b[l] } else { m[l] };
            nan[l] |= b[l].is_nan();
        }
    }
    let mut best = m.iter().fold(f32::NEG_INFINITY, |a, &b| a.max(b));
    let mut any_nan = nan.iter().any(|&b| b);
    for &t in tail {
        best = best.max(t);
        any_nan |= t.is_nan();
    }
    (best, any_nan)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::ConstantVelocity;

    struct Near([f32; 2], f32);
    impl Likelihood for Near {
        fn add(&self, p: ParticleView<'_>, logw: &mut [f32]) -> f32 {
            let mut g = f32::NEG_INFINITY;
            for ((x, y), lw) in p.x.iter().zip(p.y).zip(logw) {
                let (dx, dy) = (x - self.0[0], y - self.0[1]);
                let l = -0.5 * (dx * dx + dy * dy) / (self.1 * self.1);
                *lw += l;
                g = g.max(l);
            }
            g
        }
    }

    fn cv() -> MotionStep {
        let m = ConstantVelocity {
            accel_sigma: 0.7,
            damping_tau: Some(2.0),
        };
        MotionStep::ConstantVelocity(m.step(0.03))
    }

    fn run(threads: usize, n: usize) -> (Particles, Estimate) {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let prior = RadiusPrior {
                min: 0.15,
                max: 0.25,
                jitter: 0.01,
                spread_min: 0.005,
            };
            let mut s = Cloud::new(n, Room::default(), Some(prior));
            s.init_uniform(0.7, 1);
            for step in 0..5u64 {
                let w =
                    s.predict_weigh(Some(&cv()), 0.03, 100 + step, Some(&Near([1.0, 1.0], 0.1)));
                s.normalise(w.logw_max).unwrap();
                s.resample(Resampling::Systematic, 200 + step).unwrap();
            }
            (s.p.clone(), s.estimate())
        })
    }

    #[test]
    fn results_do_not_depend_on_thread_count() {
        let (a, ea) = run(1, 3 * CHUNK + 17);
        let (b, eb) = run(2, 3 * CHUNK + 17);
        assert_eq!(a, b);
        assert_eq!(ea, eb);
        assert!(
            (ea.mean[0] - 1.0).abs() < 0.02 && (ea.mean[1] - 1.0).abs() < 0.02,
            "{ea:?}"
        );
        assert!(a.radius.iter().all(|r| (0.15..=0.25).contains(r)));
    }

    #[test]
    fn weighted_moments_are_right() {
        let mut s = Cloud::new(4, Room::default(), None);
        s.p.x = vec![1.0, 1.0, 1.5, 1.5];
        s.p.y = vec![-1.0, -1.2, -1.0, -1.2];
        s.logw = vec![0.0, 0.0, 3f32.ln(), 3f32.ln()];
        let (ess, fused) = s.normalise(3f32.ln()).unwrap();
        // Weights [1,1,3,3]/8: ESS = 1 / (2/64 + 18/64) = 3.2.
        assert!((ess - 3.2).abs() < 1e-4, "{ess}");
        let e = s.estimate();
        assert_eq!(
            fused, e,
            "the normalising pass's moments are the estimate's"
        );
        assert!(
            (e.mean[0] - 1.375).abs() < 1e-5 && (e.mean[1] + 1.1).abs() < 1e-5,
            "{e:?}"
        );
        // var x = E[x²] - E[x]² = 0.0469 (two-point 1 / 1.5 with p = 0.25 / 0.75).
        assert!((e.cov[0][0] - 0.046875).abs() < 1e-5 && (e.cov[1][1] - 0.01).abs() < 1e-5);
        assert!(e.cov[0][1].abs() < 1e-6);
    }

    #[test]
    fn nan_log_weights_are_reported_degenerate() {
        let mut s = Cloud::new(10, Room::default(), None);
        s.init_uniform(0.5, 3);
        s.logw[4] = f32::NAN;
        let w = s.predict_weigh::<Near>(Some(&cv()), 0.03, 1, None);
        assert!(w.logw_max.is_nan());
        assert!(s.normalise(w.logw_max).is_none());
        assert!(s.normalise(f32::NEG_INFINITY).is_none());
    }

    #[test]
    fn radius_diffuses_inside_its_prior_and_keeps_its_spread() {
        let prior = RadiusPrior {
            min: 0.15,
            max: 0.25,
            jitter: 0.05,
            spread_min: 0.0,
        };
        let mut s = Cloud::new(20_000, Room::default(), Some(prior));
        s.init_uniform(0.5, 3);
        let mean0 = s.mean_radius();
        // Uniform on [0.15, 0.25]: mean 0.2, sd 0.1/√12 = 0.0289.
        assert!((mean0 - 0.2).abs() < 0.002, "{mean0}");
        for k in 0..100 {
            s.predict_weigh::<Near>(Some(&cv()), 0.03, k, None);
        }
        let r = &s.view().radius;
        assert!(r.iter().all(|v| (0.15..=0.25).contains(v)));
        // A walk mirrored in the range keeps the uniform law.
        let m = r.iter().sum::<f32>() / r.len() as f32;
        let sd = (r.iter().map(|v| (v - m).powi(2)).sum::<f32>() / r.len() as f32).sqrt();
        assert!(
            (m - 0.2).abs() < 0.002 && (sd - 0.0289).abs() < 0.002,
            "{m} {sd}"
        );
        let mut fixed = Cloud::new(8, Room::default(), None);
        fixed.init_uniform(0.5, 3);
        assert!(fixed.p.radius.iter().all(|&r| r == 0.0));
    }
}
