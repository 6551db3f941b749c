//! [`Dataset`]: frames of a scenario — every sensor reading, the joint state, and the ground
//! truth beside them — generated with the vectorised env and stored as `.npy` arrays plus a
//! `meta.json`, readable from NumPy with no Rust.
//!
//! S is the number of readings per frame: one per single-zone sensor, one per zone of a
//! multizone sensor ([`insideout_env::TofConfig::num_readings`]).
//!
//! Frames are kept in episode order and, within an episode, in time order, and each frame keeps
//! its full readings, so [`Dataset::observation_into`] rebuilds the exact [`Observation`] the
//! env produced: trackers replay held-out episodes frame by frame from a dataset alone. The
//! observation columns and the truth columns are apart, as the env keeps [`Observation`] and
//! [`Info`] apart: rebuilding an observation never touches a truth column.
//!
//! Episode `e` of `generate(cfg, n, seed, ..)` is the episode a fresh env gives for
//! `reset(Some(seed + e))`, whatever the thread count; [`DatasetMeta::reset_seeds`] records it.
//!
//! | file | dtype | shape | meaning |
//! |---|---|---|---|
//! | `distances.npy` | f32 | [N, S] | measured range (m), `max_range` when no return |
//! | `points.npy` | f32 | [N, S, 3] | `origin + distance · direction`, world (m) |
//! | `origins.npy` | f32 | [N, S, 3] | sensor origin, world (m) |
//! | `directions.npy` | f32 | [N, S, 3] | unit centre-ray direction (sensor +z), world |
//! | `ups.npy` | f32 | [N, S, 3] | unit sensor +x (the ray pattern's reference), world |
//! | `statuses.npy` | u8 | [N, S] | [`Status::code`]: 0 valid, 1 no target, 2 invalid, 3 dropout |
//! | `sigmas.npy` | f32 | [N, S] | the range sigma the sensor reported (m) |
//! | `joint_angles.npy` | f32 | [N, 6] | rad |
//! | `joint_velocities.npy` | f32 | [N, 6] | rad/s |
//! | `episodes.npy` | u32 | [N] | episode index from 0 |
//! | `times.npy` | f32 | [N] | episode time (s) |
//! | `poses.npy` | f32 | [N, 5] | truth: person x, y (m), heading (rad), vx, vy (m/s), world |
//! | `true_hits.npy` | f32 | [N, S, 3] | truth: where each return really came from ([`Info::true_hits`]), world (m) |
//! | `labels.npy` | u8 | [N, S] | truth: what each return hit ([`Info::labels`], [`Label::code`]: 0 no return, 1 human, 2 robot, 3 static, 4 dropout) |
//! | `human_returns.npy` | u8 | [N] | truth: readings whose return came from a person, anyone (saturating at 255) |
//! | `hit_person.npy` | u8 | [N, S] | truth: whose return each reading was ([`Info::hit_person`]: the person's id, 255 for none) |
//!
//! No real ranger reports a label: estimators class the readings with the robot's own
//! [`insideout_env::Twin`] ([`Dataset::associate`]); the truth labels are for scoring, for the
//! frame sets of the tables, and for the `--oracle-labels` baselines ([`Dataset::truth_labels`]).
//!
//! Files: this one (the columns and frame access), `generate.rs` (simulation), `split.rs`
//! (whole-episode splits), `store.rs` (`.npy` + `meta.json` with checksums, and the checks on
//! load).

mod generate;
mod split;
mod store;

use std::ops::Range;

use insideout_env::{
    Association, EnvConfig, EnvError, HumanPose, Info, Label, NUM_JOINTS, Observation, Reading,
    Status, Twin,
};
use serde::{Deserialize, Serialize};

pub use generate::MAX_FRAMES;
pub use split::{SplitConfig, Splits};

/// Version of the on-disk layout; bumped when an array is added, removed or changes meaning.
pub const FORMAT_VERSION: u32 = 5;

/// `hit_person.npy`'s code of a reading whose return came from no person (ids are below
/// [`insideout_env::MAX_PEOPLE`]).
pub const NO_PERSON: u8 = u8::MAX;

/// One array file's record in `meta.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ArrayMeta {
    /// File name inside the dataset directory.
    pub file: String,
    /// NumPy dtype string.
    pub dtype: String,
    /// Shape.
    pub shape: Vec<usize>,
    /// File length (bytes).
    pub bytes: u64,
    /// FNV-1a 64 of the whole file, hex.
    pub fnv1a64: String,
}

