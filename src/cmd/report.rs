//! `insideout report`: renders every results table of README.md and docs/*.md from the run
//! reports in docs/*.json, in place between its `<!-- report:NAME -->` markers; `--check`
//! writes nothing and fails naming each stale table.

use std::path::PathBuf;

use insideout::report::{self, Sources, TABLES};

/// Arguments of `insideout report`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Write nothing; exit with an error naming every table whose text differs from its
    /// rendering (what CI and `tests/report.rs` check).
    #[arg(long)]
    pub check: bool,
    /// The repository root: its README.md, ARCHITECTURE.md, CHANGELOG.md and docs/*.md are
    /// rewritten.
    #[arg(long, default_value = ".")]
    pub root: PathBuf,
    /// The folder of the run reports (*.json) the tables are rendered from [default:
    /// ROOT/docs].
    #[arg(long)]
    pub json_dir: Option<PathBuf>,
    /// Print one table's Markdown to stdout instead (a name from --list).
    #[arg(long, value_name = "NAME")]
    pub print: Option<String>,
    /// List the tables and what each shows.
    #[arg(long)]
    pub list: bool,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    if args.list {
        for t in TABLES {
            println!("{:<24} {}", t.name, t.about);
        }
        return Ok(());
    }
    let json_dir = args.json_dir.unwrap_or_else(|| args.root.join("docs"));
    let sources = Sources::load(&json_dir)?;
    if let Some(name) = &args.print {
        print!("{}", report::render(name, &sources)?);
        return Ok(());
    }
    let docs = report::documents(&args.root)?;
    let outcomes = report::update(&docs, &sources, args.check)?;
    let mut stale = Vec::new();
    let mut tables = 0;
    for o in &outcomes {
        tables += o.tables.len();
        for t in &o.stale {
            stale.push(format!("{}: `{t}`", o.path.display()));
        }
    }
    if args.check {
        if !stale.is_empty() {
            anyhow::bail!(
                "{} of {tables} tables differ from their JSON (run `insideout report` and \
                 commit the result): {}",
                stale.len(),
                stale.join(", ")
            );
        }
        println!(
            "{tables} tables in {} documents match {}",
            outcomes.len(),
            json_dir.display()
        );
    } else {
        println!(
            "{tables} tables in {} documents rendered from {}; {} rewritten{}",
            outcomes.len(),
            json_dir.display(),
            stale.len(),
            if stale.is_empty() {
                String::new()
            } else {
                format!(": {}", stale.join(", "))
            }
        );
    }
    Ok(())
}
