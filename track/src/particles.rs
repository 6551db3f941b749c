//! The particle cloud, stored as a structure of arrays (one `Vec<f32>` per state component) so
//! the per-particle loops vectorise, and the SIR machinery every particle filter here shares:
//! predict, weigh (log domain, max-shifted, so no weight underflows to zero), effective sample
//! size, resampling and the weighted moments. Work is split into [`CHUNK`]-sized chunks, each
//! with its own generator, so results do not depend on the thread count.

use rand::RngExt;

use crate::chunk::{CHUNK, chunk_rng, map_chunks};
use crate::error::TrackError;
use crate::estimate::Estimate;
use crate::fast_math;
use crate::motion::Motion;
use crate::normal;
use crate::random_turn::{RandomTurn, TurnStep};
use crate::resampling::{Resampling, resample_into};
use crate::workspace::Workspace;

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
}

impl Particles {
    fn zeros(n: usize) -> Self {
        Particles {
            x: vec![0.0; n],
            y: vec![0.0; n],
            vx: vec![0.0; n],
            vy: vec![0.0; n],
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

/// A log-likelihood the set adds to each particle's log-weight: called once per chunk with the
/// predicted positions `(x, y)`, it adds `ln p(z | particle)` into `logw` and returns the
/// chunk's maximum of the statistic the filter gates re-initialisation on.
pub(crate) trait Likelihood: Sync {
    fn add(&self, x: &[f32], y: &[f32], logw: &mut [f32]) -> f32;
}

/// How particles move in one step.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Propagation {
    /// Constant velocity (optionally damped) with white acceleration.
    Linear(Motion),
    /// The random-turn walk.
    Turn(TurnStep),
}

impl Propagation {
    /// The random-turn walk when given, else constant velocity with white acceleration of
    /// density `accel_sigma²` and optional damping.
    pub fn new(
        dt: f32,
        accel_sigma: f32,
        damping_tau: Option<f32>,
        random_turn: Option<&RandomTurn>,
    ) -> Self {
        match random_turn {
            Some(t) => Propagation::Turn(t.step(dt)),
            None => Propagation::Linear(Motion::new(dt, accel_sigma, damping_tau)),
        }
    }
}

/// What one predict-and-weigh pass found.
pub(crate) struct Weighing {
    /// Largest gate statistic over all particles (`-inf` without a likelihood).
    pub gate_max: f32,
    /// Largest log-weight (NaN or `-inf` when the weights are degenerate).
    pub logw_max: f32,
    /// Without a likelihood the weights do not change, so the pass also takes the moved
    /// cloud's moments: its estimate. `None` with a likelihood (see [`ParticleSet::normalise`]).
    pub estimate: Option<Estimate>,
}

/// The cloud, its weights and scratch buffers (reused across steps, so a step does not
/// allocate beyond rayon's per-chunk bookkeeping).
#[derive(Clone, Debug)]
pub(crate) struct ParticleSet {
    pub p: Particles,
    spare: Particles,
    /// Log-weights, shifted so the largest is 0 after each correction.
    pub logw: Vec<f32>,
    /// Unnormalised weights `exp(logw)`, with sum `wsum`.
    pub w: Vec<f32>,
    wsum: f64,
    idx: Vec<u32>,
    cum: Vec<f64>,
    pub ws: Workspace,
}

struct ChunkMut<'a> {
    x: &'a mut [f32],
    y: &'a mut [f32],
    vx: &'a mut [f32],
    vy: &'a mut [f32],
    logw: &'a mut [f32],
    w: &'a [f32],
    /// Scratch for the normal draws (the spare arrays, free outside resampling).
    nx: &'a mut [f32],
    ny: &'a mut [f32],
    nvx: &'a mut [f32],
    nvy: &'a mut [f32],
}

impl ParticleSet {
    pub fn new(n: usize, ws: Workspace) -> Self {
        ParticleSet {
            p: Particles::zeros(n),
            spare: Particles::zeros(n),
            logw: vec![0.0; n],
            w: vec![1.0; n],
            wsum: n as f64,
            idx: vec![0; n],
            cum: Vec::with_capacity(n),
            ws,
        }
    }

