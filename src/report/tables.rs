//! Every generated table of the docs ([`TABLES`]): which report it reads, which keys, and how
//! it lays them out. A table ends with a line naming its sources with the command, commit and
//! machine each records, so a reader can rerun it.

use std::fmt::Write as _;

use insideout_learn::eval::POOLED_RETURNS;

use super::format::{count, m3, m4, pct, rate, ratio, secs, verdict};
use super::{Report, ReportError, Sources};

/// One generated table: the name its markers use, what it shows, and its renderer.
#[derive(Clone, Copy)]
pub struct Table {
    /// The name in `<!-- report:NAME -->`.
    pub name: &'static str,
    /// What it shows (`insideout report --list`).
    pub about: &'static str,
    /// Renders it from the reports.
    pub render: fn(&Sources) -> Result<String, ReportError>,
}

impl std::fmt::Debug for Table {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Table").field("name", &self.name).finish()
    }
}

/// Every table, by name.
pub const TABLES: &[Table] = &[
    Table {
        name: "headline",
        about: "the paper's figures against ours, the safety verdict, the speed against MuJoCo",
        render: headline,
    },
    Table {
        name: "paper_trackers",
        about: "every tracker on three frame sets and its 95 % region, twin and --oracle-labels",
        render: paper_trackers,
    },
    Table {
        name: "paper_detectors",
        about: "every detector's held-out and validation RMSE, twin and --oracle-labels",
        render: paper_detectors,
    },
    Table {
        name: "paper_by_returns",
        about: "the chosen detector's RMSE by number of true person returns",
        render: paper_by_returns,
    },
    Table {
        name: "paper_targets",
        about: "the association issue's targets against the paper run",
        render: paper_targets,
    },
    Table {
        name: "association_classes",
        about: "the twin's precision and recall per class on the held-out readings",
        render: association_classes,
    },
    Table {
        name: "association_confusions",
        about: "the twin's confusions on the held-out readings",
        render: association_confusions,
    },
    Table {
        name: "safety_seed1",
        about: "the safety closed loop, seed 1, twin and --oracle-labels",
        render: safety_seed1,
    },
    Table {
        name: "robots",
        about: "the paper's experiment on each shipped robot: the UR10 and the UR5e",
        render: robots,
    },
    Table {
        name: "cells",
        about: "everyone in each shipped scene tracked: GOSPA and CLEAR MOT",
        render: cells,
    },
    Table {
        name: "safety_cells",
        about: "the safety closed loop in the workbench and shared-floor scenes, scored against everyone",
        render: safety_cells,
    },
    Table {
        name: "safety_seed2",
        about: "the safety closed loop, seed 2, twin and --oracle-labels",
        render: safety_seed2,
    },
    Table {
        name: "safety_calibration",
        about: "Z_d's multiplier per eyes, calibrated on the validation episodes, seeds 1 and 2",
        render: safety_calibration,
    },
    Table {
        name: "safety_faults",
        about: "safety --faults: each injected fault on seeds 1 and 2, reaction and score",
        render: safety_faults,
    },
    Table {
        name: "safety_targets",
        about: "the safety issue's targets against both seeds",
        render: safety_targets,
    },
    Table {
        name: "study",
        about: "the sensor-layout study",
        render: study,
    },
    Table {
        name: "bench",
        about: "insideout bench --vs-mujoco: every figure, the ratios and their targets",
        render: bench,
    },
    Table {
        name: "run_times",
        about: "how long each committed run took, stage by stage, and where",
        render: run_times,
    },
];

const PAPER: &str = "paper_report.json";
const PAPER_LABELS: &str = "paper_report_oracle_labels.json";
const PAPER_DYNAMIC: &str = "paper_report_dynamic.json";
const PAPER_UR5E: &str = "paper_report_ur5e.json";
const CELLS: &str = "cells.json";
/// `insideout safety --scene NAME --config docs/safety_people.toml --json`, per scene.
const SAFETY_CELLS: [(&str, &str); 2] = [
    ("workbench", "safety_workbench.json"),
    ("shared-floor", "safety_shared_floor.json"),
];
const SAFETY: [&str; 2] = ["safety_report.json", "safety_report_seed2.json"];
const SAFETY_LABELS: [&str; 2] = [
    "safety_report_oracle_labels.json",
    "safety_report_oracle_labels_seed2.json",
];
const STUDY: &str = "study.json";
const BENCH: &str = "bench.json";

/// The paper's own figures (its table: RMSE on frames with a return, m).
const PAPER_NETWORK_RMSE: f64 = 0.1196;
const PAPER_FILTER_RMSE: f64 = 0.1061;

/// The trackers a real robot can run: `ray_pf_exact` knows the simulator's 9-ray cone pattern,
/// which does not transfer to a real sensor, so it is never the best honest tracker.
const HONEST_TRACKERS: [&str; 3] = ["pf", "kf", "ray_pf"];

/// A Markdown table under construction.
struct Md {
    text: String,
}

