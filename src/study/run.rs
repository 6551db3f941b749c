//! The study: [`run`] puts each layout of a [`StudyConfig`] through the paper pipeline
//! ([`crate::paper::run`], unchanged), keeps each layout's headline numbers as a
//! [`LayoutRow`], and draws the figure.

use std::path::Path;
use std::time::Instant;

use super::config::StudyConfig;
use super::figure::layout_figure;
use super::report::{LayoutRow, StudyReport};
use crate::error::{Error, Result};
use crate::paper::metrics::FrameSet;
use crate::paper::{self, PaperReport, Progress};

/// Runs every layout with `seed` (each layout's data, training and filters seeded as
/// `insideout paper --seed` seeds them, so layouts see the same episode seeds) and writes
/// the figure (`study.png`, `study.svg`) into `out` when given. Progress stages are the
/// paper's, prefixed by the layout's name (`"single_zone 3x16: track"`).
pub fn run(
    cfg: &StudyConfig,
    seed: u64,
    out: Option<&Path>,
    progress: Progress<'_>,
) -> Result<StudyReport> {
    cfg.validate()?;
    let start = Instant::now();
    let mut layouts = Vec::with_capacity(cfg.layouts.len());
    for layout in &cfg.layouts {
        let pcfg = cfg.paper_for(layout)?;
        let name = &layout.name;
        let report = paper::run(&pcfg, seed, None, &mut |s, d, t| {
            progress(&format!("{name}: {s}"), d, t)
        })?;
        // Every episode is `max_steps` steps after its reset frame.
        let frames = pcfg.episodes * (pcfg.env.episode.max_steps as usize + 1);
        let s = &pcfg.env.sensors;
        layouts.push(row(
            &report,
            &cfg.exclude_from_best,
            RowFacts {
                name: name.clone(),
                kind: layout.kind_name().to_string(),
                zones: layout.zones(),
                sensors: s.num_sensors(),
                rays_per_frame: s.rays_per_frame(),
                frames_per_s: frames as f64 / report.stages.simulate,
            },
        ));
    }
    let mut figures = Vec::new();
    if let Some(dir) = out {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let title = format!(
            "sensor layouts: {} episodes x {:.0} s per layout, seed {seed}",
            cfg.paper.episodes, cfg.episode_seconds
        );
        let fig = layout_figure(&layouts, &title);
        for ext in ["png", "svg"] {
            let p = dir.join(format!("study.{ext}"));
            fig.save(&p)?;
            figures.push(p);
        }
    }
    Ok(StudyReport {
        seconds: start.elapsed().as_secs_f64(),
        layouts,
        figures,
    })
}

/// What a layout's row says about the layout itself (not measured by the pipeline's scores).
struct RowFacts {
    name: String,
    kind: String,
    zones: usize,
    sensors: usize,
    rays_per_frame: usize,
    frames_per_s: f64,
}

/// A layout's row from its paper report: the best tracker is the one not in `exclude` with the
/// lowest RMSE on all frames (ties to the first; when no tracker has such frames, the first
/// eligible one, its scores NaN).
fn row(report: &PaperReport, exclude: &[String], facts: RowFacts) -> LayoutRow {
    let s = &report.scores;
    let eligible: Vec<usize> = (0..s.trackers.len())
        .filter(|&k| !exclude.contains(&s.trackers[k]))
        .collect();
    let best = eligible
        .iter()
        .copied()
        .filter(|&k| s.rmse(k, FrameSet::All).is_finite())
        .min_by(|&a, &b| {
            s.rmse(a, FrameSet::All)
                .total_cmp(&s.rmse(b, FrameSet::All))
        })
        .or(eligible.first().copied())
        .unwrap_or(0);
    let tracker = |set| {
        if s.trackers.is_empty() {
            f64::NAN
        } else {
            s.rmse(best, set)
        }
    };
    LayoutRow {
        name: facts.name,
        kind: facts.kind,
        zones: facts.zones,
        sensors: facts.sensors,
        rays_per_frame: facts.rays_per_frame,
        coverage: s.coverage(),
        assoc_person_precision: report.association.person.precision,
        assoc_person_recall: report.association.person.recall,
        detector_rmse: s.detector.value(),
        best_tracker: s.trackers.get(best).cloned().unwrap_or_default(),
        tracker_rmse: tracker(FrameSet::WithInput),
        tracker_rmse_gap1s: tracker(FrameSet::Gap1s),
        tracker_rmse_all: tracker(FrameSet::All),
        cover95: if s.trackers.is_empty() {
            f64::NAN
        } else {
            s.cover95(best)
        },
        frames_per_s: facts.frames_per_s,
    }
}