/// `meta.json`: how the dataset was made, and what its files hold.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DatasetMeta {
    /// [`FORMAT_VERSION`] of the writer.
    pub format_version: u32,
    /// `insideout-data` version of the writer.
    pub crate_version: String,
    /// The full env configuration.
    pub env: EnvConfig,
    /// Base seed: episode `e` was reset with `seed + e`.
    pub seed: u64,
    /// Number of episodes.
    pub episodes: u32,
    /// Number of frames N.
    pub frames: usize,
    /// Readings per frame S (sensors, with every zone of a multizone sensor counted).
    pub sensors: usize,
    /// The `reset` seed of each episode (`seed + e`).
    pub reset_seeds: Vec<u64>,
    /// Per episode, the seed the env derived its streams from ([`Info::episode_seed`]).
    pub episode_seeds: Vec<u64>,
    /// The array files (filled by [`Dataset::save`]).
    #[serde(default)]
    pub arrays: Vec<ArrayMeta>,
}

/// How many values a column holds per frame: `dims` values, or `dims` per sensor.
#[derive(Clone, Copy, Debug)]
enum Width {
    Frame(&'static [usize]),
    Sensor(&'static [usize]),
}

/// One column of the table: its file and per-frame shape, and whether it is ground truth.
#[derive(Clone, Copy, Debug)]
struct Column {
    file: &'static str,
    width: Width,
    truth: bool,
}

impl Column {
    /// The array's shape for `n` frames of `s` sensors.
    fn shape(&self, n: usize, s: usize) -> Vec<usize> {
        match self.width {
            Width::Frame(d) => std::iter::once(n).chain(d.iter().copied()).collect(),
            Width::Sensor(d) => [n, s].into_iter().chain(d.iter().copied()).collect(),
        }
    }

    /// Values per frame for `s` sensors.
    fn per_frame(&self, s: usize) -> usize {
        self.shape(1, s).iter().product()
    }
}

/// A column's values, whatever their element type.
enum Values<'a> {
    F32(&'a Vec<f32>),
    U8(&'a Vec<u8>),
    U32(&'a Vec<u32>),
}

/// A column's values, mutable.
enum ValuesMut<'a> {
    F32(&'a mut Vec<f32>),
    U8(&'a mut Vec<u8>),
    U32(&'a mut Vec<u32>),
}

impl ValuesMut<'_> {
    /// Appends `src[range]` (element indices) of the same-typed column.
    fn extend_from(&mut self, src: &Values<'_>, r: Range<usize>) {
        match (self, src) {
            (ValuesMut::F32(d), Values::F32(s)) => d.extend_from_slice(&s[r]),
            (ValuesMut::U8(d), Values::U8(s)) => d.extend_from_slice(&s[r]),
            (ValuesMut::U32(d), Values::U32(s)) => d.extend_from_slice(&s[r]),
            _ => unreachable!("both sides come from the same column table"),
        }
    }

    fn reserve(&mut self, n: usize) {
        match self {
            ValuesMut::F32(v) => v.reserve(n),
            ValuesMut::U8(v) => v.reserve(n),
            ValuesMut::U32(v) => v.reserve(n),
        }
    }
}

/// The one list of columns: the struct's fields, the table every bulk operation (reserve,
/// append, select, save, load, checks) walks, and each file's shape and meaning.
macro_rules! columns {
    ($( $(#[$doc:meta])* $field:ident: $ty:ident, $variant:ident, $file:literal, $width:expr, $truth:expr; )*) => {
        /// Frames with their full readings and ground truth, columnar, in episode then time order.
        #[derive(Clone, Debug, PartialEq)]
        pub struct Dataset {
            /// How it was made.
            pub meta: DatasetMeta,
            $( $(#[$doc])* pub $field: Vec<$ty>, )*
        }

        impl Dataset {
            fn with_meta(meta: DatasetMeta) -> Dataset {
                Dataset { meta, $( $field: Vec::new(), )* }
            }

            fn columns(&self) -> Vec<(Column, Values<'_>)> {
                vec![$( (Column { file: $file, width: $width, truth: $truth }, Values::$variant(&self.$field)), )*]
            }

            fn columns_mut(&mut self) -> Vec<(Column, ValuesMut<'_>)> {
                vec![$( (Column { file: $file, width: $width, truth: $truth }, ValuesMut::$variant(&mut self.$field)), )*]
            }
        }
    };
}

columns! {
    /// \[N·S\] measured ranges (m).
    distances: f32, F32, "distances.npy", Width::Sensor(&[]), false;
    /// \[N·S·3\] centre-ray points, world (m).
    points: f32, F32, "points.npy", Width::Sensor(&[3]), false;
    /// \[N·S·3\] sensor origins, world (m).
    origins: f32, F32, "origins.npy", Width::Sensor(&[3]), false;
    /// \[N·S·3\] unit centre-ray directions, world.
    directions: f32, F32, "directions.npy", Width::Sensor(&[3]), false;
    /// \[N·S·3\] unit sensor-frame +x, world.
    ups: f32, F32, "ups.npy", Width::Sensor(&[3]), false;
    /// \[N·S\] status codes ([`Status::code`]).
    statuses: u8, U8, "statuses.npy", Width::Sensor(&[]), false;
    /// \[N·S\] reported range sigmas (m).
    sigmas: f32, F32, "sigmas.npy", Width::Sensor(&[]), false;
    /// \[N·6\] joint angles (rad).
    joint_angles: f32, F32, "joint_angles.npy", Width::Frame(&[NUM_JOINTS]), false;
    /// \[N·6\] joint velocities (rad/s).
    joint_velocities: f32, F32, "joint_velocities.npy", Width::Frame(&[NUM_JOINTS]), false;
    /// \[N\] episode index.
    episodes: u32, U32, "episodes.npy", Width::Frame(&[]), false;
    /// \[N\] episode time (s).
    times: f32, F32, "times.npy", Width::Frame(&[]), false;
    /// \[N·5\] truth: person x, y, heading, vx, vy.
    poses: f32, F32, "poses.npy", Width::Frame(&[5]), true;
    /// \[N·S·3\] truth: the true hit of each reading's return, world (m).
    true_hits: f32, F32, "true_hits.npy", Width::Sensor(&[3]), true;
    /// \[N·S\] truth: what each return hit ([`Label::code`]).
    labels: u8, U8, "labels.npy", Width::Sensor(&[]), true;
    /// \[N\] truth: readings whose return came from a person (anyone).
    human_returns: u8, U8, "human_returns.npy", Width::Frame(&[]), true;
    /// \[N·S\] truth: whose return each reading was (person id; [`NO_PERSON`] for none).
    hit_person: u8, U8, "hit_person.npy", Width::Sensor(&[]), true;
}

impl Dataset {
    /// An empty dataset for `cfg`.
    pub fn empty(cfg: &EnvConfig, seed: u64) -> Dataset {
        Dataset::with_meta(DatasetMeta {
            format_version: FORMAT_VERSION,
            crate_version: env!("CARGO_PKG_VERSION").to_string(),
            env: cfg.clone(),
            seed,
            episodes: 0,
            frames: 0,
            sensors: cfg.sensors.num_readings(),
            reset_seeds: Vec::new(),
            episode_seeds: Vec::new(),
            arrays: Vec::new(),
        })
    }

    /// Number of frames N.
    pub fn len(&self) -> usize {
        self.episodes.len()
    }

    /// Whether there are no frames.
    pub fn is_empty(&self) -> bool {
        self.episodes.is_empty()
    }

    /// Readings per frame S.
    pub fn sensors(&self) -> usize {
        self.meta.sensors
    }

    /// The names of the ground-truth files: what no observation is rebuilt from.
    pub fn truth_files() -> Vec<&'static str> {
        Dataset::empty(&EnvConfig::default(), 0)
            .columns()
            .into_iter()
            .filter(|(c, _)| c.truth)
            .map(|(c, _)| c.file)
            .collect()
    }

    /// Overwrites every ground-truth column with pseudo-random values (in ±10 m, from
    /// `seed`; labels with random codes, person counts with random counts): for tests that prove an estimator's output does not depend on the truth (it
    /// must be bit-identical before and after). Scores against the scrambled truth are
    /// meaningless.
    pub fn scramble_truth(&mut self, seed: u64) {
        let mut z = seed;
        let mut next = move || {
            // SplitMix64: no dependency, and any seed gives a full-period stream.
            z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut x = z;
            x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((x ^ (x >> 31)) >> 40) as f32 / (1u64 << 24) as f32 * 20.0 - 10.0
        };
        let codes = Label::ALL.len() as f32;
        for (c, v) in self.columns_mut() {
            match v {
                ValuesMut::F32(v) if c.truth => v.iter_mut().for_each(|x| *x = next()),
                ValuesMut::U8(v) if c.truth && c.file == "hit_person.npy" => v
                    .iter_mut()
                    .for_each(|x| *x = ((next() + 10.0) / 20.0 * 17.0).min(16.0) as u8),
                ValuesMut::U8(v) if c.truth && c.file == "labels.npy" => v
                    .iter_mut()
                    .for_each(|x| *x = ((next() + 10.0) / 20.0 * codes).min(codes - 1.0) as u8),
                ValuesMut::U8(v) if c.truth => v
                    .iter_mut()
                    .for_each(|x| *x = ((next() + 10.0) / 20.0 * 48.0) as u8),
                _ if c.truth => unreachable!("truth columns are f32 or u8"),
                _ => {}
            }
        }
    }

    fn reserve(&mut self, frames: usize) {
        let s = self.meta.sensors;
        for (c, mut v) in self.columns_mut() {
            v.reserve(frames * c.per_frame(s));
        }
    }

    /// Appends one frame. `obs` and `info` must hold [`Dataset::sensors`] readings and hits.
    pub fn push(&mut self, obs: &Observation, info: &Info, episode: u32) {
        debug_assert_eq!(obs.readings.len(), self.meta.sensors);
        debug_assert_eq!(info.true_hits.len(), self.meta.sensors);
        debug_assert_eq!(info.labels.len(), self.meta.sensors);
        self.labels.extend(info.labels.iter().map(|l| l.code()));
        self.hit_person.extend(
            info.hit_person
                .iter()
                .map(|p| p.map_or(NO_PERSON, |k| k.min(u16::from(NO_PERSON - 1)) as u8)),
        );
        for r in &obs.readings {
            self.distances.push(r.distance);
            self.points.extend_from_slice(&r.point);
            self.origins.extend_from_slice(&r.origin);
            self.directions.extend_from_slice(&r.direction);
            self.ups.extend_from_slice(&r.up);
            self.statuses.push(r.status.code());
            self.sigmas.push(r.sigma);
        }
        self.joint_angles.extend_from_slice(&obs.joint_angles);
        self.joint_velocities
            .extend_from_slice(&obs.joint_velocities);
        self.human_returns
            .push(info.human_returns().min(u8::MAX as usize) as u8);
        self.episodes.push(episode);
        self.times.push(obs.time);
        let h = &info.human;
        self.poses
            .extend_from_slice(&[h.x, h.y, h.heading, h.vx, h.vy]);
        for p in &info.true_hits {
            self.true_hits.extend_from_slice(p);
        }
        self.meta.frames = self.episodes.len();
    }

    /// Appends frames `r` of `src` (same sensor count).
    fn copy_frames(&mut self, src: &Dataset, r: Range<usize>) {
        let s = src.meta.sensors;
        let from = src.columns();
        for ((c, mut dst), (_, v)) in self.columns_mut().into_iter().zip(&from) {
            let w = c.per_frame(s);
            dst.extend_from(v, r.start * w..r.end * w);
        }
        self.meta.frames = self.episodes.len();
    }

    /// Rebuilds frame `i`'s observation into `obs`, reusing its buffer. Reads observation
    /// columns only.
    pub fn observation_into(&self, i: usize, obs: &mut Observation) {
        let s = self.meta.sensors;
        obs.readings.resize(s, Reading::default());
        for (k, r) in obs.readings.iter_mut().enumerate() {
            let j = i * s + k;
            let v3 = |a: &[f32]| [a[3 * j], a[3 * j + 1], a[3 * j + 2]];
            *r = Reading {
                distance: self.distances[j],
                origin: v3(&self.origins),
                direction: v3(&self.directions),
                up: v3(&self.ups),
                point: v3(&self.points),
                status: Status::from_code(self.statuses[j]).unwrap_or(Status::Dropout),
                sigma: self.sigmas[j],
            };
        }
        obs.joint_angles
            .copy_from_slice(&self.joint_angles[i * NUM_JOINTS..(i + 1) * NUM_JOINTS]);
        obs.joint_velocities
            .copy_from_slice(&self.joint_velocities[i * NUM_JOINTS..(i + 1) * NUM_JOINTS]);
        obs.time = self.times[i];
        obs.joints_time = self.times[i];
    }

    /// Frame `i`'s observation, exactly as the env produced it.
    pub fn observation(&self, i: usize) -> Observation {
        let mut o = Observation::default();
        self.observation_into(i, &mut o);
        o
    }

    /// Every reading's truth label, frame-major (N·S): what the scorers and the
    /// `--oracle-labels` baselines read. No estimator of the robot may.
    pub fn truth_labels(&self) -> Vec<Label> {
        // Codes were validated on load and are written by `push` only.
        self.labels
            .iter()
            .map(|&c| Label::from_code(c).unwrap_or(Label::Dropout))
            .collect()
    }

    /// Every reading classed by the robot's own `twin`, frame-major (N·S), from the
    /// observation columns alone.
    ///
    /// # Errors
    /// [`EnvError::ReadingCount`] when the twin was built for another layout.
    pub fn associate(&self, twin: &Twin) -> Result<Vec<Label>, EnvError> {
        let mut out = Vec::with_capacity(self.len() * self.sensors());
        let (mut obs, mut a) = (Observation::default(), Association::default());
        for i in 0..self.len() {
            self.observation_into(i, &mut obs);
            twin.associate(&obs, &mut a)?;
            out.extend_from_slice(&a.labels);
        }
        Ok(out)
    }

    /// Frame `i`'s ground-truth pose of the person.
    pub fn pose(&self, i: usize) -> HumanPose {
        let p = &self.poses[5 * i..5 * i + 5];
        HumanPose {
            x: p[0],
            y: p[1],
            heading: p[2],
            vx: p[3],
            vy: p[4],
        }
    }

    /// Frame `i`'s true floor position (x, y) of the person (m).
    pub fn truth(&self, i: usize) -> [f32; 2] {
        [self.poses[5 * i], self.poses[5 * i + 1]]
    }

    /// Frame `i`'s true hit points, one `[x, y, z]` per reading (m, world).
    pub fn true_hits(&self, i: usize) -> &[f32] {
        let s = 3 * self.meta.sensors;
        &self.true_hits[i * s..(i + 1) * s]
    }

    /// The same frames as an oracle sensor would report them: every return's point and
    /// direction replaced by the true hit of the cone ray that returned (from the truth
    /// column). What `insideout paper --oracle-hits` feeds its detectors and trackers, to
    /// measure what the cone's ambiguity costs; no real single-zone sensor can do this.
    pub fn with_true_hits(&self) -> Dataset {
        let mut d = self.clone();
        for (k, &code) in self.labels.iter().enumerate() {
            let returned = Label::from_code(code).is_some_and(Label::is_return);
            let (o, h) = (
                &self.origins[3 * k..3 * k + 3],
                &self.true_hits[3 * k..3 * k + 3],
            );
            let v = [h[0] - o[0], h[1] - o[1], h[2] - o[2]];
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if returned && n > 1e-6 {
                let (dir, hit) = ([v[0] / n, v[1] / n, v[2] / n], [h[0], h[1], h[2]]);
                d.directions[3 * k..3 * k + 3].copy_from_slice(&dir);
                d.points[3 * k..3 * k + 3].copy_from_slice(&hit);
            }
        }
        d
    }

    /// The distinct episode indices present, ascending.
    pub fn episode_ids(&self) -> Vec<u32> {
        let mut v = self.episodes.clone();
        v.dedup();
        v
    }

    /// The frame range of each episode, in order: `(episode, frames)`.
    pub fn episode_ranges(&self) -> Vec<(u32, Range<usize>)> {
        let mut out = Vec::new();
        let mut start = 0;
        for i in 1..=self.len() {
            if i == self.len() || self.episodes[i] != self.episodes[start] {
                out.push((self.episodes[start], start..i));
                start = i;
            }
        }
        out
    }

    /// The frames of the given episodes (in the order given), as a new dataset.
    pub fn select(&self, episodes: &[u32]) -> Dataset {
        let ranges = self.episode_ranges();
        let mut out = Dataset::empty(&self.meta.env, self.meta.seed);
        out.meta.sensors = self.meta.sensors;
        for &e in episodes {
            if let Some((_, r)) = ranges.iter().find(|(id, _)| *id == e) {
                out.copy_frames(self, r.clone());
                if let Some(k) = self.meta.reset_seeds.get(e as usize) {
                    out.meta.reset_seeds.push(*k);
                }
                if let Some(k) = self.meta.episode_seeds.get(e as usize) {
                    out.meta.episode_seeds.push(*k);
                }
            }
        }
        out.meta.episodes = self.meta.episodes;
        out
    }

    /// Appends all of `other`'s frames.
    fn append(&mut self, other: Dataset) {
        self.copy_frames(&other, 0..other.len());
    }
}