    pub fn len(&self) -> usize {
        self.p.len()
    }

    fn chunks(&mut self) -> Vec<ChunkMut<'_>> {
        let p = &mut self.p;
        p.x.chunks_mut(CHUNK)
            .zip(p.y.chunks_mut(CHUNK))
            .zip(p.vx.chunks_mut(CHUNK))
            .zip(p.vy.chunks_mut(CHUNK))
            .zip(self.logw.chunks_mut(CHUNK))
            .zip(self.w.chunks(CHUNK))
            .zip(self.spare.x.chunks_mut(CHUNK))
            .zip(self.spare.y.chunks_mut(CHUNK))
            .zip(self.spare.vx.chunks_mut(CHUNK))
            .zip(self.spare.vy.chunks_mut(CHUNK))
            .map(
                |(((((((((x, y), vx), vy), logw), w), nx), ny), nvx), nvy)| ChunkMut {
                    x,
                    y,
                    vx,
                    vy,
                    logw,
                    w,
                    nx,
                    ny,
                    nvx,
                    nvy,
                },
            )
            .collect()
    }

    fn reset_weights(&mut self) {
        self.logw.fill(0.0);
        self.w.fill(1.0);
        self.wsum = self.len() as f64;
    }

    /// Gaussian cloud around `centre` (m) with velocities around `vel` (m/s), folded into the
    /// workspace.
    pub fn init_gaussian(
        &mut self,
        centre: [f32; 2],
        pos_sigma: f32,
        vel: [f32; 2],
        vel_sigma: f32,
        seed: u64,
    ) {
        let ws = self.ws;
        map_chunks(self.chunks(), |c, ch| {
            let mut rng = chunk_rng(seed, c);
            normal::fill_pairs(&mut rng, ch.x, ch.y);
            normal::fill_pairs(&mut rng, ch.vx, ch.vy);
            for i in 0..ch.x.len() {
                ch.x[i] = centre[0] + pos_sigma * ch.x[i];
                ch.y[i] = centre[1] + pos_sigma * ch.y[i];
                ch.vx[i] = vel[0] + vel_sigma * ch.vx[i];
                ch.vy[i] = vel[1] + vel_sigma * ch.vy[i];
            }
            ws.reflect(ch.x, ch.y, ch.vx, ch.vy);
        });
        self.reset_weights();
    }

    /// The prior: uniform over the workspace, zero-mean Gaussian velocities.
    pub fn init_uniform(&mut self, vel_sigma: f32, seed: u64) {
        let ws = self.ws;
        map_chunks(self.chunks(), |c, ch| {
            let mut rng = chunk_rng(seed, c);
            normal::fill_pairs(&mut rng, ch.vx, ch.vy);
            for i in 0..ch.x.len() {
                let mut p = [0.0f32; 2];
                // Rejection from the square; the disc covers under 10% of it by default.
                for _ in 0..64 {
                    p = [
                        rng.random_range(-ws.half..=ws.half),
                        rng.random_range(-ws.half..=ws.half),
                    ];
                    if ws.contains(p) {
                        break;
                    }
                }
                let p = ws.project(p);
                ch.x[i] = p[0];
                ch.y[i] = p[1];
                ch.vx[i] *= vel_sigma;
                ch.vy[i] *= vel_sigma;
            }
        });
        self.reset_weights();
    }

