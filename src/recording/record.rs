//! [`record`]: closed-loop episodes written as MCAP files, one per episode, each with the
//! summary of its live run (the report its replay is compared with).

use std::path::{Path, PathBuf};

use insideout_env::RobotModel;

use super::config::RecordingConfig;
use super::layout::foxglove_layout;
use super::sensors::sensor_frames;
use super::summary::{EpisodeSummary, SummaryBuilder};
use super::writer::EpisodeWriter;
use crate::error::{Error, Result};
use crate::safety::{controller_for, run_observed};

/// One recorded episode.
#[derive(Clone, Debug)]
pub struct Recorded {
    /// The file written.
    pub path: PathBuf,
    /// Its size (bytes).
    pub bytes: u64,
    /// The live run's report.
    pub summary: EpisodeSummary,
    /// The episode's length (s).
    pub seconds: f64,
}

/// Records `episodes` episodes into `out` (created if missing): `episode_00.mcap`, ...,
/// reset with seeds `reset_seed`, `reset_seed + 1`, ..., trackers seeded
/// `cfg.tracker_seed + e`; `replay.json`, the first episode's config, for replaying a log of
/// the same robot that lacks our metadata; and `foxglove_layout.json` ([`foxglove_layout`]). `progress(done, total)` per episode.
pub fn record(
    cfg: &RecordingConfig,
    out: &Path,
    episodes: usize,
    reset_seed: u64,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Vec<Recorded>> {
    cfg.validate()?;
    if episodes == 0 || episodes > 10_000 {
        return Err(Error::invalid(
            "episodes",
            format!("record 1 to 10000 episodes, got {episodes}"),
        ));
    }
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let detector = cfg.build_detector()?;
    let controller = controller_for(&cfg.safety, Some(cfg.eyes), &[])?;
    let env = &cfg.safety.paper.env;
    let model = RobotModel::from_config(&env.robot)?;
    let mut done = Vec::with_capacity(episodes);
    progress(0, episodes);
    for e in 0..episodes {
        let mut ep = cfg.clone();
        ep.reset_seed = reset_seed.wrapping_add(e as u64);
        ep.tracker_seed = cfg.tracker_seed.wrapping_add(e as u64);
        if e == 0 {
            let layout = foxglove_layout(&ep.topics, &sensor_frames(&env.sensors));
            for (name, v) in [
                ("replay.json", serde_json::to_value(&ep)),
                ("foxglove_layout.json", Ok(layout)),
            ] {
                let p = out.join(name);
                let text = v
                    .and_then(|v| serde_json::to_string_pretty(&v))
                    .map_err(|err| Error::invalid("recording", err.to_string()))?;
                std::fs::write(&p, text + "\n").map_err(|err| Error::io(&p, err))?;
            }
        }
        let path = out.join(format!("episode_{e:02}.mcap"));
        let mut writer = EpisodeWriter::create(&path, &ep, &model)?;
        let name = path
            .file_name()
            .map_or(String::new(), |n| n.to_string_lossy().into_owned());
        let mut summary = SummaryBuilder::new(name, ep.eyes.name());
        run_observed(
            &ep.safety,
            ep.eyes,
            &controller,
            &detector,
            ep.detector_rmse,
            ep.reset_seed,
            ep.tracker_seed,
            None,
            &mut |v| {
                let h = &v.info.human;
                summary.frame(v.sight, v.decision, Some((v.record, [h.x, h.y])));
                writer.frame(v)
            },
        )?;
        let (path, frames) = writer.finish()?;
        let bytes = std::fs::metadata(&path)
            .map_err(|err| Error::io(&path, err))?
            .len();
        done.push(Recorded {
            path,
            bytes,
            summary: summary.finish(),
            seconds: frames as f64 * f64::from(env.physics.sensor_period),
        });
        progress(e + 1, episodes);
    }
    Ok(done)
}
