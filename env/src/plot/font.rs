//! The font figures are drawn in: a subset of DejaVu Sans bundled into the build
//! (`env/assets/DejaVuSans-subset.ttf`, licence beside it), so PNGs carry the same text on any
//! machine without system fonts. Text is laid out on one line with the font's advance widths
//! and pair kerning, and drawn as outlines that tiny-skia fills like any other path.

use std::sync::OnceLock;

use tiny_skia::{Path, PathBuilder};
use ttf_parser::{Face, GlyphId, OutlineBuilder};

/// The `font-family` SVG output asks for: the bundled face first, then faces with the same
/// metrics (Bitstream Vera, which DejaVu extends) and the closest common one (Verdana).
pub(super) const SVG_FAMILY: &str = "DejaVu Sans, Bitstream Vera Sans, Verdana, sans-serif";

static DATA: &[u8] = include_bytes!("../../assets/DejaVuSans-subset.ttf");

fn face() -> &'static Face<'static> {
    static FACE: OnceLock<Face<'static>> = OnceLock::new();
    FACE.get_or_init(|| match Face::parse(DATA, 0) {
        Ok(face) => face,
        // The bytes are compiled in and checked by the tests: this cannot happen at run time.
        Err(e) => panic!("the bundled font does not parse: {e}"),
    })
}

/// Pixels per font unit at `size` px (the em size, as SVG's `font-size`).
fn px_per_unit(size: f32) -> f32 {
    size / face().units_per_em() as f32
}

/// Height above the baseline the font reserves (px).
pub(super) fn ascent(size: f32) -> f32 {
    face().ascender() as f32 * px_per_unit(size)
}

/// Depth below the baseline the font reserves (px, positive).
pub(super) fn descent(size: f32) -> f32 {
    -(face().descender() as f32) * px_per_unit(size)
}

/// Height of capital letters above the baseline (px): where to put a baseline to centre
/// digits and capitals on a point.
pub(super) fn cap_height(size: f32) -> f32 {
    let face = face();
    let units = face
        .capital_height()
        .map(f32::from)
        .or_else(|| {
            let h = face.glyph_index('H')?;
            Some(face.glyph_bounding_box(h)?.y_max as f32)
        })
        .unwrap_or(0.7 * face.units_per_em() as f32);
    units * px_per_unit(size)
}

/// The glyphs of `text` and the pen position of each (font units), and the total advance.
fn layout(text: &str) -> (Vec<(GlyphId, f32)>, f32) {
    let face = face();
    let kern = face.tables().kern;
    let mut out = Vec::with_capacity(text.len());
    let mut pen = 0.0f32;
    let mut prev: Option<GlyphId> = None;
    for ch in text.chars() {
        // Characters outside the subset draw as the font's empty box (glyph 0).
        let g = face.glyph_index(ch).unwrap_or(GlyphId(0));
        if let (Some(p), Some(kern)) = (prev, kern) {
            let k = kern
                .subtables
                .into_iter()
                .filter(|s| s.horizontal && !s.variable && !s.has_cross_stream)
                .find_map(|s| s.glyphs_kerning(p, g));
            pen += k.map_or(0.0, f32::from);
        }
        out.push((g, pen));
        pen += face.glyph_hor_advance(g).map_or(0.0, f32::from);
        prev = Some(g);
    }
    (out, pen)
}

/// Width of `text` set at `size` px (its advance, kerning included).
pub(super) fn width(text: &str, size: f32) -> f32 {
    layout(text).1 * px_per_unit(size)
}

/// Outlines of `text` at `size` px in pixel coordinates (y down) with the baseline on y = 0
/// and the pen starting at x = `x0`; `None` when no glyph has an outline (spaces only).
pub(super) fn outline(text: &str, size: f32, x0: f32) -> Option<Path> {
    let face = face();
    let s = px_per_unit(size);
    let mut pen = Pen {
        pb: PathBuilder::new(),
        dx: 0.0,
        s,
    };
    let (glyphs, _) = layout(text);
    for (g, x) in glyphs {
        pen.dx = x0 + x * s;
        face.outline_glyph(g, &mut pen);
    }
    pen.pb.finish()
}

/// Feeds glyph outlines (font units, y up) into a path (pixels, y down).
struct Pen {
    pb: PathBuilder,
    dx: f32,
    s: f32,
}

impl Pen {
    fn p(&self, x: f32, y: f32) -> (f32, f32) {
        (self.dx + x * self.s, -y * self.s)
    }
}

impl OutlineBuilder for Pen {
    fn move_to(&mut self, x: f32, y: f32) {
        let (x, y) = self.p(x, y);
        self.pb.move_to(x, y);
    }
    fn line_to(&mut self, x: f32, y: f32) {
        let (x, y) = self.p(x, y);
        self.pb.line_to(x, y);
    }
    fn quad_to(&mut self, x1: f32, y1: f32, x: f32, y: f32) {
        let (x1, y1) = self.p(x1, y1);
        let (x, y) = self.p(x, y);
        self.pb.quad_to(x1, y1, x, y);
    }
    fn curve_to(&mut self, x1: f32, y1: f32, x2: f32, y2: f32, x: f32, y: f32) {
        let (x1, y1) = self.p(x1, y1);
        let (x2, y2) = self.p(x2, y2);
        let (x, y) = self.p(x, y);
        self.pb.cubic_to(x1, y1, x2, y2, x, y);
    }
    fn close(&mut self) {
        self.pb.close();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference values read from the font file with fontTools (hmtx, kern, hhea, the bounds
    // of 'H'), independently of this code; DejaVu Sans has 2048 units per em.

    #[test]
    fn metrics_match_the_font_file() {
        assert_eq!(face().units_per_em(), 2048);
        assert!((ascent(2048.0) - 1901.0).abs() < 1e-3);
        assert!((descent(2048.0) - 483.0).abs() < 1e-3);
        assert!((cap_height(2048.0) - 1493.0).abs() < 1e-3);
    }

    #[test]
    fn widths_are_advances_plus_kerning() {
        // H 1540 + e 1260 + l 569 + l 569 + o 1253, no kerning pairs among them.
        assert!((width("Hello", 2048.0) - 5191.0).abs() < 1e-3);
        // A 1401 + V 1401, with the kern pair A-V = -131.
        assert!((width("AV", 2048.0) - (2802.0 - 131.0)).abs() < 1e-3);
        // T 1251 + o 1253, kern T-o = -348.
        assert!((width("To", 2048.0) - (2504.0 - 348.0)).abs() < 1e-3);
        // Every digit advances 1303 units, so tick labels line up.
        assert!((width("0.5", 20.0) - (1303.0 * 2.0 + 651.0) * 20.0 / 2048.0).abs() < 1e-3);
        assert_eq!(width("", 12.0), 0.0);
    }

    #[test]
    fn outline_sits_on_the_baseline() {
        // 'H' spans x 201..1339 and y 0..1493 in font units.
        let p = outline("H", 2048.0, 10.0).unwrap();
        let b = p.bounds();
        assert!((b.left() - 211.0).abs() < 0.5, "{b:?}");
        assert!((b.right() - 1349.0).abs() < 0.5, "{b:?}");
        assert!((b.top() + 1493.0).abs() < 0.5, "{b:?}");
        assert!(b.bottom().abs() < 0.5, "{b:?}");
        assert!(outline("   ", 12.0, 0.0).is_none());
    }
}
