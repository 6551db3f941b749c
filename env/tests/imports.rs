//! No source file of the workspace imports a file that imports it back, directly or round a
//! longer circle (issue 26): a circle means neither file can be read, changed or moved without
//! the other, which is what splitting a crate into files is meant to prevent. The crates
//! checked are the env, data, learn and track crates, the facade (`src/`: its library and its
//! binary, each a crate of its own) and the Python binding; `vendor/` is not ours.
//!
//! The check reads the sources rather than asking the compiler, which knows modules, not
//! files. Every path that names another module counts as an import: `use` trees (`crate::`,
//! `super::`, `self::`, a child module's name, nested braces, `as` renames, over several
//! lines) and paths written in code (`crate::world::label_of_user_data(…)`), in
//! `#[cfg(test)]` modules too (they are included: a test that imports a file importing its
//! own is a circle all the same), outside comments (doc comments included) and strings. A name
//! imported through a re-export (`crate::Env`, `super::Figure`) is followed to the file that
//! defines it: a `lib.rs` or `mod.rs` in between is only a namespace. A file importing an item
//! its own parent module defines (`super::Dataset` in `dataset/generate.rs`, the `Dataset` of
//! `dataset/mod.rs`) is not counted: the parent is the namespace its children live in, and
//! declares and often imports them; two siblings that import each other, through the parent's
//! re-exports or not, are a circle. `mod x;` declares a child, it does not import it. Paths into other crates
//! (`insideout_env::…`) are not followed: crates cannot import each other in a circle.
//!
//! It lives in the env's tests, the cheapest package to build, and reads the workspace from
//! there.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// A source token: an identifier (keywords included), `::`, or one other punctuation char.
#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Ident(String),
    Path,
    Punct(char),
}

/// The tokens of `src` with their 1-based lines; comments, string, char and number literals
/// and lifetimes are dropped, so a path in a doc comment or an SVG string is not an import.
fn tokens(src: &str) -> Vec<(Tok, usize)> {
    let s: Vec<char> = src.chars().collect();
    let ident = |c: char| c.is_alphanumeric() || c == '_';
    let (mut out, mut i, mut line) = (Vec::new(), 0, 1);
    // Skips to just past `close`, counting lines.
    let skip_to = |i: &mut usize, line: &mut usize, close: &[char]| {
        while *i < s.len() && !s[*i..].starts_with(close) {
            *line += (s[*i] == '\n') as usize;
            *i += 1;
        }
        *i = (*i + close.len()).min(s.len());
    };
    while i < s.len() {
        let c = s[i];
        let next = s.get(i + 1).copied();
        if c == '\n' {
            line += 1;
            i += 1;
        } else if c.is_whitespace() {
            i += 1;
        } else if c == '/' && next == Some('/') {
            skip_to(&mut i, &mut line, &['\n']);
            line += 1;
        } else if c == '/' && next == Some('*') {
            // Block comments nest.
            let mut depth = 0;
            while i < s.len() {
                if s[i..].starts_with(&['/', '*']) {
                    depth += 1;
                    i += 2;
                } else if s[i..].starts_with(&['*', '/']) {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    line += (s[i] == '\n') as usize;
                    i += 1;
                }
            }
        } else if c == '"' {
            i += 1;
            while i < s.len() && s[i] != '"' {
                line += (s[i] == '\n') as usize;
                i += if s[i] == '\\' { 2 } else { 1 };
            }
            i += 1;
        } else if c == '\'' {
            // A char literal ('x', '"', '\n', '\u{2212}') or a lifetime ('a, 'static).
            if next == Some('\\') {
                // Past the backslash and the char it escapes (which may be a quote).
                i += 3;
                skip_to(&mut i, &mut line, &['\'']);
            } else if s.get(i + 2) == Some(&'\'') {
                i += 3;
            } else {
                i += 1;
                while i < s.len() && ident(s[i]) {
                    i += 1;
                }
            }
        } else if c.is_ascii_digit() {
            while i < s.len()
                && (ident(s[i])
                    || (s[i] == '.' && s.get(i + 1).is_some_and(|d| d.is_ascii_digit())))
            {
                i += 1;
            }
        } else if ident(c) {
            let start = i;
            while i < s.len() && ident(s[i]) {
                i += 1;
            }
            let word: String = s[start..i].iter().collect();
            // Raw strings r"…", r#"…"#, br"…": skip to the matching quote and hashes.
            if (word == "r" || word == "br") && matches!(s.get(i), Some('"' | '#')) {
                let hashes = s[i..].iter().take_while(|&&h| h == '#').count();
                if s.get(i + hashes) == Some(&'"') {
                    i += hashes + 1;
                    let close: Vec<char> = std::iter::once('"')
                        .chain(std::iter::repeat_n('#', hashes))
                        .collect();
                    skip_to(&mut i, &mut line, &close);
                    continue;
                }
            }
            if word == "b" && s.get(i) == Some(&'\'') {
                // A byte literal b'x': the quote is handled as a char literal next.
                continue;
            }
            out.push((Tok::Ident(word), line));
        } else if c == ':' && next == Some(':') {
            out.push((Tok::Path, line));
            i += 2;
        } else {
            out.push((Tok::Punct(c), line));
            i += 1;
        }
    }
    out
}