    /// Moves every particle by the motion model, reflects it at the workspace edges, and adds
    /// the log-likelihood (if any) to its log-weight.
    pub fn predict_weigh<L: Likelihood>(
        &mut self,
        m: &Propagation,
        seed: u64,
        ll: Option<&L>,
    ) -> Weighing {
        let ws = self.ws;
        let m = *m;
        // Reference for the moments: particle 0 before the move, a few cm from after it.
        let p = &self.p;
        let r = [p.x[0], p.y[0], p.vx[0], p.vy[0]];
        let parts = map_chunks(self.chunks(), |c, ch| {
            let mut rng = chunk_rng(seed, c);
            match m {
                Propagation::Linear(m) => {
                    move_linear(&m, &mut rng, ch.x, ch.y, ch.vx, ch.vy, ch.nx, ch.ny)
                }
                Propagation::Turn(t) => {
                    normal::fill_pairs(&mut rng, ch.nx, ch.ny);
                    normal::fill_pairs(&mut rng, ch.nvx, ch.nvy);
                    move_turn(&t, ch.x, ch.y, ch.vx, ch.vy, [ch.nx, ch.ny, ch.nvx, ch.nvy]);
                }
            }
            ws.reflect(ch.x, ch.y, ch.vx, ch.vy);
            let (gate, moments) = match ll {
                Some(l) => (l.add(ch.x, ch.y, ch.logw), None),
                None => (
                    f32::NEG_INFINITY,
                    Some(chunk_moments(ch.x, ch.y, ch.vx, ch.vy, ch.w, r)),
                ),
            };
            let (lmax, nan) = max_and_nan(ch.logw);
            (gate, if nan { f32::NAN } else { lmax }, moments)
        });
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
                .zip(self.idx.chunks(CHUNK))
                .collect();
        map_chunks(items, |_, ((((x, y), vx), vy), idx)| {
            for (j, &i) in idx.iter().enumerate() {
                let i = i as usize;
                x[j] = src.x[i];
                y[j] = src.y[i];
                vx[j] = src.vx[i];
                vy[j] = src.vy[i];
            }
        });
        std::mem::swap(&mut self.p, &mut self.spare);
        self.reset_weights();
        Ok(())
    }

    /// Weighted mean and covariance of the cloud.
    pub fn estimate(&self) -> Estimate {
        let p = &self.p;
        // Moments about the first particle keep the f32 sums inside a chunk accurate.
        let r = [p.x[0], p.y[0], p.vx[0], p.vy[0]];
        let items: Vec<_> =
            p.x.chunks(CHUNK)
                .zip(p.y.chunks(CHUNK))
                .zip(p.vx.chunks(CHUNK))
                .zip(p.vy.chunks(CHUNK))
                .zip(self.w.chunks(CHUNK))
                .collect();
        let parts = map_chunks(items, |_, ((((x, y), vx), vy), w)| {
            chunk_moments(x, y, vx, vy, w, r)
        });
        combine_moments(parts.iter(), r, self.wsum)
    }
}

/// One chunk's weighted first and second moments about the reference state `r`: the sums of
/// `w d` and of `w d_a d_b` (upper triangle, row-major) with `d = state - r`.
type ChunkMoments = ([f32; 4], [f32; 10]);

/// Constant-velocity step: `x += cx v + k Δv`, `v = cv v + Δv`, `Δv ~ N(0, sv²)` per axis.
#[allow(clippy::too_many_arguments)]
fn move_linear<R: rand::Rng>(
    m: &Motion,
    rng: &mut R,
    x: &mut [f32],
    y: &mut [f32],
    vx: &mut [f32],
    vy: &mut [f32],
    nx: &mut [f32],
    ny: &mut [f32],
) {
    let (cx, cv, sv, k) = (m.cx, m.cv, m.sv(), m.k());
    let n = x.len();
    let (nx, ny) = (&mut nx[..n], &mut ny[..n]);
    if sv > 0.0 {
        normal::fill_pairs(rng, nx, ny);
    } else {
        nx.fill(0.0);
        ny.fill(0.0);
    }
    let (y, vx, vy) = (&mut y[..n], &mut vx[..n], &mut vy[..n]);
    for i in 0..n {
        let dvx = sv * nx[i];
        let dvy = sv * ny[i];
        x[i] += cx * vx[i] + k * dvx;
        y[i] += cx * vy[i] + k * dvy;
        vx[i] = cv * vx[i] + dvx;
        vy[i] = cv * vy[i] + dvy;
    }
}

