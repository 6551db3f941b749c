//! The paper's trajectory figure: ground truth, the network's outputs and the trackers' estimates
//! over one held-out episode, seen from above with the robot at the origin.

use insideout_env::plot::{Figure, LegendEntry, Rgba, Shape, Swatch};

use super::metrics::Frame;

/// Line colours of the trackers, in order.
const TRACK_COLORS: [Rgba; 4] = [
    Rgba::rgb(44, 160, 44),
    Rgba::rgb(148, 103, 189),
    Rgba::rgb(255, 127, 14),
    Rgba::rgb(140, 86, 75),
];

/// Draws `frames` (one episode, time order) into a figure of the workspace `[-half, half]²`.
pub fn trajectory_figure(frames: &[Frame], trackers: &[String], half: f32, title: &str) -> Figure {
    let mut fig = Figure::square(half + 0.3, 900);
    fig.grid(0.5);
    fig.axes(0.5, "x (m)", "y (m)").title(title);
    fig.shapes.push(Shape::Polyline {
        points: vec![
            [-half, -half],
            [half, -half],
            [half, half],
            [-half, half],
            [-half, -half],
        ],
        color: Rgba(0, 0, 0, 120),
        width: 1.5,
    });
    // The robot's base at the origin.
    fig.shapes.push(Shape::Circle {
        c: [0.0, 0.0],
        r: 0.1,
        fill: Some(Rgba(60, 60, 60, 220)),
        stroke: None,
        width: 0.0,
    });
    // Tracker lines, broken where the tracker had not yet started (before the first detection).
    for (k, _) in trackers.iter().enumerate() {
        let color = TRACK_COLORS[k % TRACK_COLORS.len()];
        let points: Vec<[f32; 2]> = frames
            .iter()
            .filter_map(|f| f.tracks.get(k).map(|t| t.mean))
            .collect();
        fig.shapes.push(Shape::Polyline {
            points,
            color,
            width: 1.6,
        });
    }
    fig.shapes.push(Shape::Polyline {
        points: frames.iter().map(|f| f.truth).collect(),
        color: Rgba::rgb(0, 0, 0),
        width: 2.2,
    });
    for f in frames {
        if let Some(d) = f.detector {
            fig.shapes.push(Shape::Circle {
                c: d,
                r: 0.012,
                fill: Some(Rgba(31, 119, 180, 170)),
                stroke: None,
                width: 0.0,
            });
        }
    }
    fig.legend([
        LegendEntry::line("ground truth", Rgba::rgb(0, 0, 0)),
        LegendEntry::dot("network", Rgba(31, 119, 180, 255)),
    ]);
    fig.legend(
        trackers
            .iter()
            .enumerate()
            .map(|(k, name)| LegendEntry::line(name.clone(), TRACK_COLORS[k % TRACK_COLORS.len()])),
    );
    fig.legend([
        LegendEntry::new(
            "robot base",
            Rgba(60, 60, 60, 220),
            Swatch::Dot { radius: 6.0 },
        ),
        LegendEntry::new("room", Rgba(0, 0, 0, 120), Swatch::Line { width: 1.5 }),
    ]);
    fig
}
