//! How the tables write a number: one function per kind of figure, so that a figure reads the
//! same in every table (metres to 0.1 mm, shares to 0.1 %, counts with thousands separators).

/// `—` for a value the run could not measure (NaN, or a minimum over no frames).
const NONE: &str = "—";

/// Metres (or any RMSE) to four decimals: `0.1113`.
pub fn m4(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.4}")
    } else {
        NONE.into()
    }
}

/// Metres to three decimals: `0.354`.
pub fn m3(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.3}")
    } else {
        NONE.into()
    }
}

/// A share as a percentage to one decimal: `0.957305` → `95.7 %`.
pub fn pct(x: f64) -> String {
    if x.is_finite() {
        format!("{:.1} %", 100.0 * x)
    } else {
        NONE.into()
    }
}

/// A count with thousands separators: `26357` → `26,357`.
pub fn count(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::with_capacity(digits.len() + digits.len() / 3);
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// A rate to three significant figures with a k or M suffix: `114745.2` → `114.7k`,
/// `90245939.0` → `90.2 M`; below 1,000 as a whole number.
pub fn rate(x: f64) -> String {
    if !x.is_finite() {
        NONE.into()
    } else if x >= 1e6 {
        format!("{:.1} M", x / 1e6)
    } else if x >= 1e3 {
        format!("{:.1}k", x / 1e3)
    } else {
        format!("{x:.0}")
    }
}

/// A ratio to two decimals with its sign: `3.1953` → `3.20×`.
pub fn ratio(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.2}×")
    } else {
        NONE.into()
    }
}

/// Seconds to the whole second: `149.24` → `149 s`.
pub fn secs(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.0} s")
    } else {
        NONE.into()
    }
}

/// A target's verdict: `met` when `ok`, else `missed`.
pub fn verdict(ok: bool) -> &'static str {
    if ok { "met" } else { "missed" }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_written_as_the_docs_write_them() {
        assert_eq!(m4(0.111_27), "0.1113");
        assert_eq!(m4(f64::NAN), "—");
        assert_eq!(m3(0.3541), "0.354");
        assert_eq!(pct(0.957_305), "95.7 %");
        assert_eq!(count(26_357), "26,357");
        assert_eq!(count(1_440_000), "1,440,000");
        assert_eq!(count(999), "999");
        assert_eq!(count(0), "0");
        assert_eq!(rate(114_745.2), "114.7k");
        assert_eq!(rate(90_245_939.0), "90.2 M");
        assert_eq!(rate(55.4), "55");
        assert_eq!(ratio(3.195_3), "3.20×");
        assert_eq!(secs(149.24), "149 s");
        assert_eq!(verdict(false), "missed");
    }
}
