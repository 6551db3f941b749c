//! Where an axis's ticks fall (the multiples of its step) and how their labels read. Both the
//! grid (`figure.rs`) and the axes (`layout.rs`) place lines on these ticks; in a file of its
//! own so that neither of those imports the other.

/// Ticks drawn per axis at most; a finer step is coarsened to a multiple of itself.
pub(super) const MAX_TICKS: usize = 200;

/// The multiples of `step` in `[lo, hi]` (ends included up to rounding), at most
/// [`MAX_TICKS`] of them (a finer step is coarsened to a multiple of itself); none when `step`
/// is not positive and finite.
pub(super) fn ticks(lo: f32, hi: f32, step: f32) -> Vec<f32> {
    if !(step > 0.0 && step.is_finite() && lo.is_finite() && hi.is_finite()) || hi < lo {
        return Vec::new();
    }
    let mut step = step as f64;
    let n = ((hi - lo) as f64 / step).floor() + 1.0;
    if n > MAX_TICKS as f64 {
        step *= (n / MAX_TICKS as f64).ceil();
    }
    let k0 = (lo as f64 / step - 1e-4).ceil() as i64;
    let k1 = (hi as f64 / step + 1e-4).floor() as i64;
    (k0..=k1).map(|k| (k as f64 * step) as f32).collect()
}

/// A tick's label: its value with as many decimals as `step` needs (at most 4), a true minus
/// sign, and no negative zero.
pub(super) fn tick_label(v: f32, step: f32) -> String {
    let mut d = 0;
    while d < 4 {
        let scaled = step as f64 * 10f64.powi(d as i32);
        if (scaled - scaled.round()).abs() < 1e-3 * scaled.max(1.0) {
            break;
        }
        d += 1;
    }
    let v = if v.abs() < step * 1e-3 { 0.0 } else { v };
    format!("{v:.d$}").replace('-', "\u{2212}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_fall_on_multiples_of_the_step() {
        assert_eq!(ticks(-1.0, 1.0, 0.5), vec![-1.0, -0.5, 0.0, 0.5, 1.0]);
        assert_eq!(ticks(-1.3, 1.3, 0.5), vec![-1.0, -0.5, 0.0, 0.5, 1.0]);
        assert_eq!(ticks(0.1, 2.9, 1.0), vec![1.0, 2.0]);
        assert!(ticks(0.0, 1.0, 0.0).is_empty());
        assert!(ticks(0.0, 1.0, f32::NAN).is_empty());
        // A step far too fine is coarsened, not drawn a million times.
        let t = ticks(0.0, 1.0, 1e-6);
        assert!(
            t.len() <= MAX_TICKS && t.len() > MAX_TICKS / 2,
            "{}",
            t.len()
        );
        assert_eq!(tick_label(-0.5, 0.5), "\u{2212}0.5");
        assert_eq!(tick_label(1e-7, 0.5), "0.0");
        assert_eq!(tick_label(-1e-7, 0.5), "0.0");
        assert_eq!(tick_label(2.0, 1.0), "2");
        assert_eq!(tick_label(0.75, 0.25), "0.75");
        assert_eq!(tick_label(1.5, 0.1), "1.5");
    }
}
