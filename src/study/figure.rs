//! The layout study's figure: each layout's best tracker RMSE on all frames after the first
//! detection against the number of sensors on the arm, one line per sensor kind, with the
//! paper's particle filter (0.1061 m) for reference.

use insideout_env::plot::{Figure, LegendEntry, Rgba, Shape, Swatch};

use super::report::LayoutRow;

/// Line colours of the kinds, in order of first appearance.
const KIND_COLORS: [Rgba; 3] = [
    Rgba::rgb(31, 119, 180),
    Rgba::rgb(214, 39, 40),
    Rgba::rgb(44, 160, 44),
];

/// The paper's particle filter RMSE (m, its frames with input): the bar a layout must reach.
const PAPER_PF: f32 = 0.1061;

/// Draws `rows` (at least one) into a figure titled `title`. The y axis is in centimetres: the
/// figure's axes share one tick step, which sensor counts (tens) and RMSE in cm (units to
/// tens) both read well with.
pub fn layout_figure(rows: &[LayoutRow], title: &str) -> Figure {
    let cm = |r: &LayoutRow| (100.0 * r.tracker_rmse_all) as f32;
    // Room on the right for the last point's label (about 16 characters at 12 px).
    let x_max = rows.iter().map(|r| r.sensors as f32).fold(1.0, f32::max) * 1.3;
    let y_max = rows
        .iter()
        .map(cm)
        .filter(|v| v.is_finite())
        .fold(100.0 * PAPER_PF, f32::max)
        * 1.15;
    let mut fig = Figure {
        width: 900,
        height: 520,
        min: [0.0, 0.0],
        max: [x_max, y_max],
        shapes: Vec::new(),
        title: None,
        axes: None,
        legend: Vec::new(),
        caption: None,
    };
    fig.grid(nice_step(x_max.max(y_max)));
    fig.shapes.push(Shape::Line {
        a: [0.0, 100.0 * PAPER_PF],
        b: [x_max, 100.0 * PAPER_PF],
        color: Rgba(0, 0, 0, 150),
        width: 1.2,
    });
    // Kinds in order of first appearance, each a line through its layouts by sensor count.
    let mut kinds: Vec<&str> = Vec::new();
    for r in rows {
        if !kinds.contains(&r.kind.as_str()) {
            kinds.push(&r.kind);
        }
    }
    // Marker radius in x units (the figure scales circles by its x axis).
    let dot = x_max / 150.0;
    for (k, kind) in kinds.iter().enumerate() {
        let color = KIND_COLORS[k % KIND_COLORS.len()];
        let mut points: Vec<(f32, f32, &str)> = rows
            .iter()
            .filter(|r| r.kind == *kind && cm(r).is_finite())
            .map(|r| (r.sensors as f32, cm(r), r.name.as_str()))
            .collect();
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        fig.shapes.push(Shape::Polyline {
            points: points.iter().map(|p| [p.0, p.1]).collect(),
            color,
            width: 2.0,
        });
        for (x, y, name) in points {
            fig.shapes.push(Shape::Circle {
                c: [x, y],
                r: dot,
                fill: Some(color),
                stroke: None,
                width: 0.0,
            });
            fig.shapes.push(Shape::Text {
                at: [x + 1.5 * dot, y + 0.02 * y_max],
                text: name.to_string(),
                color,
                size: 12.0,
            });
        }
    }
    fig.axes(
        nice_step(x_max.max(y_max)),
        "sensors on the arm",
        "best tracker RMSE, all frames (cm)",
    )
    .title(title)
    .caption("all frames: every held-out frame after the episode's first detection");
    fig.legend(
        kinds
            .iter()
            .enumerate()
            .map(|(k, kind)| LegendEntry::line(*kind, KIND_COLORS[k % KIND_COLORS.len()])),
    );
    fig.legend([LegendEntry::new(
        "paper's particle filter (0.1061 m)",
        Rgba(0, 0, 0, 150),
        Swatch::Line { width: 1.2 },
    )]);
    fig
}

/// A tick step of 1, 2 or 5 times a power of ten giving about ten ticks over `[0, span]`.
fn nice_step(span: f32) -> f32 {
    let raw = (span / 10.0).max(1e-6);
    let p = 10f32.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * p)
}
