//! ARCHITECTURE.md and the source kept in step, by reading both: every path the document names
//! exists, and every source file is named in its crate's section; its crate graph is the
//! workspace manifests' dependency graph, arrow for arrow; and no two source files of a crate
//! import each other.
//!
//! "Imports" is read from the text: `use` trees and `crate::`/`super::`/`self::` paths, each
//! resolved to the deepest module file it names, and a name a module re-exports (`pub use`,
//! the crate root's above all) to the file that defines it, so that a cycle cannot hide behind
//! `crate::Name`. A module file's references to its own submodules are not counted: it declares
//! them, and re-exporting them is its job. So a cycle is two files, neither inside the other,
//! each of which reaches into the other.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn architecture() -> String {
    std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap()
}

/// The module path of every `.rs` file under `src` (`[]` for lib.rs or main.rs).
fn modules(src: &Path) -> BTreeMap<Vec<String>, PathBuf> {
    fn walk(dir: &Path, prefix: &[String], out: &mut BTreeMap<Vec<String>, PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            let name = path.file_stem().unwrap().to_string_lossy().to_string();
            if path.is_dir() {
                let mut inner = prefix.to_vec();
                inner.push(path.file_name().unwrap().to_string_lossy().to_string());
                walk(&path, &inner, out);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let mut module = prefix.to_vec();
                if !["mod", "lib", "main"].contains(&name.as_str()) {
                    module.push(name);
                }
                out.insert(module, path);
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(src, &[], &mut out);
    out
}

/// The code of a file without comments, string literals and its inline test module.
fn code_of(text: &str) -> String {
    let text = match text.find("#[cfg(test)]\nmod tests {") {
        Some(i) => &text[..i],
        None => text,
    };
    let mut out = String::new();
    for line in text.lines() {
        let mut in_string = false;
        let mut prev = ' ';
        let chars: Vec<char> = line.chars().collect();
        let mut i = 0;
        while i < chars.len() {
            let c = chars[i];
            if !in_string && c == '/' && chars.get(i + 1) == Some(&'/') {
                break;
            }
            if c == '"' && prev != '\\' {
                in_string = !in_string;
            } else if !in_string {
                out.push(c);
            }
            prev = if prev == '\\' && c == '\\' { ' ' } else { c };
            i += 1;
        }
        out.push('\n');
    }
    out
}

/// A `use` tree expanded into its paths: `super::{a::X, b}` is `super::a::X` and `super::b`.
fn expand(tree: &str, prefix: &str, out: &mut Vec<String>) {
    let tree = tree.trim();
    if let Some(open) = tree.find('{') {
        let head = tree[..open].trim().trim_end_matches("::");
        let body = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
        let base = join(prefix, head);
        let mut depth = 0;
        let mut start = 0;
        for (i, c) in body.char_indices() {
            match c {
                '{' => depth += 1,
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    expand(&body[start..i], &base, out);
                    start = i + 1;
                }
                _ => {}
            }
        }
        expand(&body[start..], &base, out);
    } else if !tree.is_empty() {
        let item = tree.split(" as ").next().unwrap().trim();
        out.push(join(prefix, item));
    }
}
fn join(prefix: &str, rest: &str) -> String {
    match (prefix.is_empty(), rest.is_empty()) {
        (true, _) => rest.to_string(),
        (_, true) => prefix.to_string(),
        _ => format!("{prefix}::{rest}"),
    }
}

/// Every path a piece of code names from `crate`, `super` or `self`: `use` trees expanded
/// (`use super::{a::X, b}` names `super::a::X` and `super::b`) and paths in expressions.
fn paths(code: &str) -> Vec<Vec<String>> {
    let mut found = Vec::new();
    // The `use` trees, expanded; the rest of the code is scanned for paths in expressions.
    let mut text = String::new();
    let mut rest = code;
    while let Some(i) = rest.find("use ") {
        let before = rest[..i].chars().last();
        let after = &rest[i + 4..];
        let Some(end) = after.find(';') else { break };
        if before.is_none_or(|c| !(c.is_alphanumeric() || c == '_')) {
            text.push_str(&rest[..i]);
            expand(&after[..end], "", &mut found);
        } else {
            text.push_str(&rest[..i + 4 + end]);
        }
        rest = &after[end..];
    }
    text.push_str(rest);
    for start in ["crate::", "super::", "self::"] {
        let mut from = 0;
        while let Some(i) = text[from..].find(start) {
            let at = from + i;
            let ok = text[..at]
                .chars()
                .last()
                .is_none_or(|c| !(c.is_alphanumeric() || c == '_' || c == ':'));
            let end = text[at..]
                .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                .map_or(text.len(), |e| at + e);
            if ok {
                found.push(text[at..end].trim_end_matches(':').to_string());
            }
            from = end.max(at + 1);
        }
    }
    found
        .into_iter()
        .filter(|p| p.starts_with("crate") || p.starts_with("super") || p.starts_with("self"))
        .map(|p| p.split("::").map(str::to_string).collect())
        .collect()
}

/// What each module re-exports (`pub use sub::Name;`, `pub use crate::a::{B, C};`): (module,
/// name) to the module file the name comes from, so that `crate::Name` reaches the file that
/// defines it, not the root that passes it on.
type Reexports = BTreeMap<(Vec<String>, String), Vec<String>>;

fn reexports(modules: &BTreeMap<Vec<String>, PathBuf>) -> Reexports {
    let mut out = Reexports::new();
    for (module, file) in modules {
        let code = code_of(&std::fs::read_to_string(file).unwrap());
        let mut rest = code.as_str();
        while let Some(i) = rest.find("pub use ") {
            let after = &rest[i + 8..];
            let Some(end) = after.find(';') else { break };
            let mut trees = Vec::new();
            expand(&after[..end], "", &mut trees);
            for tree in trees {
                let mut segments: Vec<String> = tree.split("::").map(str::to_string).collect();
                if !matches!(segments[0].as_str(), "crate" | "self" | "super") {
                    segments.insert(0, "self".into());
                }
                let name = segments.last().unwrap().clone();
                if let Some(target) = resolve(&segments, module, modules, &Reexports::new())
                    && &target != module
                {
                    out.insert((module.clone(), name), target);
                }
            }
            rest = &after[end..];
        }
    }
    out
}

/// The module file `path` (named from module `here`) reaches: its deepest module, or for a
/// name a module re-exports, the file it comes from.
fn resolve(
    path: &[String],
    here: &[String],
    modules: &BTreeMap<Vec<String>, PathBuf>,
    reexports: &Reexports,
) -> Option<Vec<String>> {
    let mut at: Vec<String> = here.to_vec();
    let mut segments = path.iter().peekable();
    match segments.next()?.as_str() {
        "crate" => at.clear(),
        "self" => {}
        "super" => {
            at.pop()?;
            while segments.peek().is_some_and(|s| *s == "super") {
                segments.next();
                at.pop()?;
            }
        }
        _ => return None,
    }
    let mut rest = segments.peekable();
    while let Some(segment) = rest.peek() {
        let mut next = at.clone();
        next.push((*segment).clone());
        if !modules.contains_key(&next) {
            break;
        }
        at = next;
        rest.next();
    }
    if let Some(name) = rest.next() {
        // A chain of re-exports ends where the name is defined.
        for _ in 0..8 {
            match reexports.get(&(at.clone(), name.clone())) {
                Some(target) => at = target.clone(),
                None => break,
            }
        }
    }
    Some(at)
}

/// Source roots: each crate's `src/` and the Python binding's.
fn source_roots() -> Vec<PathBuf> {
    let mut roots: Vec<PathBuf> = std::fs::read_dir(root().join("crates"))
        .unwrap()
        .map(|e| e.unwrap().path().join("src"))
        .filter(|p| p.is_dir())
        .collect();
    roots.push(root().join("python/src"));
    roots.sort();
    roots
}

#[test]
fn no_two_source_files_import_each_other() {
    let mut cycles = Vec::new();
    for src in source_roots() {
        let modules = modules(&src);
        let reexports = reexports(&modules);
        let mut edges: BTreeSet<(Vec<String>, Vec<String>)> = BTreeSet::new();
        for (module, file) in &modules {
            let code = code_of(&std::fs::read_to_string(file).unwrap());
            for path in paths(&code) {
                let Some(target) = resolve(&path, module, &modules, &reexports) else {
                    continue;
                };
                // A module's own submodules are its declaration, not an import.
                if target.starts_with(module) {
                    continue;
                }
                edges.insert((module.clone(), target));
            }
        }
        for (a, b) in &edges {
            if a < b && edges.contains(&(b.clone(), a.clone())) {
                let name =
                    |m: &Vec<String>| modules[m].strip_prefix(&src).unwrap().display().to_string();
                cycles.push(format!("{}: {} <-> {}", src.display(), name(a), name(b)));
            }
        }
    }
    assert!(
        cycles.is_empty(),
        "files that import each other:\n{}",
        cycles.join("\n")
    );
}

/// The checker reads what it should: a sibling cycle is found, a parent's use of its child is
/// not one, `use` trees and expression paths both count.
#[test]
fn the_import_reader_finds_what_it_should() {
    let code = code_of(
        "use super::{a::X, b as c};\nuse crate::x::{y::{Z, W}};\nfn f() { let s = \"crate::q\"; crate::p::r(); } // crate::comment\n",
    );
    let found: Vec<String> = paths(&code).iter().map(|p| p.join("::")).collect();
    assert_eq!(
        found,
        [
            "super::a::X",
            "super::b",
            "crate::x::y::Z",
            "crate::x::y::W",
            "crate::p::r"
        ]
    );
    let modules: BTreeMap<Vec<String>, PathBuf> =
        [vec![], vec!["a".into()], vec!["a".into(), "b".into()]]
            .into_iter()
            .map(|m| (m, PathBuf::new()))
            .collect();
    let here = vec!["a".to_string(), "b".to_string()];
    let none = Reexports::new();
    assert_eq!(
        resolve(&["super".into(), "Thing".into()], &here, &modules, &none),
        Some(vec!["a".to_string()])
    );
    assert_eq!(
        resolve(
            &["crate".into(), "a".into(), "b".into(), "f".into()],
            &[],
            &modules,
            &none
        ),
        Some(here.clone())
    );
    // A root re-export (`pub use a::b::Thing;` in lib.rs) leads `crate::Thing` to a/b.rs.
    let reexported: Reexports = [((vec![], "Thing".to_string()), here.clone())].into();
    assert_eq!(
        resolve(
            &["crate".into(), "Thing".into()],
            &["a".into()],
            &modules,
            &reexported
        ),
        Some(here.clone())
    );
}

/// The crate graph ARCHITECTURE.md gives, as `crate → dependency, ...` lines in its
/// "Crate graph" block.
pub(super) fn documented_graph() -> Vec<(String, BTreeSet<String>)> {
    let text = architecture();
    let start = text
        .find("```crate-graph\n")
        .expect("a ```crate-graph block")
        + 15;
    let end = start + text[start..].find("```").unwrap();
    text[start..end]
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|line| {
            let (from, to) = line.split_once('→').expect("`crate → deps` lines");
            let deps = to
                .split(',')
                .map(|d| d.trim().to_string())
                .filter(|d| !d.is_empty() && d != "(none)")
                .collect();
            (from.trim().to_string(), deps)
        })
        .collect()
}

