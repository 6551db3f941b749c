//! A figure laid out in output pixels ([`Scene`]): the world shapes mapped into the plot area,
//! the margins its furniture needs, and every string placed at its baseline and anchor with the
//! bundled font's metrics. Both writers draw this one layout, which is why an SVG and a PNG of
//! a figure agree; what each does with it is theirs (`svg.rs`, `png.rs`).

use super::figure::{Figure, Rgba, Shape, Swatch};
use super::font;
use super::ticks::{tick_label, ticks};

/// Text sizes (px) and spacing of a figure's furniture.
const PAD: f32 = 12.0;
const TITLE_SIZE: f32 = 18.0;
const TICK_SIZE: f32 = 13.0;
const AXIS_LABEL_SIZE: f32 = 14.0;
const LEGEND_SIZE: f32 = 14.0;
const CAPTION_SIZE: f32 = 13.0;
const TICK_LEN: f32 = 5.0;
/// Space between a tick's end and its label.
const TICK_GAP: f32 = 6.0;
const SWATCH_LEN: f32 = 28.0;
const INK: Rgba = Rgba::rgb(0, 0, 0);
const FRAME: Rgba = Rgba(0, 0, 0, 170);

impl Figure {
    /// The output's size in pixels (width, height): the plot area and the margins its title,
    /// axes, legend and caption need.
    pub fn size(&self) -> (u32, u32) {
        let s = self.scene();
        (s.width, s.height)
    }

    /// The ticks of axis 0 (x) or 1 (y): plot pixel and label. Where labels on every tick
    /// would crowd (closer than their size plus a gap), only every k-th tick is labelled,
    /// counting from 0 m, with the smallest such k.
    fn axis_ticks(&self, axis: usize, step: f32) -> Vec<(f32, Option<String>)> {
        let vs = ticks(self.min[axis], self.max[axis], step);
        let labels: Vec<String> = vs.iter().map(|v| tick_label(*v, step)).collect();
        let pos = |v: f32| match axis {
            0 => self.to_px([v, 0.0]).0,
            _ => self.to_px([0.0, v]).1,
        };
        // The step actually used (ticks() coarsens one that is too fine).
        let real = if vs.len() > 1 { vs[1] - vs[0] } else { step };
        let spacing = (pos(real) - pos(0.0)).abs();
        let need = match axis {
            0 => {
                labels
                    .iter()
                    .map(|l| font::width(l, TICK_SIZE))
                    .fold(0.0, f32::max)
                    + 8.0
            }
            _ => font::ascent(TICK_SIZE) + font::descent(TICK_SIZE) + 2.0,
        };
        let k = (1..=vs.len().max(1))
            .find(|&k| k as f32 * spacing >= need)
            .unwrap_or(vs.len().max(1)) as i64;
        vs.iter()
            .zip(labels)
            .map(|(&v, l)| {
                let i = (v / real).round() as i64;
                (pos(v), (i % k == 0).then_some(l))
            })
            .collect()
    }

