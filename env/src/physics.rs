//! [`PhysicsConfig`]: the world's time step, the sensor period and rapier's solver settings.

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
use crate::validate::{check_positive, check_range};

/// Physics and sensing rates.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PhysicsConfig {
    /// Physics time step (s). Default 0.002 (500 Hz, the UR e-Series control rate).
    pub dt: f32,
    /// One `env.step()`: the ToF sensor period (s), a whole number of physics steps.
    /// Default 0.030 (the VL53L0X's default timing budget).
    pub sensor_period: f32,
    /// Rapier solver iterations. Default 1: no contacts are solved in this scene and the arm's
    /// servos are springs in the multibody's own solve, not solver constraints (see `world.rs`).
    pub solver_iterations: usize,
    /// Gravity along −z (m/s²). Default 9.81.
    pub gravity: f32,
}

impl Default for PhysicsConfig {
    fn default() -> Self {
        PhysicsConfig {
            dt: 0.002,
            sensor_period: 0.030,
            solver_iterations: 1,
            gravity: 9.81,
        }
    }
}

impl PhysicsConfig {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_positive("physics.dt", self.dt)?;
        if self.dt > 0.02 {
            return Err(ConfigError::invalid(
                "physics.dt",
                self.dt,
                "must be at most 0.02 s for a stable arm",
            ));
        }
        check_positive("physics.sensor_period", self.sensor_period)?;
        check_range("physics.sensor_period", self.sensor_period, 0.0, 1.0)?;
        let n = self.sensor_period / self.dt;
        if n.round() < 1.0 || (n - n.round()).abs() > 1e-3 {
            return Err(ConfigError::invalid(
                "physics.sensor_period",
                self.sensor_period,
                format!("must be a whole multiple of physics.dt = {}", self.dt),
            ));
        }
        if self.solver_iterations == 0 || self.solver_iterations > 64 {
            return Err(ConfigError::invalid(
                "physics.solver_iterations",
                self.solver_iterations,
                "must be in 1..=64",
            ));
        }
        check_range("physics.gravity", self.gravity, -100.0, 100.0)?;
        Ok(())
    }

    /// Physics steps per sensor period.
    pub fn substeps(&self) -> usize {
        (self.sensor_period / self.dt).round() as usize
    }
}