/// The module path of a source file relative to the crate's `src/`: `lib.rs` is the root,
/// `a.rs` and `a/mod.rs` are `a`, `a/b.rs` is `a::b`.
fn module_of(file: &str) -> Vec<String> {
    let mut parts: Vec<String> = file
        .trim_end_matches(".rs")
        .split('/')
        .map(String::from)
        .collect();
    if matches!(
        parts.last().map(String::as_str),
        Some("lib" | "main" | "mod")
    ) {
        parts.pop();
    }
    parts
}

/// One path a file names: the module it is named from, the path's segments as written, the
/// name a `use` binds it to (none for a glob or a path in code), and its line.
struct Mention {
    from: Vec<String>,
    segments: Vec<String>,
    binds: Option<String>,
    line: usize,
}

/// Parses a `use` tree at `toks[*i..]` (after `use`, up to `;`): every leaf path, prefixed by
/// `prefix`, with the name it binds (`None` for a glob).
fn use_tree(
    toks: &[(Tok, usize)],
    i: &mut usize,
    prefix: Vec<String>,
    out: &mut Vec<(Vec<String>, Option<String>)>,
) {
    let mut path = prefix;
    loop {
        match toks.get(*i).map(|t| &t.0) {
            Some(Tok::Path) => *i += 1,
            Some(Tok::Punct('*')) => {
                *i += 1;
                out.push((path, None));
                return;
            }
            Some(Tok::Punct('{')) => {
                *i += 1;
                loop {
                    match toks.get(*i).map(|t| &t.0) {
                        Some(Tok::Punct('}')) | None => {
                            *i += 1;
                            return;
                        }
                        Some(Tok::Punct(',')) => *i += 1,
                        _ => use_tree(toks, i, path.clone(), out),
                    }
                }
            }
            Some(Tok::Ident(w)) => {
                path.push(w.clone());
                *i += 1;
                if toks.get(*i).map(|t| &t.0) == Some(&Tok::Path) {
                    continue;
                }
                let mut name = path.last().cloned();
                if toks.get(*i).map(|t| &t.0) == Some(&Tok::Ident("as".into())) {
                    name = match toks.get(*i + 1) {
                        Some((Tok::Ident(a), _)) => Some(a.clone()),
                        _ => None,
                    };
                    *i += 2;
                }
                // `a::{self, B}` names the module `a` itself.
                if path.last().map(String::as_str) == Some("self") && path.len() > 1 {
                    path.pop();
                    if name.as_deref() == Some("self") {
                        name = path.last().cloned();
                    }
                }
                out.push((path, name));
                return;
            }
            _ => return,
        }
    }
}

