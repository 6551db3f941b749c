//! Standard normal draws for the particle loops, filled two arrays at a time by the Box–Muller
//! transform with branch-free `ln`, `sqrt` and a polynomial sine/cosine ([`fast_math::sin_cos_half`]), so the transform
//! vectorises. `rand_distr::StandardNormal` draws one `f64` at a time through a ziggurat with
//! table look-ups and a rejection branch; at 2,000 draws per 1,000-particle step it was most of
//! the update's time.
//!
//! Precision: each pair uses 24 random bits for the radius and 24 for the angle. The radius
//! uniform lies in `(0, 1)`, so draws are bounded by `sqrt(2 ln 2^24) ≈ 5.8` standard
//! deviations (a tail probability of 1e-8 dropped, irrelevant for process noise); the
//! polynomial sine and cosine err by less than 5e-7.

use rand::Rng;

use crate::fast_math;

/// `2^-24`.
const INV_2_24: f32 = 1.0 / 16_777_216.0;

/// Fills `a` and `b` (equal lengths) with independent standard normal draws from `rng`: one
/// 64-bit draw per pair `(a[i], b[i])`.
pub fn fill_pairs<R: Rng + ?Sized>(rng: &mut R, a: &mut [f32], b: &mut [f32]) {
    debug_assert_eq!(a.len(), b.len());
    // First the raw uniforms (the generator is sequential), then the transform in a separate
    // loop the compiler can vectorise.
    for (ai, bi) in a.iter_mut().zip(b.iter_mut()) {
        let r = rng.next_u64();
        *ai = f32::from_bits((r >> 40) as u32);
        *bi = f32::from_bits(((r >> 8) & 0x00ff_ffff) as u32);
        // (As i32 below: the signed conversion is one SSE2 instruction, the unsigned one not.)
    }
    for (ai, bi) in a.iter_mut().zip(b.iter_mut()) {
        // 24-bit integers stored in the bit patterns above, recovered exactly.
        let u1 = (ai.to_bits() as i32 as f32 + 0.5) * INV_2_24;
        let u2 = bi.to_bits() as i32 as f32 * INV_2_24;
        let rad = (-2.0 * fast_math::ln(u1)).sqrt();
        // Angle θ = π (2 u2 - 1) in [-π, π); its half is in the polynomial's range.
        let (sin, cos) = fast_math::sin_cos_half(std::f32::consts::PI * (u2 - 0.5));
        *ai = rad * cos;
        *bi = rad * sin;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::SmallRng;

    #[test]
    fn moments_and_quantiles_are_standard_normal() {
        let n = 1 << 20;
        let (mut a, mut b) = (vec![0.0f32; n], vec![0.0f32; n]);
        fill_pairs(&mut SmallRng::seed_from_u64(3), &mut a, &mut b);
        let (mut m1, mut m2, mut m4, mut ab) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        let mut below = [0usize; 3];
        for (&x, &y) in a.iter().zip(&b) {
            for v in [x as f64, y as f64] {
                m1 += v;
                m2 += v * v;
                m4 += v.powi(4);
                for (k, q) in [-1.959_964, 0.0, 1.0].iter().enumerate() {
                    below[k] += (v < *q) as usize;
                }
            }
            ab += x as f64 * y as f64;
        }
        let t = 2.0 * n as f64;
        let (mean, var, kurt) = (m1 / t, m2 / t, m4 / t);
        // Standard errors at 2^21 draws: mean 7e-4, variance 1e-3, fourth moment 7e-3.
        assert!(mean.abs() < 4e-3, "mean {mean}");
        assert!((var - 1.0).abs() < 5e-3, "variance {var}");
        assert!((kurt - 3.0).abs() < 0.04, "fourth moment {kurt}");
        assert!(
            (ab / n as f64).abs() < 5e-3,
            "pair correlation {}",
            ab / n as f64
        );
        for (got, want) in below.iter().zip([0.025, 0.5, 0.841_345]) {
            let f = *got as f64 / t;
            assert!((f - want).abs() < 2e-3, "CDF {f} vs {want}");
        }
        assert!(a.iter().chain(&b).all(|v| v.is_finite() && v.abs() < 6.0));
    }
}
