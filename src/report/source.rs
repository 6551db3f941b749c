//! [`Sources`]: the committed run reports (`docs/*.json`) a table is rendered from, read with
//! errors that name the file and the key.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde_json::Value;

use super::ReportError;

/// Every `*.json` of one folder, by file name.
#[derive(Clone, Debug, Default)]
pub struct Sources {
    dir: PathBuf,
    files: BTreeMap<String, (PathBuf, Value)>,
}

impl Sources {
    /// Reads every `*.json` file of `dir`.
    pub fn load(dir: &Path) -> Result<Sources, ReportError> {
        let io = |e| ReportError::Io {
            path: dir.to_path_buf(),
            source: e,
        };
        let mut files = BTreeMap::new();
        for entry in std::fs::read_dir(dir).map_err(io)? {
            let path = entry.map_err(io)?.path();
            if path.extension().and_then(|e| e.to_str()) != Some("json") {
                continue;
            }
            let text = std::fs::read_to_string(&path).map_err(|e| ReportError::Io {
                path: path.clone(),
                source: e,
            })?;
            let value = serde_json::from_str(&text).map_err(|e| ReportError::Json {
                path: path.clone(),
                message: e.to_string(),
            })?;
            let name = path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            files.insert(name, (path, value));
        }
        Ok(Sources {
            dir: dir.to_path_buf(),
            files,
        })
    }

    /// Sources held in memory (tests, and a table rendered from a report just computed):
    /// `(file name, JSON)` pairs, shown as if they lay in `dir`.
    pub fn from_values(dir: &Path, files: impl IntoIterator<Item = (String, Value)>) -> Sources {
        Sources {
            dir: dir.to_path_buf(),
            files: files
                .into_iter()
                .map(|(name, v)| (name.clone(), (dir.join(name), v)))
                .collect(),
        }
    }

    /// The folder the files were read from.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The report in `file` (e.g. `paper_report.json`).
    pub fn get(&self, file: &str) -> Result<Report<'_>, ReportError> {
        let (path, value) = self
            .files
            .get(file)
            .ok_or_else(|| ReportError::MissingFile {
                path: self.dir.join(file),
            })?;
        Ok(Report { file: path, value })
    }
}

/// One JSON value and where it came from, so that a missing or mistyped key names both.
#[derive(Clone, Copy, Debug)]
pub struct Report<'a> {
    file: &'a Path,
    value: &'a Value,
}

impl<'a> Report<'a> {
    /// The file as the docs name it: its folder's name and its own (`docs/bench.json`).
    pub fn file_name(&self) -> String {
        let name = |p: Option<&std::ffi::OsStr>| p.map(|n| n.to_string_lossy().into_owned());
        match (
            name(self.file.parent().and_then(Path::file_name)),
            name(self.file.file_name()),
        ) {
            (Some(dir), Some(file)) => format!("{dir}/{file}"),
            (None, Some(file)) => file,
            _ => self.file.display().to_string(),
        }
    }

    fn field(&self, key: &str) -> Result<&'a Value, ReportError> {
        self.value.get(key).ok_or_else(|| ReportError::MissingKey {
            path: self.file.to_path_buf(),
            key: key.to_string(),
        })
    }

    fn wrong(&self, key: &str, expected: &str) -> ReportError {
        ReportError::WrongType {
            path: self.file.to_path_buf(),
            key: key.to_string(),
            expected: expected.to_string(),
        }
    }

    /// The number at `key` (`null`, a value the run could not measure, is NaN).
    pub fn num(&self, key: &str) -> Result<f64, ReportError> {
        match self.field(key)? {
            Value::Null => Ok(f64::NAN),
            v => v.as_f64().ok_or_else(|| self.wrong(key, "a number")),
        }
    }

    /// The non-negative integer at `key`.
    pub fn int(&self, key: &str) -> Result<u64, ReportError> {
        self.field(key)?
            .as_u64()
            .ok_or_else(|| self.wrong(key, "a non-negative integer"))
    }

    /// The string at `key`.
    pub fn str(&self, key: &str) -> Result<&'a str, ReportError> {
        self.field(key)?
            .as_str()
            .ok_or_else(|| self.wrong(key, "a string"))
    }

    /// The boolean at `key`.
    pub fn bool(&self, key: &str) -> Result<bool, ReportError> {
        self.field(key)?
            .as_bool()
            .ok_or_else(|| self.wrong(key, "true or false"))
    }

    /// The element of the array at `key` whose `field` is `value` (a safety report's row of
    /// one eyes, a study's row of one layout).
    pub fn row(&self, key: &str, field: &str, value: &str) -> Result<Report<'a>, ReportError> {
        let rows = self
            .field(key)?
            .as_array()
            .ok_or_else(|| self.wrong(key, "an array"))?;
        let row = rows
            .iter()
            .find(|r| r.get(field).and_then(Value::as_str) == Some(value))
            .ok_or_else(|| ReportError::MissingKey {
                path: self.file.to_path_buf(),
                key: format!("{key}[{field} = {value:?}]"),
            })?;
        Ok(Report {
            file: self.file,
            value: row,
        })
    }

    /// The object at `key` (a nested part of a report).
    pub fn object(&self, key: &str) -> Result<Report<'a>, ReportError> {
        let value = self.field(key)?;
        if !value.is_object() {
            return Err(self.wrong(key, "an object"));
        }
        Ok(Report {
            file: self.file,
            value,
        })
    }

    /// Every element of the array at `key`, in order.
    pub fn rows(&self, key: &str) -> Result<Vec<Report<'a>>, ReportError> {
        let rows = self
            .field(key)?
            .as_array()
            .ok_or_else(|| self.wrong(key, "an array"))?;
        Ok(rows
            .iter()
            .map(|value| Report {
                file: self.file,
                value,
            })
            .collect())
    }
}
