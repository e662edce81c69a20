//! The diagnosis (`gnprl gym diagnose`): the same rows on 1 and 2 threads, a report that is a
//! pure function of its CSV, and the committed report regenerated from the committed CSV.

use super::on_threads;
use gnprl_gym::{
    DiagnosisSize, diagnose, diagnosis_csv, diagnosis_from_csv, diagnosis_report, write_diagnosis,
};
use std::path::Path;

#[test]
fn a_tiny_diagnosis_gives_the_same_rows_on_one_and_two_threads_and_reads_back() {
    let rows: Vec<_> = [1, 2]
        .into_iter()
        .map(|threads| {
            on_threads(threads, || {
                diagnose(DiagnosisSize::Tiny, &|_, _, _| {}).unwrap()
            })
        })
        .collect();
    assert_eq!(diagnosis_csv(&rows[0]), diagnosis_csv(&rows[1]));
    let rows = &rows[0];
    // Every cell of the tiny plan: 2 environments × 17 levels × subnodes 1 and 3 × 1 seed.
    assert_eq!(rows.len(), 2 * 17 * 2);
    // SGNP has nothing to choose: no execution leaves a node's first choice, and its three
    // test modes play the same policy.
    for r in rows.iter().filter(|r| r.subnodes == 1) {
        assert_eq!(r.switched_share, 0.0, "{r:?}");
        assert_eq!(r.adapting, r.frozen_greedy, "{r:?}");
    }
    // With ε 0.1, a 3-subnode champion's choices leave the first choice somewhere.
    assert!(
        rows.iter()
            .filter(|r| r.subnodes == 3 && r.factor == "baseline")
            .all(|r| r.switched_share > 0.0),
        "{rows:?}"
    );
    let csv = diagnosis_csv(rows);
    let back = diagnosis_from_csv(&csv, "diagnosis.csv").unwrap();
    assert_eq!(diagnosis_csv(&back), csv);
    // What write_diagnosis writes: the CSV, and the report of the rows read back from it.
    let dir = tempfile::tempdir().unwrap();
    write_diagnosis(dir.path(), rows, "cmd").unwrap();
    let written = |name: &str| std::fs::read_to_string(dir.path().join(name)).unwrap();
    assert_eq!(written("diagnosis.csv"), csv);
    let report = diagnosis_report(&back, "cmd");
    assert_eq!(written("diagnosis.md"), report);
    assert!(
        report.contains("## CartPole-v1 (solved at 475)"),
        "{report}"
    );
    assert!(report.contains("| epsilon | 0 |"), "{report}");
    // A damaged file is named, with its line.
    let damaged = csv.replacen("CartPole-v1,baseline", "CartPole-v1;baseline", 1);
    let error = diagnosis_from_csv(&damaged, "x.csv")
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("x.csv") && error.contains("line 2"),
        "{error}"
    );
}

#[test]
fn the_committed_diagnosis_report_is_what_its_csv_gives() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/results/gym");
    let csv = std::fs::read_to_string(dir.join("diagnosis.csv")).unwrap();
    let rows = diagnosis_from_csv(&csv, "diagnosis.csv").unwrap();
    let committed = std::fs::read_to_string(dir.join("diagnosis.md")).unwrap();
    assert_eq!(
        diagnosis_report(&rows, "gnprl gym diagnose --out docs/results/gym"),
        committed,
        "docs/results/gym/diagnosis.md: rewrite it with gnprl gym diagnose --out docs/results/gym --report-only"
    );
}
