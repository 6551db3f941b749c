//! The env crate's errors: what was wrong, and with which field, file or action.

use std::path::PathBuf;

/// A configuration value that cannot describe a physical setup, or a config file that cannot be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// A field holds a value outside its allowed range (or NaN).
    #[error("invalid config: `{field}` = {value}: {reason}")]
    Invalid {
        /// Dotted path of the field, e.g. `sensors.max_range`.
        field: String,
        /// The offending value, formatted.
        value: String,
        /// What the value must satisfy.
        reason: String,
    },
    /// The file could not be read.
    #[error("cannot read config file {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The file is not valid TOML/JSON for an `EnvConfig`.
    #[error("cannot parse config file {path}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// The parser's message (it names the line and the field).
        message: String,
    },
    /// A robot description (`robot.urdf`, or a shipped `robot.model`) that cannot drive the
    /// env: not valid URDF, not a serial chain of six revolute joints, or too many shapes.
    #[error("robot description {source_name}: {message}")]
    Robot {
        /// The file, or `model "<name>"` for a shipped one.
        source_name: String,
        /// What is wrong and what to do about it.
        message: String,
    },
    /// The file name ends in neither `.toml` nor `.json`.
    #[error("config file {path}: unknown format, use a .toml or .json file")]
    Format {
        /// The file.
        path: PathBuf,
    },
}

impl ConfigError {
    /// Shorthand for an [`ConfigError::Invalid`] naming `field`.
    pub(crate) fn invalid(
        field: impl Into<String>,
        value: impl std::fmt::Debug,
        reason: impl Into<String>,
    ) -> Self {
        ConfigError::Invalid {
            field: field.into(),
            value: format!("{value:?}"),
            reason: reason.into(),
        }
    }
}

/// Errors from [`crate::Env`] and [`crate::VecEnv`] calls.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum EnvError {
    /// The configuration was rejected.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// An explicit joint target is NaN or outside the action space.
    #[error("invalid action: joint {joint} target {value} rad is outside [{low}, {high}]")]
    Action {
        /// Joint index, 0-based (0 = base).
        joint: usize,
        /// The requested target (rad).
        value: f32,
        /// Lower bound of the action space for that joint (rad).
        low: f32,
        /// Upper bound (rad).
        high: f32,
    },
    /// `step` was called after the episode ended; call `reset` first (as Gymnasium requires).
    #[error("the episode has ended (terminated or truncated): call reset() before step()")]
    NeedsReset,
    /// A vectorised call was given the wrong number of actions.
    #[error("expected {expected} actions, one per sub-environment, got {got}")]
    ActionCount {
        /// Number of sub-environments.
        expected: usize,
        /// Number of actions given.
        got: usize,
    },
    /// An observation handed to the [`crate::Twin`] does not have one reading per sensor of the
    /// layout the twin was built for.
    #[error("expected {expected} readings, one per sensor of the twin's layout, got {got}")]
    ReadingCount {
        /// Readings per frame of the layout.
        expected: usize,
        /// Readings in the observation.
        got: usize,
    },
    /// The physics produced a non-finite state (should never happen; reported rather than returned as NaN).
    #[error("physics diverged at t = {time} s: {what} is not finite")]
    Diverged {
        /// Simulation time of the episode (s).
        time: f32,
        /// Which quantity.
        what: &'static str,
    },
    /// Writing a rendered frame failed.
    #[error("cannot write {path}: {message}")]
    Render {
        /// Output file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}
