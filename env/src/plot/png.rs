//! The PNG writer: a figure's layout rasterised by tiny-skia, text filled as the bundled
//! font's outlines at the sizes, baselines and anchors the SVG's `<text>` elements ask for, so
//! both formats show the same picture without a system font.

use super::figure::{Figure, Rgba};
use super::font;
use super::layout::Prim;

impl Figure {
    /// Draws the figure into a pixmap; `with_text: false` leaves every text out (for tests).
    fn pixmap(&self, with_text: bool) -> Result<tiny_skia::Pixmap, String> {
        use tiny_skia::{Color, FillRule, Mask, PathBuilder, Pixmap, Transform};
        let scene = self.scene();
        let mut pm =
            Pixmap::new(scene.width, scene.height).ok_or("figure size must be non-zero")?;
        pm.fill(Color::WHITE);
        let p = scene.plot;
        let whole = p.x == 0.0 && p.y == 0.0 && p.w as u32 == scene.width;
        let clip = if whole && p.h as u32 == scene.height {
            None
        } else {
            let mut mask = Mask::new(scene.width, scene.height).ok_or("figure size")?;
            if let Some(r) = tiny_skia::Rect::from_xywh(p.x, p.y, p.w, p.h) {
                mask.fill_path(
                    &PathBuilder::from_rect(r),
                    FillRule::Winding,
                    false,
                    Transform::identity(),
                );
            }
            Some(mask)
        };
        for prim in &scene.data {
            prim.draw(&mut pm, clip.as_ref(), with_text);
        }
        for prim in &scene.overlay {
            prim.draw(&mut pm, None, with_text);
        }
        Ok(pm)
    }

    /// The figure as PNG bytes, text included (drawn in the bundled font).
    pub fn to_png(&self) -> Result<Vec<u8>, String> {
        self.pixmap(true)?.encode_png().map_err(|e| e.to_string())
    }
}

