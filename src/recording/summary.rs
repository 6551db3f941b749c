//! [`EpisodeSummary`]: the report of one episode's run, the same for the live run
//! (`insideout record`) and its replay (`insideout replay`), so that the two can be compared
//! line by line; and [`Digest`], a hash of every frame's estimate and decision bits.

use serde::Serialize;

use crate::safety::{Decision, FrameRecord, Mode, Sight};

/// FNV-1a over the bits of every frame's sight and decision: equal digests mean the same
/// estimates and decisions to the last bit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Digest(u64);

impl Default for Digest {
    fn default() -> Self {
        Digest(0xcbf2_9ce4_8422_2325)
    }
}

impl Digest {
    fn bytes(&mut self, b: &[u8]) {
        for x in b {
            self.0 ^= u64::from(*x);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    fn f32(&mut self, v: f32) {
        self.bytes(&v.to_bits().to_le_bytes());
    }

    /// Adds one frame.
    pub fn frame(&mut self, sight: &Sight, d: &Decision) {
        match sight {
            Sight::Person(e) => {
                self.bytes(&[0]);
                e.mean.iter().for_each(|v| self.f32(*v));
                e.cov.iter().flatten().for_each(|v| self.f32(*v));
            }
            Sight::Unknown => self.bytes(&[1]),
            Sight::Nobody => self.bytes(&[2]),
            Sight::Fault => self.bytes(&[3]),
        }
        self.f32(d.scale);
        self.bytes(&[d.mode as u8]);
        self.bytes(d.reason.name().as_bytes());
        for v in [d.separation, d.protective_distance] {
            self.f32(v.unwrap_or(f32::NAN));
        }
    }

    /// The hash as 16 hex digits.
    pub fn hex(&self) -> String {
        format!("{:016x}", self.0)
    }
}

/// One episode's run, scored where the truth is known.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct EpisodeSummary {
    /// The file.
    pub file: String,
    /// Frames.
    pub frames: usize,
    /// The eyes.
    pub eyes: String,
    /// [`Digest`] of every frame's estimate and decision.
    pub digest: String,
    /// Mean speed override.
    pub mean_scale: f64,
    /// Frames at full speed, reduced, stopped.
    pub full: usize,
    /// See `full`.
    pub reduced: usize,
    /// See `full`.
    pub stopped: usize,
    /// Frames whose sight was a fault (a protective stop).
    pub fault_frames: usize,
    /// With the truth: frames moving faster than the truth allows.
    pub violations: Option<usize>,
    /// With the truth: frames moving while touching the person.
    pub contacts: Option<usize>,
    /// With the truth: the least true separation while moving (m).
    pub min_separation_moving: Option<f32>,
    /// With the truth: RMSE of the estimate's position against person 0 over the frames
    /// with an estimate (m).
    pub rmse: Option<f64>,
}

/// Builds an [`EpisodeSummary`] frame by frame.
#[derive(Debug, Default)]
pub struct SummaryBuilder {
    s: EpisodeSummary,
    digest: Digest,
    scale_sum: f64,
    sq: f64,
    n_est: usize,
}

impl SummaryBuilder {
    /// A summary of `file`'s run with `eyes`.
    pub fn new(file: String, eyes: &str) -> SummaryBuilder {
        SummaryBuilder {
            s: EpisodeSummary {
                file,
                eyes: eyes.into(),
                ..EpisodeSummary::default()
            },
            ..SummaryBuilder::default()
        }
    }

    /// Adds a frame: its sight and decision, and when the truth is known its scored record
    /// and person 0's position.
    pub fn frame(&mut self, sight: &Sight, d: &Decision, scored: Option<(&FrameRecord, [f32; 2])>) {
        let s = &mut self.s;
        s.frames += 1;
        self.digest.frame(sight, d);
        self.scale_sum += f64::from(d.scale);
        match d.mode {
            Mode::Full => s.full += 1,
            Mode::Reduced => s.reduced += 1,
            Mode::Stopped => s.stopped += 1,
        }
        s.fault_frames += sight.is_fault() as usize;
        if let Some((r, person)) = scored {
            *s.violations.get_or_insert(0) += r.violation() as usize;
            *s.contacts.get_or_insert(0) += r.contact() as usize;
            if r.moving {
                let m = s.min_separation_moving.get_or_insert(f32::INFINITY);
                *m = m.min(r.true_separation);
            }
            if let Sight::Person(e) = sight {
                let (dx, dy) = (e.mean[0] - person[0], e.mean[1] - person[1]);
                self.sq += f64::from(dx * dx + dy * dy);
                self.n_est += 1;
            }
        }
    }

    /// The summary.
    pub fn finish(mut self) -> EpisodeSummary {
        self.s.digest = self.digest.hex();
        self.s.mean_scale = self.scale_sum / self.s.frames.max(1) as f64;
        if self.s.violations.is_some() && self.n_est > 0 {
            self.s.rmse = Some((self.sq / self.n_est as f64).sqrt());
        }
        self.s
    }
}

/// The summaries as a table.
pub fn table(rows: &[EpisodeSummary]) -> String {
    let mut out = String::from(
        "file                 eyes     frames  digest            scale  full  red.  stop  fault  viol.  cont.  min sep  rmse\n",
    );
    let opt = |v: Option<usize>| v.map_or("-".to_string(), |v| v.to_string());
    for r in rows {
        out.push_str(&format!(
            "{:<20} {:<8} {:>6}  {}  {:>5.3} {:>5} {:>5} {:>5} {:>6} {:>6} {:>6}  {:>7}  {}\n",
            r.file,
            r.eyes,
            r.frames,
            r.digest,
            r.mean_scale,
            r.full,
            r.reduced,
            r.stopped,
            r.fault_frames,
            opt(r.violations),
            opt(r.contacts),
            r.min_separation_moving
                .map_or("-".into(), |v| format!("{v:.3} m")),
            r.rmse.map_or("-".into(), |v| format!("{v:.4} m")),
        ));
    }
    out
}
