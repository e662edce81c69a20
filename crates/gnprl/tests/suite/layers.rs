//! The layering of the `gnprl` crate (docs in `lib.rs` and ARCHITECTURE.md), kept true by
//! reading the source: a module may use only its own module and the layers below it, never one
//! above. And the workspace's crate graph: each crate depends only on the crates it may know.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The crate's modules, top layer first.
const LAYERS: &[&[&str]] = &[
    &["paper"],
    &["sweep"],
    &["bench", "trajectory", "replay", "graph"],
    &["train", "scenario"],
    &["wall"],
    &["faults"],
    &["config"],
    &["error", "seeds"],
];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|layer| layer.contains(&module))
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

/// The source without comments (a doc link to a higher layer is not a dependency).
fn code_of(text: &str) -> String {
    text.lines()
        .map(|line| match line.find("//") {
            Some(i) if !line[..i].contains('"') => &line[..i],
            _ => line,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The top-level modules a piece of code names through `crate::`: `crate::a::b`, and each
/// first name inside `crate::{a::x, b}`.
fn crate_references(code: &str) -> BTreeSet<String> {
    let mut found = BTreeSet::new();
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect()
    };
    let mut rest = code;
    while let Some(i) = rest.find("crate::") {
        rest = &rest[i + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let mut depth = 1;
            let mut start = true;
            for (k, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' => {
                        depth -= 1;
                        if depth == 0 {
                            break;
                        }
                    }
                    ',' if depth == 1 => start = true,
                    c if c.is_whitespace() => {}
                    _ if start && depth == 1 => {
                        found.insert(ident(&group[k..]));
                        start = false;
                    }
                    _ => {}
                }
            }
        } else {
            found.insert(ident(rest));
        }
    }
    found.retain(|m| !m.is_empty());
    found
}

#[test]
fn the_reference_reader_sees_every_form_of_use() {
    let code =
        "use crate::config::{A, B};\nuse crate::{error::Result, wall};\nlet x = crate::faults::F;";
    let found: Vec<String> = crate_references(code).into_iter().collect();
    assert_eq!(found, ["config", "error", "faults", "wall"]);
    assert!(crate_references(&code_of("// see crate::paper\nlet a = 1;")).is_empty());
}

#[test]
fn no_module_uses_a_layer_above_its_own() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut violations = Vec::new();
    let mut seen_modules = BTreeSet::new();
    for file in &files {
        let relative = file.strip_prefix(&src).unwrap();
        let module = relative
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy()
            .trim_end_matches(".rs")
            .to_string();
        if module == "lib" {
            continue;
        }
        let own = layer_of(&module).unwrap_or_else(|| {
            panic!("module {module} ({relative:?}) is in no layer: add it to LAYERS and lib.rs")
        });
        seen_modules.insert(module.clone());
        let text = std::fs::read_to_string(file).unwrap();
        for used in crate_references(&code_of(&text)) {
            if used == module {
                continue;
            }
            match layer_of(&used) {
                Some(layer) if layer > own => {}
                Some(_) => violations.push(format!(
                    "{}: {module} uses crate::{used}, which is not below it",
                    relative.display()
                )),
                None => violations.push(format!(
                    "{}: crate::{used} is in no layer",
                    relative.display()
                )),
            }
        }
    }
    assert!(violations.is_empty(), "{}", violations.join("\n"));
    let listed: BTreeSet<String> = LAYERS
        .iter()
        .flat_map(|l| l.iter().map(|m| m.to_string()))
        .collect();
    assert_eq!(
        seen_modules, listed,
        "LAYERS lists exactly the crate's modules"
    );
}

/// The crate graph (ARCHITECTURE.md's block, which `the_documented_crate_graph_is_the_manifests`
/// keeps equal to the manifests) has no arrow back up: the block lists the crates bottom-up, and
/// each depends only on crates listed before it.
#[test]
fn the_crate_graph_has_no_arrow_back_up() {
    let graph = super::architecture::documented_graph();
    let mut below = BTreeSet::new();
    for (name, deps) in &graph {
        for dep in deps {
            assert!(
                below.contains(dep),
                "{name} depends on {dep}, which is not below it in ARCHITECTURE.md's crate graph"
            );
        }
        below.insert(name.clone());
    }
}

/// What `start` reaches in `graph` (the manifests'), however indirectly.
fn reached_from(
    graph: &std::collections::BTreeMap<String, BTreeSet<String>>,
    start: &str,
) -> BTreeSet<String> {
    let mut reached = BTreeSet::new();
    let mut stack = vec![start.to_string()];
    while let Some(name) = stack.pop() {
        for dep in &graph[&name] {
            if reached.insert(dep.clone()) {
                stack.push(dep.clone());
            }
        }
    }
    reached
}

/// The roles of ARCHITECTURE.md: the chart crate, the graph of a program and the task-free sweep
/// reach no task (not the simulator, not a task crate, not Gymnasium's environments); the
/// algorithm, the simulator and Gymnasium's environments stand alone; the Gymnasium task knows no
/// robot; nothing depends on a front end.
#[test]
fn each_crate_reaches_only_what_its_role_allows() {
    let graph = super::architecture::manifest_graph();
    let tasks = ["khepera", "gnprl", "tileworld", "gnprl-gym", "gnprl-envs"];
    for start in ["gnprl-plot", "gnp-graph", "gnprl-sweep"] {
        let reached = reached_from(&graph, start);
        for task in tasks {
            assert!(
                !reached.contains(task),
                "{start} depends on {task} (it reaches {reached:?})"
            );
        }
    }
    for alone in ["gnp", "khepera", "gnprl-envs", "gnprl-io", "gnprl-stats"] {
        assert!(
            reached_from(&graph, alone).is_empty(),
            "{alone} uses a workspace crate"
        );
    }
    for gym in ["gnprl-gym", "tileworld"] {
        let reached = reached_from(&graph, gym);
        assert!(
            !reached.contains("khepera") && !reached.contains("gnprl"),
            "{gym} reaches the robot"
        );
    }
    for (name, deps) in &graph {
        for front in ["gnprl-cli", "gnprl-python"] {
            assert!(
                !deps.contains(front),
                "{name} depends on the front end {front}"
            );
        }
    }
}
