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

/// Generator lanes: independent xoshiro256++ streams stepped together, so the 64-bit
/// shifts, rotations and additions run in SIMD registers rather than one draw at a time.
const LANES: usize = 4;

/// Fills `a` and `b` (equal lengths) with independent standard normal draws: one 64-bit draw
/// per pair `(a[i], b[i])`, from four xoshiro256++ streams seeded from `rng`.
pub fn fill_pairs<R: Rng + ?Sized>(rng: &mut R, a: &mut [f32], b: &mut [f32]) {
    debug_assert_eq!(a.len(), b.len());
    let n = a.len().min(b.len());
    let (a, b) = (&mut a[..n], &mut b[..n]);
    // State word k of lane l in st[k][l]; an all-zero state would be stuck at zero.
    let mut st = [[0u64; LANES]; 4];
    for word in st.iter_mut() {
        for v in word.iter_mut() {
            *v = rng.next_u64();
        }
    }
    for l in 0..LANES {
        if st.iter().all(|w| w[l] == 0) {
            st[0][l] = 1;
        }
    }
    // First the raw uniforms, then the transform in a separate loop the compiler can
    // vectorise.
    let put = |ai: &mut f32, bi: &mut f32, r: u64| {
        *ai = f32::from_bits((r >> 40) as u32);
        *bi = f32::from_bits(((r >> 8) & 0x00ff_ffff) as u32);
    };
    let next = |st: &mut [[u64; LANES]; 4]| -> [u64; LANES] {
        let mut out = [0u64; LANES];
        for l in 0..LANES {
            out[l] = st[0][l]
                .wrapping_add(st[3][l])
                .rotate_left(23)
                .wrapping_add(st[0][l]);
            let t = st[1][l] << 17;
            st[2][l] ^= st[0][l];
            st[3][l] ^= st[1][l];
            st[1][l] ^= st[2][l];
            st[0][l] ^= st[3][l];
            st[2][l] ^= t;
            st[3][l] = st[3][l].rotate_left(45);
        }
        out
    };
    let mut ca = a.chunks_exact_mut(LANES);
    let mut cb = b.chunks_exact_mut(LANES);
    for (xa, xb) in (&mut ca).zip(&mut cb) {
        let r = next(&mut st);
        for l in 0..LANES {
            put(&mut xa[l], &mut xb[l], r[l]);
        }
    }
    let r = next(&mut st);
    for ((ai, bi), r) in ca
        .into_remainder()
        .iter_mut()
        .zip(cb.into_remainder())
        .zip(r)
    {
        put(ai, bi, r);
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