/// The workspace's crates and the workspace crates each depends on, from the manifests.
pub(super) fn manifest_graph() -> BTreeMap<String, BTreeSet<String>> {
    let root = root();
    let workspace: toml::Table =
        toml::from_str(&std::fs::read_to_string(root.join("Cargo.toml")).unwrap()).unwrap();
    let members: Vec<String> = workspace["workspace"]["members"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m.as_str().unwrap().to_string())
        .collect();
    let manifest = |dir: &str| -> toml::Table {
        toml::from_str(&std::fs::read_to_string(root.join(dir).join("Cargo.toml")).unwrap())
            .unwrap()
    };
    let names: BTreeSet<String> = members
        .iter()
        .map(|m| manifest(m)["package"]["name"].as_str().unwrap().to_string())
        .collect();
    members
        .iter()
        .map(|m| {
            let table = manifest(m);
            let name = table["package"]["name"].as_str().unwrap().to_string();
            let deps = table
                .get("dependencies")
                .and_then(|d| d.as_table())
                .map(|d| d.keys().filter(|k| names.contains(*k)).cloned().collect())
                .unwrap_or_default();
            (name, deps)
        })
        .collect()
}

#[test]
fn the_documented_crate_graph_is_the_manifests() {
    let documented: BTreeMap<String, BTreeSet<String>> = documented_graph().into_iter().collect();
    assert_eq!(documented, manifest_graph());
}

