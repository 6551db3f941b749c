//! [`Dataset`]: frames of the default scenario — every sensor reading, the joint state and the
//! person's true pose — generated with the vectorised env and stored as `.npy` arrays plus a
//! `meta.json`, readable from NumPy with no Rust.
//!
//! Frames are kept in episode order and, within an episode, in time order, and each frame keeps
//! its full readings, so [`Dataset::observation`] rebuilds the exact [`Observation`] the env
//! produced: trackers replay held-out episodes frame by frame from a dataset alone.
//!
//! Episode `e` of `generate(cfg, n, seed, ..)` is the episode a fresh env gives for
//! `reset(Some(seed + e))`, whatever the thread count; [`DatasetMeta::reset_seeds`] records it.
//!
//! | file | dtype | shape | meaning |
//! |---|---|---|---|
//! | `distances.npy` | f32 | [N, S] | measured range (m), `max_range` when no return |
//! | `labels.npy` | u8 | [N, S] | 0 no return, 1 human, 2 robot, 3 static, 4 dropout |
//! | `points.npy` | f32 | [N, S, 3] | hit point `origin + distance * direction`, world (m) |
//! | `hits.npy` | f32 | [N, S, 3] | true hit of the cone ray that returned (simulation-only oracle), world (m) |
//! | `origins.npy` | f32 | [N, S, 3] | sensor origin, world (m) |
//! | `directions.npy` | f32 | [N, S, 3] | unit centre-ray direction, world |
//! | `joint_angles.npy` | f32 | [N, 6] | rad |
//! | `joint_velocities.npy` | f32 | [N, 6] | rad/s |
//! | `poses.npy` | f32 | [N, 5] | person x, y (m), heading (rad), vx, vy (m/s), world |
//! | `human_returns.npy` | u8 | [N] | readings labelled human |
//! | `episodes.npy` | u32 | [N] | episode index from 0 |
//! | `times.npy` | f32 | [N] | episode time (s) |

use std::ops::Range;
use std::path::{Path, PathBuf};

use insideout_env::{
    Action, EnvConfig, HumanPose, Info, Label, NUM_JOINTS, Observation, Reading, VecEnv,
};
use serde::{Deserialize, Serialize};

use crate::checksum::fnv1a64_hex;
use crate::error::LearnError;
use crate::npy::{self, Element};

/// Version of the on-disk layout; bumped when an array is added, removed or changes meaning.
pub const FORMAT_VERSION: u32 = 2;

/// Numeric code of a label in `labels.npy`.
pub fn label_code(l: Label) -> u8 {
    match l {
        Label::NoReturn => 0,
        Label::Human => 1,
        Label::Robot => 2,
        Label::Static => 3,
        Label::Dropout => 4,
    }
}

/// The label of a `labels.npy` code, `None` for an unknown code.
pub fn label_from_code(c: u8) -> Option<Label> {
    Some(match c {
        0 => Label::NoReturn,
        1 => Label::Human,
        2 => Label::Robot,
        3 => Label::Static,
        4 => Label::Dropout,
        _ => return None,
    })
}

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
    /// `insideout-learn` version of the writer.
    pub crate_version: String,
    /// The full env configuration.
    pub env: EnvConfig,
    /// Base seed: episode `e` was reset with `seed + e`.
    pub seed: u64,
    /// Number of episodes.
    pub episodes: u32,
    /// Number of frames N.
    pub frames: usize,
    /// Sensors per frame S.
    pub sensors: usize,
    /// The `reset` seed of each episode (`seed + e`).
    pub reset_seeds: Vec<u64>,
    /// Per episode, the seed the env derived its streams from ([`Info::episode_seed`]).
    pub episode_seeds: Vec<u64>,
    /// The array files (filled by [`Dataset::save`]).
    #[serde(default)]
    pub arrays: Vec<ArrayMeta>,
}

