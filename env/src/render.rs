//! Top-down pictures: a small vector [`Figure`] — lines, circles, polylines and text placed in
//! world metres, and a plot's furniture: axes with tick labels in metres ([`Figure::axes`]), a
//! title, a legend of named swatches, a caption — written as SVG or PNG; and [`render_frame`],
//! which draws one env frame (links, rings, rays coloured by label, the person) for the README
//! and for debugging.
//!
//! Both formats are drawn from one layout in output pixels, so they agree. PNGs draw text with
//! a font compiled into the build (a DejaVu Sans subset, `env/assets/`; no system font is
//! needed) at the size, colour, baseline and anchor of the SVG's `<text>` elements, which ask
//! for the same face.
//!
//! Without title, axes, legend or caption a figure is `width` × `height` pixels, the world
//! region filling it; each of those adds a margin around that plot area, which keeps its size
//! and scale.

mod font;

use std::fmt::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::env::Env;
use crate::error::EnvError;
use crate::label::Label;

/// An sRGB colour with alpha.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Rgba(pub u8, pub u8, pub u8, pub u8);

impl Rgba {
    /// Opaque colour.
    pub const fn rgb(r: u8, g: u8, b: u8) -> Rgba {
        Rgba(r, g, b, 255)
    }
    fn svg(self) -> String {
        format!(
            "rgba({},{},{},{:.3})",
            self.0,
            self.1,
            self.2,
            self.3 as f32 / 255.0
        )
    }
}

/// The colour a ray of each label is drawn in.
pub fn label_color(label: Label) -> Rgba {
    match label {
        Label::Human => Rgba::rgb(214, 39, 40),
        Label::Robot => Rgba::rgb(255, 127, 14),
        Label::Static => Rgba(31, 119, 180, 140),
        Label::NoReturn => Rgba(160, 160, 160, 90),
        Label::Dropout => Rgba(148, 103, 189, 140),
    }
}

/// One drawn element; coordinates (`a`, `b`, `c`, `at`, `points`) are world metres (x right,
/// y up), `r` is metres, `width` and `size` are pixels. Shapes are clipped to the plot area.
#[allow(missing_docs)] // the fields are described above, once for all variants
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A straight segment.
    Line {
        a: [f32; 2],
        b: [f32; 2],
        color: Rgba,
        width: f32,
    },
    /// A circle of radius `r` metres.
    Circle {
        c: [f32; 2],
        r: f32,
        fill: Option<Rgba>,
        stroke: Option<Rgba>,
        width: f32,
    },
    /// An open polyline.
    Polyline {
        points: Vec<[f32; 2]>,
        color: Rgba,
        width: f32,
    },
    /// One line of text, `size` pixels (the em size, SVG's `font-size`), starting at `at` on
    /// its baseline. For a figure's title, legend and captions use [`Figure::title`],
    /// [`Figure::legend`] and [`Figure::caption`], which lay themselves out in the margins.
    Text {
        at: [f32; 2],
        text: String,
        color: Rgba,
        size: f32,
    },
}

/// Axes drawn around the plot area: a frame, ticks every `step` metres on both axes, their
/// values as labels (metres), and a title under the x axis and beside the y axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Axes {
    /// Tick spacing (m), positive; ticks fall on its multiples.
    pub step: f32,
    /// Title of the horizontal axis (e.g. `"x (m)"`).
    pub x_label: String,
    /// Title of the vertical axis, drawn upright along it (e.g. `"y (m)"`).
    pub y_label: String,
}

/// How a legend entry shows what it names.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Swatch {
    /// A short stroke `width` px wide: lines, paths, rays.
    Line {
        /// Stroke width (px).
        width: f32,
    },
    /// A filled disc of `radius` px: points, markers.
    Dot {
        /// Radius (px).
        radius: f32,
    },
    /// A circle outline of `radius` px, stroked `width` px: circles and discs drawn outlined.
    Ring {
        /// Radius (px).
        radius: f32,
        /// Stroke width (px).
        width: f32,
    },
}

/// One row of a legend: a swatch in `color` and its name.
#[derive(Clone, Debug, PartialEq)]
pub struct LegendEntry {
    /// What the swatch stands for.
    pub name: String,
    /// The swatch's colour (the colour the figure draws the named thing in).
    pub color: Rgba,
    /// The swatch's form.
    pub swatch: Swatch,
}