/// Every path ARCHITECTURE.md names in backticks exists: from the repository's root, or, under a
/// crate's heading (`### crates/gnp`), from the crate's directory or its `src/`.
#[test]
fn every_path_the_architecture_names_exists() {
    let root = root();
    let mut crate_dir: Option<PathBuf> = None;
    let mut missing = Vec::new();
    let mut named = 0;
    for line in architecture().lines() {
        if let Some(heading) = line.strip_prefix("### ") {
            crate_dir = heading
                .split('`')
                .nth(1)
                .map(|d| root.join(d))
                .filter(|d| d.join("Cargo.toml").is_file());
        }
        for (i, token) in line.split('`').enumerate() {
            let looks_like_path = i % 2 == 1
                && !token.contains(' ')
                && (token.contains('/') || token.ends_with(".rs") || token.ends_with(".md"))
                && !token.contains("::")
                && !token.contains('<')
                && !token.contains('*');
            if !looks_like_path {
                continue;
            }
            named += 1;
            let token = token.trim_end_matches('/');
            let mut places = vec![root.join(token)];
            if let Some(dir) = &crate_dir {
                places.push(dir.join(token));
                places.push(dir.join("src").join(token));
            }
            if !places.iter().any(|p| p.exists()) {
                missing.push(token.to_string());
            }
        }
    }
    assert!(named > 40, "only {named} paths found: is the reader right?");
    assert!(
        missing.is_empty(),
        "ARCHITECTURE.md names missing paths: {missing:?}"
    );
}