    /// Lays the figure out in output pixels: the world shapes mapped into the plot area, and
    /// the furniture around it. SVG and PNG are both drawn from this.
    pub(super) fn scene(&self) -> Scene {
        let (pw, ph) = (self.width as f32, self.height as f32);
        let decorated = self.title.is_some()
            || self.axes.is_some()
            || !self.legend.is_empty()
            || self.caption.is_some();
        let m = if decorated { PAD } else { 0.0 };
        let (mut left, mut right, mut top, mut bottom) = (m, m, m, m);

        // Tick positions (plot pixels) and labels.
        let (xt, yt) = match &self.axes {
            Some(a) => (self.axis_ticks(0, a.step), self.axis_ticks(1, a.step)),
            None => (Vec::new(), Vec::new()),
        };
        let y_tick_w = yt
            .iter()
            .filter_map(|(_, t)| t.as_deref())
            .map(|t| font::width(t, TICK_SIZE))
            .fold(0.0, f32::max);
        let line = |size: f32| font::ascent(size) + font::descent(size);
        if self.title.is_some() {
            top += line(TITLE_SIZE) + 0.5 * PAD;
        }
        if self.axes.is_some() {
            left += line(AXIS_LABEL_SIZE) + 8.0 + y_tick_w + TICK_GAP + TICK_LEN;
            bottom += TICK_LEN
                + TICK_GAP
                + font::cap_height(TICK_SIZE)
                + font::descent(TICK_SIZE)
                + 8.0
                + font::cap_height(AXIS_LABEL_SIZE)
                + font::descent(AXIS_LABEL_SIZE);
            // The last x label is centred on the plot's right edge, the top y label on its
            // top edge.
            if let Some((x, Some(t))) = xt.iter().rev().find(|t| t.1.is_some()) {
                right = right.max(x + 0.5 * font::width(t, TICK_SIZE) - pw + 2.0);
            }
            top = top.max(font::ascent(TICK_SIZE));
        }
        if self.caption.is_some() {
            bottom += 8.0 + line(CAPTION_SIZE);
        }
        let row = 1.6 * LEGEND_SIZE;
        let legend_name_w = self
            .legend
            .iter()
            .map(|e| font::width(&e.name, LEGEND_SIZE))
            .fold(0.0, f32::max);
        let legend_w = 8.0 + SWATCH_LEN + 8.0 + legend_name_w + 10.0;
        if !self.legend.is_empty() {
            right += 1.5 * PAD + legend_w;
        }
        // Title and caption may be wider than the plot: widen the margins to fit them.
        if let Some(t) = &self.title {
            let over = 0.5 * (font::width(t, TITLE_SIZE) - pw);
            left = left.max(over + PAD);
            right = right.max(over + PAD);
        }
        if let Some(c) = &self.caption {
            right = right.max(font::width(c, CAPTION_SIZE) - pw + PAD);
        }
        let legend_h = self.legend.len() as f32 * row + 8.0;
        if !self.legend.is_empty() {
            bottom = bottom.max(legend_h - ph + PAD);
        }
        let (left, right, top, bottom) = (left.ceil(), right.ceil(), top.ceil(), bottom.ceil());
        let plot = Rect {
            x: left,
            y: top,
            w: pw,
            h: ph,
        };
        let width = (left + pw + right) as u32;
        let height = (top + ph + bottom) as u32;

        let at = |p: [f32; 2]| {
            let (x, y) = self.to_px(p);
            (x + plot.x, y + plot.y)
        };
        let data = self
            .shapes
            .iter()
            .map(|s| match s {
                Shape::Line { a, b, color, width } => Prim::Line {
                    a: at(*a),
                    b: at(*b),
                    color: *color,
                    width: *width,
                },
                Shape::Circle {
                    c,
                    r,
                    fill,
                    stroke,
                    width,
                } => Prim::Circle {
                    c: at(*c),
                    r: r * self.scale(),
                    fill: *fill,
                    stroke: *stroke,
                    width: *width,
                },
                Shape::Polyline {
                    points,
                    color,
                    width,
                } => Prim::Polyline {
                    points: points.iter().map(|p| at(*p)).collect(),
                    color: *color,
                    width: *width,
                },
                Shape::Text {
                    at: p,
                    text,
                    color,
                    size,
                } => {
                    let (x, y) = at(*p);
                    Prim::Text(TextItem {
                        x,
                        y,
                        text: text.clone(),
                        color: *color,
                        size: *size,
                        anchor: Anchor::Start,
                        upright: false,
                    })
                }
            })
            .collect();

        let mut overlay = Vec::new();
        let text = |x: f32, y: f32, text: &str, size: f32, anchor: Anchor| {
            Prim::Text(TextItem {
                x,
                y,
                text: text.to_string(),
                color: INK,
                size,
                anchor,
                upright: false,
            })
        };
        if let Some(a) = &self.axes {
            // The frame's 1 px lines sit on pixel centres, just inside the plot area.
            overlay.push(Prim::Rect {
                r: Rect {
                    x: plot.x + 0.5,
                    y: plot.y + 0.5,
                    w: plot.w - 1.0,
                    h: plot.h - 1.0,
                },
                fill: None,
                stroke: Some(FRAME),
                width: 1.0,
            });
            let x_base = plot.y + ph + TICK_LEN + TICK_GAP + font::cap_height(TICK_SIZE);
            for (x, label) in &xt {
                let x = plot.x + x;
                overlay.push(Prim::Line {
                    a: (x, plot.y + ph),
                    b: (x, plot.y + ph + TICK_LEN),
                    color: FRAME,
                    width: 1.0,
                });
                if let Some(label) = label {
                    overlay.push(text(x, x_base, label, TICK_SIZE, Anchor::Middle));
                }
            }
            let y_right = plot.x - TICK_LEN - TICK_GAP;
            for (y, label) in &yt {
                let y = plot.y + y;
                overlay.push(Prim::Line {
                    a: (plot.x - TICK_LEN, y),
                    b: (plot.x, y),
                    color: FRAME,
                    width: 1.0,
                });
                if let Some(label) = label {
                    let base = y + 0.5 * font::cap_height(TICK_SIZE);
                    overlay.push(text(y_right, base, label, TICK_SIZE, Anchor::End));
                }
            }
            let xl_base =
                x_base + font::descent(TICK_SIZE) + 8.0 + font::cap_height(AXIS_LABEL_SIZE);
            overlay.push(text(
                plot.x + 0.5 * pw,
                xl_base,
                &a.x_label,
                AXIS_LABEL_SIZE,
                Anchor::Middle,
            ));
            // Upright: read bottom to top, the glyphs' tops facing left.
            let yl_base = y_right - y_tick_w - 8.0 - font::descent(AXIS_LABEL_SIZE);
            overlay.push(Prim::Text(TextItem {
                x: yl_base,
                y: plot.y + 0.5 * ph,
                text: a.y_label.clone(),
                color: INK,
                size: AXIS_LABEL_SIZE,
                anchor: Anchor::Middle,
                upright: true,
            }));
        }
        if let Some(t) = &self.title {
            overlay.push(text(
                plot.x + 0.5 * pw,
                PAD + font::ascent(TITLE_SIZE),
                t,
                TITLE_SIZE,
                Anchor::Middle,
            ));
        }
        if !self.legend.is_empty() {
            let x0 = plot.x + pw + 1.5 * PAD;
            overlay.push(Prim::Rect {
                r: Rect {
                    x: x0 + 0.5,
                    y: plot.y + 0.5,
                    w: legend_w - 1.0,
                    h: legend_h - 1.0,
                },
                fill: None,
                stroke: Some(Rgba(0, 0, 0, 60)),
                width: 1.0,
            });
            for (i, e) in self.legend.iter().enumerate() {
                let cy = plot.y + 4.0 + (i as f32 + 0.5) * row;
                let (sx, cx) = (x0 + 8.0, x0 + 8.0 + 0.5 * SWATCH_LEN);
                overlay.push(match e.swatch {
                    Swatch::Line { width } => Prim::Line {
                        a: (sx, cy),
                        b: (sx + SWATCH_LEN, cy),
                        color: e.color,
                        width,
                    },
                    Swatch::Dot { radius } => Prim::Circle {
                        c: (cx, cy),
                        r: radius,
                        fill: Some(e.color),
                        stroke: None,
                        width: 0.0,
                    },
                    Swatch::Ring { radius, width } => Prim::Circle {
                        c: (cx, cy),
                        r: radius,
                        fill: None,
                        stroke: Some(e.color),
                        width,
                    },
                });
                overlay.push(text(
                    sx + SWATCH_LEN + 8.0,
                    cy + 0.5 * font::cap_height(LEGEND_SIZE),
                    &e.name,
                    LEGEND_SIZE,
                    Anchor::Start,
                ));
            }
        }
        if let Some(c) = &self.caption {
            overlay.push(text(
                plot.x,
                height as f32 - PAD - font::descent(CAPTION_SIZE),
                c,
                CAPTION_SIZE,
                Anchor::Start,
            ));
        }
        Scene {
            width,
            height,
            plot,
            data,
            overlay,
        }
    }