/// Frames with their full readings and ground truth, columnar, in episode then time order.
#[derive(Clone, Debug, PartialEq)]
pub struct Dataset {
    /// How it was made.
    pub meta: DatasetMeta,
    /// [N·S] measured ranges (m).
    pub distances: Vec<f32>,
    /// [N·S] label codes ([`label_code`]).
    pub labels: Vec<u8>,
    /// [N·S·3] hit points, world (m).
    pub points: Vec<f32>,
    /// [N·S·3] true hit points of the returning cone ray (simulation oracle), world (m).
    pub hits: Vec<f32>,
    /// [N·S·3] sensor origins, world (m).
    pub origins: Vec<f32>,
    /// [N·S·3] unit centre-ray directions, world.
    pub directions: Vec<f32>,
    /// [N·6] joint angles (rad).
    pub joint_angles: Vec<f32>,
    /// [N·6] joint velocities (rad/s).
    pub joint_velocities: Vec<f32>,
    /// [N·5] person x, y, heading, vx, vy.
    pub poses: Vec<f32>,
    /// [N] readings labelled human.
    pub human_returns: Vec<u8>,
    /// [N] episode index.
    pub episodes: Vec<u32>,
    /// [N] episode time (s).
    pub times: Vec<f32>,
}

/// Whole-episode fractions for [`Dataset::split`]; the test share is what remains.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SplitConfig {
    /// Share of episodes for training (default 0.70).
    pub train: f32,
    /// Share for validation (default 0.15).
    pub val: f32,
}

impl Default for SplitConfig {
    fn default() -> Self {
        SplitConfig {
            train: 0.70,
            val: 0.15,
        }
    }
}

/// Train / validation / test parts of a dataset, split by whole episodes (neighbouring frames
/// are near duplicates; a frame-level split would report a falsely low error).
#[derive(Clone, Debug)]
pub struct Splits {
    /// Training episodes.
    pub train: Dataset,
    /// Validation episodes (model selection, early stopping).
    pub val: Dataset,
    /// Held-out test episodes.
    pub test: Dataset,
}

impl Dataset {
    /// An empty dataset for `cfg`.
    pub fn empty(cfg: &EnvConfig, seed: u64) -> Dataset {
        Dataset {
            meta: DatasetMeta {
                format_version: FORMAT_VERSION,
                crate_version: env!("CARGO_PKG_VERSION").to_string(),
                env: cfg.clone(),
                seed,
                episodes: 0,
                frames: 0,
                sensors: cfg.sensors.num_sensors(),
                reset_seeds: Vec::new(),
                episode_seeds: Vec::new(),
                arrays: Vec::new(),
            },
            distances: Vec::new(),
            labels: Vec::new(),
            points: Vec::new(),
            hits: Vec::new(),
            origins: Vec::new(),
            directions: Vec::new(),
            joint_angles: Vec::new(),
            joint_velocities: Vec::new(),
            poses: Vec::new(),
            human_returns: Vec::new(),
            episodes: Vec::new(),
            times: Vec::new(),
        }
    }

    /// Simulates `episodes` episodes of `cfg` with [`Action::Auto`] on `threads` worker threads
    /// (0 = one per core). Episode `e` is reset with `seed + e`, so the result does not depend
    /// on `threads`. `progress(frames_done, frames_total)` is called after every step.
    pub fn generate(
        cfg: &EnvConfig,
        episodes: usize,
        seed: u64,
        threads: usize,
        mut progress: impl FnMut(usize, usize),
    ) -> Result<Dataset, LearnError> {
        cfg.validate()?;
        if episodes == 0 || episodes > u32::MAX as usize {
            return Err(LearnError::config(
                "episodes",
                episodes,
                "must be at least 1 and fit in u32",
            ));
        }
        let per_episode = cfg.episode.max_steps as usize + 1;
        let total = episodes * per_episode;
        // The batch width only changes speed: each sub-env is reset with its own episode's seed.
        let width = episodes.min(8);
        let mut vec = VecEnv::new(cfg.clone(), width, threads)?;
        let mut out = Dataset::empty(cfg, seed);
        out.reserve(total);
        let mut done_frames = 0;
        let mut first = 0;
        while first < episodes {
            let n = width.min(episodes - first);
            let mut chunks: Vec<Dataset> = (0..n).map(|_| Dataset::empty(cfg, seed)).collect();
            for c in &mut chunks {
                c.reserve(per_episode);
            }
            let mut alive = vec![true; n];
            let steps = vec.reset(Some(seed.wrapping_add(first as u64)));
            let episode_seeds: Vec<u64> = steps[..n].iter().map(|s| s.info.episode_seed).collect();
            for (i, c) in chunks.iter_mut().enumerate() {
                c.push(&steps[i].observation, &steps[i].info, (first + i) as u32);
            }
            done_frames += n;
            let actions = vec![Action::Auto; width];
            while alive.iter().any(|&a| a) {
                let steps = vec.step(&actions)?;
                for (i, c) in chunks.iter_mut().enumerate() {
                    if alive[i] {
                        c.push(&steps[i].observation, &steps[i].info, (first + i) as u32);
                        done_frames += 1;
                        alive[i] = !(steps[i].terminated || steps[i].truncated);
                    }
                }
                progress(done_frames.min(total), total);
            }
            for (i, c) in chunks.into_iter().enumerate() {
                out.meta
                    .reset_seeds
                    .push(seed.wrapping_add((first + i) as u64));
                out.meta.episode_seeds.push(episode_seeds[i]);
                out.append(c);
            }
            first += n;
        }
        out.meta.episodes = episodes as u32;
        progress(total, total);
        Ok(out)
    }
}

