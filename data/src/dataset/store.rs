//! [`Dataset::save`] / [`Dataset::load`]: `.npy` arrays plus `meta.json`, which records every
//! file's shape, dtype, length and FNV-1a checksum. Loading treats the files as untrusted:
//! every length, checksum, shape and dtype is compared with `meta.json` before a value is
//! used, and the values are checked against each other.

use std::path::{Path, PathBuf};

use insideout_env::{Label, MAX_PEOPLE, Status};

use super::{
    ArrayMeta, Column, Dataset, DatasetMeta, FORMAT_VERSION, NO_PERSON, Values, ValuesMut,
};
use crate::checksum::fnv1a64_hex;
use crate::error::DataError;
use crate::npy::{self, Element};

impl Dataset {
    /// Writes the arrays and `meta.json` (with each file's length and checksum) into `dir`,
    /// creating it if needed.
    pub fn save(&self, dir: impl AsRef<Path>) -> Result<(), DataError> {
        let dir = dir.as_ref();
        std::fs::create_dir_all(dir).map_err(|e| DataError::io(dir, e))?;
        let (n, s) = (self.len(), self.meta.sensors);
        let mut arrays = Vec::new();
        for (c, v) in self.columns() {
            let shape = c.shape(n, s);
            let path = dir.join(c.file);
            let (bytes, dtype) = match v {
                Values::F32(d) => (npy::write(&path, &shape, d)?, f32::DESCR),
                Values::U8(d) => (npy::write(&path, &shape, d)?, u8::DESCR),
                Values::U32(d) => (npy::write(&path, &shape, d)?, u32::DESCR),
            };
            arrays.push(ArrayMeta {
                file: c.file.to_string(),
                dtype: dtype.to_string(),
                shape,
                bytes: bytes.len() as u64,
                fnv1a64: fnv1a64_hex(&bytes),
            });
        }
        let mut meta = self.meta.clone();
        meta.frames = n;
        meta.arrays = arrays;
        let path = dir.join("meta.json");
        let text = serde_json::to_string_pretty(&meta).map_err(|e| DataError::Json {
            path: path.clone(),
            message: e.to_string(),
        })?;
        std::fs::write(&path, text).map_err(|e| DataError::io(&path, e))
    }

    /// Reads a dataset written by [`Dataset::save`], checking every file against the length and
    /// checksum in `meta.json`, every shape and dtype, and the arrays' mutual consistency.
    pub fn load(dir: impl AsRef<Path>) -> Result<Dataset, DataError> {
        let dir = dir.as_ref();
        let path = dir.join("meta.json");
        let text = std::fs::read_to_string(&path).map_err(|e| DataError::io(&path, e))?;
        let meta: DatasetMeta = serde_json::from_str(&text).map_err(|e| DataError::Json {
            path: path.clone(),
            message: e.to_string(),
        })?;
        let bad = |array: &str, reason: String| DataError::Inconsistent {
            path: dir.to_path_buf(),
            array: array.to_string(),
            reason,
        };
        if meta.format_version != FORMAT_VERSION {
            return Err(bad(
                "meta.json",
                format!(
                    "format version {} (this build reads {FORMAT_VERSION}; regenerate the dataset with `insideout generate`)",
                    meta.format_version
                ),
            ));
        }
        meta.env.validate()?;
        let (n, s) = (meta.frames, meta.sensors);
        if s != meta.env.sensors.num_readings() {
            return Err(bad(
                "meta.json",
                format!(
                    "{s} readings per frame, but the env config has {}",
                    meta.env.sensors.num_readings()
                ),
            ));
        }
        let mut ds = Dataset::with_meta(meta.clone());
        for (c, v) in ds.columns_mut() {
            let shape = c.shape(n, s);
            match v {
                ValuesMut::F32(d) => *d = read_checked(dir, &meta, &c, &shape)?,
                ValuesMut::U8(d) => *d = read_checked(dir, &meta, &c, &shape)?,
                ValuesMut::U32(d) => *d = read_checked(dir, &meta, &c, &shape)?,
            }
        }
        ds.check_consistency().map_err(|(a, r)| bad(a, r))?;
        Ok(ds)
    }