impl Md {
    fn new(header: &[&str]) -> Md {
        let mut md = Md {
            text: String::new(),
        };
        md.row(header.iter().map(|h| h.to_string()));
        md.text.push('|');
        for _ in header {
            md.text.push_str("---|");
        }
        md.text.push('\n');
        md
    }

    fn row(&mut self, cells: impl IntoIterator<Item = String>) {
        self.text.push('|');
        for c in cells {
            let _ = write!(self.text, " {c} |");
        }
        self.text.push('\n');
    }

    /// The table, a blank line, and the line naming its sources.
    fn finish(self, sources: &[Report<'_>]) -> Result<String, ReportError> {
        let mut text = self.text;
        text.push('\n');
        text.push_str(&source_line(sources)?);
        Ok(text)
    }
}

/// `<sub>From `docs/x.json` (`command`, commit `abc1234`, machine).</sub>` for each source.
fn source_line(sources: &[Report<'_>]) -> Result<String, ReportError> {
    let mut parts = Vec::new();
    for r in sources {
        let commit = r.str("commit")?;
        let short = match commit.split_once('-') {
            Some((hash, rest)) => format!("{}-{rest}", &hash[..hash.len().min(7)]),
            None => commit[..commit.len().min(7)].to_string(),
        };
        parts.push(format!(
            "`{}` (`{}`; commit `{short}`; {})",
            r.file_name(),
            shown_command(r.str("command")?),
            r.str("machine")?
        ));
    }
    Ok(format!(
        "<sub>Generated by `insideout report` from {}.</sub>\n",
        parts.join(", ")
    ))
}

/// A recorded command as the docs show it: without `--out DIR` and `--json`, which choose
/// where the files go and how the result is printed, never a figure.
fn shown_command(command: &str) -> String {
    let mut words = command.split(' ').peekable();
    let mut out = Vec::new();
    while let Some(w) = words.next() {
        match w {
            "--json" => {}
            "--out" => {
                words.next();
            }
            _ if w.starts_with("--out=") => {}
            _ => out.push(w),
        }
    }
    out.join(" ")
}

/// `twin (labels)`.
fn pair(twin: String, labels: String) -> String {
    format!("{twin} ({labels})")
}

fn headline(s: &Sources) -> Result<String, ReportError> {
    let (p, o, b) = (s.get(PAPER)?, s.get(PAPER_LABELS)?, s.get(BENCH)?);
    let best = best_tracker(&p)?;
    let mut md = Md::new(&["", "the paper", "insideout", "insideout, `--oracle-labels`"]);
    md.row([
        "detector (network) RMSE, held-out frames with a person return (m)".into(),
        m4(PAPER_NETWORK_RMSE),
        m4(p.num("nn_rmse")?),
        m4(o.num("nn_rmse")?),
    ]);
    md.row([
        "the paper's particle filter on it (m)".into(),
        m4(PAPER_FILTER_RMSE),
        m4(p.num("pf_rmse")?),
        m4(o.num("pf_rmse")?),
    ]);
    md.row([
        format!("best honest tracker, `{best}` (m)"),
        "—".into(),
        m4(p.num(&format!("{best}_rmse"))?),
        m4(o.num(&format!("{best}_rmse"))?),
    ]);
    md.row([
        "person returns told from the background: precision / recall".into(),
        "given by the physics engine".into(),
        format!(
            "{} / {}",
            m4(p.num("assoc_person_precision")?),
            m4(p.num("assoc_person_recall")?)
        ),
        "given by the simulator".into(),
    ]);
    let mut verdicts = [String::new(), String::new()];
    let mut shares = [String::new(), String::new()];
    for (k, files) in [SAFETY, SAFETY_LABELS].iter().enumerate() {
        let mut v = Vec::new();
        let mut sh = Vec::new();
        for f in files {
            let row = s.get(f)?.row("rows", "eyes", "ray_pf")?;
            v.push(format!(
                "{} / {}",
                row.int("violations")?,
                row.int("contacts")?
            ));
            sh.push(pct(row.num("productivity_vs_oracle")?));
        }
        verdicts[k] = v.join("; ");
        shares[k] = sh.join("; ");
    }
    md.row([
        "safety closed loop with `ray_pf`, seeds 1; 2: violating frames / contacts".into(),
        "—".into(),
        verdicts[0].clone(),
        verdicts[1].clone(),
    ]);
    md.row([
        "`ray_pf`'s productivity, share of the oracle's, seeds 1; 2".into(),
        "—".into(),
        shares[0].clone(),
        shares[1].clone(),
    ]);
    md.row([
        "speed against MuJoCo, same run: kinematic 48 × 9 frame / dynamic frame / physics + 48 rays"
            .into(),
        "—".into(),
        format!(
            "{} / {} / {}",
            ratio(b.num("ratio_kinematic_48x9_vs_mujoco")?),
            ratio(b.num("ratio_dynamic_48x9_vs_mujoco")?),
            ratio(b.num("ratio_physics_rays_vs_mujoco")?)
        ),
        "—".into(),
    ]);
    let mut sources = vec![p, o];
    for f in SAFETY.iter().chain(&SAFETY_LABELS) {
        sources.push(s.get(f)?);
    }
    sources.push(b);
    md.finish(&sources)
}

/// The honest tracker with the lowest RMSE on frames with input.
fn best_tracker(p: &Report<'_>) -> Result<&'static str, ReportError> {
    let mut best = (HONEST_TRACKERS[0], f64::INFINITY);
    for t in HONEST_TRACKERS {
        let v = p.num(&format!("{t}_rmse"))?;
        if v < best.1 {
            best = (t, v);
        }
    }
    Ok(best.0)
}

/// The trackers of the paper run, in table order, with what each is.
const TRACKERS: [(&str, &str); 4] = [
    (
        "pf",
        "`pf` — the paper's SIR particle filter (constant velocity) on the detector",
    ),
    (
        "kf",
        "`kf` — constant-velocity Kalman filter on the detector",
    ),
    (
        "ray_pf",
        "`ray_pf` — particle filter on the raw rays, continuous-cone beam model, random-turn motion",
    ),
    (
        "ray_pf_exact",
        "`ray_pf_exact` — the same, knowing the simulator's 9-ray cone pattern (does not transfer to a real sensor)",
    ),
];

fn paper_trackers(s: &Sources) -> Result<String, ReportError> {
    let (p, o) = (s.get(PAPER)?, s.get(PAPER_LABELS)?);
    let mut md = Md::new(&[
        "tracker",
        "with input",
        "gap ≤ 1 s",
        "all",
        "95 % region holds truth",
    ]);
    for (t, about) in TRACKERS {
        let mut cells = vec![about.to_string()];
        for suffix in ["_rmse", "_rmse_gap1s", "_rmse_all"] {
            let key = format!("{t}{suffix}");
            cells.push(pair(m4(p.num(&key)?), m4(o.num(&key)?)));
        }
        let key = format!("{t}_cover95");
        cells.push(pair(pct(p.num(&key)?), pct(o.num(&key)?)));
        md.row(cells);
    }
    md.row([
        "frames".into(),
        count(p.int("frames_with_input")?),
        count(p.int("frames_gap1s")?),
        count(p.int("frames_all")?),
        String::new(),
    ]);
    md.finish(&[p, o])
}

fn robots(s: &Sources) -> Result<String, ReportError> {
    let mut md = Md::new(&[
        "robot",
        "frames with a person return",
        "twin: person precision / recall",
        "detector",
        "`pf`",
        "`kf`",
        "`ray_pf`",
    ]);
    let (ur10, ur5e) = (s.get(PAPER)?, s.get(PAPER_UR5E)?);
    for (what, r) in [
        ("UR10 (built in, `insideout paper`)", ur10),
        (
            "UR5e (`robot.model = \"ur5e\"`, `--config docs/paper_ur5e.toml`)",
            ur5e,
        ),
    ] {
        md.row([
            what.into(),
            pct(r.num("coverage")?),
            format!(
                "{} / {}",
                m4(r.num("assoc_person_precision")?),
                m4(r.num("assoc_person_recall")?)
            ),
            m4(r.num("nn_rmse")?),
            m4(r.num("pf_rmse")?),
            m4(r.num("kf_rmse")?),
            m4(r.num("ray_pf_rmse")?),
        ]);
    }
    md.finish(&[ur10, ur5e])
}

fn cells(s: &Sources) -> Result<String, ReportError> {
    let c = s.get(CELLS)?;
    let mut md = Md::new(&[
        "scene",
        "people scored",
        "GOSPA (m)",
        "localisation / missed / false (m²)",
        "MOTA",
        "MOTP (m)",
        "identity switches a person-minute",
    ]);
    for row in c.rows("scenes")? {
        let name = row.str("scene")?.to_string();
        for (key, region) in [("everyone", "everyone"), ("near", "within 2 m of the base")] {
            let r = row.object(key)?;
            md.row([
                format!("`{name}`"),
                region.into(),
                m3(r.num("gospa")?),
                format!(
                    "{} / {} / {}",
                    m3(r.num("gospa_localisation")?),
                    m3(r.num("gospa_missed")?),
                    m3(r.num("gospa_false")?)
                ),
                m3(r.num("mota")?),
                m3(r.num("motp")?),
                format!("{:.1}", r.num("switches_per_person_minute")?),
            ]);
        }
    }
    md.finish(&[c])
}

fn safety_cells(s: &Sources) -> Result<String, ReportError> {
    let mut md = Md::new(&[
        "scene",
        "eyes",
        "violating frames (episodes)",
        "contacts",
        "min separation while moving (m)",
        "productivity",
        "of the oracle's",
        "goals per episode",
    ]);
    let mut files = Vec::new();
    for (scene, file) in SAFETY_CELLS {
        let f = s.get(file)?;
        for r in f.rows("rows")? {
            md.row([
                format!("`{scene}`"),
                format!("`{}`", r.str("eyes")?),
                format!(
                    "{} ({})",
                    r.int("violations")?,
                    r.int("violation_episodes")?
                ),
                count(r.int("contacts")?),
                m3(r.num("min_separation_moving")?),
                pct(r.num("productivity")?),
                pct(r.num("productivity_vs_oracle")?),
                format!("{:.2}", r.num("goals_per_episode")?),
            ]);
        }
        files.push(f);
    }
    md.finish(&files)
}

/// The detectors of the paper run by their JSON id, in table order, with what each is.
const DETECTORS: [(&str, &str); 6] = [
    (
        "residual",
        "residual network on the circle fit (`--kind residual`, the default)",
    ),
    (
        "paper",
        "the paper's network read as \"input vector of size 54\": 48 distances + 6 joint angles (`--kind paper`)",
    ),
    (
        "hit_points",
        "the paper's network read as \"the 3D observation reported by a lidar\": 48 points + 6 joint angles (`--kind hit-points`)",
    ),
    (
        "circle_fit",
        "least-squares circle of the known radius through the hit points (`--kind circle-fit`)",
    ),
    (
        "pushed_out",
        "mean hit point pushed out by the body radius (`--kind pushed-out`)",
    ),
    (
        "oracle_circle_fit",
        "circle fit through the *true* hit points (simulation oracle, `--kind oracle-circle-fit`)",
    ),
];

fn paper_detectors(s: &Sources) -> Result<String, ReportError> {
    let (p, o) = (s.get(PAPER)?, s.get(PAPER_LABELS)?);
    let chosen = p.str("detector_chosen")?;
    let mut md = Md::new(&["detector", "held-out RMSE (m)", "validation RMSE (m)"]);
    for (id, about) in DETECTORS {
        let rmse = format!("detector_{id}_rmse");
        let val = format!("detector_{id}_val_rmse");
        let name = if id == chosen {
            format!("{about} — feeds the trackers")
        } else {
            about.to_string()
        };
        md.row([
            name,
            pair(m4(p.num(&rmse)?), m4(o.num(&rmse)?)),
            pair(m4(p.num(&val)?), m4(o.num(&val)?)),
        ]);
    }
    md.finish(&[p, o])
}

fn paper_by_returns(s: &Sources) -> Result<String, ReportError> {
    let (p, o) = (s.get(PAPER)?, s.get(PAPER_LABELS)?);
    let mut header = vec!["true person returns".to_string()];
    for k in 1..POOLED_RETURNS {
        header.push(k.to_string());
    }
    header.push(format!("≥ {POOLED_RETURNS}"));
    header.push("frames with an output / with input".into());
    let refs: Vec<&str> = header.iter().map(String::as_str).collect();
    let mut md = Md::new(&refs);
    for (label, r) in [("twin", &p), ("`--oracle-labels`", &o)] {
        let mut cells = vec![label.to_string()];
        for k in 1..=POOLED_RETURNS {
            let key = if k == POOLED_RETURNS {
                format!("nn_rmse_returns_{k}_plus")
            } else {
                format!("nn_rmse_returns_{k}")
            };
            cells.push(m4(r.num(&key)?));
        }
        cells.push(format!(
            "{} / {}",
            count(r.int("nn_frames_with_output")?),
            count(r.int("frames_with_input")?)
        ));
        md.row(cells);
    }
    md.finish(&[p, o])
}

fn paper_targets(s: &Sources) -> Result<String, ReportError> {
    let p = s.get(PAPER)?;
    let best = best_tracker(&p)?;
    let mut md = Md::new(&[
        "target (seed 1, held-out frames, the twin)",
        "measured",
        "verdict",
    ]);
    let mut at_most = |what: String, key: String, limit: f64| -> Result<(), ReportError> {
        let v = p.num(&key)?;
        md.row([what, m4(v), verdict(v <= limit).into()]);
        Ok(())
    };
    at_most("detector ≤ 0.110 m".into(), "nn_rmse".into(), 0.110)?;
    at_most(
        "the paper's filter on it ≤ 0.100 m".into(),
        "pf_rmse".into(),
        0.100,
    )?;
    at_most(
        format!("best tracker (`{best}`) with input ≤ 0.090 m"),
        format!("{best}_rmse"),
        0.090,
    )?;
    let precision = p.num("assoc_person_precision")?;
    md.row([
        "person precision ≥ 0.99".into(),
        m4(precision),
        verdict(precision >= 0.99).into(),
    ]);
    let recall = p.num("assoc_person_recall")?;
    md.row([
        "person recall ≥ 0.98".into(),
        m4(recall),
        verdict(recall >= 0.98).into(),
    ]);
    let mut covers = Vec::new();
    for (t, _) in TRACKERS {
        covers.push(p.num(&format!("{t}_cover95"))?);
    }
    let (lo, hi) = covers
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &c| {
            (a.min(c), b.max(c))
        });
    md.row([
        "every tracker's 95 % region holds the truth 90–99 % of the time".into(),
        format!("{}–{}", pct(lo), pct(hi)),
        verdict(lo >= 0.90 && hi <= 0.99).into(),
    ]);
    let secs_run = p.num("seconds")?;
    md.row([
        format!("`insideout paper` under 120 s ({})", p.str("machine")?),
        secs(secs_run),
        verdict(secs_run < 120.0).into(),
    ]);
    md.finish(&[p])
}

fn association_classes(s: &Sources) -> Result<String, ReportError> {
    let p = s.get(PAPER)?;
    let mut md = Md::new(&["class", "precision", "recall"]);
    for (class, key) in [
        ("person", "person"),
        ("arm", "arm"),
        ("static background", "background"),
    ] {
        md.row([
            class.into(),
            m4(p.num(&format!("assoc_{key}_precision"))?),
            m4(p.num(&format!("assoc_{key}_recall"))?),
        ]);
    }
    md.finish(&[p])
}

fn association_confusions(s: &Sources) -> Result<String, ReportError> {
    let p = s.get(PAPER)?;
    let mut md = Md::new(&["readings", "count"]);
    for (what, key) in [
        ("scored (every held-out reading)", "assoc_readings"),
        ("truly of the person", "assoc_person_truth"),
        (
            "person classed static background",
            "assoc_person_as_background",
        ),
        ("person classed arm", "assoc_person_as_arm"),
        (
            "static background classed person",
            "assoc_background_as_person",
        ),
        ("arm classed person", "assoc_arm_as_person"),
    ] {
        md.row([what.into(), count(p.int(key)?)]);
    }
    md.finish(&[p])
}

/// What each eyes of a safety run is.
const EYES: [(&str, &str); 7] = [
    ("oracle", "oracle (the true person state: the upper bound)"),
    ("pf", "`pf` on the detector"),
    ("kf", "`kf` on the detector"),
    ("ray_pf", "`ray_pf`"),
    (
        "detector",
        "the detector alone (no memory; no detection = blind speed)",
    ),
    ("blind", "blind (a fixed speed safe anywhere)"),
    (
        "nobody",
        "nobody (eyes that never see the person: the scorer's positive control)",
    ),
];

/// Whether an eyes reads the association at all (the oracle reads the truth, the blind cell
/// nothing), so that its `--oracle-labels` figures are the same run's and not shown twice.
fn reads_classes(eyes: &str) -> bool {
    !matches!(eyes, "oracle" | "blind" | "nobody")
}

fn safety_table(s: &Sources, seed: usize) -> Result<String, ReportError> {
    let (t, l) = (s.get(SAFETY[seed])?, s.get(SAFETY_LABELS[seed])?);
    let mut md = Md::new(&[
        "eyes",
        "violating frames (episodes)",
        "contacts",
        "min separation while moving (m)",
        "false stops",
        "productivity",
        "of the oracle's",
        "goals per episode (of the oracle's)",
        "stopped",
    ]);
    // The run's own rows, in its order: an eyes added to the experiment shows up here without
    // a change to this table (with its name, until it has a description).
    for a in t.rows("rows")? {
        let eyes = a.str("eyes")?;
        let about = EYES
            .iter()
            .find(|(e, _)| *e == eyes)
            .map_or_else(|| format!("`{eyes}`"), |(_, about)| about.to_string());
        let b = l.row("rows", "eyes", eyes)?;
        let both = |x: String, y: String| {
            if reads_classes(eyes) {
                format!("{x} [{y}]")
            } else {
                x
            }
        };
        md.row([
            about,
            both(
                format!(
                    "{} ({})",
                    a.int("violations")?,
                    a.int("violation_episodes")?
                ),
                format!(
                    "{} ({})",
                    b.int("violations")?,
                    b.int("violation_episodes")?
                ),
            ),
            both(count(a.int("contacts")?), count(b.int("contacts")?)),
            both(
                m3(a.num("min_separation_moving")?),
                m3(b.num("min_separation_moving")?),
            ),
            both(count(a.int("false_stops")?), count(b.int("false_stops")?)),
            pct(a.num("productivity")?),
            both(
                pct(a.num("productivity_vs_oracle")?),
                pct(b.num("productivity_vs_oracle")?),
            ),
            both(
                format!(
                    "{:.1} ({})",
                    a.num("goals_per_episode")?,
                    pct(a.num("goals_vs_oracle")?)
                ),
                format!(
                    "{:.1} ({})",
                    b.num("goals_per_episode")?,
                    pct(b.num("goals_vs_oracle")?)
                ),
            ),
            pct(a.num("stopped_fraction")?),
        ]);
    }
    md.finish(&[t, l])
}

fn safety_seed1(s: &Sources) -> Result<String, ReportError> {
    safety_table(s, 0)
}

fn safety_seed2(s: &Sources) -> Result<String, ReportError> {
    safety_table(s, 1)
}

/// A time in seconds to two decimals: `0.28`.
fn s2(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.2}")
    } else {
        "—".into()
    }
}