impl Dataset {
    /// Number of frames N.
    pub fn len(&self) -> usize {
        self.episodes.len()
    }

    /// Whether there are no frames.
    pub fn is_empty(&self) -> bool {
        self.episodes.is_empty()
    }

    /// Sensors per frame S.
    pub fn sensors(&self) -> usize {
        self.meta.sensors
    }

    fn reserve(&mut self, frames: usize) {
        let s = self.meta.sensors;
        self.distances.reserve(frames * s);
        self.labels.reserve(frames * s);
        self.points.reserve(frames * s * 3);
        self.hits.reserve(frames * s * 3);
        self.origins.reserve(frames * s * 3);
        self.directions.reserve(frames * s * 3);
        self.joint_angles.reserve(frames * NUM_JOINTS);
        self.joint_velocities.reserve(frames * NUM_JOINTS);
        self.poses.reserve(frames * 5);
        self.human_returns.reserve(frames);
        self.episodes.reserve(frames);
        self.times.reserve(frames);
    }

    /// Appends one frame. `obs` must hold [`Dataset::sensors`] readings.
    pub fn push(&mut self, obs: &Observation, info: &Info, episode: u32) {
        debug_assert_eq!(obs.readings.len(), self.meta.sensors);
        for r in &obs.readings {
            self.distances.push(r.distance);
            self.labels.push(label_code(r.label));
            self.points.extend_from_slice(&r.point);
            self.hits.extend_from_slice(&r.hit);
            self.origins.extend_from_slice(&r.origin);
            self.directions.extend_from_slice(&r.direction);
        }
        self.joint_angles.extend_from_slice(&obs.joint_angles);
        self.joint_velocities
            .extend_from_slice(&obs.joint_velocities);
        let h = &info.human;
        self.poses
            .extend_from_slice(&[h.x, h.y, h.heading, h.vx, h.vy]);
        self.human_returns.push(obs.human_returns() as u8);
        self.episodes.push(episode);
        self.times.push(obs.time);
        self.meta.frames = self.episodes.len();
    }

    fn append(&mut self, other: Dataset) {
        self.distances.extend(other.distances);
        self.labels.extend(other.labels);
        self.points.extend(other.points);
        self.hits.extend(other.hits);
        self.origins.extend(other.origins);
        self.directions.extend(other.directions);
        self.joint_angles.extend(other.joint_angles);
        self.joint_velocities.extend(other.joint_velocities);
        self.poses.extend(other.poses);
        self.human_returns.extend(other.human_returns);
        self.episodes.extend(other.episodes);
        self.times.extend(other.times);
        self.meta.frames = self.episodes.len();
    }