/// Random-turn step: the velocity turns by `turn_sd n0` and its length relaxes toward the
/// mean speed (noise `speed_sd n1`, clamped); the position moves by the new velocity plus
/// `pos_sd (n2, n3)`.
fn move_turn(
    t: &TurnStep,
    x: &mut [f32],
    y: &mut [f32],
    vx: &mut [f32],
    vy: &mut [f32],
    noise: [&mut [f32]; 4],
) {
    let n = x.len();
    let [n0, n1, n2, n3] = noise;
    let (n0, n1, n2, n3) = (&n0[..n], &n1[..n], &n2[..n], &n3[..n]);
    let (y, vx, vy) = (&mut y[..n], &mut vx[..n], &mut vy[..n]);
    for i in 0..n {
        let s = (vx[i] * vx[i] + vy[i] * vy[i]).sqrt();
        // A particle at rest has no heading: give it one (+x) rather than keep it still.
        let moving = s > 1e-6;
        let inv = 1.0 / s.max(1e-6);
        let (ux, uy) = if moving {
            (vx[i] * inv, vy[i] * inv)
        } else {
            (1.0, 0.0)
        };
        let (sn, cs) = fast_math::sin_cos(t.turn_sd * n0[i]);
        let s2 = (t.speed_mean + (s - t.speed_mean) * t.decay + t.speed_sd * n1[i])
            .clamp(t.speed_min, t.speed_max);
        let (wx, wy) = (s2 * (ux * cs - uy * sn), s2 * (ux * sn + uy * cs));
        vx[i] = wx;
        vy[i] = wy;
        x[i] += wx * t.dt + t.pos_sd * n2[i];
        y[i] += wy * t.dt + t.pos_sd * n3[i];
    }
}