fn safety_calibration(s: &Sources) -> Result<String, ReportError> {
    let (a, b) = (s.get(SAFETY[0])?, s.get(SAFETY[1])?);
    let mut md = Md::new(&[
        "eyes",
        "k, seed 1",
        "k, seed 2",
        "validation frames scored (seed 1; 2)",
        "scores within the uncalibrated 3 σ (seed 1; 2)",
    ]);
    for x in a.rows("calibration")? {
        let eyes = x.str("eyes")?;
        let y = b.row("calibration", "eyes", eyes)?;
        md.row([
            format!("`{eyes}`"),
            format!("{:.2}", x.num("k")?),
            format!("{:.2}", y.num("k")?),
            format!("{}; {}", count(x.int("frames")?), count(y.int("frames")?)),
            format!(
                "{}; {}",
                pct(x.num("covered_at_3")?),
                pct(y.num("covered_at_3")?)
            ),
        ]);
    }
    md.finish(&[a, b])
}

fn safety_faults(s: &Sources) -> Result<String, ReportError> {
    let (a, b) = (s.get(SAFETY[0])?, s.get(SAFETY[1])?);
    let mut md = Md::new(&[
        "fault (seed 1; seed 2)",
        "reaction",
        "violating frames / contacts",
        "to the safe state, median / max (s)",
        "episodes that never reach it",
        "faulted readings still believed",
        "path, of the fault-free run's",
    ]);
    for x in a.rows("faults")? {
        let name = x.str("fault")?;
        let y = b.row("faults", "fault", name)?;
        let both = |f: &dyn Fn(&Report<'_>) -> Result<String, ReportError>| {
            Ok::<_, ReportError>(format!("{}; {}", f(&x)?, f(&y)?))
        };
        md.row([
            format!("`{name}`"),
            x.str("reaction")?.to_string(),
            both(&|r| Ok(format!("{} / {}", r.int("violations")?, r.int("contacts")?)))?,
            both(&|r| {
                Ok(format!(
                    "{} / {}",
                    s2(r.num("time_to_safe_median")?),
                    s2(r.num("time_to_safe_max")?)
                ))
            })?,
            both(&|r| {
                Ok(format!(
                    "{} of {}",
                    r.int("never_safe")?,
                    r.int("episodes")?
                ))
            })?,
            both(&|r| Ok(pct(r.num("evidence_share")?)))?,
            both(&|r| Ok(pct(r.num("productivity_vs_clean")?)))?,
        ]);
    }
    md.finish(&[a, b])
}

