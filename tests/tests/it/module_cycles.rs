//! No crate of the workspace has modules that import each other in a
//! circle of three or more (two modules that know each other are allowed:
//! a type and its error, say).
//!
//! Read from the source, as text: every file of a crate's `src/` is a
//! module (`a/b.rs` and `a/b/mod.rs` are `a::b`); every `crate::…`,
//! `super::…` and `self::…` path in its code (`use` lines included, braces
//! expanded) is an arrow to the module it names, through the `pub use`
//! re-exports of a module's file (`crate::books::Collector`, re-exported by
//! `books/mod.rs` from `collector`, is an arrow to `books::collector`).
//! Test code is left out: `#[cfg(test)]` blocks, and files that only tests
//! declare; so are a module's uses of its ancestors (the files that declare
//! it and hand its names on). The strongly connected components of that
//! graph of three files or more are the circles.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Module path (`["books", "collector"]`, `[]` for the crate root) → file.
type Modules = BTreeMap<Vec<String>, PathBuf>;

fn workspace() -> PathBuf {
    test_support::repo::root()
}

/// Every crate's `src` folder, from the workspace's member list.
fn crate_sources() -> Vec<PathBuf> {
    let root = workspace();
    let manifest = std::fs::read_to_string(root.join("Cargo.toml")).unwrap();
    let start = manifest.find("members = [").expect("a members list");
    let end = start + manifest[start..].find(']').unwrap();
    manifest[start..end]
        .split('"')
        .skip(1)
        .step_by(2)
        .map(|m| root.join(m).join("src"))
        .filter(|src| src.is_dir())
        .collect()
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut parts: Vec<String> = rel
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    if matches!(
        parts.last().map(String::as_str),
        Some("mod" | "lib" | "main")
    ) {
        parts.pop();
    }
    parts
}

/// The code of a file without comments and `#[cfg(test)]` items.
fn code(text: &str) -> String {
    let mut out = String::new();
    let mut skip_depth: Option<i32> = None;
    let mut depth = 0i32;
    let mut pending_test = false;
    for line in text.lines() {
        let line = match line.find("//") {
            Some(i) => &line[..i],
            None => line,
        };
        let trimmed = line.trim();
        if trimmed.starts_with("#[cfg(test)]") {
            pending_test = true;
            continue;
        }
        let opens = line.matches('{').count() as i32;
        let closes = line.matches('}').count() as i32;
        if pending_test && trimmed.starts_with("#[") {
            continue; // more attributes of the test item
        }
        if pending_test && !trimmed.is_empty() {
            pending_test = false;
            if trimmed.ends_with(';') {
                continue; // `mod tests;`
            }
            skip_depth = Some(depth);
        }
        depth += opens - closes;
        if let Some(d) = skip_depth {
            if depth <= d && (opens > 0 || closes > 0) {
                skip_depth = None;
            }
            continue;
        }
        out.push_str(line);
        out.push('\n');
    }
    out
}

/// Modules a file declares only under `#[cfg(test)]` (their files are
/// test code).
fn test_only_children(text: &str) -> Vec<String> {
    let lines: Vec<&str> = text.lines().map(str::trim).collect();
    let mut out = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        if l.starts_with("#[cfg(test)]") {
            let mut j = i + 1;
            while j < lines.len() && lines[j].starts_with("#[") {
                // `#[path = "x.rs"]` names the file.
                if let Some(p) = lines[j].strip_prefix("#[path = \"") {
                    out.push(
                        p.trim_end_matches("\"]")
                            .trim_end_matches(".rs")
                            .to_string(),
                    );
                }
                j += 1;
            }
            if let Some(rest) = lines.get(j).and_then(|l| {
                l.strip_prefix("mod ")
                    .or_else(|| l.strip_prefix("pub(crate) mod "))
            }) && let Some(name) = rest.strip_suffix(';')
            {
                out.push(name.trim().to_string());
            }
        }
    }
    out
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// Every path starting with `crate`, `super` or `self` in `code`, braces
/// of `use` groups expanded: `crate::a::{b, c::D}` gives `crate::a::b` and
/// `crate::a::c::D`.
fn paths(code: &str) -> Vec<Vec<String>> {
    let chars: Vec<char> = code.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let starts = ["crate::", "super::", "self::"]
            .iter()
            .find(|p| chars[i..].starts_with(&p.chars().collect::<Vec<_>>()));
        if let Some(p) = starts
            && (i == 0 || !is_ident(chars[i - 1]) && chars[i - 1] != ':')
        {
            let (found, next) = parse_path(&chars, i, Vec::new());
            out.extend(found);
            i = next.max(i + p.len());
        } else {
            i += 1;
        }
    }
    out
}

