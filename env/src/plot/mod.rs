//! Figures: a small vector [`Figure`] — lines, circles, polylines and text placed in world
//! metres, and a plot's furniture: axes with tick labels in metres ([`Figure::axes`]), a
//! title, a legend of named swatches, a caption — written as SVG or PNG. It knows nothing of
//! the env, which draws its frame with it ([`crate::render::render_frame`]) as the facade's
//! figures (paper, study, safety) do; this is their one path to it.
//!
//! Both formats are drawn from one layout in output pixels, so they agree. PNGs draw text with
//! a font compiled into the build (a DejaVu Sans subset, `env/assets/`; no system font is
//! needed) at the size, colour, baseline and anchor of the SVG's `<text>` elements, which ask
//! for the same face.
//!
//! Without title, axes, legend or caption a figure is `width` × `height` pixels, the world
//! region filling it; each of those adds a margin around that plot area, which keeps its size
//! and scale.
//!
//! One concept per file, each importing only those before it: `ticks.rs` (where ticks fall,
//! how they read), `figure.rs` (what a figure holds, and its builders), `font.rs` (the bundled
//! face), `layout.rs` (the figure in output pixels), `svg.rs` and `png.rs` (the two writers of
//! that layout); this file re-exports the figure and saves it in either format.

mod figure;
mod font;
mod layout;
mod png;
mod svg;
mod ticks;

use std::path::Path;

use crate::error::EnvError;

#[cfg(test)]
pub(crate) use figure::decorated;
pub use figure::{Axes, Figure, LegendEntry, Rgba, Shape, Swatch};

// Here rather than in a writer's file: the one method that needs both writers.
impl Figure {
    /// Writes the figure; the format follows the extension (`.svg` or `.png`).
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), EnvError> {
        let path = path.as_ref();
        let err = |message: String| EnvError::Render {
            path: path.into(),
            message,
        };
        let bytes = match path.extension().and_then(|e| e.to_str()) {
            Some("svg") => self.to_svg().into_bytes(),
            Some("png") => self.to_png().map_err(err)?,
            _ => return Err(err("unknown image format: use .svg or .png".into())),
        };
        std::fs::write(path, bytes).map_err(|e| err(e.to_string()))
    }
}
