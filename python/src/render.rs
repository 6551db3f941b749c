//! `render()`: the env's top-down frame ([`render_frame`]) as an H×W×3 uint8 array.
//!
//! The figure is rasterised by its own PNG writer ([`insideout_env::plot::Figure::to_png`],
//! so the array shows exactly what `insideout demo --render frame.png` writes, margins and
//! text included) and decoded again; a few milliseconds at 512 px, far from the step loop.
//! `px` is the side of the plot area; H and W are what the figure's layout makes of it (the
//! same for every frame of an env).

use insideout_env::Env;
use insideout_env::render::render_frame;
use numpy::PyArray3;
use pyo3::prelude::*;

use crate::errors::{ConfigError, InsideoutError, guarded};

/// Smallest and largest frame side (px).
pub const PX_RANGE: (u32, u32) = (16, 4096);

/// The frame as RGB bytes, row-major, with its height and width.
fn rgb_bytes(env: &Env, px: u32) -> Result<(Vec<u8>, usize, usize), String> {
    let png = render_frame(env, px).to_png()?;
    let pm = tiny_skia::Pixmap::decode_png(&png).map_err(|e| e.to_string())?;
    let mut out = Vec::with_capacity(3 * pm.pixels().len());
    for p in pm.pixels() {
        let c = p.demultiply();
        out.extend_from_slice(&[c.red(), c.green(), c.blue()]);
    }
    Ok((out, pm.height() as usize, pm.width() as usize))
}

/// The env's frame as an (H, W, 3) uint8 array, drawn with the GIL released.
pub fn rgb_frame<'py>(py: Python<'py>, env: &Env, px: u32) -> PyResult<Bound<'py, PyArray3<u8>>> {
    if !(PX_RANGE.0..=PX_RANGE.1).contains(&px) {
        return Err(ConfigError::new_err(format!(
            "invalid config: `render_size` = {px}: must be in {}..={} px",
            PX_RANGE.0, PX_RANGE.1
        )));
    }
    let (bytes, h, w) = py
        .detach(|| guarded(|| rgb_bytes(env, px)))
        .map_err(|p| p.into_py("render"))?
        .map_err(|e| InsideoutError::new_err(format!("cannot render the frame: {e}")))?;
    numpy::ndarray::Array3::from_shape_vec((h, w, 3), bytes)
        .map(|a| numpy::IntoPyArray::into_pyarray(a, py))
        .map_err(|e| InsideoutError::new_err(e.to_string()))
}
