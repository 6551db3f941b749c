//! The docs against their runs: every table between `<!-- report:NAME -->` markers in
//! README.md and docs/*.md must be exactly what `insideout report` renders from the committed
//! docs/*.json, so that a figure cannot drift from the run that produced it; a changed figure
//! or a hand-edited table is caught; the CLI reference names every flag the CLI has; and no
//! user document points outside the repository or at a file that is not there.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use insideout::report::{self, ReportError, Sources, TABLES};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The committed reports, parsed, by file name: for tests that change one in memory.
fn committed_json() -> BTreeMap<String, serde_json::Value> {
    let mut out = BTreeMap::new();
    for entry in std::fs::read_dir(root().join("docs")).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().and_then(|e| e.to_str()) == Some("json") {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            out.insert(name, serde_json::from_str(&read(&p)).unwrap());
        }
    }
    out
}

fn sources_of(files: BTreeMap<String, serde_json::Value>) -> Sources {
    Sources::from_values(&root().join("docs"), files)
}

#[test]
fn every_marked_table_matches_its_json() {
    let sources = Sources::load(&root().join("docs")).unwrap();
    let docs = report::documents(root()).unwrap();
    let outcomes = report::update(&docs, &sources, true).unwrap();
    let mut used: Vec<&str> = Vec::new();
    let mut stale = Vec::new();
    for o in &outcomes {
        println!("{}: {:?}", o.path.display(), o.tables);
        used.extend(o.tables.iter().map(String::as_str));
        stale.extend(o.stale.iter().map(|t| format!("{}: {t}", o.path.display())));
    }
    assert!(
        stale.is_empty(),
        "tables differ from docs/*.json (run `cargo run --release -- report`): {stale:?}"
    );
    // A renderer no document uses is a table someone meant to show and lost.
    for t in TABLES {
        assert!(used.contains(&t.name), "no document shows `{}`", t.name);
    }
}

#[test]
fn every_report_records_its_command_commit_and_machine() {
    for (file, json) in committed_json() {
        for key in ["command", "commit", "machine"] {
            let v = json.get(key).and_then(|v| v.as_str());
            assert!(
                v.is_some_and(|v| !v.is_empty()),
                "docs/{file} has no `{key}`"
            );
        }
        let command = json["command"].as_str().unwrap();
        assert!(command.starts_with("insideout "), "docs/{file}: {command}");
        let commit = json["commit"].as_str().unwrap();
        let hash = commit.strip_suffix("-dirty").unwrap_or(commit);
        assert!(
            hash == "unknown" || (hash.len() == 40 && hash.chars().all(|c| c.is_ascii_hexdigit())),
            "docs/{file}: commit {commit:?}"
        );
    }
}

#[test]
fn a_changed_figure_makes_its_tables_stale() {
    let readme = read(&root().join("README.md"));
    let mut files = committed_json();
    let before = report::rewrite("README.md", &readme, &sources_of(files.clone())).unwrap();
    assert!(before.stale.is_empty(), "{:?}", before.stale);
    assert!(before.tables.contains(&"headline".to_string()));
    // The detector's RMSE moves by 0.1 mm: the headline table must notice.
    let nn = files["paper_report.json"]["nn_rmse"].as_f64().unwrap();
    files.get_mut("paper_report.json").unwrap()["nn_rmse"] = (nn + 1e-4).into();
    let after = report::rewrite("README.md", &readme, &sources_of(files)).unwrap();
    assert_eq!(after.stale, ["headline"]);
    assert!(after.text.contains(&format!("{:.4}", nn + 1e-4)));
    assert!(!after.text.contains(&format!("| {nn:.4} |")));
}

#[test]
fn a_hand_edited_table_is_found_and_rendered_back() {
    let sources = Sources::load(&root().join("docs")).unwrap();
    let table = report::render("safety_seed1", &sources).unwrap();
    let doc = format!(
        "# x\n\n<!-- report:safety_seed1 -->\n{}<!-- /report:safety_seed1 -->\n\ntext after\n",
        table.replacen("| 0 (0) [0 (0)]", "| 1 (1) [0 (0)]", 1)
    );
    assert_ne!(
        doc.matches(&table).count(),
        1,
        "the edit must change the table"
    );
    let r = report::rewrite("x.md", &doc, &sources).unwrap();
    assert_eq!(r.stale, ["safety_seed1"]);
    assert!(r.text.contains(&table));
    assert!(
        r.text
            .ends_with("<!-- /report:safety_seed1 -->\n\ntext after\n")
    );
    // Rendering the rendered text again changes nothing.
    let again = report::rewrite("x.md", &r.text, &sources).unwrap();
    assert!(again.stale.is_empty());
    assert_eq!(again.text, r.text);
}

