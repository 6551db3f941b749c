//! The per-frame safety log (`insideout safety --log DIR`): every frame of every closed-loop
//! run as a row of a CSV file, with the controller's reason, every `S_p` term at the eyes'
//! binding capsule and at the truth's, so that a safety engineer can follow each decision and
//! each stop to the term that caused it. One file per episode and eyes
//! (`episode_00_ray_pf.csv`), and `index.csv` listing them with their reset seeds and paths.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use insideout_track::ssm::SsmTerms;

use super::controller::Mode;
use super::record::{EpisodeRuns, FrameRecord};
use crate::error::{Error, Result};

/// The columns of a log file, in order. `eyes_*` are the `S_p` terms (SI units, as
/// [`SsmTerms`]) at the binding capsule as the eyes see the person (empty without an
/// estimate), `true_*` the same from the true person state, the ones the scorer judges by.
pub const LOG_COLUMNS: &[&str] = &[
    "time",
    "scale",
    "mode",
    "reason",
    "eyes_link",
    "eyes_separation",
    "eyes_v_h",
    "eyes_v_r",
    "eyes_t_r",
    "eyes_t_s",
    "eyes_s_h",
    "eyes_s_r",
    "eyes_s_s",
    "eyes_c",
    "eyes_z_d",
    "eyes_z_r",
    "eyes_s_p",
    "true_link",
    "true_separation",
    "true_margin",
    "true_v_h",
    "true_v_r",
    "true_t_r",
    "true_t_s",
    "true_s_h",
    "true_s_r",
    "true_s_s",
    "true_c",
    "true_z_d",
    "true_z_r",
    "true_s_p",
    "moving",
    "braking",
    "fault",
    "violation",
    "contact",
];

/// Writes every run of `episodes` into `dir` (created if missing): one CSV per episode and
/// eyes, with the header [`LOG_COLUMNS`], and `index.csv`. Returns the paths written.
pub fn write_log(dir: &Path, episodes: &[EpisodeRuns]) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let mut index = String::from("file,episode,reset_seed,eyes,frames,path,free_path\n");
    let mut written = Vec::new();
    for (i, ep) in episodes.iter().enumerate() {
        for run in &ep.runs {
            let name = format!("episode_{i:02}_{}.csv", run.eyes.name());
            let mut text = LOG_COLUMNS.join(",");
            text.push('\n');
            for f in &run.frames {
                row(&mut text, f);
            }
            let path = dir.join(&name);
            std::fs::write(&path, text).map_err(|e| Error::io(&path, e))?;
            let _ = writeln!(
                index,
                "{name},{i},{},{},{},{},{}",
                ep.reset_seed,
                run.eyes.name(),
                run.frames.len(),
                run.path,
                ep.free_path
            );
            written.push(path);
        }
    }
    let path = dir.join("index.csv");
    std::fs::write(&path, index).map_err(|e| Error::io(&path, e))?;
    written.push(path);
    Ok(written)
}

/// One frame as a CSV row (floats in their shortest exact form, `None` as an empty field).
fn row(out: &mut String, f: &FrameRecord) {
    let mode = match f.mode {
        Mode::Full => "full",
        Mode::Reduced => "reduced",
        Mode::Stopped => "stopped",
    };
    let opt = |v: Option<f32>| v.map_or(String::new(), |v| v.to_string());
    let _ = write!(
        out,
        "{},{},{mode},{},{},{}",
        f.time,
        f.scale,
        f.reason.name(),
        f.link.map_or(String::new(), |l| l.to_string()),
        opt(f.separation)
    );
    terms(out, f.terms.as_ref());
    let _ = write!(
        out,
        ",{},{},{}",
        f.true_link, f.true_separation, f.true_margin
    );
    terms(out, Some(&f.true_terms));
    let b = |v: bool| u8::from(v);
    let _ = writeln!(
        out,
        ",{},{},{},{},{}",
        b(f.moving),
        b(f.braking),
        b(f.fault),
        b(f.violation()),
        b(f.contact())
    );
}

/// The eleven `S_p` terms, each after a comma (empty fields for `None`).
fn terms(out: &mut String, t: Option<&SsmTerms>) {
    match t {
        Some(t) => {
            for v in [
                t.v_h, t.v_r, t.t_r, t.t_s, t.s_h, t.s_r, t.s_s, t.c, t.z_d, t.z_r, t.s_p,
            ] {
                let _ = write!(out, ",{v}");
            }
        }
        None => out.push_str(",,,,,,,,,,,"),
    }
}
