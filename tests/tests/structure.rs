//! The house rules a newcomer relies on, checked on the source tree: no Rust file longer
//! than 600 lines (golden fixtures and build output excluded), and no two files of a crate
//! that import each other (`use crate::..`, `use super::..` and inline `crate::`/`super::`
//! paths, resolved to the file that defines the module; the crate root, which re-exports,
//! and a file's own `mod tests` are not counted).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const MAX_LINES: usize = 600;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

/// Every `.rs` file of the repository but build output, golden fixtures and what
/// `embedded/qemu-test.sh` generates (`embedded/robot`, a model crate `skyarm gen` writes).
fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        if path.is_dir() {
            let generated = path.ends_with("embedded/robot") || path.ends_with("embedded/io");
            if !generated && !matches!(name.as_str(), "target" | ".git" | "fixtures" | "node_modules") {
                sources(&path, out);
            }
        } else if name.ends_with(".rs") {
            out.push(path);
        }
    }
}

#[test]
fn no_source_file_is_longer_than_600_lines() {
    let mut files = Vec::new();
    sources(&root(), &mut files);
    assert!(files.len() > 50, "found the sources ({} files)", files.len());
    let long: Vec<String> = files
        .iter()
        .filter_map(|f| {
            let n = std::fs::read_to_string(f).unwrap().lines().count();
            (n > MAX_LINES).then(|| format!("{} ({n} lines)", f.strip_prefix(root()).unwrap().display()))
        })
        .collect();
    assert!(long.is_empty(), "files over {MAX_LINES} lines: {long:?}");
}

/// A crate's modules: module path (`a::b`) -> its file, for the `src/` of one crate.
fn modules(src: &Path) -> BTreeMap<Vec<String>, PathBuf> {
    let mut files = Vec::new();
    sources(src, &mut files);
    files
        .into_iter()
        .map(|f| {
            let rel = f.strip_prefix(src).unwrap().with_extension("");
            let mut path: Vec<String> = rel.iter().map(|s| s.to_string_lossy().to_string()).collect();
            if matches!(path.last().map(String::as_str), Some("mod" | "lib" | "main")) {
                path.pop();
            }
            (path, f)
        })
        .collect()
}

/// `use` trees expanded into paths: `super::{a, b::c}` -> `super::a`, `super::b::c`.
fn expand(tree: &str, prefix: &str, out: &mut Vec<String>) {
    let tree = tree.trim();
    if let Some(open) = tree.find('{') {
        let head = format!("{prefix}{}", &tree[..open]);
        let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
        let (mut depth, mut start) = (0, 0);
        for (i, ch) in inner.char_indices() {
            match ch {
                '{' => depth += 1,
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    expand(&inner[start..i], &head, out);
                    start = i + 1;
                }
                _ => {}
            }
        }
        expand(&inner[start..], &head, out);
    } else if !tree.is_empty() {
        out.push(format!("{prefix}{tree}"));
    }
}

/// The `crate::`/`super::` paths a file names, up to its `mod tests`.
fn paths(text: &str) -> Vec<String> {
    let text = text.split("\nmod tests {").next().unwrap();
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(i) = rest.find("use ") {
        let after = &rest[i + 4..];
        let end = after.find(';').unwrap_or(after.len());
        let starts_word = i == 0 || !rest.as_bytes()[i - 1].is_ascii_alphanumeric() && rest.as_bytes()[i - 1] != b'_';
        if starts_word && (after.starts_with("crate::") || after.starts_with("super::")) {
            expand(&after[..end], "", &mut out);
        }
        rest = &after[end.min(after.len())..];
    }
    let bytes = text.as_bytes();
    for anchor in ["crate::", "super::"] {
        for (i, _) in text.match_indices(anchor) {
            if i > 0 && (bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_' || bytes[i - 1] == b'$') {
                continue;
            }
            let end = text[i..].find(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == ':')).map_or(text.len(), |e| i + e);
            out.push(text[i..end].trim_end_matches(':').to_string());
        }
    }
    out
}

/// The module a path from `from` (a module path; `is_dir_module` for a `mod.rs`) lands in.
fn resolve(path: &str, from: &[String], known: &BTreeMap<Vec<String>, PathBuf>) -> Option<Vec<String>> {
    let mut segments: Vec<&str> = path.split("::").map(str::trim).filter(|s| !s.is_empty()).collect();
    let mut base: Vec<String> = match segments.first() {
        Some(&"crate") => Vec::new(),
        Some(&"super") => from[..from.len().checked_sub(1)?].to_vec(),
        _ => return None,
    };
    segments.remove(0);
    while segments.first() == Some(&"super") {
        base.pop();
        segments.remove(0);
    }
    let mut best = known.contains_key(&base).then(|| base.clone());
    for s in segments {
        base.push(s.to_string());
        if known.contains_key(&base) {
            best = Some(base.clone());
        }
    }
    best
}

#[test]
fn no_two_files_import_each_other() {
    let root = root();
    let mut circles = Vec::new();
    let mut crates = 0;
    for manifest in [
        "model",
        "model-spec",
        "codegen",
        "generated",
        "study-models",
        "controller",
        "sim",
        "replay",
        "cli",
        "cli/bin",
        "capi",
        "tests",
        "embedded",
        "python",
        "python/core",
    ] {
        let src = root.join(manifest).join("src");
        if !src.is_dir() {
            continue;
        }
        crates += 1;
        let known = modules(&src);
        let mut edges: BTreeSet<(Vec<String>, Vec<String>)> = BTreeSet::new();
        for (module, file) in &known {
            let text = std::fs::read_to_string(file).unwrap();
            // `super` of a file `a/b.rs` is `a`; of `a/mod.rs` (module `a`) it is `a`'s parent:
            // both are `module` minus its last segment.
            for p in paths(&text) {
                if let Some(to) = resolve(&p, module, &known)
                    && &to != module
                    && !to.is_empty()
                    && !module.is_empty()
                {
                    edges.insert((module.clone(), to));
                }
            }
        }
        for (a, b) in &edges {
            if a < b && edges.contains(&(b.clone(), a.clone())) {
                circles.push(format!("{manifest}: {} <-> {}", known[a].display(), known[b].display()));
            }
        }
    }
    assert!(crates >= 10, "found the crates ({crates})");
    assert!(circles.is_empty(), "files that import each other: {circles:#?}");
}

#[test]
fn the_import_reader_sees_groups_and_inline_paths() {
    let text = "use super::{plot, setup::{a, b}};\nuse crate::x::Y;\nfn f() { super::shard::Shard::new(); }\nmod tests {\nuse super::*;\n}";
    let got = paths(text);
    for want in ["super::plot", "super::setup::a", "super::setup::b", "crate::x::Y", "super::shard::Shard::new"] {
        assert!(got.iter().any(|g| g == want), "{want} in {got:?}");
    }
    let known: BTreeMap<Vec<String>, PathBuf> =
        [(vec!["a".to_string()], PathBuf::from("a.rs")), (vec!["a".into(), "b".into()], PathBuf::from("a/b.rs"))].into_iter().collect();
    assert_eq!(resolve("super::Thing", &["a".into(), "b".into()], &known), Some(vec!["a".to_string()]));
    assert_eq!(resolve("crate::a::b::f", &["c".into()], &known), Some(vec!["a".to_string(), "b".to_string()]));
}