impl LegendEntry {
    /// An entry with any swatch.
    pub fn new(name: impl Into<String>, color: Rgba, swatch: Swatch) -> LegendEntry {
        LegendEntry {
            name: name.into(),
            color,
            swatch,
        }
    }
    /// An entry for something drawn as lines (a 4 px stroke swatch).
    pub fn line(name: impl Into<String>, color: Rgba) -> LegendEntry {
        LegendEntry::new(name, color, Swatch::Line { width: 4.0 })
    }
    /// An entry for something drawn as points (a disc of radius 4 px).
    pub fn dot(name: impl Into<String>, color: Rgba) -> LegendEntry {
        LegendEntry::new(name, color, Swatch::Dot { radius: 4.0 })
    }
}

/// A picture of a region of the floor, drawn back to front, with optional title, axes,
/// legend and caption in margins around it.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// Width of the plot area (px): the world region's width on the page. The output is this
    /// plus the margins (see [`Figure::size`]).
    pub width: u32,
    /// Height of the plot area (px).
    pub height: u32,
    /// World region shown: x from `min[0]` to `max[0]`, y from `min[1]` to `max[1]` (m).
    pub min: [f32; 2],
    /// See `min`.
    pub max: [f32; 2],
    /// What to draw in the plot area.
    pub shapes: Vec<Shape>,
    /// The title, centred above the plot area.
    pub title: Option<String>,
    /// Axes in metres around the plot area.
    pub axes: Option<Axes>,
    /// Legend rows, drawn to the right of the plot area, top first.
    pub legend: Vec<LegendEntry>,
    /// A line of text under the plot area (and the x axis), left-aligned with it.
    pub caption: Option<String>,
}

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
/// Ticks drawn per axis at most; a finer step is coarsened to a multiple of itself.
const MAX_TICKS: usize = 200;

impl Figure {
    /// An empty figure showing the square `[-half, half]²` at `px` pixels a side.
    pub fn square(half: f32, px: u32) -> Figure {
        Figure {
            width: px,
            height: px,
            min: [-half, -half],
            max: [half, half],
            shapes: Vec::new(),
            title: None,
            axes: None,
            legend: Vec::new(),
            caption: None,
        }
    }

    fn to_px(&self, p: [f32; 2]) -> (f32, f32) {
        let sx = self.width as f32 / (self.max[0] - self.min[0]);
        let sy = self.height as f32 / (self.max[1] - self.min[1]);
        ((p[0] - self.min[0]) * sx, (self.max[1] - p[1]) * sy)
    }

    /// Pixels per metre along x.
    fn scale(&self) -> f32 {
        self.width as f32 / (self.max[0] - self.min[0])
    }

    /// Adds a light grid every `step` metres, with the lines through the origin darker.
    pub fn grid(&mut self, step: f32) {
        for v in ticks(self.min[0], self.max[0], step) {
            self.shapes.push(Shape::Line {
                a: [v, self.min[1]],
                b: [v, self.max[1]],
                color: grid_color(v),
                width: 1.0,
            });
        }
        for v in ticks(self.min[1], self.max[1], step) {
            self.shapes.push(Shape::Line {
                a: [self.min[0], v],
                b: [self.max[0], v],
                color: grid_color(v),
                width: 1.0,
            });
        }
    }