    /// Every string the figure draws, world labels and furniture: for tests outside the
    /// plotting module, which cannot see the layout.
    #[cfg(test)]
    pub(crate) fn texts(&self) -> Vec<String> {
        self.scene()
            .texts()
            .iter()
            .map(|t| t.text.clone())
            .collect()
    }

    /// The labels of axis 0 (x) or 1 (y) at `step`, `None` where a tick is left unlabelled:
    /// for tests outside the plotting module.
    #[cfg(test)]
    pub(crate) fn tick_labels(&self, axis: usize, step: f32) -> Vec<Option<String>> {
        self.axis_ticks(axis, step)
            .into_iter()
            .map(|t| t.1)
            .collect()
    }

    /// Panics unless every string of the furniture lies inside the canvas, outside the plot
    /// area and clear of every other: for tests of any figure, here and outside the module.
    #[cfg(test)]
    pub(crate) fn assert_furniture_fits(&self) {
        let scene = self.scene();
        let overlay: Vec<Rect> = scene
            .overlay
            .iter()
            .filter_map(|p| match p {
                Prim::Text(t) => Some(t.bbox()),
                _ => None,
            })
            .collect();
        let (w, h) = (scene.width as f32, scene.height as f32);
        for (i, a) in overlay.iter().enumerate() {
            assert!(
                a.x >= 0.0 && a.y >= 0.0 && a.x + a.w <= w && a.y + a.h <= h,
                "{a:?} outside {w}x{h}"
            );
            let p = scene.plot;
            let into_plot =
                a.x < p.x + p.w && p.x < a.x + a.w && a.y < p.y + p.h && p.y < a.y + a.h;
            assert!(!into_plot, "{a:?} over the plot {p:?}");
            for b in &overlay[i + 1..] {
                let meet = a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;
                assert!(!meet, "{a:?} overlaps {b:?}");
            }
        }
    }
}