/// The largest value and whether any is NaN (NaN is not ordered, so it is looked for
/// explicitly: one NaN particle poisons the weight sum).
pub(crate) fn max_and_nan(v: &[f32]) -> (f32, bool) {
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

/// Accumulator lanes: independent partial sums the compiler keeps in SIMD registers (a single
/// f32 accumulator would serialise the loop, floating-point addition not being associative).
const LANES: usize = 8;

#[inline]
fn chunk_moments(
    x: &[f32],
    y: &[f32],
    vx: &[f32],
    vy: &[f32],
    w: &[f32],
    r: [f32; 4],
) -> ChunkMoments {
    /// The moments of one particle: `w d` (4) and `w d_a d_b` (10).
    #[inline(always)]
    fn terms(p: [f32; 4], wi: f32, r: [f32; 4]) -> [f32; 14] {
        let d = [p[0] - r[0], p[1] - r[1], p[2] - r[2], p[3] - r[3]];
        let wd = [wi * d[0], wi * d[1], wi * d[2], wi * d[3]];
        [
            wd[0],
            wd[1],
            wd[2],
            wd[3],
            wd[0] * d[0],
            wd[0] * d[1],
            wd[0] * d[2],
            wd[0] * d[3],
            wd[1] * d[1],
            wd[1] * d[2],
            wd[1] * d[3],
            wd[2] * d[2],
            wd[2] * d[3],
            wd[3] * d[3],
        ]
    }
    const L: usize = LANES;
    let mut acc = [[0.0f32; L]; 14];
    let blocks = x
        .chunks_exact(L)
        .zip(y.chunks_exact(L))
        .zip(vx.chunks_exact(L))
        .zip(vy.chunks_exact(L))
        .zip(w.chunks_exact(L));
    for ((((bx, by), bvx), bvy), bw) in blocks {
        for l in 0..L {
            let t = terms([bx[l], by[l], bvx[l], bvy[l]], bw[l], r);
            for (a, v) in acc.iter_mut().zip(t) {
                a[l] += v;
            }
        }
    }
    let mut tail = [0.0f32; 14];
    for i in x.len() - x.len() % L..x.len() {
        let t = terms([x[i], y[i], vx[i], vy[i]], w[i], r);
        for (a, v) in tail.iter_mut().zip(t) {
            *a += v;
        }
    }
    let sum = |k: usize| acc[k].iter().sum::<f32>() + tail[k];
    (
        std::array::from_fn(sum),
        std::array::from_fn(|k| sum(k + 4)),
    )
}

/// Mean and covariance from the chunks' moments (summed in f64), the reference and the
/// weight total.
fn combine_moments<'a>(
    parts: impl Iterator<Item = &'a ChunkMoments>,
    r: [f32; 4],
    wsum: f64,
) -> Estimate {
    let mut m = [0.0f64; 4];
    let mut s = [0.0f64; 10];
    for (pm, ps) in parts {
        for a in 0..4 {
            m[a] += pm[a] as f64;
        }
        for a in 0..10 {
            s[a] += ps[a] as f64;
        }
    }
    let mean: [f64; 4] = std::array::from_fn(|a| m[a] / wsum);
    let pairs = [
        (0, 0),
        (0, 1),
        (0, 2),
        (0, 3),
        (1, 1),
        (1, 2),
        (1, 3),
        (2, 2),
        (2, 3),
        (3, 3),
    ];
    let mut cov = [[0.0f32; 4]; 4];
    for (n, &(a, b)) in pairs.iter().enumerate() {
        let mut c = s[n] / wsum - mean[a] * mean[b];
        if a == b {
            c = c.max(0.0);
        }
        cov[a][b] = c as f32;
        cov[b][a] = c as f32;
    }
    Estimate {
        mean: std::array::from_fn(|a| (mean[a] + r[a] as f64) as f32),
        cov,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Near([f32; 2], f32);
    impl Likelihood for Near {
        fn add(&self, x: &[f32], y: &[f32], logw: &mut [f32]) -> f32 {
            let mut g = f32::NEG_INFINITY;
            for i in 0..x.len() {
                let (dx, dy) = (x[i] - self.0[0], y[i] - self.0[1]);
                let l = -0.5 * (dx * dx + dy * dy) / (self.1 * self.1);
                logw[i] += l;
                g = g.max(l);
            }
            g
        }
    }

    fn run(threads: usize, n: usize) -> (Particles, Estimate) {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut s = ParticleSet::new(n, Workspace::default());
            s.init_uniform(0.7, 1);
            let m = Propagation::Linear(Motion::new(0.03, 0.7, Some(2.0)));
            for step in 0..5u64 {
                let w = s.predict_weigh(&m, 100 + step, Some(&Near([1.0, 1.0], 0.1)));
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
            (ea.mean[0] - 1.0).abs() < 0.05 && (ea.mean[1] - 1.0).abs() < 0.05,
            "{ea:?}"
        );
    }

    #[test]
    fn weighted_moments_are_right() {
        let mut s = ParticleSet::new(4, Workspace::default());
        s.p.x = vec![1.0, 1.0, 1.5, 1.5];
        s.p.y = vec![-1.0, -1.2, -1.0, -1.2];
        s.p.vx = vec![0.0; 4];
        s.p.vy = vec![0.0; 4];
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
        let mut s = ParticleSet::new(10, Workspace::default());
        s.init_uniform(0.5, 3);
        s.logw[4] = f32::NAN;
        let w =
            s.predict_weigh::<Near>(&Propagation::Linear(Motion::new(0.03, 0.7, None)), 1, None);
        assert!(w.logw_max.is_nan());
        assert!(s.normalise(w.logw_max).is_none());
        assert!(s.normalise(f32::NEG_INFINITY).is_none());
    }
}
