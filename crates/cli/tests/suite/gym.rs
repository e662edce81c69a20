//! `gnprl gym list|train|test`, `gnprl show` of a gym program and a gym sweep, through the
//! binary: what a user sees, the files written, exit codes of bad input.

use super::run_gnprl;
use std::path::Path;

fn train_tiny(out: &Path, extra: &[&str]) -> (i32, String, String) {
    let mut args = vec![
        "gym",
        "train",
        "--env",
        "CartPole-v1",
        "--population",
        "30",
        "--generations",
        "3",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(extra);
    run_gnprl(&args)
}

#[test]
fn gym_list_names_every_environment_with_its_features_and_actions() {
    let (code, out, _) = run_gnprl(&["gym", "list"]);
    assert_eq!(code, 0);
    for id in gnprl_envs::IDS {
        assert!(out.contains(id), "{id} missing:\n{out}");
    }
    assert!(out.contains("pole angle"), "{out}");
    assert!(out.contains("push left, push right"), "{out}");
    assert!(
        out.contains("unbounded: seen in 100 random episodes"),
        "{out}"
    );
    assert!(
        out.contains("action torque: 21 values from -2 to 2"),
        "{out}"
    );
}

#[test]
fn gym_train_then_test_and_show_a_program() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let (code, out, err) = train_tiny(&run, &[]);
    assert_eq!(code, 0, "{err}");
    // 30 individuals × 3 episodes and the 5 fittest re-scored on 10 more, 3 generations, and
    // the validation target not reached: the champion is the best-validated generation's best.
    assert!(out.contains("trained 3 generations (420 episodes"), "{out}");
    assert!(out.contains("did not reach 475"), "{out}");
    assert!(
        out.contains("champion: the best program of generation "),
        "{out}"
    );
    for file in [
        "config.toml",
        "layout.json",
        "generations.csv",
        "best.json",
        "summary.json",
    ] {
        assert!(run.join(file).is_file(), "{file}");
    }
    let best = run.join("best.json");
    let best = best.to_str().unwrap();
    let (code, out, err) = run_gnprl(&["gym", "test", "--individual", best, "--episodes", "10"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("10 episodes (seeds 1000000..1000009), faults none"),
        "{out}"
    );
    // Beside the test, the figure the champion was chosen on.
    assert!(
        out.contains("validation when it was chosen (generation ")
            && out.contains("over 100 episodes (seeds 2000000..2000099), mode adapting"),
        "{out}"
    );
    let (code, faulty, err) = run_gnprl(&[
        "gym",
        "test",
        "--individual",
        best,
        "--episodes",
        "10",
        "--faults",
        "5:2+3",
        "--fault-mode",
        "freeze",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(faulty.contains("faults 5:2+3 (freeze)"), "{faulty}");
    for protocol in ["sim1", "sim2"] {
        let (code, out, err) = run_gnprl(&[
            "gym",
            "test",
            "--individual",
            best,
            "--episodes",
            "5",
            "--protocol",
            protocol,
            "--order",
            "2,3",
        ]);
        assert_eq!(code, 0, "{err}");
        assert!(
            out.contains("order 2,3 (pole angle, pole angular velocity)"),
            "{out}"
        );
        assert_eq!(out.lines().count(), 5, "{out}");
    }
    let picture = dir.path().join("program.dot");
    let (code, _, err) = run_gnprl(&[
        "show",
        "--individual",
        best,
        "--out",
        picture.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let dot = std::fs::read_to_string(&picture).unwrap();
    assert!(dot.contains("CartPole-v1"), "{dot}");
    assert!(
        dot.contains("push left") || dot.contains("push right"),
        "{dot}"
    );
    assert!(dot.contains(" ≥ "), "{dot}");
}

#[test]
fn an_existing_run_is_refused_without_resume_and_resumed_with_it() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    assert_eq!(train_tiny(&run, &[]).0, 0);
    let summary = std::fs::read_to_string(run.join("summary.json")).unwrap();
    let (code, _, err) = train_tiny(&run, &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--resume"), "{err}");
    let (code, _, err) = run_gnprl(&["gym", "train", "--out", run.to_str().unwrap(), "--resume"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        std::fs::read_to_string(run.join("summary.json")).unwrap(),
        summary
    );
}

#[test]
fn max_seconds_ends_a_run_as_finished_and_bad_seconds_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("timed");
    // 1 ms: the first generation already ends after it.
    let (code, said, err) = train_tiny(&out, &["--max-seconds", "0.001"]);
    assert_eq!(code, 0, "{err}");
    // One generation, in the singular.
    assert!(said.contains("trained 1 generation ("), "{said}");
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("\"generations\": 1,"), "{summary}");
    assert!(out.join("best.json").exists());
    for bad in ["0", "-1", "inf", "soon"] {
        let again = dir.path().join("bad");
        let (code, _, err) = train_tiny(&again, &["--max-seconds", bad]);
        assert_eq!(code, 2, "{bad}: {err}");
        assert!(err.contains("--max-seconds") && err.contains(bad), "{err}");
        assert!(!again.exists(), "{bad}");
    }
}

#[test]
fn bad_gym_input_exits_with_code_2_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x");
    let out = out.to_str().unwrap();
    let (code, _, err) = run_gnprl(&["gym", "train", "--env", "CartPole-v0", "--out", out]);
    assert_eq!(code, 2);
    assert!(
        err.contains("CartPole-v0") && err.contains("CartPole-v1"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    let (code, _, err) = run_gnprl(&["gym", "train", "--out", out]);
    assert_eq!(code, 2);
    assert!(err.contains("--env"), "{err}");
    let (code, _, err) = run_gnprl(&[
        "gym",
        "train",
        "--env",
        "Acrobot-v1",
        "--population",
        "0",
        "--out",
        out,
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("evolution.population = 0"), "{err}");

    let run = dir.path().join("run");
    assert_eq!(train_tiny(&run, &[]).0, 0);
    let best = run.join("best.json");
    let best = best.to_str().unwrap();
    let (code, _, err) = run_gnprl(&["gym", "test", "--individual", best, "--faults", "10:4"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("\"10:4\"") && err.contains("4 features"),
        "{err}"
    );
    let (code, _, err) = run_gnprl(&["gym", "test", "--individual", best, "--env", "Acrobot-v1"]);
    assert_eq!(code, 2);
    assert!(err.contains("trained on CartPole-v1"), "{err}");
    let (code, _, err) = run_gnprl(&[
        "gym",
        "test",
        "--individual",
        best,
        "--protocol",
        "sim1",
        "--order",
        "1,9",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("\"9\""), "{err}");
    let (code, _, err) = run_gnprl(&["gym", "test", "--individual", best, "--fault-mode", "melt"]);
    assert_eq!(code, 2);
    assert!(err.contains("melt"), "{err}");
    // A fault mode given where the test mode goes says where it belongs.
    let (code, _, err) = run_gnprl(&["gym", "test", "--individual", best, "--mode", "freeze"]);
    assert_eq!(code, 2);
    assert!(err.contains("--fault-mode freeze"), "{err}");
    // The test modes by name: greedy and frozen-greedy give one policy each, and frozen-greedy
    // never learns, so its episodes are the same whatever ran before them.
    for mode in ["adapting", "adapting-greedy", "frozen-greedy", "frozen"] {
        let (code, out, err) = run_gnprl(&[
            "gym",
            "test",
            "--individual",
            best,
            "--episodes",
            "5",
            "--mode",
            mode,
        ]);
        assert_eq!(code, 0, "{err}");
        assert!(out.contains(&format!("mode {mode}:")), "{out}");
    }
}

#[test]
fn a_gym_sweep_plans_runs_and_merges_through_the_sweep_commands() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("gym.toml");
    std::fs::write(
        &spec,
        r#"
task = "gym"
runs = 1
tests = ["test", "sim2"]
test_episodes = 5
fault_features = 2
[set]
env = "Acrobot-v1"
population = 20
"evolution.generations" = 2
[grid]
subnodes = [1, 2]
"#,
    )
    .unwrap();
    let sweep = dir.path().join("sweep");
    let sweep = sweep.to_str().unwrap();
    let (code, out, err) = run_gnprl(&[
        "sweep",
        "plan",
        "--spec",
        spec.to_str().unwrap(),
        "--out",
        sweep,
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("planned 2 runs"), "{out}");
    let (code, _, err) = run_gnprl(&["sweep", "run", "--dir", sweep]);
    assert_eq!(code, 0, "{err}");
    let (code, out, err) = run_gnprl(&["sweep", "status", "--dir", sweep]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("done 2"), "{out}");
    let (code, _, err) = run_gnprl(&["sweep", "merge", "--dir", sweep]);
    assert_eq!(code, 0, "{err}");
    let runs = std::fs::read_to_string(Path::new(sweep).join("runs.csv")).unwrap();
    let header = runs.lines().next().unwrap();
    for column in ["train_best", "episodes", "test_r0", "sim2_k0", "sim2_k2"] {
        assert!(header.contains(column), "{column} missing: {header}");
    }
    assert_eq!(runs.lines().count(), 3, "{runs}");
    // A run's configuration is a gym run's: gnprl gym test reads it.
    let best = Path::new(sweep).join("runs/subnodes=2/run00/best.json");
    let (code, out, err) = run_gnprl(&[
        "gym",
        "test",
        "--individual",
        best.to_str().unwrap(),
        "--episodes",
        "3",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("on Acrobot-v1"), "{out}");

    // A key no gym run has is refused at planning, naming it.
    std::fs::write(&spec, "task = \"gym\"\n[set]\n\"learning.alpah\" = 0.5\n").unwrap();
    let (code, _, err) = run_gnprl(&[
        "sweep",
        "plan",
        "--spec",
        spec.to_str().unwrap(),
        "--out",
        sweep,
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("learning.alpah"), "{err}");
}
