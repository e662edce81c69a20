//! `gnprl replay`: the page of a committed program's Simulation I episode — its size, its data
//! against the library's episode, and in a real browser (headless Chromium, where installed):
//! no script error, every step drawn when played to the end, the scrubber's pose at step k the
//! pose `gnprl trajectory` draws at step k.

use super::{
    committed_episode, committed_individual, run_gnprl, run_on_committed, tool_available, workspace,
};
use gnprl::{ReplayData, Scenario, pose_text};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// The data inlined in a replay page.
fn data_of(html: &str) -> ReplayData {
    let open = "<script id=\"replay-data\" type=\"application/json\">";
    let start = html.find(open).expect("the data element") + open.len();
    let end = start + html[start..].find("</script>").expect("its end");
    serde_json::from_str(&html[start..end]).expect("the inlined data parses")
}

/// The browser `tools/replay-check.sh` drives: `CHROMIUM`, else Debian's `/usr/bin/chromium`.
fn browser() -> PathBuf {
    std::env::var_os("CHROMIUM").map_or_else(|| PathBuf::from("/usr/bin/chromium"), PathBuf::from)
}

fn replay(out: &Path, extra: &[&str]) -> (i32, String, String) {
    run_on_committed("replay", out, extra)
}

#[test]
fn a_simulation_one_replay_is_small_and_plays_in_a_real_browser() {
    let dir = tempfile::tempdir().unwrap();
    let page = dir.path().join("sim1.html");
    let (code, out, err) = replay(&page, &["--scenario", "sim1"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("6000 steps"), "{out}");
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(
        html.len() < 2_000_000,
        "{} bytes for 6,000 steps",
        html.len()
    );
    println!("replay of 6,000 steps: {} bytes", html.len());

    // The page's data is the library's episode, step by step.
    let (program, episode) = committed_episode(Scenario::Sim1);
    let data = data_of(&html);
    assert_eq!(data.steps, 6000);
    assert_eq!(data.steps, episode.trace.len());
    assert_eq!(data.nodes.len() as u32, program.node_count());
    for (k, t) in episode.trace.iter().enumerate() {
        let shown = [0, 1, 2]
            .map(|i| serde_json::to_string(&data.poses[3 * k + i]).unwrap())
            .join(",");
        assert_eq!(shown, pose_text(t.pose), "step {k}");
        assert_eq!(data.readings[8 * k..8 * k + 8], t.readings, "step {k}");
        assert_eq!(
            data.exec_counts[k] as usize,
            episode.visits_of(k).len(),
            "step {k}"
        );
    }
    let faults: Vec<(u32, Vec<usize>)> = data
        .faults
        .iter()
        .map(|e| (e.step, e.sensors.clone()))
        .collect();
    assert_eq!(
        faults,
        [
            (1000, vec![2]),
            (2000, vec![5]),
            (3000, vec![6]),
            (4000, vec![4]),
            (5000, vec![7])
        ]
    );
    let graph = data
        .graph_svg
        .as_deref()
        .expect("the program's graph inline");
    for k in 0..program.node_count() {
        assert!(graph.contains(&format!("id=\"node-{k}\"")), "node {k}");
    }

    // In the browser: played to the end, then the scrubber at steps just after the first fault
    // and at the last step.
    let chromium = browser();
    if !tool_available(
        "chromium",
        "GNPRL_REQUIRE_BROWSER",
        Command::new(&chromium).arg("--version"),
    ) {
        return;
    }
    let mut args = vec![page.to_str().unwrap().to_string()];
    for k in [1013usize, 5999] {
        args.push(pose_text(episode.trace[k].pose));
        args.push(k.to_string());
    }
    let started = Instant::now();
    let check = Command::new(workspace().join("tools/replay-check.sh"))
        .args(&args)
        .env("CHROMIUM", &chromium)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&check.stdout);
    assert!(
        check.status.success(),
        "tools/replay-check.sh {args:?} failed:\n{stdout}{}",
        String::from_utf8_lossy(&check.stderr)
    );
    assert!(stdout.contains("drew all 6000 steps"), "{stdout}");
    assert_eq!(stdout.matches("ok: #seek=").count(), 2, "{stdout}");
    println!(
        "{stdout}browser check: {:.1} s",
        started.elapsed().as_secs_f64()
    );
}

#[test]
fn a_simulation_two_replay_shows_its_k_5_episode() {
    let dir = tempfile::tempdir().unwrap();
    let page = dir.path().join("nested/sim2.html");
    let (code, _, err) = replay(&page, &["--scenario", "sim2", "--fault-order", "mirror"]);
    assert_eq!(code, 0, "{err}");
    let data = data_of(&std::fs::read_to_string(&page).unwrap());
    assert!(data.subtitle.contains("k = 5"), "{}", data.subtitle);
    assert!(
        data.subtitle.contains("fault order mirror"),
        "{}",
        data.subtitle
    );
    let sensors: Vec<usize> = data.faults.iter().flat_map(|e| e.sensors.clone()).collect();
    assert_eq!(
        sensors,
        [0, 1, 3, 6, 7],
        "the mirror images of 2, 5, 6, 4, 7"
    );
    assert_eq!(data.faults.len(), 1, "all five at once");
}

#[test]
fn replay_refuses_a_bad_output_name_and_a_missing_individual_before_the_work() {
    let dir = tempfile::tempdir().unwrap();
    let individual = committed_individual();
    let cases: [(Vec<String>, &str); 3] = [
        (
            vec![
                "--individual".into(),
                individual.display().to_string(),
                "--out".into(),
                dir.path().join("page.png").display().to_string(),
            ],
            "page.png: a replay is an HTML page",
        ),
        (
            vec![
                "--individual".into(),
                dir.path().join("none.json").display().to_string(),
                "--out".into(),
                dir.path().join("page.html").display().to_string(),
            ],
            "none.json",
        ),
        (
            vec![
                "--individual".into(),
                individual.display().to_string(),
                "--fault-order".into(),
                "sideways".into(),
                "--out".into(),
                dir.path().join("page.html").display().to_string(),
            ],
            "sideways",
        ),
    ];
    for (args, expected) in cases {
        let mut all = vec!["replay"];
        all.extend(args.iter().map(String::as_str));
        let started = Instant::now();
        let (code, _, err) = run_gnprl(&all);
        assert_eq!(code, 2, "{all:?}: {err}");
        assert!(
            err.contains(expected),
            "{all:?}: {err:?} lacks {expected:?}"
        );
        assert!(!err.contains("panicked"), "{err}");
        assert!(
            started.elapsed().as_secs_f64() < 5.0,
            "refused only after running"
        );
    }
    assert!(!dir.path().join("page.html").exists());
    assert!(!dir.path().join("page.png").exists());
}