    /// Draws axes around the plot area: a frame, ticks every `step` metres on both axes,
    /// labelled with their values in metres (as many decimals as `step` needs), and the axis
    /// titles `x_label` (under the x axis) and `y_label` (upright, left of the y axis).
    pub fn axes(
        &mut self,
        step: f32,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> &mut Figure {
        self.axes = Some(Axes {
            step,
            x_label: x_label.into(),
            y_label: y_label.into(),
        });
        self
    }

    /// Sets the title, centred above the plot area.
    pub fn title(&mut self, text: impl Into<String>) -> &mut Figure {
        self.title = Some(text.into());
        self
    }

    /// Sets the caption, one line under the plot area and its x axis.
    pub fn caption(&mut self, text: impl Into<String>) -> &mut Figure {
        self.caption = Some(text.into());
        self
    }

    /// Appends legend rows (drawn right of the plot area, in this order from the top).
    pub fn legend(&mut self, entries: impl IntoIterator<Item = LegendEntry>) -> &mut Figure {
        self.legend.extend(entries);
        self
    }

    /// The figure without its title, axes, legend and caption: only the plot area, exactly
    /// `width` × `height` pixels (e.g. fixed-size frames for video from [`render_frame`]).
    pub fn plot_only(mut self) -> Figure {
        self.title = None;
        self.axes = None;
        self.legend.clear();
        self.caption = None;
        self
    }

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
    fn scene(&self) -> Scene {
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

    /// The figure as an SVG document. Text is `<text>` in the bundled font's family.
    pub fn to_svg(&self) -> String {
        let scene = self.scene();
        let mut s = String::new();
        let _ = writeln!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}"><rect width="100%" height="100%" fill="white"/>"#,
            w = scene.width,
            h = scene.height
        );
        let p = scene.plot;
        let _ = writeln!(
            s,
            r#"<defs><clipPath id="plot"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath></defs><g clip-path="url(#plot)">"#,
            p.x, p.y, p.w, p.h
        );
        for prim in &scene.data {
            prim.write_svg(&mut s);
        }
        s.push_str("</g>\n");
        for prim in &scene.overlay {
            prim.write_svg(&mut s);
        }
        s.push_str("</svg>\n");
        s
    }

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

/// Grid line colour: the lines through the origin darker.
fn grid_color(v: f32) -> Rgba {
    if v.abs() < 1e-6 {
        Rgba(0, 0, 0, 90)
    } else {
        Rgba(0, 0, 0, 25)
    }
}

/// The multiples of `step` in `[lo, hi]` (ends included up to rounding), at most
/// [`MAX_TICKS`] of them (a finer step is coarsened to a multiple of itself); none when `step`
/// is not positive and finite.
fn ticks(lo: f32, hi: f32, step: f32) -> Vec<f32> {
    if !(step > 0.0 && step.is_finite() && lo.is_finite() && hi.is_finite()) || hi < lo {
        return Vec::new();
    }
    let mut step = step as f64;
    let n = ((hi - lo) as f64 / step).floor() + 1.0;
    if n > MAX_TICKS as f64 {
        step *= (n / MAX_TICKS as f64).ceil();
    }
    let k0 = (lo as f64 / step - 1e-4).ceil() as i64;
    let k1 = (hi as f64 / step + 1e-4).floor() as i64;
    (k0..=k1).map(|k| (k as f64 * step) as f32).collect()
}

/// A tick's label: its value with as many decimals as `step` needs (at most 4), a true minus
/// sign, and no negative zero.
fn tick_label(v: f32, step: f32) -> String {
    let mut d = 0;
    while d < 4 {
        let scaled = step as f64 * 10f64.powi(d as i32);
        if (scaled - scaled.round()).abs() < 1e-3 * scaled.max(1.0) {
            break;
        }
        d += 1;
    }
    let v = if v.abs() < step * 1e-3 { 0.0 } else { v };
    format!("{v:.d$}").replace('-', "\u{2212}")
}

/// Horizontal alignment of text on its point (SVG's `text-anchor`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Anchor {
    Start,
    Middle,
    End,
}

/// A rectangle in output pixels (y down).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Rect {
    x: f32,
    y: f32,
    w: f32,
    h: f32,
}

/// One line of text in output pixels: baseline point, anchor, and whether it is turned to run
/// upwards (SVG `rotate(-90)` about its point).
#[derive(Clone, Debug, PartialEq)]
struct TextItem {
    x: f32,
    y: f32,
    text: String,
    color: Rgba,
    size: f32,
    anchor: Anchor,
    upright: bool,
}