#[test]
fn broken_markers_and_missing_figures_are_errors_that_say_where() {
    let sources = Sources::load(&root().join("docs")).unwrap();
    let e = report::rewrite(
        "a.md",
        "x\n<!-- report:nope -->\n<!-- /report:nope -->\n",
        &sources,
    )
    .unwrap_err();
    assert!(
        matches!(&e, ReportError::UnknownTable { line: 2, name, .. } if name == "nope"),
        "{e}"
    );
    assert!(e.to_string().contains("a.md:2") && e.to_string().contains("headline"));
    let e = report::rewrite("b.md", "\n\n<!-- report:study -->\n| old |\n", &sources).unwrap_err();
    assert!(e.to_string().starts_with("b.md:3:"), "{e}");
    let e = report::rewrite("c.md", "<!-- /report:study -->\n", &sources).unwrap_err();
    assert!(e.to_string().contains("without"), "{e}");
    let e = report::rewrite(
        "d.md",
        "<!-- report:study -->\n<!-- /report:bench -->\n",
        &sources,
    )
    .unwrap_err();
    assert!(e.to_string().contains("closes"), "{e}");

    // A report without a key a table needs: the error names the file and the key.
    let mut files = committed_json();
    files
        .get_mut("bench.json")
        .unwrap()
        .as_object_mut()
        .unwrap()
        .remove("ratio_physics_rays_vs_mujoco");
    let e = report::render("bench", &sources_of(files.clone())).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("bench.json") && msg.contains("ratio_physics_rays_vs_mujoco"),
        "{msg}"
    );
    files.get_mut("study.json").unwrap()["layouts"] = "none".into();
    let e = report::render("study", &sources_of(files.clone())).unwrap_err();
    assert!(e.to_string().contains("`layouts` must be an array"), "{e}");
    files.remove("safety_report_seed2.json");
    let e = report::render("safety_seed2", &sources_of(files)).unwrap_err();
    assert!(
        e.to_string()
            .contains("safety_report_seed2.json is missing"),
        "{e}"
    );
}

