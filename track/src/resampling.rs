//! Resampling schemes of Arulampalam et al. (2002) / Douc & Cappé (2005). Each draws `N`
//! ancestor indices with `E[count_i] = N w_i`; they differ in variance (systematic lowest in
//! practice, multinomial highest) and cost. Systematic, stratified and multinomial split the
//! output into chunks and run in parallel; residual's deterministic copies run on one thread.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::chunk::{CHUNK, chunk_rng, map_chunks};
use crate::error::TrackError;

/// How ancestors are drawn when the effective sample size falls below the threshold.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Resampling {
    /// One uniform offset, `N` evenly spaced points: O(N), lowest variance. The default, as in
    /// the paper's reference tutorial.
    #[default]
    Systematic,
    /// One uniform point in each of `N` equal strata.
    Stratified,
    /// `floor(N w_i)` copies of each particle, the remainder drawn multinomially from the
    /// residual weights.
    Residual,
    /// `N` independent draws from the weights.
    Multinomial,
}

/// Draws `weights.len()` ancestor indices into `out` (resized). Weights need not be normalised;
/// negative or NaN weights count as zero. `seed` fixes the draw (same seed, same indices,
/// whatever the thread count).
///
/// # Errors
/// [`TrackError::DegenerateWeights`] when no weight is positive and finite in sum.
pub fn resample(
    scheme: Resampling,
    weights: &[f32],
    seed: u64,
    out: &mut Vec<u32>,
) -> Result<(), TrackError> {
    let mut cum = Vec::new();
    out.resize(weights.len(), 0);
    resample_into(scheme, weights, seed, &mut cum, out)
}

/// [`resample`] with a caller-owned cumulative-sum buffer, so the filters do not allocate.
pub(crate) fn resample_into(
    scheme: Resampling,
    weights: &[f32],
    seed: u64,
    cum: &mut Vec<f64>,
    out: &mut [u32],
) -> Result<(), TrackError> {
    let n = weights.len();
    debug_assert_eq!(out.len(), n);
    if n == 0 {
        return Ok(());
    }
    let total = cumulative(weights, cum);
    if !(total.is_finite() && total > 0.0) {
        return Err(TrackError::DegenerateWeights { len: n });
    }
    match scheme {
        Resampling::Systematic | Resampling::Stratified | Resampling::Multinomial => {
            let cum = &cum[..];
            map_chunks(out.chunks_mut(CHUNK).collect(), |c, o: &mut [u32]| {
                let mut rng = chunk_rng(seed, c);
                let k0 = c * CHUNK;
                let step = total / n as f64;
                // Sorted points in [0, total) for this chunk's outputs; the evenly spaced
                // schemes generate them on the fly instead of through a buffer.
                match scheme {
                    Resampling::Systematic => {
                        // One offset for the whole set: every chunk derives the same one.
                        let u: f64 = chunk_rng(seed, usize::MAX).random();
                        walk(cum, |j| ((k0 + j) as f64 + u) * step, o);
                    }
                    Resampling::Stratified => {
                        walk(cum, |j| ((k0 + j) as f64 + rng.random::<f64>()) * step, o);
                    }
                    _ => {
                        let mut p: Vec<f64> =
                            (0..o.len()).map(|_| rng.random::<f64>() * total).collect();
                        p.sort_unstable_by(f64::total_cmp);
                        walk(cum, |j| p[j], o);
                    }
                }
            });
        }
        Resampling::Residual => {
            let scale = n as f64 / total;
            let mut k = 0usize;
            let mut residual = Vec::with_capacity(n);
            for (i, &w) in weights.iter().enumerate() {
                let nw = clean(w) as f64 * scale;
                let copies = (nw.floor() as usize).min(n - k);
                out[k..k + copies].fill(i as u32);
                k += copies;
                residual.push((nw - nw.floor()) as f32);
            }
            if k < n {
                let rest_total = cumulative(&residual, cum);
                let mut rng = chunk_rng(seed, 0);
                let mut pts: Vec<f64> = if rest_total > 0.0 {
                    (k..n).map(|_| rng.random::<f64>() * rest_total).collect()
                } else {
                    // Rounding left no residual mass: fall back to the original weights.
                    cumulative(weights, cum);
                    (k..n).map(|_| rng.random::<f64>() * total).collect()
                };
                pts.sort_unstable_by(f64::total_cmp);
                walk(cum, |j| pts[j], &mut out[k..]);
            }
        }
    }
    Ok(())
}

fn clean(w: f32) -> f32 {
    if w > 0.0 && w.is_finite() { w } else { 0.0 }
}

/// Inclusive prefix sums of the cleaned weights into `cum` (in parallel by chunk); returns the
/// total.
fn cumulative(weights: &[f32], cum: &mut Vec<f64>) -> f64 {
    cum.resize(weights.len(), 0.0);
    let sums: Vec<f64> = map_chunks(weights.chunks(CHUNK).collect(), |_, c: &[f32]| {
        c.iter().map(|&w| clean(w) as f64).sum()
    });
    let mut offsets = Vec::with_capacity(sums.len());
    let mut acc = 0.0;
    for s in &sums {
        offsets.push(acc);
        acc += s;
    }
    let items: Vec<_> = cum
        .chunks_mut(CHUNK)
        .zip(weights.chunks(CHUNK))
        .zip(offsets)
        .collect();
    map_chunks(items, |_, ((c, w), off)| {
        let mut a = off;
        for (ci, &wi) in c.iter_mut().zip(w) {
            a += clean(wi) as f64;
            *ci = a;
        }
    });
    acc
}