impl TextItem {
    /// Where the pen starts along the baseline, relative to the anchor point.
    fn start(&self) -> f32 {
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
    fn bbox(&self) -> Rect {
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

    fn write_svg(&self, s: &mut String) {
        let esc = self
            .text
            .replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;");
        let anchor = match self.anchor {
            Anchor::Start => "",
            Anchor::Middle => r#" text-anchor="middle""#,
            Anchor::End => r#" text-anchor="end""#,
        };
        let turn = if self.upright {
            format!(r#" transform="rotate(-90 {:.1} {:.1})""#, self.x, self.y)
        } else {
            String::new()
        };
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" font-family="{}" font-size="{}" fill="{}"{anchor}{turn}>{esc}</text>"#,
            self.x,
            self.y,
            font::SVG_FAMILY,
            self.size,
            self.color.svg()
        );
    }
}

/// A drawing primitive in output pixels; both writers draw these.
#[derive(Clone, Debug, PartialEq)]
enum Prim {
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

impl Prim {
    fn write_svg(&self, s: &mut String) {
        let paint = |c: &Option<Rgba>| c.map_or("none".to_string(), |c| c.svg());
        match self {
            Prim::Line { a, b, color, width } => {
                let _ = writeln!(
                    s,
                    r#"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{}" stroke-width="{width}" stroke-linecap="round"/>"#,
                    a.0,
                    a.1,
                    b.0,
                    b.1,
                    color.svg()
                );
            }
            Prim::Circle {
                c,
                r,
                fill,
                stroke,
                width,
            } => {
                let _ = writeln!(
                    s,
                    r#"<circle cx="{:.1}" cy="{:.1}" r="{r:.1}" fill="{}" stroke="{}" stroke-width="{width}"/>"#,
                    c.0,
                    c.1,
                    paint(fill),
                    paint(stroke)
                );
            }
            Prim::Polyline {
                points,
                color,
                width,
            } => {
                let pts: Vec<String> = points
                    .iter()
                    .map(|(x, y)| format!("{x:.1},{y:.1}"))
                    .collect();
                let _ = writeln!(
                    s,
                    r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="{width}" stroke-linejoin="round"/>"#,
                    pts.join(" "),
                    color.svg()
                );
            }
            Prim::Rect {
                r,
                fill,
                stroke,
                width,
            } => {
                let _ = writeln!(
                    s,
                    r#"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="{}" stroke="{}" stroke-width="{width}"/>"#,
                    r.x,
                    r.y,
                    r.w,
                    r.h,
                    paint(fill),
                    paint(stroke)
                );
            }
            Prim::Text(t) => t.write_svg(s),
        }
    }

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

/// A figure laid out in output pixels.
struct Scene {
    width: u32,
    height: u32,
    /// Where the world region lands.
    plot: Rect,
    /// The world shapes, clipped to `plot`.
    data: Vec<Prim>,
    /// Axes, title, legend and caption, drawn over everything.
    overlay: Vec<Prim>,
}

impl Scene {
    /// Every text item, data and furniture.
    #[cfg(test)]
    fn texts(&self) -> Vec<&TextItem> {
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

/// Draws the env's current frame from above, with axes in metres, a title, a legend and a
/// caption (time, human returns, separation): workspace, keep-out disc, person, arm links,
/// sensors and their centre rays coloured by label ([`label_color`]: red person, orange arm,
/// blue floor, grey nothing within range). `px` is the plot area's side in pixels.
pub fn render_frame(env: &Env, px: u32) -> Figure {
    let cfg = env.config();
    let half = cfg.room.half + 0.3;
    let mut fig = Figure::square(half, px);
    fig.grid(0.5);
    fig.axes(0.5, "x (m)", "y (m)");
    fig.title("The cell from above: each sensor's ray coloured by what it hit");
    let w = cfg.room.half;
    let border = vec![[-w, -w], [w, -w], [w, w], [-w, w], [-w, -w]];
    let border_color = Rgba(0, 0, 0, 120);
    fig.shapes.push(Shape::Polyline {
        points: border,
        color: border_color,
        width: 1.5,
    });
    let keep_out_color = Rgba(0, 0, 0, 80);
    fig.shapes.push(Shape::Circle {
        c: [0.0, 0.0],
        r: cfg.room.keep_out,
        fill: None,
        stroke: Some(keep_out_color),
        width: 1.0,
    });
    let info = env.info();
    let person = Rgba::rgb(214, 39, 40);
    fig.shapes.push(Shape::Circle {
        c: [info.human.x, info.human.y],
        r: cfg.human.body.radius,
        fill: Some(Rgba(214, 39, 40, 60)),
        stroke: Some(person),
        width: 2.0,
    });
    let poses = env.world.link_poses();
    let arm = Rgba(60, 60, 60, 200);
    fig.shapes.push(Shape::Circle {
        c: [0.0, 0.0],
        r: cfg.robot.base_radius,
        fill: Some(arm),
        stroke: None,
        width: 0.0,
    });
    for c in env.capsules() {
        let a = poses[c.link].transform_point(c.a);
        let b = poses[c.link].transform_point(c.b);
        let width = 2.0 * c.radius * fig.scale();
        fig.shapes.push(Shape::Line {
            a: [a.x, a.y],
            b: [b.x, b.y],
            color: arm,
            width,
        });
    }
    // A figure of the truth: the rays are coloured by what they really hit (`Info::labels`).
    let labels = &env.info().labels;
    for (r, &label) in env.observation().readings.iter().zip(labels) {
        let end = if label == Label::NoReturn || label == Label::Dropout {
            let d = cfg.sensors.max_range;
            [
                r.origin[0] + r.direction[0] * d,
                r.origin[1] + r.direction[1] * d,
            ]
        } else {
            [r.point[0], r.point[1]]
        };
        let width = if label == Label::Human { 2.0 } else { 1.0 };
        fig.shapes.push(Shape::Line {
            a: [r.origin[0], r.origin[1]],
            b: end,
            color: label_color(label),
            width,
        });
    }
    let ring = |radius| Swatch::Ring { radius, width: 2.0 };
    fig.legend([
        LegendEntry::line("ray hit the person", label_color(Label::Human)),
        LegendEntry::line("ray hit the arm", label_color(Label::Robot)),
        LegendEntry::line("ray hit the floor", label_color(Label::Static)),
        LegendEntry::line(
            format!("nothing within {} m", cfg.sensors.max_range),
            label_color(Label::NoReturn),
        ),
    ]);
    if cfg.sensors.dropout > 0.0 {
        fig.legend([LegendEntry::line(
            "dropout (no reading)",
            label_color(Label::Dropout),
        )]);
    }
    fig.legend([
        LegendEntry::new("person", person, ring(7.0)),
        LegendEntry::new("arm links", arm, Swatch::Line { width: 7.0 }),
        LegendEntry::new(
            format!("keep-out disc, r = {} m", cfg.room.keep_out),
            keep_out_color,
            Swatch::Ring {
                radius: 7.0,
                width: 1.0,
            },
        ),
        LegendEntry::new("room", border_color, Swatch::Line { width: 1.5 }),
    ]);
    fig.caption(format!(
        "t = {:.2} s, {} human returns, separation {:.2} m",
        info.time,
        env.info().human_returns(),
        info.min_separation
    ));
    fig
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gray(pm: &tiny_skia::Pixmap, x: u32, y: u32) -> u8 {
        let p = pm.pixel(x, y).unwrap().demultiply();
        ((p.red() as u32 + p.green() as u32 + p.blue() as u32) / 3) as u8
    }

    fn inside(r: &Rect, x: u32, y: u32, margin: f32) -> bool {
        let (x, y) = (x as f32 + 0.5, y as f32 + 0.5);
        x >= r.x - margin && x <= r.x + r.w + margin && y >= r.y - margin && y <= r.y + r.h + margin
    }

    /// A figure with every kind of text: title, axes, legend, caption and a world label.
    fn decorated() -> Figure {
        let mut fig = Figure::square(1.0, 300);
        fig.grid(0.5);
        fig.shapes.push(Shape::Polyline {
            points: vec![[-0.9, -0.9], [0.2, 0.4], [0.9, -0.2]],
            color: Rgba::rgb(44, 160, 44),
            width: 2.0,
        });
        fig.shapes.push(Shape::Text {
            at: [-0.8, 0.7],
            text: "world label".into(),
            color: Rgba::rgb(0, 0, 0),
            size: 14.0,
        });
        fig.axes(0.5, "x (m)", "y (m)")
            .title("A test figure")
            .legend([
                LegendEntry::line("path", Rgba::rgb(44, 160, 44)),
                LegendEntry::dot("points", Rgba::rgb(31, 119, 180)),
            ])
            .caption("caption & <notes>");
        fig
    }

    #[test]
    fn ticks_fall_on_multiples_of_the_step() {
        assert_eq!(ticks(-1.0, 1.0, 0.5), vec![-1.0, -0.5, 0.0, 0.5, 1.0]);
        assert_eq!(ticks(-1.3, 1.3, 0.5), vec![-1.0, -0.5, 0.0, 0.5, 1.0]);
        assert_eq!(ticks(0.1, 2.9, 1.0), vec![1.0, 2.0]);
        assert!(ticks(0.0, 1.0, 0.0).is_empty());
        assert!(ticks(0.0, 1.0, f32::NAN).is_empty());
        // A step far too fine is coarsened, not drawn a million times.
        let t = ticks(0.0, 1.0, 1e-6);
        assert!(
            t.len() <= MAX_TICKS && t.len() > MAX_TICKS / 2,
            "{}",
            t.len()
        );
        assert_eq!(tick_label(-0.5, 0.5), "\u{2212}0.5");
        assert_eq!(tick_label(1e-7, 0.5), "0.0");
        assert_eq!(tick_label(-1e-7, 0.5), "0.0");
        assert_eq!(tick_label(2.0, 1.0), "2");
        assert_eq!(tick_label(0.75, 0.25), "0.75");
        assert_eq!(tick_label(1.5, 0.1), "1.5");
    }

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

    #[test]
    fn furniture_text_does_not_overlap_and_fits_the_canvas() {
        // At 300 px the 0.5 m ticks of the frame are too close for every label.
        for fig in [decorated(), frame(800), frame(300)] {
            let scene = fig.scene();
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
                    let meet =
                        a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;
                    assert!(!meet, "{a:?} overlaps {b:?}");
                }
            }
        }
    }

    /// The `<text>` elements of an SVG document: (content unescaped, x, y, anchor, rotated).
    fn svg_texts(svg: &str) -> Vec<(String, f32, f32, String, bool)> {
        let attr = |tag: &str, name: &str| {
            let key = format!(" {name}=\"");
            tag.find(&key).map(|i| {
                let rest = &tag[i + key.len()..];
                rest[..rest.find('"').unwrap()].to_string()
            })
        };
        let mut out = Vec::new();
        let mut rest = svg;
        while let Some(i) = rest.find("<text ") {
            rest = &rest[i..];
            let open = rest.find('>').unwrap();
            let close = rest.find("</text>").unwrap();
            let tag = &rest[..open];
            let content = rest[open + 1..close]
                .replace("&lt;", "<")
                .replace("&gt;", ">")
                .replace("&amp;", "&");
            out.push((
                content,
                attr(tag, "x").unwrap().parse().unwrap(),
                attr(tag, "y").unwrap().parse().unwrap(),
                attr(tag, "text-anchor").unwrap_or_else(|| "start".into()),
                attr(tag, "transform").is_some(),
            ));
            rest = &rest[close..];
        }
        out
    }

    #[test]
    fn svg_and_png_carry_the_same_strings() {
        let fig = decorated();
        let svg = fig.to_svg();
        let mut in_svg: Vec<String> = svg_texts(&svg).into_iter().map(|t| t.0).collect();
        in_svg.sort();
        let mut expected: Vec<String> = [
            "A test figure",
            "x (m)",
            "y (m)",
            "path",
            "points",
            "caption & <notes>",
            "world label",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain(
            ["\u{2212}1.0", "\u{2212}0.5", "0.0", "0.5", "1.0"]
                .iter()
                .flat_map(|s| [s.to_string(), s.to_string()]),
        )
        .collect();
        expected.sort();
        assert_eq!(in_svg, expected);
        assert!(svg.contains("caption &amp; &lt;notes&gt;"));
        // The PNG draws the same items at the same points and anchors (and the test above
        // shows each one inks its box).
        let scene = fig.scene();
        let mut drawn: Vec<(String, f32, f32, String, bool)> = scene
            .texts()
            .iter()
            .map(|t| {
                let anchor = match t.anchor {
                    Anchor::Start => "start",
                    Anchor::Middle => "middle",
                    Anchor::End => "end",
                };
                let r = |v: f32| (v * 10.0).round() / 10.0;
                (
                    t.text.clone(),
                    r(t.x),
                    r(t.y),
                    anchor.to_string(),
                    t.upright,
                )
            })
            .collect();
        let mut in_svg = svg_texts(&svg);
        let key = |a: &(String, f32, f32, String, bool), b: &(String, f32, f32, String, bool)| {
            (&a.0, a.1, a.2).partial_cmp(&(&b.0, b.1, b.2)).unwrap()
        };
        drawn.sort_by(key);
        in_svg.sort_by(key);
        assert_eq!(drawn, in_svg);
        // Which anchors the layout uses: x ticks centred, y ticks right-aligned, y title
        // upright.
        let find = |s: &str| -> Vec<_> { in_svg.iter().filter(|t| t.0 == s).cloned().collect() };
        assert!(find("y (m)")[0].4);
        assert_eq!(find("x (m)")[0].3, "middle");
        let mut ones: Vec<String> = find("1.0").into_iter().map(|t| t.3).collect();
        ones.sort();
        assert_eq!(ones, ["end", "middle"]);
    }

    fn frame(px: u32) -> Figure {
        let mut env = Env::new(crate::config::EnvConfig::default()).unwrap();
        env.reset(Some(3));
        for _ in 0..20 {
            env.step(&crate::action::Action::Auto).unwrap();
        }
        render_frame(&env, px)
    }

    #[test]
    fn crowded_tick_labels_are_thinned_from_zero() {
        let labels = |fig: &Figure, axis| -> Vec<Option<String>> {
            fig.axis_ticks(axis, 0.5).into_iter().map(|t| t.1).collect()
        };
        let l = |s: &str| Some(s.to_string());
        // 800 px over 4.6 m: 87 px between 0.5 m ticks, every one labelled.
        let wide = frame(800);
        assert_eq!(labels(&wide, 0).iter().flatten().count(), 9);
        // 300 px: 33 px apart, less than "−1.5" (31 px) plus the gap, so every other one
        // from 0 m; upright the 15 px line height fits, so y keeps them all.
        let narrow = frame(300);
        assert_eq!(
            labels(&narrow, 0),
            [
                l("\u{2212}2.0"),
                None,
                l("\u{2212}1.0"),
                None,
                l("0.0"),
                None,
                l("1.0"),
                None,
                l("2.0")
            ]
        );
        assert_eq!(labels(&narrow, 1).iter().flatten().count(), 9);
        // 100 px: 11 px apart, so y thins too (every 2nd tick: 22 px > 17 px).
        let tiny = frame(100);
        let y = labels(&tiny, 1);
        assert_eq!(y.iter().flatten().count(), 5);
        assert_eq!(y[4], l("0.0"));
    }

    #[test]
    fn frame_has_axes_legend_and_caption() {
        let fig = frame(800);
        let scene = fig.scene();
        let texts: Vec<&str> = scene.texts().iter().map(|t| t.text.as_str()).collect();
        for s in [
            "x (m)",
            "y (m)",
            "ray hit the person",
            "ray hit the arm",
            "ray hit the floor",
            "nothing within 2 m",
            "person",
            "\u{2212}2.0",
            "2.0",
        ] {
            assert!(texts.contains(&s), "{s:?} missing from {texts:?}");
        }
        // 20 steps of the default 30 ms sensor period.
        assert!(
            texts.iter().any(|t| t.starts_with("t = 0.60 s, ")),
            "{texts:?}"
        );
        // Room half 2 m + 0.3 m: ticks from -2.0 to 2.0 every 0.5 m on each axis.
        let ticks = texts
            .iter()
            .filter(|t| t.ends_with(".0") || t.ends_with(".5"));
        assert_eq!(ticks.count(), 2 * 9);
        // Samples to look at: the frame and the decorated test figure, PNG and SVG.
        let dir = std::env::temp_dir();
        for (fig, name) in [
            (&fig, "insideout-frame"),
            (&frame(300), "insideout-frame-300"),
            (&decorated(), "insideout-figure"),
        ] {
            for ext in ["png", "svg"] {
                let p = dir.join(format!("{name}.{ext}"));
                fig.save(&p).unwrap();
                assert!(std::fs::metadata(&p).unwrap().len() > 1000);
            }
        }
    }
}