/// Parses a path (with groups) from `i`; returns the paths and the index after.
fn parse_path(chars: &[char], mut i: usize, prefix: Vec<String>) -> (Vec<Vec<String>>, usize) {
    let mut segs = prefix;
    loop {
        while i < chars.len() && chars[i].is_whitespace() {
            i += 1;
        }
        if i < chars.len() && chars[i] == '{' {
            let mut found = Vec::new();
            i += 1;
            loop {
                while i < chars.len() && (chars[i].is_whitespace() || chars[i] == ',') {
                    i += 1;
                }
                if i >= chars.len() || chars[i] == '}' {
                    return (found, i + 1);
                }
                let (more, next) = parse_path(chars, i, segs.clone());
                found.extend(more);
                if next <= i {
                    return (found, i + 1);
                }
                i = next;
            }
        }
        let start = i;
        while i < chars.len() && is_ident(chars[i]) {
            i += 1;
        }
        if i == start {
            return (vec![segs], i);
        }
        segs.push(chars[start..i].iter().collect());
        if chars[i..].starts_with(&[':', ':']) {
            i += 2;
        } else {
            return (vec![segs], i);
        }
    }
}

/// The `pub use …` re-exports of a module file: Name → the path it comes
/// from (`pub use collector::Collector` gives Collector → `collector`;
/// paths may start with `crate`, `self` or `super`).
fn reexports(code: &str) -> BTreeMap<String, Vec<String>> {
    let mut map = BTreeMap::new();
    for stmt in code.split(';') {
        let Some(rest) = stmt.trim().strip_prefix("pub use ") else {
            continue;
        };
        let chars: Vec<char> = rest.chars().collect();
        for mut path in parse_path(&chars, 0, Vec::new()).0 {
            if path.len() >= 2
                && let Some(name) = path.pop()
            {
                map.insert(name, path);
            }
        }
    }
    map
}

/// The module `path` (of module `here`) names: its longest prefix that is
/// a module, following re-exports (a few levels deep).
fn resolve(
    path: &[String],
    here: &[String],
    modules: &Modules,
    exports: &BTreeMap<Vec<String>, BTreeMap<String, Vec<String>>>,
) -> Option<Vec<String>> {
    resolve_in(path, here, modules, exports, 4)
}

fn resolve_in(
    path: &[String],
    here: &[String],
    modules: &Modules,
    exports: &BTreeMap<Vec<String>, BTreeMap<String, Vec<String>>>,
    depth: u32,
) -> Option<Vec<String>> {
    let (mut base, mut rest): (Vec<String>, &[String]) = match path.first()?.as_str() {
        "crate" => (Vec::new(), &path[1..]),
        "self" => (here.to_vec(), &path[1..]),
        "super" => (here[..here.len().saturating_sub(1)].to_vec(), &path[1..]),
        // A relative path inside a re-export: from `here`.
        _ => (here.to_vec(), path),
    };
    while rest.first().is_some_and(|s| s == "super") {
        base.pop();
        rest = &rest[1..];
    }
    for (i, seg) in rest.iter().enumerate() {
        let mut next = base.clone();
        next.push(seg.clone());
        if modules.contains_key(&next) {
            base = next;
            continue;
        }
        if depth > 0
            && let Some(from) = exports.get(&base).and_then(|e| e.get(seg))
        {
            let mut again = from.clone();
            again.push(seg.clone());
            again.extend(rest[i + 1..].iter().cloned());
            if let Some(found) = resolve_in(&again, &base, modules, exports, depth - 1) {
                return Some(found);
            }
        }
        break;
    }
    Some(base)
}

/// Strongly connected components (Tarjan) of size ≥ 3.
fn circles(edges: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) -> Vec<Vec<Vec<String>>> {
    struct T<'a> {
        edges: &'a BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        index: BTreeMap<Vec<String>, usize>,
        low: BTreeMap<Vec<String>, usize>,
        stack: Vec<Vec<String>>,
        on: BTreeSet<Vec<String>>,
        out: Vec<Vec<Vec<String>>>,
    }
    fn visit(t: &mut T<'_>, v: &Vec<String>) {
        let n = t.index.len();
        t.index.insert(v.clone(), n);
        t.low.insert(v.clone(), n);
        t.stack.push(v.clone());
        t.on.insert(v.clone());
        for w in t.edges.get(v).into_iter().flatten() {
            if !t.index.contains_key(w) {
                visit(t, w);
                let lw = t.low[w];
                let lv = t.low.get_mut(v).unwrap();
                *lv = (*lv).min(lw);
            } else if t.on.contains(w) {
                let iw = t.index[w];
                let lv = t.low.get_mut(v).unwrap();
                *lv = (*lv).min(iw);
            }
        }
        if t.low[v] == t.index[v] {
            let mut comp = Vec::new();
            while let Some(w) = t.stack.pop() {
                t.on.remove(&w);
                let done = &w == v;
                comp.push(w);
                if done {
                    break;
                }
            }
            if comp.len() >= 3 {
                t.out.push(comp);
            }
        }
    }
    let mut t = T {
        edges,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in edges.keys() {
        if !t.index.contains_key(v) {
            visit(&mut t, v);
        }
    }
    t.out
}