fn safety_targets(s: &Sources) -> Result<String, ReportError> {
    let mut md = Md::new(&[
        "target (the best honest tracker, `ray_pf`)",
        "seed 1",
        "seed 2",
        "verdict",
    ]);
    let mut reports = Vec::new();
    for f in SAFETY.iter().chain(&SAFETY_LABELS) {
        reports.push(s.get(f)?);
    }
    let rows: Vec<Report<'_>> = reports
        .iter()
        .map(|r| r.row("rows", "eyes", "ray_pf"))
        .collect::<Result<_, _>>()?;
    let cell = |k: usize, key: &str| -> Result<(u64, u64), ReportError> {
        Ok((rows[k].int(key)?, rows[k + 2].int(key)?))
    };
    let mut unsafe_frames = 0;
    let mut cells = Vec::new();
    for k in 0..2 {
        let (v, vl) = cell(k, "violations")?;
        let (c, cl) = cell(k, "contacts")?;
        unsafe_frames += v + vl + c + cl;
        cells.push(format!("{v} / {c} [{vl} / {cl}]"));
    }
    md.row([
        "zero violating frames and zero contacts (twin [labels])".into(),
        cells[0].clone(),
        cells[1].clone(),
        verdict(unsafe_frames == 0).into(),
    ]);
    let mut shares = Vec::new();
    let mut lowest = f64::INFINITY;
    for k in 0..2 {
        let (a, b) = (
            rows[k].num("productivity_vs_oracle")?,
            rows[k + 2].num("productivity_vs_oracle")?,
        );
        lowest = lowest.min(a).min(b);
        shares.push(format!("{} [{}]", pct(a), pct(b)));
    }
    md.row([
        "≥ 90 % of the oracle's productivity (twin [labels])".into(),
        shares[0].clone(),
        shares[1].clone(),
        verdict(lowest >= 0.90).into(),
    ]);
    let mut fault_cells = Vec::new();
    let mut faults_safe = true;
    for r in &reports[..2] {
        let rows = r.rows("faults")?;
        let (mut v, mut c) = (0, 0);
        for f in &rows {
            v += f.int("violations")?;
            c += f.int("contacts")?;
        }
        faults_safe &= !rows.is_empty() && v + c == 0;
        fault_cells.push(format!("{v} / {c} ({} faults)", rows.len()));
    }
    md.row([
        "`--faults`: zero violating frames and zero contacts under every fault".into(),
        fault_cells[0].clone(),
        fault_cells[1].clone(),
        verdict(faults_safe).into(),
    ]);
    let (a, b) = (reports[0].num("seconds")?, reports[1].num("seconds")?);
    md.row([
        format!(
            "`insideout safety --faults` under 5 minutes ({})",
            reports[0].str("machine")?
        ),
        secs(a),
        secs(b),
        verdict(a < 300.0 && b < 300.0).into(),
    ]);
    md.finish(&reports)
}