fn insideout(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_insideout"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn report_check_passes_here_and_fails_on_a_stale_copy() {
    let out = insideout(&["report", "--check", "--root", root().to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // A copy of the docs with one figure typed by hand: --check names it and writes nothing;
    // without --check it is rendered back.
    let dir = std::env::temp_dir().join(format!("insideout-report-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("docs")).unwrap();
    for (file, json) in committed_json() {
        std::fs::write(dir.join("docs").join(file), json.to_string()).unwrap();
    }
    let readme = read(&root().join("README.md"));
    let sources = Sources::load(&root().join("docs")).unwrap();
    let table = report::render("headline", &sources).unwrap();
    let edited = readme.replacen(&table, &table.replacen("| 0.1196 |", "| 0.1197 |", 1), 1);
    assert_ne!(edited, readme);
    std::fs::write(dir.join("README.md"), &edited).unwrap();
    let root_arg = dir.to_str().unwrap();
    let out = insideout(&["report", "--check", "--root", root_arg]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(err.contains("README.md: `headline`"), "{err}");
    assert_eq!(read(&dir.join("README.md")), edited);
    let out = insideout(&["report", "--root", root_arg]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(read(&dir.join("README.md")), readme);
    std::fs::remove_dir_all(&dir).ok();
}

/// Every `--flag` in a `--help` text.
fn flags(help: &str) -> Vec<String> {
    let mut out = Vec::new();
    for word in help.split(|c: char| c.is_whitespace() || c == ',' || c == '[' || c == ']') {
        let word = word.trim_end_matches(['.', ':', ')']);
        if let Some(name) = word.strip_prefix("--")
            && !name.is_empty()
            && name.chars().all(|c| c.is_ascii_lowercase() || c == '-')
            && name != "help"
        {
            out.push(format!("--{name}"));
        }
    }
    out.sort();
    out.dedup();
    out
}

#[test]
fn the_guide_documents_every_subcommand_and_flag() {
    let guide = read(&root().join("docs/guide.md"));
    let top = insideout(&["--help"]);
    let top = String::from_utf8_lossy(&top.stdout).into_owned();
    let commands: Vec<&str> = top
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .collect();
    assert!(commands.len() >= 10, "{commands:?}");
    for cmd in commands {
        let heading = format!("### `insideout {cmd}`");
        let start = guide
            .find(&heading)
            .unwrap_or_else(|| panic!("docs/guide.md has no `{heading}`"));
        let section = &guide[start + heading.len()..];
        let section = &section[..section.find("\n### ").unwrap_or(section.len())];
        let help = insideout(&[cmd, "--help"]);
        assert!(help.status.success());
        for flag in flags(&String::from_utf8_lossy(&help.stdout)) {
            assert!(
                section.contains(&format!("`{flag}")),
                "docs/guide.md's `insideout {cmd}` section does not document {flag}"
            );
        }
    }
}

/// The user documents: ours, and the binding's and the benches' READMEs that ours link to.
fn user_docs() -> Vec<PathBuf> {
    let mut docs = report::documents(root()).unwrap();
    for extra in ["python/README.md", "benches/mujoco/README.md"] {
        let p = root().join(extra);
        if p.is_file() {
            docs.push(p);
        }
    }
    docs
}

#[test]
fn documents_link_only_to_files_inside_the_repository() {
    let root = root().canonicalize().unwrap();
    for doc in user_docs() {
        let text = read(&doc);
        let name = doc
            .strip_prefix(&root)
            .unwrap_or(&doc)
            .display()
            .to_string();
        assert!(
            !text.contains("../shared") && !text.contains("/shared/"),
            "{name} names a path outside the repository"
        );
        // Markdown links and images: `](target)`.
        for (i, _) in text.match_indices("](") {
            let rest = &text[i + 2..];
            let Some(end) = rest.find(')') else { continue };
            let target = rest[..end].split('#').next().unwrap_or("");
            if target.is_empty() || target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            let path = doc.parent().unwrap().join(target);
            let resolved = path
                .canonicalize()
                .unwrap_or_else(|_| panic!("{name} links to {target}, which does not exist"));
            assert!(
                resolved.starts_with(&root),
                "{name} links to {target}, outside the repository"
            );
        }
    }
}

#[test]
fn the_readme_is_a_landing_page() {
    let readme = read(&root().join("README.md"));
    let lines = readme.lines().count();
    assert!(lines <= 200, "README.md has {lines} lines (at most 200)");
    for section in [
        "## Install",
        "## Licence",
        "docs/guide.md",
        "ARCHITECTURE.md",
    ] {
        assert!(readme.contains(section), "README.md lacks {section}");
    }
    assert!(readme.contains("```rust") && readme.contains("```python"));
}

#[test]
fn the_dynamic_arm_config_of_the_docs_is_the_dynamic_arm() {
    let cfg =
        insideout::paper::PaperConfig::from_file(&root().join("docs/paper_dynamic.toml")).unwrap();
    assert_eq!(cfg.env.robot.mode, insideout::env::ArmMode::Dynamic);
    assert_eq!(
        insideout::paper::PaperConfig::default().env.robot.mode,
        insideout::env::ArmMode::Kinematic
    );
}

#[test]
fn every_repository_path_a_document_names_exists() {
    // Paths in code spans that start at a top-level folder: a file moved or renamed without
    // its docs shows here (ARCHITECTURE.md names one file per stage).
    let tops = [
        "env/",
        "data/",
        "learn/",
        "track/",
        "src/",
        "tests/",
        "benches/",
        "python/",
        "docs/",
        "vendor/",
        "examples/",
        ".ci/",
    ];
    let mut missing = Vec::new();
    for doc in report::documents(root()).unwrap() {
        let text = read(&doc);
        for (k, span) in text.split('`').enumerate() {
            let path = span.trim_end_matches(['.', ',', ':']);
            if k % 2 == 0
                || !tops.iter().any(|t| path.starts_with(t))
                || !path
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || "_./-".contains(c))
            {
                continue;
            }
            if !root().join(path).exists() {
                missing.push(format!("{}: {path}", doc.display()));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "named but not in the repository: {missing:#?}"
    );
}