    /// Rebuilds frame `i`'s observation into `obs`, reusing its buffer.
    pub fn observation_into(&self, i: usize, obs: &mut Observation) {
        let s = self.meta.sensors;
        obs.readings.resize(s, Reading::default());
        for (k, r) in obs.readings.iter_mut().enumerate() {
            let j = i * s + k;
            let v3 = |a: &[f32]| [a[3 * j], a[3 * j + 1], a[3 * j + 2]];
            *r = Reading {
                distance: self.distances[j],
                // Codes were validated on load and are written by `push` only.
                label: label_from_code(self.labels[j]).unwrap_or(Label::Dropout),
                origin: v3(&self.origins),
                direction: v3(&self.directions),
                point: v3(&self.points),
                hit: v3(&self.hits),
            };
        }
        obs.joint_angles
            .copy_from_slice(&self.joint_angles[i * NUM_JOINTS..(i + 1) * NUM_JOINTS]);
        obs.joint_velocities
            .copy_from_slice(&self.joint_velocities[i * NUM_JOINTS..(i + 1) * NUM_JOINTS]);
        obs.time = self.times[i];
    }

    /// Frame `i`'s observation, exactly as the env produced it.
    pub fn observation(&self, i: usize) -> Observation {
        let mut o = Observation::default();
        self.observation_into(i, &mut o);
        o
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

    fn copy_frames(&mut self, src: &Dataset, r: Range<usize>) {
        let s = src.meta.sensors;
        let (a, b) = (r.start, r.end);
        self.distances
            .extend_from_slice(&src.distances[a * s..b * s]);
        self.labels.extend_from_slice(&src.labels[a * s..b * s]);
        self.points
            .extend_from_slice(&src.points[3 * a * s..3 * b * s]);
        self.hits.extend_from_slice(&src.hits[3 * a * s..3 * b * s]);
        self.origins
            .extend_from_slice(&src.origins[3 * a * s..3 * b * s]);
        self.directions
            .extend_from_slice(&src.directions[3 * a * s..3 * b * s]);
        let j = NUM_JOINTS;
        self.joint_angles
            .extend_from_slice(&src.joint_angles[a * j..b * j]);
        self.joint_velocities
            .extend_from_slice(&src.joint_velocities[a * j..b * j]);
        self.poses.extend_from_slice(&src.poses[5 * a..5 * b]);
        self.human_returns
            .extend_from_slice(&src.human_returns[a..b]);
        self.episodes.extend_from_slice(&src.episodes[a..b]);
        self.times.extend_from_slice(&src.times[a..b]);
        self.meta.frames = self.episodes.len();
    }

    /// Splits by whole episodes: the first `train` share of episode indices for training, the
    /// next `val` share for validation, the rest for test (episodes are i.i.d., so a contiguous
    /// split is as good as a shuffled one and plainly deterministic). Each part gets at least
    /// one episode; fewer than three episodes is an error.
    pub fn split(&self, cfg: &SplitConfig) -> Result<Splits, LearnError> {
        let ok = |v: f32| v.is_finite() && v > 0.0 && v < 1.0;
        if !(ok(cfg.train) && ok(cfg.val) && cfg.train + cfg.val < 1.0) {
            return Err(LearnError::config(
                "split",
                cfg,
                "train and val must be in (0, 1) with train + val < 1",
            ));
        }
        let ids = self.episode_ids();
        let n = ids.len();
        if n < 3 {
            return Err(LearnError::config(
                "episodes",
                n,
                "a train/val/test split needs at least 3 episodes",
            ));
        }
        let n_train = ((n as f32 * cfg.train).round() as usize).clamp(1, n - 2);
        let n_val = ((n as f32 * cfg.val).round() as usize).clamp(1, n - 1 - n_train);
        Ok(Splits {
            train: self.select(&ids[..n_train]),
            val: self.select(&ids[n_train..n_train + n_val]),
            test: self.select(&ids[n_train + n_val..]),
        })
    }
}

/// The array files, in the order they are written.
const FILES: [&str; 12] = [
    "distances.npy",
    "labels.npy",
    "points.npy",
    "origins.npy",
    "directions.npy",
    "joint_angles.npy",
    "joint_velocities.npy",
    "poses.npy",
    "human_returns.npy",
    "episodes.npy",
    "times.npy",
    "hits.npy",
];

impl Dataset {
    /// Writes the arrays and `meta.json` (with each file's length and checksum) into `dir`,
    /// creating it if needed.
    pub fn save(&self, dir: impl AsRef<Path>) -> Result<(), LearnError> {
        let dir = dir.as_ref();
        std::fs::create_dir_all(dir).map_err(|e| LearnError::io(dir, e))?;
        let (n, s) = (self.len(), self.meta.sensors);
        let mut arrays = Vec::new();
        let mut put = |file: &str, descr: &str, shape: Vec<usize>, bytes: Vec<u8>| {
            arrays.push(ArrayMeta {
                file: file.to_string(),
                dtype: descr.to_string(),
                shape,
                bytes: bytes.len() as u64,
                fnv1a64: fnv1a64_hex(&bytes),
            });
        };
        fn w<T: Element>(
            dir: &Path,
            file: &str,
            shape: &[usize],
            data: &[T],
        ) -> Result<Vec<u8>, LearnError> {
            npy::write(&dir.join(file), shape, data)
        }
        let j = NUM_JOINTS;
        let f32s: [(&str, Vec<usize>, &[f32]); 9] = [
            (FILES[0], vec![n, s], &self.distances),
            (FILES[2], vec![n, s, 3], &self.points),
            (FILES[11], vec![n, s, 3], &self.hits),
            (FILES[3], vec![n, s, 3], &self.origins),
            (FILES[4], vec![n, s, 3], &self.directions),
            (FILES[5], vec![n, j], &self.joint_angles),
            (FILES[6], vec![n, j], &self.joint_velocities),
            (FILES[7], vec![n, 5], &self.poses),
            (FILES[10], vec![n], &self.times),
        ];
        for (file, shape, data) in f32s {
            let b = w(dir, file, &shape, data)?;
            put(file, f32::DESCR, shape, b);
        }
        let b = w(dir, FILES[1], &[n, s], &self.labels)?;
        put(FILES[1], u8::DESCR, vec![n, s], b);
        let b = w(dir, FILES[8], &[n], &self.human_returns)?;
        put(FILES[8], u8::DESCR, vec![n], b);
        let b = w(dir, FILES[9], &[n], &self.episodes)?;
        put(FILES[9], u32::DESCR, vec![n], b);
        arrays.sort_by_key(|a| FILES.iter().position(|f| *f == a.file));
        let mut meta = self.meta.clone();
        meta.frames = n;
        meta.arrays = arrays;
        let path = dir.join("meta.json");
        let text = serde_json::to_string_pretty(&meta).map_err(|e| LearnError::Json {
            path: path.clone(),
            message: e.to_string(),
        })?;
        std::fs::write(&path, text).map_err(|e| LearnError::io(&path, e))
    }

