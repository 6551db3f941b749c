//! The docs' results tables, rendered from the run reports they quote (`docs/*.json`), so that
//! no figure in README.md or docs/ can drift from the run that produced it.
//!
//! A generated table sits between two marker comments in a Markdown file:
//!
//! ```text
//! <!-- report:safety_seed1 -->
//! | eyes | violations (episodes) | ...
//! <!-- /report:safety_seed1 -->
//! ```
//!
//! [`rewrite`] replaces what lies between each pair with [`render`] of the table named in the
//! marker; `insideout report` does so in place for [`documents`], and `insideout report
//! --check` (and `tests/report.rs`) fails naming every table whose text differs. A table not
//! between markers is not generated; the docs give the command that produced it instead.
//!
//! Files: `source.rs` ([`Sources`]: the JSON files, with errors naming file and key),
//! `format.rs` (how a number is written), `tables.rs` (every table: [`TABLES`]).

mod format;
mod source;
mod tables;

use std::path::{Path, PathBuf};

pub use source::{Report, Sources};
pub use tables::{TABLES, Table};

/// Why a table could not be rendered or a document not rewritten.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReportError {
    /// A file or folder could not be read or written.
    #[error("cannot access {path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A report is not valid JSON.
    #[error("cannot parse {path}: {message}")]
    Json {
        /// The file.
        path: PathBuf,
        /// The parser's message.
        message: String,
    },
    /// A table needs a report that is not there.
    #[error("{path} is missing: a table is rendered from it")]
    MissingFile {
        /// The file expected.
        path: PathBuf,
    },
    /// A report lacks a key a table needs.
    #[error("{path} has no `{key}`")]
    MissingKey {
        /// The report.
        path: PathBuf,
        /// The key (an array element as `rows[eyes = "pf"]`).
        key: String,
    },
    /// A report's key holds the wrong kind of value.
    #[error("{path}: `{key}` must be {expected}")]
    WrongType {
        /// The report.
        path: PathBuf,
        /// The key.
        key: String,
        /// What it must hold.
        expected: String,
    },
    /// A marker names no table of [`TABLES`].
    #[error("{doc}:{line}: no table is called `{name}` (known: {known})")]
    UnknownTable {
        /// The document.
        doc: String,
        /// 1-based line of the marker.
        line: usize,
        /// The name in the marker.
        name: String,
        /// Every table's name.
        known: String,
    },
    /// Markers that do not pair up: an opening one without its end, an end without its
    /// opening, or a marker inside another table.
    #[error("{doc}:{line}: {reason}")]
    Markers {
        /// The document.
        doc: String,
        /// 1-based line of the offending marker.
        line: usize,
        /// What is wrong.
        reason: String,
    },
}

/// The table called `name`, rendered from `sources`: its Markdown lines, each ending in a
/// newline.
pub fn render(name: &str, sources: &Sources) -> Result<String, ReportError> {
    let table =
        TABLES
            .iter()
            .find(|t| t.name == name)
            .ok_or_else(|| ReportError::UnknownTable {
                doc: "(render)".into(),
                line: 0,
                name: name.to_string(),
                known: known(),
            })?;
    (table.render)(sources)
}

fn known() -> String {
    TABLES.iter().map(|t| t.name).collect::<Vec<_>>().join(", ")
}

/// What [`rewrite`] made of one document.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rewritten {
    /// The document with every marked table rendered afresh.
    pub text: String,
    /// Every table marked in it, in order.
    pub tables: Vec<String>,
    /// The marked tables whose text differed from their rendering.
    pub stale: Vec<String>,
}

const OPEN: &str = "<!-- report:";
const CLOSE: &str = "<!-- /report:";
const END: &str = " -->";

/// The table name of a marker line (`<!-- report:NAME -->` or `<!-- /report:NAME -->`, spaces
/// around it allowed), and whether it closes.
fn marker(line: &str) -> Option<(&str, bool)> {
    let l = line.trim();
    let (rest, closing) = if let Some(r) = l.strip_prefix(CLOSE) {
        (r, true)
    } else {
        (l.strip_prefix(OPEN)?, false)
    };
    Some((rest.strip_suffix(END)?.trim(), closing))
}

