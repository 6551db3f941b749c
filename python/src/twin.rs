//! The robot's own association from Python: [`Twin::associate`] on an [`Observation`] rebuilt
//! from the arrays of an observation dict, so that it runs on a live step's observation, a
//! batch of them, or a recorded one (a dataset's columns, an `.npz`) alike. Nothing of the
//! ground truth is read: only the keys below.
//!
//! Input: any mapping of numpy arrays with the observation's keys (other keys are ignored):
//!
//! | key | dtype | shape |
//! |---|---|---|
//! | `distances`, `sigmas` | float32 | (S,) |
//! | `statuses` | uint8 | (S,), `Status::code` |
//! | `origins`, `directions`, `ups`, `points` | float32 | (S, 3) |
//! | `joint_angles`, `joint_velocities` | float32 | (6,) |
//!
//! with `S` the twin's layout, or all with one leading batch axis `N` (a vector env's
//! observation, a dataset's columns). A missing key, another dtype or shape, or an unknown
//! status code raises `insideout.ObservationError` (a `ValueError`) naming the key; nothing is
//! converted silently.
//!
//! Output: `{"labels": uint8 (S,) or (N, S), "background": float32 (S,) or (N, S)}`: the
//! twin's class of each reading as a `Label::code` (0 no return, 1 human = foreground,
//! 2 robot = its own arm, 3 static = the cell, 4 dropout) and the predicted nearest background
//! range (m; `inf` where no background surface is in the sensor's field of view).
//!
//! Frames are copied into [`Observation`]s under the GIL, [`CHUNK`] at a time, and classified
//! with the GIL released.

use insideout_env::{
    Association, EnvConfig, EnvError, NUM_JOINTS, Observation, Reading, Status, Twin, TwinConfig,
};
use numpy::ndarray::{ArrayD, ArrayView2, ArrayView3, CowArray, Ix2, Ix3, IxDyn, Order};
use numpy::{Element, IntoPyArray, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::config;
use crate::errors::{ConfigError, InsideoutError, ObservationError, config_err, env_err, guarded};

/// Frames classified per release of the GIL (bounds the copy held at once).
const CHUNK: usize = 256;

/// The twin of `cfg`'s sensor layout and arm, with the twin settings `twin`.
pub fn build(cfg: &EnvConfig, twin: &TwinConfig) -> PyResult<Twin> {
    Twin::of_env(cfg, twin).map_err(|e| config_err(&e))
}

/// A Python dict of twin settings (`k_sigma`, `margin`, `support_sigma`, `person`, `cell`;
/// missing fields keep their defaults) as a [`TwinConfig`]; errors name the field
/// (`twin_config.k_sigma`).
pub fn twin_config(d: Option<&Bound<'_, PyDict>>) -> PyResult<TwinConfig> {
    let Some(d) = d else {
        return Ok(TwinConfig::default());
    };
    let value = config::to_toml(d.as_any(), "twin_config")?;
    let cfg: TwinConfig = serde_path_to_error::deserialize(value).map_err(|e| {
        ConfigError::new_err(format!(
            "invalid config: `twin_config.{}`: {}",
            e.path(),
            e.inner().message()
        ))
    })?;
    // Validated by `Twin::new` (errors name the field).
    Ok(cfg)
}

/// A shape as Python prints it: `(48,)`, `(2, 48, 3)`.
fn shape_str(shape: &[usize]) -> String {
    match shape {
        [x] => format!("({x},)"),
        _ => {
            let parts: Vec<String> = shape.iter().map(|x| x.to_string()).collect();
            format!("({})", parts.join(", "))
        }
    }
}

/// What `v` is, for an error message: `an array of float64 with shape (48,)` or `a list`.
pub(crate) fn describe(v: &Bound<'_, PyAny>) -> String {
    if let Ok(a) = v.cast::<numpy::PyUntypedArray>() {
        let dtype = a
            .dtype()
            .str()
            .map(|s| s.to_string())
            .unwrap_or_else(|_| "?".into());
        return format!("an array of {dtype} with shape {}", shape_str(a.shape()));
    }
    let ty = v
        .get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_default();
    format!("a {ty}")
}

fn bad(msg: String) -> PyErr {
    ObservationError::new_err(format!("invalid observation: {msg}"))
}

/// `obs[key]` as a read-only array of `T` (`dtype` its numpy name) with shape `shape`
/// (`None`: any 1-D or 2-D shape, for `distances`, which fixes the batch).
fn field<'py, T: Element>(
    obs: &Bound<'py, PyAny>,
    key: &str,
    dtype: &str,
    shape: Option<&[usize]>,
) -> PyResult<numpy::PyReadonlyArrayDyn<'py, T>> {
    let v = obs.get_item(key).map_err(|_| {
        bad(format!(
            "no `{key}` array (the observation must be a mapping of numpy arrays, as reset() and \
             step() return it; got {})",
            describe(obs)
        ))
    })?;
    let want = match shape {
        Some(s) => shape_str(s),
        None => "(S,) or (N, S)".into(),
    };
    let a = v.cast::<PyArrayDyn<T>>().map_err(|_| {
        bad(format!(
            "`{key}` must be a numpy array of {dtype} with shape {want}, got {}",
            describe(&v)
        ))
    })?;
    let ok = match shape {
        Some(s) => a.shape() == s,
        None => matches!(a.ndim(), 1 | 2),
    };
    if !ok {
        return Err(bad(format!(
            "`{key}` must have shape {want}, got {}",
            shape_str(a.shape())
        )));
    }
    a.try_readonly()
        .map_err(|e| bad(format!("`{key}` cannot be read: {e}")))
}