/// Every path `src` (the file of module `module`) names, and the inline modules it declares.
fn mentions(module: &[String], src: &str) -> (Vec<Mention>, Vec<Vec<String>>) {
    let toks = tokens(src);
    let word = |i: usize| match toks.get(i) {
        Some((Tok::Ident(w), _)) => Some(w.as_str()),
        _ => None,
    };
    let (mut out, mut inline) = (Vec::new(), Vec::new());
    // Inline `mod name { … }` blocks open at brace depth `d`: (name, d).
    let mut stack: Vec<(String, usize)> = Vec::new();
    let mut depth = 0;
    let mut i = 0;
    while i < toks.len() {
        let here: Vec<String> = module
            .iter()
            .cloned()
            .chain(stack.iter().map(|m| m.0.clone()))
            .collect();
        let line = toks[i].1;
        match &toks[i].0 {
            Tok::Punct('{') => depth += 1,
            Tok::Punct('}') => {
                depth -= 1;
                if stack.last().is_some_and(|m| m.1 == depth) {
                    stack.pop();
                }
            }
            Tok::Ident(w) if w == "mod" => {
                if let (Some(name), Some((Tok::Punct('{'), _))) = (word(i + 1), toks.get(i + 2)) {
                    stack.push((name.to_string(), depth));
                    let mut m = here.clone();
                    m.push(name.to_string());
                    inline.push(m);
                    depth += 1;
                    i += 3;
                    continue;
                }
            }
            Tok::Ident(w) if w == "use" => {
                i += 1;
                let mut leaves = Vec::new();
                use_tree(&toks, &mut i, Vec::new(), &mut leaves);
                // A `use` in a function body binds no name of the module.
                let module_level = depth == stack.last().map_or(0, |m| m.1 + 1);
                for (segments, binds) in leaves {
                    out.push(Mention {
                        from: here.clone(),
                        segments,
                        binds: binds.filter(|_| module_level),
                        line,
                    });
                }
                continue;
            }
            Tok::Ident(w)
                if matches!(w.as_str(), "crate" | "super" | "self")
                    && toks.get(i + 1).map(|t| &t.0) == Some(&Tok::Path)
                    && (i == 0 || toks[i - 1].0 != Tok::Path) =>
            {
                // A path in code: `crate::a::b(…)`, `super::X`.
                let mut segments = vec![w.clone()];
                let mut j = i + 1;
                while toks.get(j).map(|t| &t.0) == Some(&Tok::Path) {
                    match word(j + 1) {
                        Some(next) => segments.push(next.to_string()),
                        None => break,
                    }
                    j += 2;
                }
                out.push(Mention {
                    from: here,
                    segments,
                    binds: None,
                    line,
                });
                i = j;
                continue;
            }
            _ => {}
        }
        i += 1;
    }
    (out, inline)
}

/// Whether module `a` is `b` or one of its ancestors (`[]`, the crate root, is every module's).
fn is_ancestor(a: &[String], b: &[String]) -> bool {
    a.len() <= b.len() && a == &b[..a.len()]
}

/// An import from one file to another: the importing file's line, and the path as written.
#[derive(Clone, Debug)]
struct Edge {
    line: usize,
    path: String,
}

