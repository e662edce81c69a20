//! The whole experiment at a tiny size, end to end (its claims decided from numbers: `verdicts.rs`).

use super::{is_timing, snapshot};
use gnprl::{
    ExperimentSummary, FaultOrder, Measure, Preset, ReproduceOptions, Reproduction, Subnodes,
    reproduce,
};
use std::path::Path;

fn tiny_plan(runs: u32, subnodes: &[Subnodes]) -> Reproduction {
    let mut plan = Reproduction::new(Preset::Tiny);
    plan.runs = runs;
    plan.configurations = subnodes.to_vec();
    plan
}

fn run(plan: &Reproduction, out: &Path) -> gnprl::Result<ExperimentSummary> {
    reproduce(&plan.plan()?, out, &ReproduceOptions::default())
}

fn run_in_pool(plan: &Reproduction, out: &Path, threads: usize) {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| run(plan, out).unwrap());
}

const F: fn(u32) -> Subnodes = Subnodes::Fixed;

#[test]
fn the_tiny_preset_runs_end_to_end_and_writes_every_file() {
    let plan = Reproduction::new(Preset::Tiny);
    let dir = tempfile::tempdir().unwrap();
    let summary = run(&plan, dir.path()).unwrap();
    assert_eq!(
        summary.configs.len(),
        6,
        "the paper's five and the adaptive one"
    );
    for name in [
        "table3.md",
        "table4.md",
        "report.md",
        "results.json",
        "config.toml",
        "timing.json",
        "plan.json",
        "summary.csv",
        "runs.csv",
        "plots/train_best-vs-subnodes.svg",
        "fig8.svg",
        "fig8.png",
        "fig8.csv",
        "fig9.svg",
        "fig9.png",
        "fig9.csv",
        "fig10.svg",
        "fig10.png",
        "fig10.csv",
        "table3_matched.md",
        "table4_matched.md",
        "cells.csv",
        "claims.csv",
        "claim_cells.csv",
        "claims.png",
        "claims.svg",
        "mechanism.csv",
        "study_runs.csv",
        "mechanism.png",
        "unseen.png",
        "arenas/unseen-0.toml",
        "arenas/square.png",
        "replays/subnodes=1.html",
        "replays/subnodes=adaptive.html",
    ] {
        let path = dir.path().join(name);
        assert!(
            path.is_file() && std::fs::metadata(&path).unwrap().len() > 0,
            "{name}"
        );
    }
    for m in ["1", "2", "3", "4", "5", "adaptive"] {
        for r in 0..plan.runs {
            let run = dir.path().join(format!("runs/subnodes={m}/run{r:02}"));
            for f in ["result.json", "best.json", "generations.csv", "rewards.csv"] {
                assert!(run.join(f).is_file(), "{}/{f}", run.display());
            }
        }
    }
    let png = std::fs::read(dir.path().join("fig9.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let table3 = std::fs::read_to_string(dir.path().join("table3.md")).unwrap();
    assert!(table3.contains("| No faulty sensor |") && table3.contains("(0.224)"));
    let report = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(report.contains("## Claims") && report.contains("Open-loop baseline"));
    assert!(report.contains("## Beyond the paper") && table3.contains("GNP-RL adaptive"));
    for section in [
        "## Claims, matched order",
        "## Simulation III",
        "## The mechanism",
        "## What does the adapting",
    ] {
        assert!(report.contains(section), "{section}");
    }
    // The study re-tests each run's program with the run's own test seed: its paper-order,
    // Sarsa-on rows are the sweep's (result.json) to the last bit.
    for c in &summary.configs {
        for (row, v) in c.sim1.iter().enumerate() {
            let cell = summary
                .cell(c.subnodes, &Measure::table("sim1", FaultOrder::Paper, row))
                .unwrap();
            assert_eq!(cell.mean, v.mean, "{} row {row}", c.subnodes);
        }
        assert_eq!(c.left_followers + c.right_followers, plan.runs);
    }
    // Each run's wall side is in runs.csv.
    let runs = std::fs::read_to_string(dir.path().join("runs.csv")).unwrap();
    assert!(runs.lines().next().unwrap().contains(",side,"), "{runs}");
    assert!(
        runs.lines()
            .skip(1)
            .all(|l| l.contains(",left,") || l.contains(",right,"))
    );
}

#[test]
fn a_rerun_skips_finished_runs_and_ends_with_the_same_results() {
    let plan = tiny_plan(1, &[F(1), F(3)]);
    let dir = tempfile::tempdir().unwrap();
    run(&plan, dir.path()).unwrap();
    let first = snapshot(dir.path(), &is_timing);
    // A finished run is not retrained: its files keep their modification time.
    let result = dir.path().join("runs/subnodes=3/run00/result.json");
    let modified = std::fs::metadata(&result).unwrap().modified().unwrap();
    // A run whose result is lost is redone from its checkpoint.
    std::fs::remove_file(dir.path().join("runs/subnodes=1/run00/result.json")).unwrap();
    run(&plan, dir.path()).unwrap();
    assert_eq!(
        std::fs::metadata(&result).unwrap().modified().unwrap(),
        modified
    );
    assert_eq!(snapshot(dir.path(), &is_timing), first);
    // Other flags for the same directory are refused before anything is written, instead of
    // replacing the plan under runs that were made with the old one.
    let mut other = plan.clone();
    other.config.set_population(14);
    let err = run(&other, dir.path()).unwrap_err();
    assert!(err.is_bad_input(), "{err:?}");
    assert!(err.to_string().contains("different configuration"), "{err}");
    assert_eq!(snapshot(dir.path(), &is_timing), first);
}

#[test]
fn one_and_two_threads_write_byte_identical_results() {
    let plan = tiny_plan(2, &[F(1), F(2)]);
    let one = tempfile::tempdir().unwrap();
    let two = tempfile::tempdir().unwrap();
    run_in_pool(&plan, one.path(), 1);
    run_in_pool(&plan, two.path(), 2);
    let a = snapshot(one.path(), &is_timing);
    let b = snapshot(two.path(), &is_timing);
    assert_eq!(a.len(), b.len());
    for ((name, x), (_, y)) in a.iter().zip(&b) {
        assert!(x == y, "{name} differs between 1 and 2 threads");
    }
}

/// The report's command runs the same experiment again: flags that differ from the preset are
/// on it, and `--config` when a file changed what no flag sets.
#[test]
fn the_reports_command_line_names_what_differs_from_the_preset() {
    use gnprl::command_line;
    let paper = Reproduction::new(Preset::Paper);
    let plain = "gnprl reproduce --preset paper --runs 30 --population 600 --generations 500";
    assert_eq!(command_line(&paper), plain);
    // The merged report's plan carries one configuration's subnodes: still no --config.
    let mut merged = paper.clone();
    merged.config.program.subnodes = F(1);
    assert_eq!(command_line(&merged), plain);
    let committed = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../docs/results/paper/report.md"
    ))
    .unwrap();
    assert!(committed.contains(&format!("Command: `{plain}`")));

    let mut flags = tiny_plan(2, &[F(1), Subnodes::Adaptive]);
    flags.config.episode.steps = 300;
    flags.config.run.seed = 9;
    assert_eq!(
        command_line(&flags),
        "gnprl reproduce --preset tiny --runs 2 --population 12 --generations 3 --subnodes 1,adaptive --steps 300 --seed 9"
    );
    let mut file = Reproduction::new(Preset::Quick);
    file.config.learning.alpha = 0.2;
    assert!(command_line(&file).ends_with("--generations 150 --config config.toml"));
}