fn study(s: &Sources) -> Result<String, ReportError> {
    let st = s.get(STUDY)?;
    let mut md = Md::new(&[
        "layout",
        "sensors",
        "rays per frame",
        "frames with a return",
        "detector",
        "best honest tracker",
        "with input",
        "gap ≤ 1 s",
        "all",
        "95 % region",
        "sim frames/s",
    ]);
    for l in st.rows("layouts")? {
        md.row([
            format!("`{}`", l.str("name")?),
            count(l.int("sensors")?),
            count(l.int("rays_per_frame")?),
            pct(l.num("coverage")?),
            m4(l.num("detector_rmse")?),
            format!("`{}`", l.str("best_tracker")?),
            m4(l.num("tracker_rmse")?),
            m4(l.num("tracker_rmse_gap1s")?),
            m4(l.num("tracker_rmse_all")?),
            pct(l.num("cover95")?),
            count(l.num("frames_per_s")?.round() as u64),
        ]);
    }
    md.finish(&[st])
}

fn bench(s: &Sources) -> Result<String, ReportError> {
    let b = s.get(BENCH)?;
    let mut md = Md::new(&[
        "figure (`docs/bench.json` key)",
        "insideout",
        "MuJoCo, same run",
        "ratio",
        "target",
    ]);
    // Ratios best against best within the run: the machine's speed drifts between figures.
    let vs = |md: &mut Md,
              what: &str,
              key: &str,
              ratio_key: &str,
              unit: &str,
              target: Option<f64>|
     -> Result<(), ReportError> {
        let r = b.num(ratio_key)?;
        md.row([
            format!("{what} (`{key}`)"),
            format!("{}{unit}", rate(b.num(&format!("{key}_best"))?)),
            rate(b.num(&format!("mujoco_{key}_best"))?),
            ratio(r),
            match target {
                Some(t) => format!("≥ {t:.1}× — {}", verdict(r >= t)),
                None => "—".into(),
            },
        ]);
        Ok(())
    };
    vs(
        &mut md,
        "one sensor frame, kinematic arm, 48 × 9 rays",
        "frames_per_s_kinematic_48x9",
        "ratio_kinematic_48x9_vs_mujoco",
        " frames/s",
        Some(3.0),
    )?;
    vs(
        &mut md,
        "one sensor frame, kinematic arm, 48 × 1 ray",
        "frames_per_s_kinematic_48x1",
        "ratio_kinematic_48x1_vs_mujoco",
        "",
        None,
    )?;
    vs(
        &mut md,
        "one sensor frame, dynamic arm: 15 physics steps + 48 × 9 rays",
        "frames_per_s_dynamic_48x9",
        "ratio_dynamic_48x9_vs_mujoco",
        "",
        Some(1.0),
    )?;
    vs(
        &mut md,
        "one sensor frame, dynamic arm, 48 × 1 ray",
        "frames_per_s_dynamic_48x1",
        "ratio_dynamic_48x1_vs_mujoco",
        "",
        None,
    )?;
    vs(
        &mut md,
        "physics + 48 rays every 2 ms step",
        "physics_rays_steps_per_s",
        "ratio_physics_rays_vs_mujoco",
        " steps/s",
        Some(0.8),
    )?;
    vs(
        &mut md,
        "physics step alone, 2 ms",
        "physics_steps_per_s",
        "ratio_physics_vs_mujoco",
        "",
        None,
    )?;
    let one = b.num("cone_scan_rays_per_s")?;
    md.row([
        "cone scan 48 × 9, one thread (`cone_scan_rays_per_s`)".into(),
        format!(
            "{} rays/s (rapier's query pipeline {})",
            rate(one),
            rate(b.num("ray_cone_scan_rapier_rays_per_s")?)
        ),
        "—".into(),
        "—".into(),
        format!("≥ 50 M — {}", verdict(one >= 50e6)),
    ]);
    let two = b.num("cone_scan_rays_per_s_2threads")?;
    md.row([
        "cone scan, two threads (`cone_scan_rays_per_s_2threads`)".into(),
        format!("{} rays/s", rate(two)),
        "—".into(),
        format!("{} one thread", ratio(two / one)),
        format!("≥ 1.8× — {}", verdict(two / one >= 1.8)),
    ]);
    md.row([
        "scan of 48 single rays (`ray_scan_rays_per_s`)".into(),
        format!(
            "{} rays/s (rapier {})",
            rate(b.num("ray_scan_rays_per_s")?),
            rate(b.num("ray_scan_rapier_rays_per_s")?)
        ),
        "—".into(),
        "—".into(),
        "—".into(),
    ]);
    md.row([
        "one ray (`ray_single_ns`)".into(),
        format!(
            "{:.0} ns (rapier {:.0} ns)",
            b.num("ray_single_ns")?,
            b.num("ray_single_rapier_ns")?
        ),
        "—".into(),
        "—".into(),
        "—".into(),
    ]);
    md.row([
        "`env.step()`, default: dynamic arm, 48 × 9 (`env_steps_per_s`)".into(),
        format!(
            "{} steps/s ({:.0}× real time)",
            count(b.num("env_steps_per_s")?.round() as u64),
            b.num("env_real_time_factor")?
        ),
        "—".into(),
        "—".into(),
        "—".into(),
    ]);
    md.row([
        "`VecEnv`, one / two threads (`vec_env_1t_steps_per_s`, `_2t_`)".into(),
        format!(
            "{} / {} steps/s",
            count(b.num("vec_env_1t_steps_per_s")?.round() as u64),
            count(b.num("vec_env_2t_steps_per_s")?.round() as u64)
        ),
        "—".into(),
        "—".into(),
        "—".into(),
    ]);
    let share = b.num("assoc_share_of_kinematic_48x9_frame")?;
    md.row([
        "the twin's association of one kinematic 48 × 9 frame, timed in that frame's loop \
         (`assoc_us_per_frame`, `assoc_share_of_kinematic_48x9_frame`)"
            .into(),
        format!(
            "{:.2} µs, {:.1} % of the frame",
            b.num("assoc_us_per_frame")?,
            100.0 * share
        ),
        "—".into(),
        "—".into(),
        format!("< 20 % — {}", verdict(share < 0.2)),
    ]);
    let one_frame = b.num("detector_batch1_us")?;
    md.row([
        "detector inference, batch 1 / 1024 (`detector_batch1_us`, `_batch1024_us`)".into(),
        format!(
            "{one_frame:.1} µs / {:.1} ms",
            b.num("detector_batch1024_us")? / 1e3
        ),
        "—".into(),
        "—".into(),
        format!("< 10 µs — {}", verdict(one_frame < 10.0)),
    ]);
    md.row([
        "training the paper's detector, one / two shards (`train_samples_per_s`, `_2shards`)"
            .into(),
        format!(
            "{} / {} samples/s",
            rate(b.num("train_samples_per_s")?),
            rate(b.num("train_samples_per_s_2shards")?)
        ),
        "—".into(),
        "—".into(),
        "—".into(),
    ]);
    md.row([
        "the paper's particle filter, one step: 1,000 particles; a million particles \
         (`pf_1k_update_us`, `pf_1m_updates_per_s`)"
            .into(),
        format!(
            "{:.1} µs; {} particle updates/s",
            b.num("pf_1k_update_us")?,
            rate(b.num("pf_1m_updates_per_s")?)
        ),
        "—".into(),
        "—".into(),
        "—".into(),
    ]);
    md.finish(&[b])
}