/// The file import graph of a crate: for each file (relative to `src/`), the files it
/// imports and where. `files` maps each file's path relative to `src/` to its source.
fn import_graph(files: &BTreeMap<String, String>) -> BTreeMap<String, BTreeMap<String, Edge>> {
    let by_module: BTreeMap<Vec<String>, String> =
        files.keys().map(|f| (module_of(f), f.clone())).collect();
    let parsed: BTreeMap<&String, (Vec<Mention>, Vec<Vec<String>>)> = files
        .iter()
        .map(|(f, src)| (f, mentions(&module_of(f), src)))
        .collect();
    let mut modules: BTreeSet<Vec<String>> = by_module.keys().cloned().collect();
    modules.extend(parsed.values().flat_map(|p| p.1.iter().cloned()));

    // A path as written, made absolute from the module it is written in; `None`: another crate.
    let absolute = |from: &[String], segments: &[String]| -> Option<Vec<String>> {
        let first = segments.first()?;
        let (base, rest) = match first.as_str() {
            "crate" => (Vec::new(), &segments[1..]),
            "self" => (from.to_vec(), &segments[1..]),
            "super" => {
                let ups = segments.iter().take_while(|s| *s == "super").count();
                (
                    from[..from.len().checked_sub(ups)?].to_vec(),
                    &segments[ups..],
                )
            }
            _ => {
                let mut child = from.to_vec();
                child.push(first.clone());
                if !modules.contains(&child) {
                    return None;
                }
                (from.to_vec(), segments)
            }
        };
        Some(base.into_iter().chain(rest.iter().cloned()).collect())
    };
    // What each `use` binds, by (module, name): the absolute path it stands for.
    let mut bindings: BTreeMap<(Vec<String>, String), Option<Vec<String>>> = BTreeMap::new();
    for (mentions, _) in parsed.values() {
        for m in mentions {
            if let Some(name) = &m.binds {
                bindings.insert(
                    (m.from.clone(), name.clone()),
                    absolute(&m.from, &m.segments),
                );
            }
        }
    }
    // Follows re-exports to the file that defines the item; `None`: another crate.
    let defining_file = |mut path: Vec<String>| -> Option<&String> {
        'follow: for _ in 0..32 {
            for k in 1..=path.len() {
                let key = (path[..k - 1].to_vec(), path[k - 1].clone());
                if let Some(target) = bindings.get(&key) {
                    let target = target.clone()?;
                    if target.len() < k || target[..k] != path[..k] {
                        path = target
                            .into_iter()
                            .chain(path[k..].iter().cloned())
                            .collect();
                        continue 'follow;
                    }
                }
            }
            break;
        }
        (0..=path.len())
            .rev()
            .find_map(|k| by_module.get(&path[..k]))
    };

    let mut graph: BTreeMap<String, BTreeMap<String, Edge>> = BTreeMap::new();
    for (file, (mentions, _)) in &parsed {
        let edges = graph.entry((*file).clone()).or_default();
        for m in mentions {
            let Some(path) = absolute(&m.from, &m.segments) else {
                continue;
            };
            // A file that imports its own ancestor's items (`super::Dataset` from
            // `dataset/mod.rs`, `crate::train::f` from `train/plain.rs`) while the ancestor
            // declares and imports it is ordinary Rust, not a circle: the parent is the
            // namespace its children live in.
            if let Some(to) = defining_file(path)
                && to != *file
                && !is_ancestor(&module_of(to), &m.from)
            {
                edges.entry(to.clone()).or_insert(Edge {
                    line: m.line,
                    path: m.segments.join("::"),
                });
            }
        }
    }
    graph
}

/// The import circles of `graph`, each written `a.rs:12 (crate::b::X) → b.rs:3 (crate::a::Y)
/// → a.rs`: for each group of files that reach each other, the files and the shortest circle
/// through each of them (circles that are one another's rotations once). Empty: no circle.
fn cycles(graph: &BTreeMap<String, BTreeMap<String, Edge>>) -> Vec<String> {
    let reach = |from: &String| -> BTreeSet<String> {
        let mut seen = BTreeSet::new();
        let mut todo = vec![from.clone()];
        while let Some(f) = todo.pop() {
            for to in graph.get(&f).into_iter().flat_map(|e| e.keys()) {
                if seen.insert(to.clone()) {
                    todo.push(to.clone());
                }
            }
        }
        seen
    };
    let reachable: BTreeMap<&String, BTreeSet<String>> =
        graph.keys().map(|f| (f, reach(f))).collect();
    // Breadth first from `start` back to it, within `group`: the files of a shortest circle.
    let shortest = |start: &String, group: &BTreeSet<&String>| -> Vec<String> {
        let mut parent: BTreeMap<&String, &String> = BTreeMap::new();
        let mut queue = std::collections::VecDeque::from([start]);
        while let Some(f) = queue.pop_front() {
            for to in graph[f].keys() {
                if to == start {
                    let mut chain = vec![f.clone()];
                    while let Some(p) = parent.get(chain.last().unwrap()) {
                        chain.push((*p).clone());
                    }
                    chain.reverse();
                    return chain;
                }
                if group.contains(to) && !parent.contains_key(to) {
                    parent.insert(to, f);
                    queue.push_back(to);
                }
            }
        }
        unreachable!("{start} is in a circle")
    };
    let mut done = BTreeSet::new();
    let mut out = Vec::new();
    for start in graph.keys() {
        if done.contains(start) || !reachable[start].contains(start) {
            continue;
        }
        let group: BTreeSet<&String> = reachable[start]
            .iter()
            .filter(|f| reachable.get(f).is_some_and(|r| r.contains(start)))
            .collect();
        done.extend(group.iter().map(|f| (*f).clone()));
        let names: Vec<&str> = group.iter().map(|f| f.as_str()).collect();
        out.push(format!(
            "{} files import each other: {}",
            group.len(),
            names.join(", ")
        ));
        let mut seen: BTreeSet<Vec<String>> = BTreeSet::new();
        for f in &group {
            let chain = shortest(f, &group);
            let mut key = chain.clone();
            key.sort();
            if !seen.insert(key) {
                continue;
            }
            let steps: Vec<String> = chain
                .iter()
                .zip(chain.iter().cycle().skip(1))
                .map(|(a, b)| {
                    let e = &graph[a][b];
                    format!("{a}:{} ({})", e.line, e.path)
                })
                .collect();
            out.push(format!("  {} → {f}", steps.join(" → ")));
        }
    }
    out
}