/// `text` (the document `doc`, named in errors) with the text between each pair of markers
/// replaced by its table rendered from `sources`; the markers themselves and everything
/// outside them are kept byte for byte.
pub fn rewrite(doc: &str, text: &str, sources: &Sources) -> Result<Rewritten, ReportError> {
    let mut out = String::with_capacity(text.len());
    let (mut tables, mut stale) = (Vec::new(), Vec::new());
    // The open table: its name, its marker's line, and the old text between the markers.
    let mut open: Option<(String, usize, String)> = None;
    for (i, line) in text.split_inclusive('\n').enumerate() {
        let at = i + 1;
        let err = |reason: String| ReportError::Markers {
            doc: doc.to_string(),
            line: at,
            reason,
        };
        match (marker(line), open.take()) {
            (None, Some((name, start, mut old))) => {
                old.push_str(line);
                open = Some((name, start, old));
            }
            (None, None) => out.push_str(line),
            (Some((name, false)), None) => {
                if !TABLES.iter().any(|t| t.name == name) {
                    return Err(ReportError::UnknownTable {
                        doc: doc.to_string(),
                        line: at,
                        name: name.to_string(),
                        known: known(),
                    });
                }
                out.push_str(line);
                open = Some((name.to_string(), at, String::new()));
            }
            (Some((name, true)), Some((open_name, start, old))) => {
                if name != open_name {
                    return Err(err(format!(
                        "`/report:{name}` closes `report:{open_name}` of line {start}"
                    )));
                }
                let new = render(name, sources)?;
                if new != old {
                    stale.push(open_name.clone());
                }
                out.push_str(&new);
                out.push_str(line);
                tables.push(open_name);
            }
            (Some((name, false)), Some((open_name, start, _))) => {
                return Err(err(format!(
                    "`report:{name}` inside `report:{open_name}` of line {start}, which has no end \
                     marker before it"
                )));
            }
            (Some((name, true)), None) => {
                return Err(err(format!("`/report:{name}` without its `report:{name}`")));
            }
        }
    }
    if let Some((name, start, _)) = open {
        return Err(ReportError::Markers {
            doc: doc.to_string(),
            line: start,
            reason: format!("`report:{name}` has no `<!-- /report:{name} -->` after it"),
        });
    }
    Ok(Rewritten {
        text: out,
        tables,
        stale,
    })
}

/// The user documents of the repository at `root` that may hold tables: `README.md`,
/// `ARCHITECTURE.md`, `CHANGELOG.md` and every `docs/*.md`, those that exist, sorted.
pub fn documents(root: &Path) -> Result<Vec<PathBuf>, ReportError> {
    let mut docs: Vec<PathBuf> = ["README.md", "ARCHITECTURE.md", "CHANGELOG.md"]
        .iter()
        .map(|f| root.join(f))
        .filter(|p| p.is_file())
        .collect();
    let dir = root.join("docs");
    let io = |e| ReportError::Io {
        path: dir.clone(),
        source: e,
    };
    let mut md: Vec<PathBuf> = Vec::new();
    for entry in std::fs::read_dir(&dir).map_err(io)? {
        let p = entry.map_err(io)?.path();
        if p.extension().and_then(|e| e.to_str()) == Some("md") {
            md.push(p);
        }
    }
    md.sort();
    docs.extend(md);
    Ok(docs)
}

/// One document after [`update`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Outcome {
    /// The document.
    pub path: PathBuf,
    /// The tables marked in it.
    pub tables: Vec<String>,
    /// Those that were stale (rewritten, unless `check`).
    pub stale: Vec<String>,
}

/// Renders every marked table of `docs` from the reports in `sources`, and writes back each
/// document that changed unless `check` (then nothing is written).
pub fn update(
    docs: &[PathBuf],
    sources: &Sources,
    check: bool,
) -> Result<Vec<Outcome>, ReportError> {
    let mut out = Vec::new();
    for path in docs {
        let text = std::fs::read_to_string(path).map_err(|e| ReportError::Io {
            path: path.clone(),
            source: e,
        })?;
        let r = rewrite(&path.display().to_string(), &text, sources)?;
        if !check && r.text != text {
            std::fs::write(path, &r.text).map_err(|e| ReportError::Io {
                path: path.clone(),
                source: e,
            })?;
        }
        out.push(Outcome {
            path: path.clone(),
            tables: r.tables,
            stale: r.stale,
        });
    }
    Ok(out)
}