/// Horizontal alignment of text on its point (SVG's `text-anchor`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Anchor {
    Start,
    Middle,
    End,
}

/// A rectangle in output pixels (y down).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Rect {
    pub(super) x: f32,
    pub(super) y: f32,
    pub(super) w: f32,
    pub(super) h: f32,
}

/// One line of text in output pixels: baseline point, anchor, and whether it is turned to run
/// upwards (SVG `rotate(-90)` about its point).
#[derive(Clone, Debug, PartialEq)]
pub(super) struct TextItem {
    pub(super) x: f32,
    pub(super) y: f32,
    pub(super) text: String,
    pub(super) color: Rgba,
    pub(super) size: f32,
    pub(super) anchor: Anchor,
    pub(super) upright: bool,
}

impl TextItem {
    /// Where the pen starts along the baseline, relative to the anchor point.
    pub(super) fn start(&self) -> f32 {
        let w = font::width(&self.text, self.size);
        match self.anchor {
            Anchor::Start => 0.0,
            Anchor::Middle => -0.5 * w,
            Anchor::End => -w,
        }
    }

    /// The box the text's glyphs stay in: its advance along the baseline, the font's ascent
    /// above and descent below.
    #[cfg(test)]
    pub(super) fn bbox(&self) -> Rect {
        let (w, a, d) = (
            font::width(&self.text, self.size),
            font::ascent(self.size),
            font::descent(self.size),
        );
        let s = self.start();
        if self.upright {
            // (along, across) → (across, −along) about the anchor point.
            Rect {
                x: self.x - a,
                y: self.y - s - w,
                w: a + d,
                h: w,
            }
        } else {
            Rect {
                x: self.x + s,
                y: self.y - a,
                w,
                h: a + d,
            }
        }
    }
}

/// A drawing primitive in output pixels; both writers draw these.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Prim {
    Line {
        a: (f32, f32),
        b: (f32, f32),
        color: Rgba,
        width: f32,
    },
    Circle {
        c: (f32, f32),
        r: f32,
        fill: Option<Rgba>,
        stroke: Option<Rgba>,
        width: f32,
    },
    Polyline {
        points: Vec<(f32, f32)>,
        color: Rgba,
        width: f32,
    },
    Rect {
        r: Rect,
        fill: Option<Rgba>,
        stroke: Option<Rgba>,
        width: f32,
    },
    Text(TextItem),
}

/// A figure laid out in output pixels.
pub(super) struct Scene {
    pub(super) width: u32,
    pub(super) height: u32,
    /// Where the world region lands.
    pub(super) plot: Rect,
    /// The world shapes, clipped to `plot`.
    pub(super) data: Vec<Prim>,
    /// Axes, title, legend and caption, drawn over everything.
    pub(super) overlay: Vec<Prim>,
}

impl Scene {
    /// Every text item, data and furniture.
    #[cfg(test)]
    pub(super) fn texts(&self) -> Vec<&TextItem> {
        self.data
            .iter()
            .chain(&self.overlay)
            .filter_map(|p| match p {
                Prim::Text(t) => Some(t),
                _ => None,
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::figure::decorated;

    #[test]
    fn a_plain_figure_is_its_plot_area() {
        let mut fig = Figure::square(1.0, 200);
        fig.grid(0.5);
        assert_eq!(fig.size(), (200, 200));
        let s = fig.scene();
        assert_eq!(
            s.plot,
            Rect {
                x: 0.0,
                y: 0.0,
                w: 200.0,
                h: 200.0
            }
        );
        assert!(s.overlay.is_empty());
        // Furniture adds margins around a plot area of unchanged size.
        let fig = decorated();
        let (w, h) = fig.size();
        let s = fig.scene();
        assert_eq!((s.plot.w, s.plot.h), (300.0, 300.0));
        assert!(w > 300 + 100 && h > 300 + 50, "{w}x{h}");
        // Without them it is the plot area again, and draws only the world text.
        let bare = fig.plot_only();
        assert_eq!(bare.size(), (300, 300));
        let texts: Vec<String> = bare
            .scene()
            .texts()
            .iter()
            .map(|t| t.text.clone())
            .collect();
        assert_eq!(texts, ["world label"]);
        let png = tiny_skia::Pixmap::decode_png(&bare.to_png().unwrap()).unwrap();
        assert_eq!((png.width(), png.height()), (300, 300));
    }

    // The env's frame is checked the same way in `render.rs`, which draws it: the plotting
    // module knows nothing of the env.
    #[test]
    fn furniture_text_does_not_overlap_and_fits_the_canvas() {
        decorated().assert_furniture_fits();
    }
}
