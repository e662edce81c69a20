//! `gnprl show`: a committed program's graph, bare and with Simulation I and II counts — DOT
//! that Graphviz's own parser accepts (where `dot` is installed), an SVG with every node, and
//! counts that add up to the episode's node executions, phase by phase.

use super::{committed_episode, committed_individual, run_gnprl, run_on_committed, tool_available};
use gnprl::{EpisodeRecord, Scenario};
use std::path::Path;
use std::process::Command;

fn show(out: &Path, extra: &[&str]) -> (i32, String, String) {
    run_on_committed("show", out, extra)
}

/// Every node's visits per phase as drawn: the numbers after each `visits ` in `text`
/// (`visits 749 / 647 / 858`; the legend's "visits per node" is not a count).
fn drawn_visits(text: &str) -> Vec<Vec<u64>> {
    text.match_indices("visits ")
        .map(|(i, m)| &text[i + m.len()..])
        .filter(|rest| rest.starts_with(|c: char| c.is_ascii_digit()))
        .map(|rest| {
            let end = rest
                .find(|c: char| !(c.is_ascii_digit() || c == ' ' || c == '/'))
                .unwrap_or(rest.len());
            rest[..end]
                .split('/')
                .map(|n| n.trim().parse::<u64>().unwrap())
                .collect()
        })
        .collect()
}

/// Node executions of `episode` in each phase, the phases starting at `starts`.
fn executions_per_phase(episode: &EpisodeRecord, starts: &[usize]) -> Vec<u64> {
    let mut bounds = starts.to_vec();
    bounds.push(episode.trace.len());
    bounds
        .windows(2)
        .map(|w| {
            (w[0]..w[1])
                .map(|s| episode.visits_of(s).len() as u64)
                .sum()
        })
        .collect()
}

/// Checks that the counts drawn in `text` add up, phase by phase, to the episode's node
/// executions.
fn check_counts(text: &str, episode: &EpisodeRecord, starts: &[usize], nodes: u32) {
    let visits = drawn_visits(text);
    // One header per judgment and processing node (the start node has none).
    assert_eq!(visits.len() as u32, nodes - 1, "{visits:?}");
    let per_phase: Vec<u64> = (0..starts.len())
        .map(|p| visits.iter().map(|v| v[p]).sum())
        .collect();
    assert_eq!(per_phase, executions_per_phase(episode, starts));
    assert_eq!(
        per_phase.iter().sum::<u64>(),
        episode.visits.len() as u64,
        "all phases: the episode's node executions"
    );
}

#[test]
fn show_with_simulation_one_draws_counts_that_add_up_and_dot_that_graphviz_accepts() {
    let dir = tempfile::tempdir().unwrap();
    let (program, episode) = committed_episode(Scenario::Sim1);
    let starts = [0, 1000, 2000, 3000, 4000, 5000];
    let mut texts = Vec::new();
    for name in ["sim1.dot", "sim1.svg"] {
        let out = dir.path().join(name);
        let (code, stdout, err) = show(&out, &["--scenario", "sim1"]);
        assert_eq!(code, 0, "{err}");
        assert!(
            stdout.contains(&format!("the episode's {}", episode.visits.len())),
            "{stdout}"
        );
        let text = std::fs::read_to_string(&out).unwrap();
        for phase in ["no fault", "after sensor 2", "after 2+5+6+4+7"] {
            assert!(text.contains(phase), "{name} lacks the phase {phase:?}");
        }
        check_counts(&text, &episode, &starts, program.node_count());
        texts.push(text);
    }
    let svg = &texts[1];
    for k in 0..program.node_count() {
        assert!(
            svg.contains(&format!("id=\"node-{k}\"")),
            "node {k} missing"
        );
    }
    // The PNG: the same drawing as pixels.
    let png = dir.path().join("sim1.png");
    assert_eq!(show(&png, &["--scenario", "sim1"]).0, 0);
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));

    if !tool_available(
        "Graphviz's dot",
        "GNPRL_REQUIRE_GRAPHVIZ",
        Command::new("dot").arg("-V"),
    ) {
        return;
    }
    let graphviz = Command::new("dot")
        .args(["-Tsvg", dir.path().join("sim1.dot").to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&graphviz.stderr);
    assert!(graphviz.status.success(), "dot refused the text: {stderr}");
    assert!(
        !stderr.contains("Error") && !stderr.contains("Warning"),
        "{stderr}"
    );
    let drawn = String::from_utf8_lossy(&graphviz.stdout);
    for k in 0..program.node_count() {
        // Graphviz writes the hyphen as a character reference.
        assert!(
            drawn.contains(&format!("id=\"node&#45;{k}\""))
                || drawn.contains(&format!("id=\"node-{k}\"")),
            "Graphviz's SVG lacks node {k}"
        );
    }
}

#[test]
fn show_with_simulation_two_counts_its_k_5_episode() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sim2.dot");
    let (code, _, err) = show(&out, &["--scenario", "sim2"]);
    assert_eq!(code, 0, "{err}");
    let (program, episode) = committed_episode(Scenario::Sim2);
    assert_eq!(episode.k, 5);
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("after 2+4+5+6+7"), "five sensors at once");
    check_counts(&text, &episode, &[0, 500], program.node_count());
}

#[test]
fn show_without_a_scenario_draws_the_bare_program() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bare.svg");
    let (code, stdout, err) = show(&out, &[]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("no counts"), "{stdout}");
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(!text.contains("visits "), "no counts drawn");
    for label in ["sensor 5 ≥ 718", "right wheel = -10", "start"] {
        assert!(text.contains(label), "{label:?} missing");
    }
    let program = gnprl::load_individual(&committed_individual()).unwrap();
    for k in 0..program.node_count() {
        assert!(
            text.contains(&format!("id=\"node-{k}\"")),
            "node {k} missing"
        );
    }
}

#[test]
fn show_refuses_a_bad_output_name_and_a_missing_individual() {
    let dir = tempfile::tempdir().unwrap();
    let jpg = dir.path().join("graph.jpg");
    let (code, _, err) = show(&jpg, &["--scenario", "sim1"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("graph.jpg: unsupported graph format"), "{err}");
    let missing = dir.path().join("none.json");
    let out = dir.path().join("graph.svg");
    for extra in [&[][..], &["--scenario", "sim2"][..]] {
        let mut args = vec![
            "show",
            "--individual",
            missing.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend(extra);
        let (code, _, err) = run_gnprl(&args);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains("none.json"), "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    assert!(!jpg.exists() && !out.exists());
}
