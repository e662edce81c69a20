//! The experiment: its tiny size writes every file deterministically, the committed quick results are what the code writes, sizes by name.

use super::*;

#[test]
fn the_tiny_experiment_writes_every_file_deterministically() {
    let dir = tempfile::tempdir().unwrap();
    let lines = std::sync::Mutex::new(Vec::new());
    let summary = tileworld::experiment(dir.path(), ExperimentSize::Tiny, &|l| {
        lines.lock().unwrap().push(l.to_string())
    })
    .unwrap();
    for file in [
        "table.md",
        "fitness.svg",
        "fitness.png",
        "results.json",
        "generations.csv",
    ] {
        let len = std::fs::metadata(dir.path().join(file)).unwrap().len();
        assert!(len > 0, "{file} is empty");
    }
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");

    let p = ExperimentSize::Tiny.params();
    let csv = std::fs::read_to_string(dir.path().join("generations.csv")).unwrap();
    assert_eq!(
        csv.lines().count(),
        1 + 2 * (p.runs * p.generations) as usize
    );
    let table = std::fs::read_to_string(dir.path().join("table.md")).unwrap();
    assert!(
        table.contains("SGNP (m=1)") && table.contains("GNP-RL (m=2)"),
        "{table}"
    );
    assert_eq!(table, summary.to_string());
    let json: tileworld::ExperimentSummary =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("results.json")).unwrap())
            .unwrap();
    assert_eq!(json.configurations.len(), 2);
    assert_eq!(json.configurations[1].runs.len(), p.runs as usize);
    let lines = lines.into_inner().unwrap();
    assert!(
        lines.iter().any(|l| l.contains("tileworld: 4/4 runs")),
        "{lines:?}"
    );
    // The runs are a sweep directory: its plan and every run's result; run again into the
    // same directory, the finished runs are kept and the files come out the same.
    assert!(dir.path().join("sweep/plan.json").is_file());
    assert!(
        dir.path()
            .join("sweep/runs/subnodes=2/run01/result.json")
            .is_file()
    );
    let table_before = std::fs::read(dir.path().join("table.md")).unwrap();
    tileworld::experiment(dir.path(), ExperimentSize::Tiny, &|_| {}).unwrap();
    assert_eq!(
        std::fs::read(dir.path().join("table.md")).unwrap(),
        table_before
    );

    let again = tempfile::tempdir().unwrap();
    tileworld::experiment(again.path(), ExperimentSize::Tiny, &|_| {}).unwrap();
    for file in ["table.md", "results.json", "generations.csv"] {
        assert_eq!(
            std::fs::read(dir.path().join(file)).unwrap(),
            std::fs::read(again.path().join(file)).unwrap(),
            "{file} differs between two runs"
        );
    }
}

/// The committed quick experiment (`docs/results/tileworld/`) is what the code writes: every
/// file, byte for byte (docs/guide/results.md, "Checking the committed results").
#[test]
fn the_committed_quick_results_are_what_the_code_writes() {
    let committed =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/results/tileworld");
    let dir = tempfile::tempdir().unwrap();
    tileworld::experiment(dir.path(), ExperimentSize::Quick, &|_| {}).unwrap();
    let mut names: Vec<String> = std::fs::read_dir(&committed)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names.len(), 5, "{names:?}");
    for name in names {
        assert!(
            std::fs::read(committed.join(&name)).unwrap()
                == std::fs::read(dir.path().join(&name)).unwrap(),
            "{name} differs from the committed file"
        );
    }
}

#[test]
fn sizes_parse_from_their_names() {
    for size in [
        ExperimentSize::Tiny,
        ExperimentSize::Quick,
        ExperimentSize::Full,
    ] {
        assert_eq!(size.name().parse::<ExperimentSize>(), Ok(size));
    }
    assert!(
        "huge"
            .parse::<ExperimentSize>()
            .unwrap_err()
            .to_string()
            .contains("tiny, quick, full")
    );
}