/// `a` as `shape` (same element count): a view when it is C-contiguous, else a C-ordered copy.
fn rows<'a, T: Clone, D: numpy::ndarray::Dimension>(
    a: numpy::ndarray::ArrayViewD<'a, T>,
    key: &str,
    shape: D,
) -> PyResult<CowArray<'a, T, D>> {
    let wrong = |e: numpy::ndarray::ShapeError| bad(format!("`{key}` cannot be reshaped: {e}"));
    if a.is_standard_layout() {
        let v = a
            .into_shape_with_order((shape, Order::RowMajor))
            .map_err(wrong)?;
        return Ok(CowArray::from(v));
    }
    let owned =
        numpy::ndarray::Array::from_shape_vec(shape, a.iter().cloned().collect()).map_err(wrong)?;
    Ok(CowArray::from(owned))
}

/// The observation's arrays, read and checked, as `n` frames of `s` readings.
struct Frames<'a> {
    distances: CowArray<'a, f32, Ix2>,
    sigmas: CowArray<'a, f32, Ix2>,
    statuses: CowArray<'a, u8, Ix2>,
    origins: CowArray<'a, f32, Ix3>,
    directions: CowArray<'a, f32, Ix3>,
    ups: CowArray<'a, f32, Ix3>,
    points: CowArray<'a, f32, Ix3>,
    joint_angles: CowArray<'a, f32, Ix2>,
    joint_velocities: CowArray<'a, f32, Ix2>,
}

fn vec3(a: &ArrayView3<'_, f32>, k: usize, i: usize) -> [f32; 3] {
    [a[[k, i, 0]], a[[k, i, 1]], a[[k, i, 2]]]
}

fn joints(a: &ArrayView2<'_, f32>, k: usize) -> [f32; NUM_JOINTS] {
    std::array::from_fn(|j| a[[k, j]])
}

impl Frames<'_> {
    /// Frame `k` into `out` (its buffer reused). Status codes were checked.
    fn fill(&self, k: usize, out: &mut Observation) {
        let (o, dir, up, p) = (
            self.origins.view(),
            self.directions.view(),
            self.ups.view(),
            self.points.view(),
        );
        let s = self.distances.ncols();
        out.readings.clear();
        out.readings.extend((0..s).map(|i| Reading {
            distance: self.distances[[k, i]],
            origin: vec3(&o, k, i),
            direction: vec3(&dir, k, i),
            up: vec3(&up, k, i),
            point: vec3(&p, k, i),
            status: Status::from_code(self.statuses[[k, i]]).unwrap_or_default(),
            sigma: self.sigmas[[k, i]],
        }));
        out.joint_angles = joints(&self.joint_angles.view(), k);
        out.joint_velocities = joints(&self.joint_velocities.view(), k);
        // Not in the observation dict; the twin does not read it.
        out.time = 0.0;
        out.joints_time = 0.0;
    }
}

/// `{"labels", "background"}` of shape `lead ++ [s]`.
pub fn result<'py>(
    py: Python<'py>,
    lead: &[usize],
    s: usize,
    labels: Vec<u8>,
    background: Vec<f32>,
) -> PyResult<Bound<'py, PyDict>> {
    let shape: Vec<usize> = lead.iter().copied().chain([s]).collect();
    let wrong =
        |e: numpy::ndarray::ShapeError| InsideoutError::new_err(format!("association: {e}"));
    let l = ArrayD::from_shape_vec(IxDyn(&shape), labels).map_err(wrong)?;
    let b = ArrayD::from_shape_vec(IxDyn(&shape), background).map_err(wrong)?;
    let d = PyDict::new(py);
    d.set_item("labels", l.into_pyarray(py))?;
    d.set_item("background", b.into_pyarray(py))?;
    Ok(d)
}