/// ARCHITECTURE.md's text under each crate's heading (`### crates/gnp`, `### python/`), by the
/// crate's directory.
fn sections() -> BTreeMap<PathBuf, String> {
    let root = root();
    let mut out: BTreeMap<PathBuf, String> = BTreeMap::new();
    let mut current: Option<PathBuf> = None;
    for line in architecture().lines() {
        if let Some(heading) = line.strip_prefix("### ") {
            current = heading
                .split('`')
                .nth(1)
                .map(|d| root.join(d.trim_end_matches('/')))
                .filter(|d| d.join("Cargo.toml").is_file());
        } else if line.starts_with("## ") {
            current = None;
        }
        if let Some(dir) = &current {
            let text = out.entry(dir.clone()).or_default();
            text.push_str(line);
            text.push('\n');
        }
    }
    out
}

/// And the other way: every source file of a crate is named in its crate's section, as
/// `file.rs`, `` `module` `` or `dir/` (a unit-test file, `tests.rs`, aside).
#[test]
fn every_source_file_is_named_in_its_crate_s_section() {
    let sections = sections();
    let mut unnamed = Vec::new();
    let mut checked = 0;
    for src in source_roots() {
        let dir = src.parent().unwrap().to_path_buf();
        let Some(text) = sections.get(&dir) else {
            unnamed.push(format!("{}: no section", dir.display()));
            continue;
        };
        for path in modules(&src).into_values() {
            let stem = path.file_stem().unwrap().to_string_lossy().to_string();
            if matches!(stem.as_str(), "lib" | "main" | "tests") {
                continue;
            }
            let name = if stem == "mod" {
                let parent = path.parent().unwrap().file_name().unwrap();
                parent.to_string_lossy().to_string()
            } else {
                stem
            };
            checked += 1;
            let named = [
                format!("{name}.rs"),
                format!("`{name}`"),
                format!("{name}/"),
            ]
            .iter()
            .any(|form| text.contains(form.as_str()));
            if !named {
                unnamed.push(
                    path.strip_prefix(root())
                        .unwrap_or(&path)
                        .display()
                        .to_string(),
                );
            }
        }
    }
    assert!(
        checked > 80,
        "only {checked} files checked: is the reader right?"
    );
    assert!(
        unnamed.is_empty(),
        "source files ARCHITECTURE.md does not name in their crate's section: {unnamed:?}"
    );
}

/// Every file of code or tests the repository keeps (Rust under `crates/` and `python/src`,
/// Python under `python/`), with its path from the root.
fn code_files() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            let name = path.file_name().unwrap().to_string_lossy().to_string();
            if path.is_dir() {
                if !name.starts_with('.') && name != "target" && name != "__pycache__" {
                    walk(&path, out);
                }
            } else if path.extension().is_some_and(|e| e == "rs" || e == "py") {
                out.push(path);
            }
        }
    }
    let mut out = Vec::new();
    walk(&root().join("crates"), &mut out);
    walk(&root().join("python"), &mut out);
    out.sort();
    out
}

/// A file a reader can hold: at most 600 lines, tests included (split by what they test).
#[test]
fn no_file_of_code_or_tests_is_over_600_lines() {
    let long: Vec<String> = code_files()
        .iter()
        .filter_map(|path| {
            let lines = std::fs::read_to_string(path).unwrap().lines().count();
            (lines > 600).then(|| format!("{} ({lines} lines)", path.display()))
        })
        .collect();
    assert!(code_files().len() > 100, "the walk found the sources");
    assert!(long.is_empty(), "files over 600 lines: {long:#?}");
}

/// A library's errors are typed (`thiserror`), never a bare `String` a caller cannot match:
/// no `Result<_, String>` in any library crate's code (the binary's argument parsers, which
/// clap wants as strings, are its own).
#[test]
fn no_library_returns_a_result_of_string() {
    let mut found = Vec::new();
    for src in source_roots() {
        if src.starts_with(root().join("crates/cli")) {
            continue;
        }
        for path in modules(&src).into_values() {
            let code =
                code_of(&std::fs::read_to_string(&path).unwrap()).replace(char::is_whitespace, "");
            if code.contains(",String>") && code.contains("Result<") {
                for (i, line) in std::fs::read_to_string(&path).unwrap().lines().enumerate() {
                    let line = line.replace(char::is_whitespace, "");
                    if line.contains("Result<")
                        && line.contains(",String>")
                        && !line.starts_with("//")
                    {
                        found.push(format!("{}:{}", path.display(), i + 1));
                    }
                }
            }
        }
    }
    assert!(
        found.is_empty(),
        "Result<_, String> in a library: {found:#?}"
    );
}
