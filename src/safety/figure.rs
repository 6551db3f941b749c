//! The safety figure: one held-out episode over time — the true separation, the `S_p` the truth
//! requires for the arm's actual speed, the separation the eyes believed, and the speed
//! override — for the best honest tracker and the oracle, violations marked.

use insideout_env::plot::{Figure, LegendEntry, Rgba, Shape, Swatch};

use super::eyes::EyesKind;
use super::record::{EpisodeRuns, EyesRun, FrameRecord};

const SEPARATION: Rgba = Rgba::rgb(0, 0, 0);
const REQUIRED: Rgba = Rgba::rgb(214, 39, 40);
const BELIEVED: Rgba = Rgba(31, 119, 180, 200);
const SCALE: Rgba = Rgba::rgb(44, 160, 44);
const ORACLE_SCALE: Rgba = Rgba(120, 120, 120, 200);
const VIOLATION: Rgba = Rgba::rgb(148, 0, 211);

/// Top of the plot (m): separations above it are clipped.
const TOP: f32 = 3.0;

/// The figure of `ep` (held-out episode number `index`, run with `seed`): the ray filter's run
/// if there is one (else the first sensing tracker's, else the oracle's), with the oracle's
/// speed override for comparison.
pub fn safety_figure(ep: &EpisodeRuns, index: usize, seed: u64) -> Figure {
    let pick = [
        EyesKind::RayPf,
        EyesKind::Pf,
        EyesKind::Kf,
        EyesKind::Oracle,
    ]
    .iter()
    .find_map(|k| ep.runs.iter().find(|r| r.eyes == *k))
    .or(ep.runs.first());
    let oracle = ep.runs.iter().find(|r| r.eyes == EyesKind::Oracle);
    let end = pick
        .and_then(|r| r.frames.last())
        .map_or(1.0, |f| f.time)
        .max(1.0);
    let mut fig = Figure {
        width: 1400,
        height: 420,
        min: [0.0, -0.25],
        max: [end, TOP],
        shapes: Vec::new(),
        title: None,
        axes: None,
        legend: Vec::new(),
        caption: None,
    };
    fig.shapes.push(Shape::Line {
        a: [0.0, 0.0],
        b: [end, 0.0],
        color: Rgba(0, 0, 0, 90),
        width: 1.0,
    });
    fig.shapes.push(Shape::Line {
        a: [0.0, 1.0],
        b: [end, 1.0],
        color: Rgba(0, 0, 0, 40),
        width: 1.0,
    });
    let clip = |v: f32| v.clamp(-0.25, TOP);
    let line = |r: &EyesRun, f: &dyn Fn(&FrameRecord) -> Option<f32>| -> Vec<Vec<[f32; 2]>> {
        // Broken where the value is missing.
        let mut parts = vec![Vec::new()];
        for fr in &r.frames {
            match f(fr) {
                Some(v) => parts
                    .last_mut()
                    .map(|p| p.push([fr.time, clip(v)]))
                    .unwrap_or(()),
                None => {
                    if parts.last().is_some_and(|p| !p.is_empty()) {
                        parts.push(Vec::new());
                    }
                }
            }
        }
        parts.retain(|p| p.len() > 1);
        parts
    };
    let mut push = |parts: Vec<Vec<[f32; 2]>>, color: Rgba, width: f32| {
        for points in parts {
            fig.shapes.push(Shape::Polyline {
                points,
                color,
                width,
            });
        }
    };
    if let Some(o) = oracle {
        push(line(o, &|f| Some(f.scale)), ORACLE_SCALE, 1.4);
    }
    let mut violations = 0;
    if let Some(r) = pick {
        push(line(r, &|f| Some(f.scale)), SCALE, 2.0);
        push(line(r, &|f| f.separation), BELIEVED, 1.4);
        push(
            line(r, &|f| Some(f.true_protective_distance())),
            REQUIRED,
            1.6,
        );
        push(line(r, &|f| Some(f.true_separation)), SEPARATION, 2.0);
        for f in r.frames.iter().filter(|f| f.violation()) {
            violations += 1;
            fig.shapes.push(Shape::Circle {
                c: [f.time, clip(f.true_separation)],
                r: 0.25,
                fill: Some(VIOLATION),
                stroke: None,
                width: 0.0,
            });
        }
    }
    let name = pick.map_or("none", |r| r.eyes.name());
    fig.axes(0.5, "time (s)", "separation (m) / speed scale")
        .title(format!(
            "held-out episode {index} (seed {seed}) closed loop on {name}: {violations} violation frames"
        ))
        .caption(
            "separation and S_p from the truth; S_p for the arm's actual joint speeds, v_h 1.6 m/s (2.0 within 0.5 m)",
        );
    fig.legend([
        LegendEntry::line("true separation", SEPARATION),
        LegendEntry::line("S_p required (truth)", REQUIRED),
        LegendEntry::line(format!("separation {name} believed"), BELIEVED),
        LegendEntry::line(format!("speed scale, {name}"), SCALE),
        LegendEntry::line("speed scale, oracle", ORACLE_SCALE),
        LegendEntry::new("violation", VIOLATION, Swatch::Dot { radius: 5.0 }),
    ]);
    fig
}
