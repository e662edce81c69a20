//! A wall-following program as its graph (`gnprl show`): [`gnp_graph`]'s DOT text or drawing in
//! the task's words ([`WallLabels`]: `sensor 3 ≥ 512`, `right wheel = 7`), optionally with the
//! node executions of a recorded test episode counted phase by phase.
//!
//! The phases of an episode ([`phases`]) are "no fault" up to its first failure, then one per
//! change of the failed set, named by every sensor failed so far in the order they failed:
//! "after sensor 2", "after 2+5", "after 2+5+6", ... (sensors failing in the same step are
//! listed by number). So each node shows its visits and each subnode its choices before and
//! after every failure, and a switch to an alternative subnode can be read off the picture.
//!
//! Invariants: [`episode_usage`] counts every node execution of the episode exactly once, in
//! the phase of the step it happened in (so the counts add up to `episode.visits.len()`, and
//! an execution that does not fit the program is an error, not a silent omission); the files
//! are written atomically through [`gnp_graph::write`].

use crate::error::{Error, Result};
use crate::scenario::EpisodeRecord;
use crate::wall::WallLabels;
use gnp::{NodeId, NodeRecord, Program};
use gnp_graph::View;
use khepera::SensorSet;
use std::path::Path;

pub use gnp_graph::{Phase, Usage};

/// The name of the phase in which the sensors `failed` (in the order they failed) are out.
fn phase_name(failed: &[usize], from_the_start: bool) -> String {
    let list = failed
        .iter()
        .map(|s| s.to_string())
        .collect::<Vec<_>>()
        .join("+");
    match (failed.len(), from_the_start) {
        (0, _) => "no fault".to_string(),
        (1, false) => format!("after sensor {list}"),
        (_, false) => format!("after {list}"),
        (1, true) => format!("sensor {list} failed from the start"),
        (_, true) => format!("{list} failed from the start"),
    }
}

/// The phases of `episode`: the first from step 0 ("no fault", or the sensors failed from the
/// start), then one from each step at which more sensors fail (see the module documentation).
pub fn phases(episode: &EpisodeRecord) -> Vec<Phase> {
    let mut failed: Vec<usize> = Vec::new();
    let mut seen = SensorSet::empty();
    let mut phases = Vec::new();
    for t in &episode.trace {
        let new: Vec<usize> = t.faults.iter().filter(|&s| !seen.contains(s)).collect();
        if new.is_empty() && !phases.is_empty() {
            continue;
        }
        for s in new {
            seen.insert(s);
            failed.push(s);
        }
        phases.push(Phase::new(phase_name(&failed, t.step == 0), t.step));
    }
    if phases.is_empty() {
        phases.push(Phase::new(phase_name(&[], false), 0));
    }
    phases
}

/// The node executions of `episode` (which `program` ran) counted by [`phases`], node, subnode
/// and branch. Refused, naming the counts: executions that do not fit `program` (another
/// program's episode).
pub fn episode_usage(program: &Program, episode: &EpisodeRecord) -> Result<Usage> {
    let mut usage = Usage::new(program, phases(episode))?;
    let visits = &episode.visits;
    let mut step = 0usize;
    for (i, visit) in visits.iter().enumerate() {
        // The step a visit belongs to: the first whose end lies beyond it (a visit after the
        // last recorded end, which a finished episode does not have, counts in the last step).
        while step < episode.step_ends.len() && episode.step_ends[step] as usize <= i {
            step += 1;
        }
        usage.record(&NodeRecord {
            step: step.min(episode.step_ends.len().saturating_sub(1)) as u32,
            agent: 0,
            node: NodeId(visit.node),
            subnode: visit.subnode,
            branch: visit.branch,
            next: NodeId(visits.get(i + 1).map_or(0, |v| v.node)),
        });
    }
    if usage.unmatched() > 0 {
        return Err(Error::ForeignUsage {
            unmatched: usage.unmatched(),
            executions: visits.len(),
            shape: format!(
                "{} judgment and {} processing nodes of {} subnodes",
                program.judgment_nodes(),
                program.node_count() - 1 - program.judgment_nodes(),
                program.subnodes()
            ),
        });
    }
    Ok(usage)
}

/// Refuses an output path [`write_graph`] cannot write (the extension must be `.dot`, `.gv`,
/// `.svg` or `.png`), before any work.
pub fn check_graph_path(path: &Path) -> Result<()> {
    Ok(gnp_graph::check_path(path)?)
}

/// Writes `program`'s graph to `path` in the format its extension names (`.dot`/`.gv` for
/// Graphviz, `.svg` or `.png` laid out and drawn without it), with `usage`'s counts if given
/// and `title` above it (none if empty).
pub fn write_graph(
    path: &Path,
    program: &Program,
    usage: Option<&Usage>,
    title: &str,
) -> Result<()> {
    let mut view = View::new(program, &WallLabels).with_title(title);
    if let Some(usage) = usage {
        view = view.with_usage(usage);
    }
    Ok(gnp_graph::write(path, &view)?)
}