    /// Reads a dataset written by [`Dataset::save`], checking every file against the length and
    /// checksum in `meta.json`, every shape and dtype, and the arrays' mutual consistency.
    pub fn load(dir: impl AsRef<Path>) -> Result<Dataset, LearnError> {
        let dir = dir.as_ref();
        let path = dir.join("meta.json");
        let text = std::fs::read_to_string(&path).map_err(|e| LearnError::io(&path, e))?;
        let meta: DatasetMeta = serde_json::from_str(&text).map_err(|e| LearnError::Json {
            path: path.clone(),
            message: e.to_string(),
        })?;
        if meta.format_version != FORMAT_VERSION {
            return Err(LearnError::Inconsistent {
                path: dir.to_path_buf(),
                array: "meta.json".into(),
                reason: format!(
                    "format version {} (this build reads {FORMAT_VERSION})",
                    meta.format_version
                ),
            });
        }
        meta.env.validate()?;
        let (n, s) = (meta.frames, meta.sensors);
        let bad = |array: &str, reason: String| LearnError::Inconsistent {
            path: dir.to_path_buf(),
            array: array.to_string(),
            reason,
        };
        if s != meta.env.sensors.num_sensors() {
            return Err(bad(
                "meta.json",
                format!(
                    "{s} sensors, but the env config has {}",
                    meta.env.sensors.num_sensors()
                ),
            ));
        }
        let j = NUM_JOINTS;
        let ds = Dataset {
            distances: read_checked(dir, &meta, FILES[0], &[n, s])?,
            labels: read_checked(dir, &meta, FILES[1], &[n, s])?,
            points: read_checked(dir, &meta, FILES[2], &[n, s, 3])?,
            hits: read_checked(dir, &meta, FILES[11], &[n, s, 3])?,
            origins: read_checked(dir, &meta, FILES[3], &[n, s, 3])?,
            directions: read_checked(dir, &meta, FILES[4], &[n, s, 3])?,
            joint_angles: read_checked(dir, &meta, FILES[5], &[n, j])?,
            joint_velocities: read_checked(dir, &meta, FILES[6], &[n, j])?,
            poses: read_checked(dir, &meta, FILES[7], &[n, 5])?,
            human_returns: read_checked(dir, &meta, FILES[8], &[n])?,
            episodes: read_checked(dir, &meta, FILES[9], &[n])?,
            times: read_checked(dir, &meta, FILES[10], &[n])?,
            meta,
        };
        ds.check_consistency().map_err(|(a, r)| bad(a, r))?;
        Ok(ds)
    }