impl Prim {
    fn draw(&self, pm: &mut tiny_skia::Pixmap, clip: Option<&tiny_skia::Mask>, with_text: bool) {
        use tiny_skia::{FillRule, LineCap, Paint, PathBuilder, Stroke, Transform};
        let paint = |c: Rgba| {
            let mut p = Paint::default();
            p.set_color_rgba8(c.0, c.1, c.2, c.3);
            p.anti_alias = true;
            p
        };
        let stroke = |w: f32, cap: LineCap| Stroke {
            width: w,
            line_cap: cap,
            ..Stroke::default()
        };
        let id = Transform::identity();
        match self {
            Prim::Line { a, b, color, width } => {
                let mut pb = PathBuilder::new();
                pb.move_to(a.0, a.1);
                pb.line_to(b.0, b.1);
                if let Some(path) = pb.finish() {
                    let st = stroke(*width, LineCap::Round);
                    pm.stroke_path(&path, &paint(*color), &st, id, clip);
                }
            }
            Prim::Circle {
                c,
                r,
                fill,
                stroke: st,
                width,
            } => {
                if let Some(path) = PathBuilder::from_circle(c.0, c.1, r.max(0.5)) {
                    if let Some(f) = fill {
                        pm.fill_path(&path, &paint(*f), FillRule::Winding, id, clip);
                    }
                    if let Some(s) = st {
                        let st = stroke(*width, LineCap::Round);
                        pm.stroke_path(&path, &paint(*s), &st, id, clip);
                    }
                }
            }
            Prim::Polyline {
                points,
                color,
                width,
            } => {
                let mut pb = PathBuilder::new();
                for (i, (x, y)) in points.iter().enumerate() {
                    if i == 0 {
                        pb.move_to(*x, *y)
                    } else {
                        pb.line_to(*x, *y)
                    }
                }
                if let Some(path) = pb.finish() {
                    let st = stroke(*width, LineCap::Round);
                    pm.stroke_path(&path, &paint(*color), &st, id, clip);
                }
            }
            Prim::Rect {
                r,
                fill,
                stroke: st,
                width,
            } => {
                if let Some(rect) = tiny_skia::Rect::from_xywh(r.x, r.y, r.w, r.h) {
                    let path = PathBuilder::from_rect(rect);
                    if let Some(f) = fill {
                        pm.fill_path(&path, &paint(*f), FillRule::Winding, id, clip);
                    }
                    if let Some(s) = st {
                        let st = stroke(*width, LineCap::Butt);
                        pm.stroke_path(&path, &paint(*s), &st, id, clip);
                    }
                }
            }
            Prim::Text(t) => {
                if !with_text {
                    return;
                }
                if let Some(path) = font::outline(&t.text, t.size, t.start()) {
                    let mut tr = Transform::from_translate(t.x, t.y);
                    if t.upright {
                        tr = tr.pre_rotate(-90.0);
                    }
                    pm.fill_path(&path, &paint(t.color), FillRule::Winding, tr, clip);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::figure::decorated;
    use crate::plot::layout::{Anchor, Rect, TextItem};

    fn gray(pm: &tiny_skia::Pixmap, x: u32, y: u32) -> u8 {
        let p = pm.pixel(x, y).unwrap().demultiply();
        ((p.red() as u32 + p.green() as u32 + p.blue() as u32) / 3) as u8
    }

    fn inside(r: &Rect, x: u32, y: u32, margin: f32) -> bool {
        let (x, y) = (x as f32 + 0.5, y as f32 + 0.5);
        x >= r.x - margin && x <= r.x + r.w + margin && y >= r.y - margin && y <= r.y + r.h + margin
    }

    /// Draws one text item alone on a white pixmap and returns the ink's extent
    /// (x0, y0, x1, y1 of pixels darker than mid-grey) and the number of such pixels.
    fn ink(item: TextItem, w: u32, h: u32) -> ((u32, u32, u32, u32), usize) {
        let mut pm = tiny_skia::Pixmap::new(w, h).unwrap();
        pm.fill(tiny_skia::Color::WHITE);
        Prim::Text(item).draw(&mut pm, None, true);
        let (mut x0, mut y0, mut x1, mut y1, mut n) = (u32::MAX, u32::MAX, 0, 0, 0);
        for y in 0..h {
            for x in 0..w {
                if gray(&pm, x, y) < 128 {
                    (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
                    n += 1;
                }
            }
        }
        ((x0, y0, x1, y1), n)
    }

    fn item(x: f32, y: f32, text: &str, anchor: Anchor, upright: bool) -> TextItem {
        TextItem {
            x,
            y,
            text: text.into(),
            color: Rgba::rgb(0, 0, 0),
            size: 20.48, // 100 font units per pixel
            anchor,
            upright,
        }
    }

    #[test]
    fn glyphs_land_where_the_font_puts_them() {
        // "Hello" at 20.48 px (DejaVu Sans, 2048 units/em, so 1 px = 100 units, values from
        // the font file): ink from H's left side bearing (201 units) to o's right edge
        // (pen 3938 + xMax 1141 units), from the top of 'l' (1556 units above the baseline)
        // to the baseline (o's overshoot dips 29 units below).
        let (x, y) = (20.0, 40.0);
        let ((x0, y0, x1, y1), n) = ink(item(x, y, "Hello", Anchor::Start, false), 120, 60);
        assert!(n > 150, "{n} dark pixels");
        assert!((x0 as f32 - (x + 2.01)).abs() <= 1.0, "left {x0}");
        assert!((x1 as f32 + 1.0 - (x + 50.79)).abs() <= 1.0, "right {x1}");
        assert!((y0 as f32 - (y - 15.56)).abs() <= 1.0, "top {y0}");
        assert!((y1 as f32 + 1.0 - (y + 0.29)).abs() <= 1.0, "bottom {y1}");

        // Middle and end anchors shift the same ink by half and all of the advance (51.91).
        let ((m0, _, m1, _), _) = ink(item(60.0, y, "Hello", Anchor::Middle, false), 120, 60);
        assert!((m0 as f32 - (60.0 - 25.955 + 2.01)).abs() <= 1.0, "{m0}");
        assert!(
            (m1 as f32 + 1.0 - (60.0 - 25.955 + 50.79)).abs() <= 1.0,
            "{m1}"
        );
        let ((e0, _, e1, _), _) = ink(item(100.0, y, "Hello", Anchor::End, false), 120, 60);
        assert!((e0 as f32 - (100.0 - 51.91 + 2.01)).abs() <= 1.0, "{e0}");
        assert!(
            (e1 as f32 + 1.0 - (100.0 - 51.91 + 50.79)).abs() <= 1.0,
            "{e1}"
        );

        // Upright text runs bottom to top: its baseline is the vertical line x = 40, the
        // glyph tops face left, and a middle anchor centres it on y = 60.
        let ((u0, v0, u1, v1), _) = ink(item(40.0, 60.0, "Hello", Anchor::Middle, true), 80, 120);
        assert!((u0 as f32 - (40.0 - 15.56)).abs() <= 1.0, "{u0}");
        assert!((u1 as f32 + 1.0 - 40.29).abs() <= 1.0, "{u1}");
        assert!(
            (v1 as f32 + 1.0 - (60.0 + 25.955 - 2.01)).abs() <= 1.0,
            "{v1}"
        );
        assert!((v0 as f32 - (60.0 + 25.955 - 50.79)).abs() <= 1.0, "{v0}");
    }

    #[test]
    fn text_takes_its_colour() {
        let mut t = item(10.0, 30.0, "H", Anchor::Start, false);
        t.color = Rgba::rgb(214, 39, 40);
        let mut pm = tiny_skia::Pixmap::new(40, 40).unwrap();
        pm.fill(tiny_skia::Color::WHITE);
        Prim::Text(t).draw(&mut pm, None, true);
        // Inside the left stem of 'H' (x 201..385 units = 2.0..3.9 px from the pen).
        let p = pm.pixel(12, 22).unwrap().demultiply();
        assert_eq!((p.red(), p.green(), p.blue()), (214, 39, 40));
    }

    #[test]
    fn png_text_changes_pixels_in_its_box_and_nowhere_else() {
        let fig = decorated();
        let with = fig.pixmap(true).unwrap();
        let without = fig.pixmap(false).unwrap();
        assert_eq!((with.width(), with.height()), fig.size());
        let scene = fig.scene();
        let boxes: Vec<Rect> = scene.texts().iter().map(|t| t.bbox()).collect();
        // 2 axis titles + 5 + 5 tick labels + title + 2 legend names + caption + world label.
        assert_eq!(boxes.len(), 17);
        let mut changed_in = vec![0usize; boxes.len()];
        let mut stray = Vec::new();
        for y in 0..with.height() {
            for x in 0..with.width() {
                if with.pixel(x, y) == without.pixel(x, y) {
                    continue;
                }
                let mut any = false;
                for (i, b) in boxes.iter().enumerate() {
                    if inside(b, x, y, 1.0) {
                        changed_in[i] += 1;
                        any = true;
                    }
                }
                if !any {
                    stray.push((x, y));
                }
            }
        }
        assert!(
            stray.is_empty(),
            "text changed pixels outside its boxes: {stray:?}"
        );
        for (i, t) in scene.texts().iter().enumerate() {
            // Each string inks a fair share of its box (one digit at 13 px is ~20 pixels).
            let b = boxes[i];
            let needed = (0.08 * b.w * b.h) as usize;
            assert!(
                changed_in[i] >= needed.max(15),
                "{:?}: {} changed pixels in a {}x{} box",
                t.text,
                changed_in[i],
                b.w,
                b.h
            );
        }
        // The PNG bytes differ too.
        assert_ne!(with.encode_png().unwrap(), without.encode_png().unwrap());
    }
}