/// `program`'s graph as DOT text (what [`write_graph`] writes to a `.dot` file).
pub fn graph_dot(program: &Program, usage: Option<&Usage>, title: &str) -> Result<String> {
    let mut view = View::new(program, &WallLabels).with_title(title);
    if let Some(usage) = usage {
        view = view.with_usage(usage);
    }
    Ok(gnp_graph::dot(&view)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::ExperimentConfig;
    use crate::faults::FaultSchedule;
    use crate::scenario::{TestMode, run_test_episode};
    use gnp_graph::Labels;
    use khepera::Arena;

    /// The committed 3-subnode program of the paper-scale results.
    fn committed() -> Program {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../docs/results/paper/runs/subnodes=3/run02/best.json");
        crate::train::load_individual(&path).expect("the committed program loads")
    }

    fn episode(program: &Program, faults: &str, steps: u32) -> EpisodeRecord {
        let arena = Arena::builtin("default").expect("built-in arena");
        let schedule: FaultSchedule = faults.parse().expect("a schedule");
        let config = ExperimentConfig::default();
        run_test_episode(
            program,
            &arena,
            &config,
            schedule,
            steps,
            TestMode::Learning,
            3,
        )
    }

    #[test]
    fn the_task_names_its_functions() {
        assert_eq!(WallLabels.judgment(3, 512), "sensor 3 ≥ 512");
        assert_eq!(WallLabels.processing(0, 7), "right wheel = 7");
        assert_eq!(WallLabels.processing(1, -3), "left wheel = -3");
        assert_eq!(WallLabels.branch(0), "A");
    }

    #[test]
    fn phases_follow_the_failures_in_their_order() {
        let program = committed();
        let e = episode(&program, "100:5,200:2,300:6+4", 400);
        let got: Vec<(String, u32)> = phases(&e).into_iter().map(|p| (p.name, p.start)).collect();
        let want = [
            ("no fault", 0),
            ("after sensor 5", 100),
            ("after 5+2", 200),
            ("after 5+2+4+6", 300),
        ];
        let want: Vec<(String, u32)> = want.iter().map(|&(n, s)| (n.to_string(), s)).collect();
        assert_eq!(got, want);
        let start = episode(&program, "0:2+5,50:6", 100);
        let names: Vec<String> = phases(&start).into_iter().map(|p| p.name).collect();
        assert_eq!(names, ["2+5 failed from the start", "after 2+5+6"]);
        let none = episode(&program, "", 30);
        assert_eq!(phases(&none), [Phase::new("no fault", 0)]);
    }

    #[test]
    fn counts_add_up_to_the_episodes_node_executions_phase_by_phase() {
        let program = committed();
        let e = episode(&program, "150:2,300:5", 450);
        let usage = episode_usage(&program, &e).expect("the episode fits its program");
        assert_eq!(usage.total(), e.visits.len() as u64);
        assert_eq!(usage.unmatched(), 0);
        for (phase, range) in [(0, 0..150), (1, 150..300), (2, 300..450)] {
            let counted: u64 = (1..program.node_count())
                .map(|n| usage.visits(phase, NodeId(n)))
                .sum();
            let executed: usize = range.map(|s| e.visits_of(s).len()).sum();
            assert_eq!(counted, executed as u64, "phase {phase}");
        }
        // Per node and subnode too, in the middle phase.
        let node = e.visits_of(200)[0];
        let chosen = (150..300)
            .flat_map(|s| e.visits_of(s))
            .filter(|v| v.node == node.node && v.subnode == node.subnode)
            .count();
        assert_eq!(
            usage.choices(1, NodeId(node.node), node.subnode),
            chosen as u64
        );
    }

    #[test]
    fn another_programs_episode_is_refused_with_its_counts() {
        let program = committed();
        let mut e = episode(&program, "", 20);
        e.visits[3].subnode = 9;
        let err = episode_usage(&program, &e).expect_err("subnode 9 of 3");
        let text = err.to_string();
        assert!(text.contains("1 of the episode's"), "{text}");
        assert!(text.contains("3 subnodes"), "{text}");
    }

    #[test]
    fn graphs_are_written_by_extension_and_a_bad_one_is_refused() {
        let program = committed();
        let e = episode(&program, "100:2", 200);
        let usage = episode_usage(&program, &e).expect("fits");
        let dir = tempfile::tempdir().expect("a temporary directory");
        for name in ["g.dot", "g.svg"] {
            let path = dir.path().join(name);
            write_graph(&path, &program, Some(&usage), "title").expect("written");
            let text = std::fs::read_to_string(&path).expect("read back");
            for k in 0..program.node_count() {
                assert!(text.contains(&format!("\"node-{k}\"")), "{name}: node {k}");
            }
            assert!(text.contains("after sensor 2"), "{name}: the phases");
        }
        let dot = graph_dot(&program, None, "").expect("dot");
        assert!(dot.contains("sensor ") && dot.contains(" wheel = "));
        let bad = dir.path().join("g.jpg");
        let err = check_graph_path(&bad).expect_err("jpg");
        assert!(err.to_string().contains("g.jpg") && err.is_bad_input());
        assert!(write_graph(&bad, &program, None, "").is_err());
    }
}