    /// Value-level checks a checksum cannot make (a dataset written by other tools).
    fn check_consistency(&self) -> Result<(), (&'static str, String)> {
        let s = self.meta.sensors;
        let max = self.meta.env.sensors.max_range;
        if let Some(k) = self
            .labels
            .iter()
            .position(|&c| label_from_code(c).is_none())
        {
            return Err((
                "labels.npy",
                format!("unknown label code {} at {k}", self.labels[k]),
            ));
        }
        if let Some(k) = self
            .distances
            .iter()
            .position(|d| !(d.is_finite() && *d >= 0.0 && *d <= max))
        {
            return Err((
                "distances.npy",
                format!("value {} at {k} outside [0, {max}]", self.distances[k]),
            ));
        }
        for (name, v) in [
            ("points.npy", &self.points),
            ("hits.npy", &self.hits),
            ("origins.npy", &self.origins),
            ("directions.npy", &self.directions),
            ("joint_angles.npy", &self.joint_angles),
            ("poses.npy", &self.poses),
            ("times.npy", &self.times),
        ] {
            if let Some(k) = v.iter().position(|x| !x.is_finite()) {
                return Err((name, format!("non-finite value at {k}")));
            }
        }
        for i in 0..self.len() {
            let humans = self.labels[i * s..(i + 1) * s]
                .iter()
                .filter(|&&c| c == label_code(Label::Human))
                .count();
            if humans != self.human_returns[i] as usize {
                return Err((
                    "human_returns.npy",
                    format!(
                        "frame {i}: {} recorded, labels.npy has {humans}",
                        self.human_returns[i]
                    ),
                ));
            }
            if i > 0 && self.episodes[i] < self.episodes[i - 1] {
                return Err(("episodes.npy", format!("frame {i}: episodes out of order")));
            }
        }
        if let Some(&e) = self.episodes.last()
            && e >= self.meta.episodes
        {
            return Err((
                "episodes.npy",
                format!(
                    "episode {e} but meta.json says {} episodes",
                    self.meta.episodes
                ),
            ));
        }
        Ok(())
    }
}

fn read_checked<T: Element>(
    dir: &Path,
    meta: &DatasetMeta,
    file: &str,
    shape: &[usize],
) -> Result<Vec<T>, LearnError> {
    let path: PathBuf = dir.join(file);
    let rec =
        meta.arrays
            .iter()
            .find(|a| a.file == file)
            .ok_or_else(|| LearnError::Inconsistent {
                path: dir.to_path_buf(),
                array: file.to_string(),
                reason: "not listed in meta.json".into(),
            })?;
    let bytes = std::fs::read(&path).map_err(|e| LearnError::io(&path, e))?;
    if bytes.len() as u64 != rec.bytes {
        return Err(LearnError::Corrupt {
            path,
            reason: format!(
                "{} bytes, meta.json records {} (truncated or overwritten)",
                bytes.len(),
                rec.bytes
            ),
        });
    }
    if fnv1a64_hex(&bytes) != rec.fnv1a64 {
        return Err(LearnError::Corrupt {
            path,
            reason: "checksum differs from meta.json (the file was modified or corrupted)".into(),
        });
    }
    let (got, data) = npy::decode::<T>(&bytes, &path)?;
    if got != shape {
        return Err(LearnError::Inconsistent {
            path: dir.to_path_buf(),
            array: file.to_string(),
            reason: format!("shape {got:?}, expected {shape:?}"),
        });
    }
    Ok(data)
}