/// For the sorted points `pt(0) <= pt(1) <= ...`, one per output, the index of the first
/// cumulative sum above each point.
fn walk(cum: &[f64], mut pt: impl FnMut(usize) -> f64, out: &mut [u32]) {
    if out.is_empty() {
        return;
    }
    let last = cum.len() - 1;
    let first = pt(0);
    let mut i = cum.partition_point(|&c| c <= first).min(last);
    let mut u = first;
    for (j, o) in out.iter_mut().enumerate() {
        if j > 0 {
            u = pt(j);
        }
        while i < last && cum[i] <= u {
            i += 1;
        }
        *o = i as u32;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mean_counts(scheme: Resampling, weights: &[f32], n_out: usize, runs: u64) -> Vec<f64> {
        // Replicate the weights so N = n_out while the probabilities stay the same.
        let reps = n_out / weights.len();
        let w: Vec<f32> = (0..reps).flat_map(|_| weights.iter().copied()).collect();
        let mut counts = vec![0.0; weights.len()];
        let mut out = Vec::new();
        for s in 0..runs {
            resample(scheme, &w, s, &mut out).unwrap();
            for &i in &out {
                counts[i as usize % weights.len()] += 1.0;
            }
        }
        counts
            .iter()
            .map(|c| c / (runs as f64 * n_out as f64))
            .collect()
    }

    #[test]
    fn every_scheme_preserves_expected_counts() {
        let w = [0.5f32, 0.25, 0.25];
        for scheme in [
            Resampling::Systematic,
            Resampling::Stratified,
            Resampling::Residual,
            Resampling::Multinomial,
        ] {
            let f = mean_counts(scheme, &w, 300, 400);
            for (got, want) in f.iter().zip([0.5, 0.25, 0.25]) {
                assert!((got - want).abs() < 0.01, "{scheme:?}: {f:?}");
            }
        }
    }

    #[test]
    fn counts_on_three_particles_are_right() {
        // N = 3, weights [0.5, 0.25, 0.25]: N w = [1.5, 0.75, 0.75].
        let w = [0.5f32, 0.25, 0.25];
        let mut out = Vec::new();
        let mut tally = [[0usize; 4]; 3];
        for s in 0..4000 {
            resample(Resampling::Residual, &w, s, &mut out).unwrap();
            let c0 = out.iter().filter(|&&i| i == 0).count();
            // Residual copies floor(1.5) = 1 of particle 0 deterministically.
            assert!(c0 >= 1, "residual lost its integer part: {out:?}");
            resample(Resampling::Systematic, &w, s, &mut out).unwrap();
            for (i, t) in tally.iter_mut().enumerate() {
                let c = out.iter().filter(|&&j| j == i as u32).count();
                t[c] += 1;
            }
        }
        // Systematic: each count is floor(N w) or ceil(N w).
        assert_eq!(tally[0][0] + tally[0][3], 0, "{tally:?}");
        assert_eq!(tally[1][2] + tally[1][3], 0, "{tally:?}");
        let mean0 = (tally[0][1] + 2 * tally[0][2]) as f64 / 4000.0;
        assert!((mean0 - 1.5).abs() < 0.05, "{mean0}");
    }

    #[test]
    fn residual_copies_integer_parts_exactly() {
        let w = [0.5f32, 0.3, 0.2, 0.0];
        let mut out = Vec::new();
        resample(Resampling::Residual, &w, 3, &mut out).unwrap();
        // N = 4: N w = [2.0, 1.2, 0.8, 0]: 2 and 1 copies fixed, one more drawn.
        let count = |i: u32| out.iter().filter(|&&j| j == i).count();
        assert!(count(0) >= 2 && count(1) >= 1 && count(3) == 0, "{out:?}");
        assert_eq!(out.len(), 4);
    }

    #[test]
    fn degenerate_weights_are_an_error_and_nan_counts_as_zero() {
        let mut out = Vec::new();
        assert_eq!(
            resample(Resampling::Systematic, &[0.0, 0.0], 1, &mut out),
            Err(TrackError::DegenerateWeights { len: 2 })
        );
        assert!(resample(Resampling::Multinomial, &[f32::NAN; 3], 1, &mut out).is_err());
        resample(Resampling::Stratified, &[f32::NAN, 1.0, -3.0], 1, &mut out).unwrap();
        assert_eq!(out, vec![1, 1, 1]);
    }

    #[test]
    fn large_sets_are_identical_across_thread_counts() {
        let w: Vec<f32> = (0..50_000).map(|i| ((i * 7919) % 101) as f32).collect();
        let run = |threads| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let mut out = Vec::new();
                resample(Resampling::Stratified, &w, 11, &mut out).unwrap();
                out
            })
        };
        assert_eq!(run(1), run(3));
    }
}