/// Every `.rs` file under `dir`, by its path relative to `root`.
fn read_sources(root: &Path, dir: &Path, out: &mut BTreeMap<String, String>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            read_sources(root, &path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            let rel = path
                .strip_prefix(root)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            out.insert(rel, std::fs::read_to_string(&path).unwrap());
        }
    }
}

/// The crates under `dir` (a crate's `src/`): each crate's files by their path relative to
/// `dir`, as [`import_graph`] reads them. A `src/` with both `lib.rs` and `main.rs` holds two
/// crates: the binary is `main.rs` and the modules it declares (`mod cmd;`: `cmd.rs`,
/// `cmd/`), the library the rest.
fn crates_in(dir: &Path) -> Vec<BTreeMap<String, String>> {
    let mut files = BTreeMap::new();
    read_sources(dir, dir, &mut files);
    let Some(main) = files
        .get("main.rs")
        .filter(|_| files.contains_key("lib.rs"))
    else {
        return vec![files];
    };
    let (_, declared) = mentions(&[], main);
    let toks = tokens(main);
    let mut bin_mods: Vec<String> = toks
        .windows(3)
        .filter_map(|w| match (&w[0].0, &w[1].0, &w[2].0) {
            (Tok::Ident(m), Tok::Ident(name), Tok::Punct(';')) if m == "mod" => Some(name.clone()),
            _ => None,
        })
        .collect();
    bin_mods.extend(declared.into_iter().filter_map(|m| m.first().cloned()));
    let in_bin = |f: &str| {
        f == "main.rs"
            || bin_mods
                .iter()
                .any(|m| f == format!("{m}.rs") || f.starts_with(&format!("{m}/")))
    };
    let (bin, lib): (BTreeMap<_, _>, BTreeMap<_, _>) =
        files.into_iter().partition(|(f, _)| in_bin(f));
    vec![lib, bin]
}

#[test]
fn no_source_file_imports_a_file_that_imports_it_back() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut found = Vec::new();
    let (mut files, mut edges) = (0, 0);
    for dir in [
        "env/src",
        "data/src",
        "learn/src",
        "track/src",
        "src",
        "python/src",
    ] {
        for (k, crate_files) in crates_in(&root.join(dir)).into_iter().enumerate() {
            let graph = import_graph(&crate_files);
            files += graph.len();
            edges += graph.values().map(BTreeMap::len).sum::<usize>();
            let name = if k == 0 {
                dir.to_string()
            } else {
                format!("{dir} (binary)")
            };
            found.extend(cycles(&graph).into_iter().map(|c| format!("{name}: {c}")));
        }
    }
    // The graph is the workspace's: a reader that found no imports would pass vacuously.
    assert!(files > 100 && edges > 200, "{files} files, {edges} imports");
    assert!(found.is_empty(), "import circles:\n{}", found.join("\n"));
}

/// A crate of `(file, source)` pairs, its circles.
fn circles_of(files: &[(&str, &str)]) -> Vec<String> {
    let files = files
        .iter()
        .map(|(f, s)| (f.to_string(), s.to_string()))
        .collect();
    cycles(&import_graph(&files))
}

#[test]
fn a_two_file_circle_is_named_and_one_way_imports_are_not() {
    let found = circles_of(&[
        ("lib.rs", "mod a; mod b;"),
        ("a.rs", "use crate::b::B;\npub struct A;"),
        ("b.rs", "use crate::a::A;\npub struct B;"),
    ]);
    assert_eq!(
        found,
        [
            "2 files import each other: a.rs, b.rs",
            "  a.rs:1 (crate::b::B) → b.rs:1 (crate::a::A) → a.rs"
        ]
    );
    let found = circles_of(&[
        ("lib.rs", "mod a; mod b;"),
        ("a.rs", "use crate::b::B;\npub struct A;"),
        ("b.rs", "pub struct B;"),
    ]);
    assert!(found.is_empty(), "{found:?}");
}