    /// Value-level checks a checksum cannot make (a dataset written by other tools).
    fn check_consistency(&self) -> Result<(), (&'static str, String)> {
        let s = self.meta.sensors;
        let max = self.meta.env.sensors.scan_range();
        if let Some(k) = self
            .labels
            .iter()
            .position(|&c| Label::from_code(c).is_none())
        {
            return Err((
                "labels.npy",
                format!("unknown label code {} at {k}", self.labels[k]),
            ));
        }
        if let Some(k) = self
            .statuses
            .iter()
            .position(|&c| Status::from_code(c).is_none())
        {
            return Err((
                "statuses.npy",
                format!("unknown status code {} at {k}", self.statuses[k]),
            ));
        }
        if let Some(k) = self
            .sigmas
            .iter()
            .position(|d| !(d.is_finite() && *d >= 0.0))
        {
            return Err((
                "sigmas.npy",
                format!(
                    "value {} at {k} is not a standard deviation",
                    self.sigmas[k]
                ),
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
        for (c, v) in self.columns() {
            if let Values::F32(v) = v
                && let Some(k) = v.iter().position(|x| !x.is_finite())
            {
                return Err((c.file, format!("non-finite value at {k}")));
            }
        }
        let human = Label::Human.code();
        for i in 0..self.len() {
            let humans = self.labels[i * s..(i + 1) * s]
                .iter()
                .filter(|&&c| c == human)
                .count()
                .min(u8::MAX as usize);
            if humans != self.human_returns[i] as usize {
                return Err((
                    "human_returns.npy",
                    format!(
                        "frame {i}: {} recorded, labels.npy has {humans}",
                        self.human_returns[i]
                    ),
                ));
            }
            let frame = i * s..(i + 1) * s;
            if let Some(k) = frame.clone().find(|&k| {
                (self.labels[k] == human) != (self.hit_person[k] != NO_PERSON)
                    || (self.hit_person[k] != NO_PERSON
                        && usize::from(self.hit_person[k]) >= MAX_PEOPLE)
            }) {
                return Err((
                    "hit_person.npy",
                    format!(
                        "reading {k}: person {} where labels.npy has code {} (a person's id \
                         below {MAX_PEOPLE} exactly where the label is the person's)",
                        self.hit_person[k], self.labels[k]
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

/// Reads one column's file after checking it against its `meta.json` record: listed, the
/// recorded length and checksum, then the shape the frame and sensor counts imply.
fn read_checked<T: Element>(
    dir: &Path,
    meta: &DatasetMeta,
    c: &Column,
    shape: &[usize],
) -> Result<Vec<T>, DataError> {
    let path: PathBuf = dir.join(c.file);
    let inconsistent = |reason: String| DataError::Inconsistent {
        path: dir.to_path_buf(),
        array: c.file.to_string(),
        reason,
    };
    let rec = meta
        .arrays
        .iter()
        .find(|a| a.file == c.file)
        .ok_or_else(|| inconsistent("not listed in meta.json".into()))?;
    if rec.shape != shape {
        return Err(inconsistent(format!(
            "meta.json records shape {:?}, the frame and sensor counts imply {shape:?}",
            rec.shape
        )));
    }
    let want: u128 = shape.iter().map(|&d| d as u128).product::<u128>() * T::SIZE as u128;
    if want > rec.bytes as u128 {
        return Err(inconsistent(format!(
            "{want} bytes of data expected, the file is recorded as {} bytes",
            rec.bytes
        )));
    }
    let bytes = std::fs::read(&path).map_err(|e| DataError::io(&path, e))?;
    if bytes.len() as u64 != rec.bytes {
        return Err(DataError::Corrupt {
            path,
            reason: format!(
                "{} bytes, meta.json records {} (truncated or overwritten)",
                bytes.len(),
                rec.bytes
            ),
        });
    }
    if fnv1a64_hex(&bytes) != rec.fnv1a64 {
        return Err(DataError::Corrupt {
            path,
            reason: "checksum differs from meta.json (the file was modified or corrupted)".into(),
        });
    }
    let (got, data) = npy::decode::<T>(&bytes, &path)?;
    if got != shape {
        return Err(inconsistent(format!("shape {got:?}, expected {shape:?}")));
    }
    Ok(data)
}