fn run_times(s: &Sources) -> Result<String, ReportError> {
    let mut md = Md::new(&[
        "run",
        "whole run",
        "simulate",
        "train",
        "track / closed loop",
        "machine",
    ]);
    for (what, file) in [
        ("`paper` (twin)", PAPER),
        ("`paper --oracle-labels`", PAPER_LABELS),
        ("`paper`, dynamic arm", PAPER_DYNAMIC),
    ] {
        let r = s.get(file)?;
        md.row([
            what.into(),
            secs(r.num("seconds")?),
            secs(r.num("seconds_simulate")?),
            secs(r.num("seconds_train")?),
            secs(r.num("seconds_track")?),
            r.str("machine")?.into(),
        ]);
    }
    for (what, file) in [
        ("`safety` (twin), seed 1", SAFETY[0]),
        ("`safety` (twin), seed 2", SAFETY[1]),
        ("`safety --oracle-labels`, seed 1", SAFETY_LABELS[0]),
        ("`safety --oracle-labels`, seed 2", SAFETY_LABELS[1]),
    ] {
        let r = s.get(file)?;
        md.row([
            what.into(),
            secs(r.num("seconds")?),
            secs(r.num("seconds_simulate")?),
            secs(r.num("seconds_train")?),
            secs(r.num("seconds_closed_loop")?),
            r.str("machine")?.into(),
        ]);
    }
    let st = s.get(STUDY)?;
    md.row([
        "`study` (5 layouts)".into(),
        secs(st.num("seconds")?),
        "—".into(),
        "—".into(),
        "—".into(),
        st.str("machine")?.into(),
    ]);
    let mut sources = vec![s.get(PAPER)?, s.get(PAPER_LABELS)?, s.get(PAPER_DYNAMIC)?];
    for f in SAFETY.iter().chain(&SAFETY_LABELS) {
        sources.push(s.get(f)?);
    }
    sources.push(st);
    md.finish(&sources)
}