#[test]
fn a_binary_beside_a_library_is_a_crate_of_its_own() {
    let dir = std::env::temp_dir().join(format!("insideout-imports-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("cmd")).unwrap();
    let write = |f: &str, s: &str| std::fs::write(dir.join(f), s).unwrap();
    write("lib.rs", "pub mod a;");
    write("a.rs", "pub struct A;");
    write("main.rs", "mod cmd;\nuse crate::cmd::run;");
    write("cmd/mod.rs", "pub fn run() {}");
    let crates = crates_in(&dir);
    std::fs::remove_dir_all(&dir).unwrap();
    let names: Vec<Vec<&String>> = crates.iter().map(|c| c.keys().collect()).collect();
    assert_eq!(
        names,
        [vec!["a.rs", "lib.rs"], vec!["cmd/mod.rs", "main.rs"]]
    );
}

#[test]
fn circles_are_found_through_every_form_of_path() {
    let lib = "mod a; mod b; mod c; mod d;";
    // Nested braces and a rename; a longer circle; a path in code; `super::` from a child file.
    for (a, b) in [
        ("use crate::{b::{X as Y}, c};", "use crate::a::Z;"),
        // A use over several lines, after a doc comment that names a path.
        (
            "use crate::{\n    b::{\n        X,\n    },\n};\n/// [`crate::d::D`]",
            "use crate::a::Z;",
        ),
        ("pub use crate::b::X;", "fn f() { crate::c::g(); }"),
        ("fn f() -> crate::b::X { todo!() }", "use super::a::{self};"),
    ] {
        let c = "use crate::a::W;";
        let found = circles_of(&[
            ("lib.rs", lib),
            ("a.rs", a),
            ("b.rs", b),
            ("c.rs", c),
            ("d.rs", ""),
        ]);
        assert!(
            found[0].starts_with("3 files") || found[0].starts_with("2 files"),
            "{found:?}"
        );
        assert!(found[1].starts_with("  a.rs:1 ("), "{a} / {b}: {found:?}");
    }
    // Two children of one mod.rs that import each other through the parent's re-exports.
    let found = circles_of(&[
        ("lib.rs", "mod p;"),
        ("p/mod.rs", "mod q; mod r; pub use q::Q; pub use r::R;"),
        ("p/q.rs", "use super::R; pub struct Q;"),
        ("p/r.rs", "use super::Q; pub struct R;"),
    ]);
    assert_eq!(
        found,
        [
            "2 files import each other: p/q.rs, p/r.rs",
            "  p/q.rs:1 (super::R) → p/r.rs:1 (super::Q) → p/q.rs"
        ]
    );
}

#[test]
fn what_is_not_an_import_makes_no_circle() {
    let found = circles_of(&[
        // The root re-exports every file; files that import its re-exports import the
        // defining file, not the root.
        (
            "lib.rs",
            "mod a; mod b; mod p; pub use a::A; pub use b::B; pub mod prelude { pub use crate::{A, B}; }",
        ),
        ("a.rs", "use crate::B; pub struct A;"),
        // A child that imports its parent's own item, while the parent imports the child.
        ("p/mod.rs", "mod q; use q::Q; pub struct P;"),
        ("p/q.rs", "use super::P; pub struct Q;"),
        (
            "b.rs",
            concat!(
                "use crate::prelude::B as _;\n",
                "/// [`crate::a::A`] in a doc comment\n",
                "// crate::a::A in a comment /* nested */\n",
                "/* block crate::a::A /* nested */ crate::a::A */\n",
                "const S: &str = \"crate::a::A\"; const R: &str = r#\"crate::a::A \" \"#;\n",
                "const Q: char = '\"'; fn f<'a>(x: &'a str) -> &'a str { x }\n",
                "pub struct B;\n",
                // A test module's `super` is the file itself.
                "#[cfg(test)] mod tests { use super::*; use super::super::b::B; }\n",
            ),
        ),
    ]);
    assert!(found.is_empty(), "{found:?}");
}
