//! The bounds of the observation's Box spaces, from the env's config (Python builds the
//! `gymnasium.spaces` from them in `insideout/spaces.py`).
//!
//! - `distances`: [0, `sensors.max_range`] (m); `joint_angles`: [-2π, 2π] (rad);
//!   `joint_velocities`: ±1.5 × `robot.max_speed` (rad/s) — all three from
//!   `Env::observation_space`, the Rust env's own flat Box.
//! - `directions`, `ups`: [-1, 1] (unit vectors).
//! - `origins`: ±R per coordinate, R = the robot model's reach (for the UR10, Σ|a_i| + Σ|d_i|
//!   of its DH table: every link axis point lies within this distance of the base frame) +
//!   `robot.base_height` + its widest capsule radius + `sensors.standoff` (≈ 1.86 m by
//!   default).
//! - `points`: ±(R + `sensors.max_range`), as a point is `origin + distance · direction`.
//! - `sigmas`: [0, the largest sigma any sensor of the layout can report] (m): each cone's
//!   noise model at its own max range.

use insideout_env::{Env, NUM_JOINTS};
use numpy::{IntoPyArray, PyArrayDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Radius of a sphere around the base frame that holds every sensor origin (m).
pub fn reach(env: &Env) -> f32 {
    let cfg = env.config();
    let model = env.robot_model();
    let radius = model
        .capsules()
        .iter()
        .map(|c| c.radius)
        .fold(0.0, f32::max);
    model.reach() + cfg.robot.base_height + radius + cfg.sensors.standoff
}

/// A Box's `(low, high)` arrays.
type Bounds<'py> = (Bound<'py, PyArrayDyn<f32>>, Bound<'py, PyArrayDyn<f32>>);

fn bounds<'py>(
    py: Python<'py>,
    shape: &[usize],
    low: Vec<f32>,
    high: Vec<f32>,
) -> PyResult<Bounds<'py>> {
    let shape = numpy::IxDyn(shape);
    let a = numpy::ndarray::ArrayD::from_shape_vec(shape.clone(), low);
    let b = numpy::ndarray::ArrayD::from_shape_vec(shape, high);
    match (a, b) {
        (Ok(a), Ok(b)) => Ok((a.into_pyarray(py), b.into_pyarray(py))),
        _ => Err(crate::errors::InsideoutError::new_err(
            "space bounds have the wrong length",
        )),
    }
}

/// `{key: (low, high)}` for every float32 key of the observation.
pub fn observation_bounds<'py>(py: Python<'py>, env: &Env) -> PyResult<Bound<'py, PyDict>> {
    let flat = env.observation_space();
    let s = env.sensor_layout().len();
    let d = PyDict::new(py);
    let part = |r: std::ops::Range<usize>| (flat.low[r.clone()].to_vec(), flat.high[r].to_vec());
    let (lo, hi) = part(0..s);
    d.set_item("distances", bounds(py, &[s], lo, hi)?)?;
    let (lo, hi) = part(s..s + NUM_JOINTS);
    d.set_item("joint_angles", bounds(py, &[NUM_JOINTS], lo, hi)?)?;
    let (lo, hi) = part(s + NUM_JOINTS..s + 2 * NUM_JOINTS);
    d.set_item("joint_velocities", bounds(py, &[NUM_JOINTS], lo, hi)?)?;
    let r = reach(env);
    let p = r + env.config().sensors.max_range;
    for (key, b) in [
        ("origins", r),
        ("directions", 1.0),
        ("ups", 1.0),
        ("points", p),
    ] {
        d.set_item(key, bounds(py, &[s, 3], vec![-b; 3 * s], vec![b; 3 * s])?)?;
    }
    let sigma = env
        .sensor_layout()
        .sensors
        .iter()
        .map(|spec| spec.cone.noise_sigma(spec.cone.max_range))
        .fold(0.0, f32::max);
    d.set_item("sigmas", bounds(py, &[s], vec![0.0; s], vec![sigma; s])?)?;
    Ok(d)
}
