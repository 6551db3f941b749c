//! What a figure is: its world region, the shapes drawn in it (placed in world metres) and
//! its furniture (title, axes, legend, caption), with the builders that fill them in. This is
//! the part callers write against; the layout (`layout.rs`) and the writers (`svg.rs`,
//! `png.rs`) read a figure and are not read by it, so they change without touching it.

use serde::{Deserialize, Serialize};

use super::ticks::ticks;

/// An sRGB colour with alpha.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Rgba(pub u8, pub u8, pub u8, pub u8);

impl Rgba {
    /// Opaque colour.
    pub const fn rgb(r: u8, g: u8, b: u8) -> Rgba {
        Rgba(r, g, b, 255)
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

    /// Where world point `p` lands in the plot area (pixels from its top left, y down).
    pub(super) fn to_px(&self, p: [f32; 2]) -> (f32, f32) {
        let sx = self.width as f32 / (self.max[0] - self.min[0]);
        let sy = self.height as f32 / (self.max[1] - self.min[1]);
        ((p[0] - self.min[0]) * sx, (self.max[1] - p[1]) * sy)
    }

    /// Pixels per metre along x.
    pub(crate) fn scale(&self) -> f32 {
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
    /// `width` × `height` pixels (e.g. fixed-size frames for video from
    /// [`render_frame`](crate::render::render_frame)).
    pub fn plot_only(mut self) -> Figure {
        self.title = None;
        self.axes = None;
        self.legend.clear();
        self.caption = None;
        self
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

/// A figure with every kind of text: title, axes, legend, caption and a world label (for the
/// tests of the layout, the writers and the env's frame).
#[cfg(test)]
pub(crate) fn decorated() -> Figure {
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
