//! The checks every config's `validate` is built from. Each takes the dotted path of the
//! field (`prefix` + name), so an error says which field of which block is wrong.

use crate::error::TrackError;

/// `prefix.name`, or `name` at the top level.
pub(crate) fn path(prefix: &str, name: &str) -> String {
    if prefix.is_empty() {
        name.to_string()
    } else {
        format!("{prefix}.{name}")
    }
}

/// Errors unless `v` is finite and `> 0` (or `>= 0` when `allow_zero`).
pub(crate) fn check_positive(field: String, v: f32, allow_zero: bool) -> Result<(), TrackError> {
    let ok = v.is_finite() && (v > 0.0 || (allow_zero && v == 0.0));
    if ok {
        Ok(())
    } else {
        let want = if allow_zero { ">= 0" } else { "> 0" };
        Err(TrackError::config(
            field,
            format!("must be finite and {want}, got {v}"),
        ))
    }
}

/// Errors unless `v` is finite and in `[lo, hi]`.
pub(crate) fn check_range(field: String, v: f32, lo: f32, hi: f32) -> Result<(), TrackError> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(TrackError::config(
            field,
            format!("must be in [{lo}, {hi}], got {v}"),
        ))
    }
}

/// Longest time any duration of a config may be (s): a bound that catches unit slips (ms
/// for s).
pub(crate) const MAX_TIME: f32 = 10.0;

/// A time (s): finite, `>= 0` (or `> 0`), at most [`MAX_TIME`].
pub(crate) fn check_time(field: &str, v: f32, allow_zero: bool) -> Result<(), TrackError> {
    check_positive(field.to_string(), v, allow_zero)?;
    check_range(field.to_string(), v, 0.0, MAX_TIME)
}

/// A per-joint deceleration (rad/s²) under `prefix.deceleration[j]`: finite, `> 0`, at most
/// 1000.
pub(crate) fn check_deceleration(prefix: &str, v: &[f32]) -> Result<(), TrackError> {
    for (j, &a) in v.iter().enumerate() {
        let field = format!("{}[{j}]", path(prefix, "deceleration"));
        check_positive(field.clone(), a, false)?;
        check_range(field, a, 0.0, 1000.0)?;
    }
    Ok(())
}

/// Errors unless `v` is in the open interval `(0, 1)`: a probability that is neither
/// impossible nor certain.
pub(crate) fn check_open_unit(field: String, v: f32) -> Result<(), TrackError> {
    if v > 0.0 && v < 1.0 {
        Ok(())
    } else {
        Err(TrackError::config(
            field,
            format!("must be in (0, 1), got {v}"),
        ))
    }
}

/// An env config check's error as this crate's: the env names the same dotted field.
pub(crate) fn from_env(e: insideout_env::ConfigError) -> TrackError {
    match e {
        insideout_env::ConfigError::Invalid {
            field,
            value,
            reason,
        } => TrackError::config(field, format!("{reason}, got {value}")),
        other => TrackError::config("", other.to_string()),
    }
}