/// Classifies `obss` (each one reading per sensor of `twin`) into codes and background ranges,
/// with the GIL released.
pub fn classify(
    py: Python<'_>,
    twin: &Twin,
    obss: &[&Observation],
    labels: &mut Vec<u8>,
    background: &mut Vec<f32>,
) -> PyResult<()> {
    let r = py.detach(|| {
        guarded(|| {
            let mut a = Association::default();
            for o in obss {
                twin.associate(o, &mut a)?;
                labels.extend(a.labels.iter().map(|l| l.code()));
                background.extend_from_slice(&a.background);
            }
            Ok::<(), EnvError>(())
        })
    });
    r.map_err(|p| p.into_py("associate"))?
        .map_err(|e| env_err(&e))
}

/// The twin's classes of the observation dict (or batch, or recorded columns) `obs`.
pub fn associate<'py>(
    py: Python<'py>,
    twin: &Twin,
    obs: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = twin.len();
    let distances = field::<f32>(obs, "distances", "float32", None)?;
    let dshape = distances.shape().to_vec();
    let lead: Vec<usize> = dshape[..dshape.len() - 1].to_vec();
    let n: usize = lead.iter().product();
    if dshape[dshape.len() - 1] != s {
        let want: Vec<usize> = lead.iter().copied().chain([s]).collect();
        return Err(bad(format!(
            "`distances` must have shape {} (this twin's layout has {s} sensors), got {}",
            shape_str(&want),
            shape_str(&dshape)
        )));
    }
    let with = |tail: &[usize]| -> Vec<usize> { lead.iter().chain(tail).copied().collect() };
    let f32s = |key: &str, tail: &[usize]| field::<f32>(obs, key, "float32", Some(&with(tail)));
    let sigmas = f32s("sigmas", &[s])?;
    let origins = f32s("origins", &[s, 3])?;
    let directions = f32s("directions", &[s, 3])?;
    let ups = f32s("ups", &[s, 3])?;
    let points = f32s("points", &[s, 3])?;
    let joint_angles = f32s("joint_angles", &[NUM_JOINTS])?;
    let joint_velocities = f32s("joint_velocities", &[NUM_JOINTS])?;
    let statuses = field::<u8>(obs, "statuses", "uint8", Some(&with(&[s])))?;
    let frames = Frames {
        distances: rows(distances.as_array(), "distances", Ix2(n, s))?,
        sigmas: rows(sigmas.as_array(), "sigmas", Ix2(n, s))?,
        statuses: rows(statuses.as_array(), "statuses", Ix2(n, s))?,
        origins: rows(origins.as_array(), "origins", Ix3(n, s, 3))?,
        directions: rows(directions.as_array(), "directions", Ix3(n, s, 3))?,
        ups: rows(ups.as_array(), "ups", Ix3(n, s, 3))?,
        points: rows(points.as_array(), "points", Ix3(n, s, 3))?,
        joint_angles: rows(joint_angles.as_array(), "joint_angles", Ix2(n, NUM_JOINTS))?,
        joint_velocities: rows(
            joint_velocities.as_array(),
            "joint_velocities",
            Ix2(n, NUM_JOINTS),
        )?,
    };
    if let Some(((k, i), c)) = frames
        .statuses
        .indexed_iter()
        .find(|(_, c)| Status::from_code(**c).is_none())
    {
        let at = if lead.is_empty() {
            format!("[{i}]")
        } else {
            format!("[{k}, {i}]")
        };
        return Err(bad(format!(
            "`statuses`{at} = {c} is not a status code (0 valid, 1 no target, 2 invalid, 3 dropout)"
        )));
    }
    let mut labels = Vec::with_capacity(n * s);
    let mut background = Vec::with_capacity(n * s);
    let mut buf = vec![Observation::default(); CHUNK.min(n)];
    for start in (0..n).step_by(CHUNK) {
        let m = CHUNK.min(n - start);
        for (j, o) in buf[..m].iter_mut().enumerate() {
            frames.fill(start + j, o);
        }
        let chunk: Vec<&Observation> = buf[..m].iter().collect();
        classify(py, twin, &chunk, &mut labels, &mut background)?;
    }
    result(py, &lead, s, labels, background)
}