/// The committed reproduction is what the code writes from its committed inputs: each run's
/// `config.toml`, `generations.csv`, `best.json` and `summary.json` (the trained programs)
/// are re-tested, and every table, figure, CSV, plan and report is rewritten byte for byte.
/// (The README's "Checking the committed results" is this test, as a command.)
#[test]
fn the_committed_paper_results_are_what_the_code_writes() {
    let committed = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/results/paper");
    let copy = tempfile::tempdir().unwrap();
    let files = super::snapshot(&committed, &|_| false);
    for (name, bytes) in &files {
        let path = copy.path().join(name);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, bytes).unwrap();
    }
    // Outputs, so that none survives from the copy unwritten.
    let outputs = |name: &str| !name.starts_with("runs/") && !name.ends_with("timing.json");
    for (name, _) in files.iter().filter(|(n, _)| outputs(n)) {
        std::fs::remove_file(copy.path().join(name)).unwrap();
    }
    run(&Reproduction::new(Preset::Paper), copy.path()).unwrap();
    let written = super::snapshot(copy.path(), &|name| {
        is_timing(name) || name.ends_with("result.json") || name.ends_with("rewards.csv")
    });
    let expected: Vec<_> = files.into_iter().filter(|(n, _)| !is_timing(n)).collect();
    let names = |v: &[(String, Vec<u8>)]| v.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
    assert_eq!(names(&written), names(&expected));
    for ((name, a), (_, b)) in written.iter().zip(&expected) {
        assert!(a == b, "{name} differs from the committed file");
    }
}
