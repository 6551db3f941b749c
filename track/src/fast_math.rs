//! Branch-free `exp` and `ln` for `f32` that the compiler can vectorise (the libm calls it
//! cannot), used in the particle weight loops. Relative error below 2e-7 on their domains.

/// `1.5 * 2^23`: adding and subtracting it rounds an `f32` of magnitude below `2^22` to the
/// nearest integer using only SSE2 arithmetic.
const ROUND: f32 = 12_582_912.0;

/// `e^x`, saturating to the smallest normal `f32` below `x = -87` and to `e^88` above `x = 88`.
/// NaN in gives NaN out.
#[inline(always)]
pub fn exp(x: f32) -> f32 {
    let x = x.clamp(-87.0, 88.0);
    let n = (x * std::f32::consts::LOG2_E + ROUND) - ROUND;
    // Cody–Waite: ln 2 split in a part exact in f32 and a remainder, so g = x - n ln 2 keeps
    // its precision for large |x|. g in [-ln2/2, ln2/2]; Taylor to degree 6 (error < 1.2e-7).
    let g = (x - n * 0.693_145_75) - n * 1.428_606_8e-6;
    let p = 1.0
        + g * (1.0
            + g * (0.5
                + g * (1.0 / 6.0 + g * (1.0 / 24.0 + g * (1.0 / 120.0 + g * (1.0 / 720.0))))));
    let scale = f32::from_bits((((n as i32) + 127) as u32) << 23);
    p * scale
}

/// `ln x` for positive normal `x` (the callers pass probabilities in `[1e-30, 1]`).
#[inline(always)]
pub fn ln(x: f32) -> f32 {
    let bits = x.to_bits();
    let e = ((bits >> 23) & 0xff) as i32 - 127;
    let m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000);
    // Mantissa into [sqrt(1/2), sqrt(2)) so |s| <= 0.172 below.
    let big = m > std::f32::consts::SQRT_2;
    let m = if big { m * 0.5 } else { m };
    let e = if big { e + 1 } else { e };
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    let series =
        2.0 * s * (1.0 + s2 * (1.0 / 3.0 + s2 * (1.0 / 5.0 + s2 * (1.0 / 7.0 + s2 / 9.0))));
    e as f32 * std::f32::consts::LN_2 + series
}

/// `(sin x, cos x)` for `|x|` below about `10^5`, branch-free: `x` is reduced to `[-π, π]`,
/// halved into `[-π/2, π/2]` where Taylor series to degree 11 err by under 5e-7, and doubled
/// back (`sin x = 2 sin h cos h`, `cos x = 1 - 2 sin² h`).
#[inline(always)]
pub fn sin_cos(x: f32) -> (f32, f32) {
    use std::f32::consts::{FRAC_1_PI, PI};
    let turns = (x * (0.5 * FRAC_1_PI) + ROUND) - ROUND;
    let h = 0.5 * (x - turns * (2.0 * PI));
    sin_cos_half(h)
}

/// `(sin 2h, cos 2h)` for `h` in `[-π/2, π/2]`.
#[inline(always)]
pub fn sin_cos_half(h: f32) -> (f32, f32) {
    let h2 = h * h;
    let s = h
        * (1.0
            + h2 * (-1.0 / 6.0
                + h2 * (1.0 / 120.0
                    + h2 * (-1.0 / 5040.0 + h2 * (1.0 / 362_880.0 - h2 / 39_916_800.0)))));
    let c = 1.0
        + h2 * (-0.5
            + h2 * (1.0 / 24.0 + h2 * (-1.0 / 720.0 + h2 * (1.0 / 40_320.0 - h2 / 3_628_800.0))));
    (2.0 * s * c, 1.0 - 2.0 * s * s)
}

#[cfg(test)]
mod tests {
    #[test]
    fn sin_cos_matches_libm() {
        let mut worst = 0.0f32;
        for i in 0..=20_000 {
            let x = -20.0 + 40.0 * i as f32 / 20_000.0;
            let (s, c) = super::sin_cos(x);
            worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
        }
        assert!(worst < 2e-6, "worst error {worst}");
    }

    #[test]
    fn exp_matches_libm() {
        let mut worst = 0.0f64;
        for i in 0..=20_000 {
            let x = -87.0 + 175.0 * i as f32 / 20_000.0;
            let want = (x as f64).exp();
            let got = super::exp(x) as f64;
            worst = worst.max(((got - want) / want).abs());
        }
        assert!(worst < 3e-7, "worst relative error {worst}");
        assert!(super::exp(f32::NAN).is_nan());
        assert!(super::exp(-1e9) > 0.0 && super::exp(-1e9) < 1e-37);
    }

    #[test]
    fn ln_matches_libm() {
        let mut worst = 0.0f64;
        for i in 0..=20_000 {
            let x = (1e-30f64 * (1e31f64).powf(i as f64 / 20_000.0)) as f32;
            let want = (x as f64).ln();
            let got = super::ln(x) as f64;
            worst = worst.max((got - want).abs() / want.abs().max(1.0));
        }
        assert!(worst < 3e-7, "worst error {worst}");
    }
}