/// The import graph of the crate whose sources are in `src`.
fn graph(src: &Path) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let texts: BTreeMap<PathBuf, String> = (files.iter())
        .map(|f| (f.clone(), std::fs::read_to_string(f).unwrap()))
        .collect();
    // Files only tests declare are test code.
    let mut test_files = BTreeSet::new();
    for (f, text) in &texts {
        let here = module_of(src, f);
        for child in test_only_children(text) {
            let mut m = here.clone();
            if f.file_name()
                .is_some_and(|n| n != "mod.rs" && n != "lib.rs" && n != "main.rs")
            {
                // `a.rs` declaring `mod tests;` lives in `a/tests.rs`; with
                // `#[path]` beside it.
                let beside = f.with_file_name(format!("{child}.rs"));
                if beside.exists() {
                    test_files.insert(beside);
                    continue;
                }
            }
            m.push(child);
            test_files.extend(files.iter().filter(|g| module_of(src, g) == m).cloned());
        }
    }
    let modules: Modules = (files.iter())
        .filter(|f| !test_files.contains(*f))
        .map(|f| (module_of(src, f), f.clone()))
        .collect();
    let exports: BTreeMap<Vec<String>, BTreeMap<String, Vec<String>>> = (modules.iter())
        .map(|(m, f)| (m.clone(), reexports(&code(&texts[f]))))
        .collect();
    let mut edges: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    for (m, f) in &modules {
        let entry = edges.entry(m.clone()).or_default();
        for p in paths(&code(&texts[f])) {
            if let Some(target) = resolve(&p, m, &modules, &exports)
                && &target != m
                && !m.starts_with(&target)
            {
                entry.insert(target);
            }
        }
    }
    edges
}

#[test]
fn no_crate_has_an_import_circle_of_three_or_more_modules() {
    let sources = crate_sources();
    assert!(sources.len() >= 10, "members found: {sources:?}");
    let mut found = Vec::new();
    let mut arrows = 0;
    for src in &sources {
        let g = graph(src);
        arrows += g.values().map(BTreeSet::len).sum::<usize>();
        for c in circles(&g) {
            let names: Vec<String> = c.iter().map(|m| m.join("::")).collect();
            found.push(format!("{}: {}", src.display(), names.join(" -> ")));
        }
    }
    assert!(arrows > 100, "the reader found only {arrows} imports");
    assert!(found.is_empty(), "import circles:\n{}", found.join("\n"));
}

#[test]
fn the_reader_finds_a_circle_it_is_shown() {
    // Three modules in a ring, written as the crates write them.
    let dir = std::env::temp_dir().join(format!("baton-cycles-{}", std::process::id()));
    let src = dir.join("src");
    std::fs::create_dir_all(src.join("b")).unwrap();
    std::fs::write(
        src.join("lib.rs"),
        "pub mod a;\npub mod b;\npub use b::c::C;\n",
    )
    .unwrap();
    std::fs::write(src.join("a.rs"), "use crate::C;\npub struct A;\n").unwrap();
    std::fs::write(src.join("b/mod.rs"), "pub mod c;\npub use c::C;\n").unwrap();
    std::fs::write(
        src.join("b/c.rs"),
        "use super::super::a::A;\npub struct C;\n#[cfg(test)]\nmod tests {\n    use crate::b;\n}\n",
    )
    .unwrap();
    std::fs::write(src.join("b/d.rs"), "use crate::{a::A, b::c::{self, C}};\n").unwrap();
    let g = graph(&src);
    let a = vec!["a".to_string()];
    let c = vec!["b".to_string(), "c".to_string()];
    assert!(
        g[&a].contains(&c),
        "crate::C resolves through the re-export: {g:?}"
    );
    assert!(g[&c].contains(&a), "{g:?}");
    // a and b::c form a circle of two: allowed.
    assert!(circles(&g).is_empty(), "{g:?}");
    // b::d -> a -> b::c -> b::d makes three.
    std::fs::write(
        src.join("b/c.rs"),
        "use super::super::a::A;\nuse super::d;\n",
    )
    .unwrap();
    let g = graph(&src);
    assert_eq!(circles(&g).len(), 1, "{g:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}
