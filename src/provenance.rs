//! [`Provenance`]: where a report came from — the command line, the commit and the machine —
//! recorded in every JSON the CLI writes, so that a figure in the docs can be traced to the
//! run that produced it (`docs/*.json` carry these three keys; `insideout report` renders
//! the docs' tables from those files).

use std::process::Command;

/// The command, commit and machine of one run.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Provenance {
    /// The command line as a user would type it: `insideout` and its arguments, each quoted
    /// for a POSIX shell where it needs it.
    pub command: String,
    /// `git rev-parse HEAD` of the working directory, with `-dirty` appended when tracked
    /// files differ from it; `unknown` outside a git checkout or without git.
    pub commit: String,
    /// `N-core MODEL` from `/proc/cpuinfo` (logical processors and the first model name);
    /// `unknown` where that file is missing.
    pub machine: String,
}

impl Provenance {
    /// This process: its own arguments, the checkout it runs in, the machine it runs on.
    pub fn of_this_process() -> Provenance {
        let args: Vec<String> = std::env::args().skip(1).collect();
        Provenance {
            command: command_line("insideout", &args),
            commit: commit(),
            machine: machine(),
        }
    }

    /// Adds `command`, `commit` and `machine` to a report's JSON object (anything else is left
    /// alone: a report is always an object).
    pub fn stamp(&self, json: &mut serde_json::Value) {
        if let Some(m) = json.as_object_mut() {
            m.insert("command".into(), self.command.clone().into());
            m.insert("commit".into(), self.commit.clone().into());
            m.insert("machine".into(), self.machine.clone().into());
        }
    }
}

/// `program` and `args` joined by spaces, an argument quoted when a shell would split or
/// expand it.
pub fn command_line(program: &str, args: &[String]) -> String {
    let mut out = program.to_string();
    for a in args {
        out.push(' ');
        out.push_str(&shell_quote(a));
    }
    out
}

/// `s` as a POSIX shell word: unchanged when it holds only characters no shell treats
/// specially, else in single quotes (a single quote inside written `'\''`).
fn shell_quote(s: &str) -> String {
    let plain = !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c));
    if plain {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}

fn git(args: &[&str]) -> Option<std::process::Output> {
    Command::new("git")
        .args(args)
        .output()
        .ok()
        .filter(|o| o.status.success())
}

fn commit() -> String {
    let Some(head) = git(&["rev-parse", "HEAD"]) else {
        return "unknown".into();
    };
    let hash = String::from_utf8_lossy(&head.stdout).trim().to_string();
    if hash.is_empty() {
        return "unknown".into();
    }
    // Untracked files do not make a run differ from its commit; edited tracked ones may.
    let dirty = git(&["status", "--porcelain", "--untracked-files=no"])
        .is_some_and(|o| !o.stdout.is_empty());
    if dirty { format!("{hash}-dirty") } else { hash }
}

fn machine() -> String {
    match std::fs::read_to_string("/proc/cpuinfo") {
        Ok(text) => machine_of_cpuinfo(&text),
        Err(_) => "unknown".into(),
    }
}

/// `N-core MODEL` from the text of `/proc/cpuinfo`, `unknown` when it names no processor.
pub fn machine_of_cpuinfo(text: &str) -> String {
    let field = |line: &str, key: &str| {
        let (k, v) = line.split_once(':')?;
        (k.trim() == key).then(|| v.trim().to_string())
    };
    let cores = text
        .lines()
        .filter(|l| field(l, "processor").is_some())
        .count();
    let model = text.lines().find_map(|l| field(l, "model name"));
    match (cores, model) {
        (0, _) => "unknown".into(),
        (n, Some(m)) => format!("{n}-core {m}"),
        (n, None) => format!("{n}-core (model not reported)"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_command_line_quotes_only_what_a_shell_would_split() {
        let args = ["paper", "--out", "out dir", "--config", "it's.toml", ""].map(String::from);
        assert_eq!(
            command_line("insideout", &args),
            r#"insideout paper --out 'out dir' --config 'it'\''s.toml' ''"#
        );
    }

    #[test]
    fn the_machine_is_the_processor_count_and_the_first_model() {
        let text = "processor\t: 0\nmodel name\t: AMD EPYC\nflags\t: a:b\n\n\
                    processor\t: 1\nmodel name\t: AMD EPYC\n";
        assert_eq!(machine_of_cpuinfo(text), "2-core AMD EPYC");
        assert_eq!(
            machine_of_cpuinfo("processor : 0\n"),
            "1-core (model not reported)"
        );
        assert_eq!(machine_of_cpuinfo(""), "unknown");
    }

    #[test]
    fn stamping_adds_the_three_keys() {
        let p = Provenance {
            command: "insideout paper".into(),
            commit: "abc".into(),
            machine: "2-core X".into(),
        };
        let mut j = serde_json::json!({"seconds": 1.0});
        p.stamp(&mut j);
        assert_eq!(j["command"], "insideout paper");
        assert_eq!(j["commit"], "abc");
        assert_eq!(j["machine"], "2-core X");
        assert_eq!(j["seconds"], 1.0);
    }
}
