//! Bad input of every kind on the command line: exit code 2 and one message naming the file,
//! key or value, never a panic.

use std::path::{Path, PathBuf};

use super::cli::file;
use super::run_gnprl as gnprl;

const ARENA_OK: &str = "name = \"box\"\n[start]\nx = 0.5\ny = 0.5\ntheta_deg = 0\n[[walls]]\na = [0.0, 0.0]\nb = [1.0, 0.0]\nthickness = 0.01\n";

/// A valid individual's JSON, edited by `edit`, written to `dir/name`.
fn individual_file(dir: &Path, name: &str, edit: impl Fn(&mut serde_json::Value)) -> PathBuf {
    let library = gnprl::wall_library();
    let config = gnp::ProgramConfig {
        judgment_nodes: 8,
        processing_nodes: 6,
        subnodes: gnp::Subnodes::Fixed(2),
    };
    let program = gnp::Program::random(&config, library, &mut gnp::seed::rng(1));
    let mut value: serde_json::Value = serde_json::from_str(&program.to_json_string()).unwrap();
    edit(&mut value);
    let path = dir.join(name);
    std::fs::write(&path, value.to_string()).unwrap();
    path
}

/// Bad input of every kind: exit code 2, one message naming the file, key or value, no panic.
#[test]
fn bad_input_exits_with_code_2_and_a_clear_message() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = d.join("out");
    let out = out.to_str().unwrap();
    let s = |p: &PathBuf| p.to_str().unwrap().to_string();
    let config = |name: &str, text: &str| s(&file(d, name, text));
    let truncated = file(
        d,
        "truncated.json",
        &std::fs::read_to_string(individual_file(d, "ok.json", |_| {})).unwrap()[..200],
    );
    let version = individual_file(d, "version.json", |v| v["version"] = 2.into());
    let to_start = individual_file(d, "start.json", |v| {
        v["nodes"][0]["subnodes"][0]["next"][0] = 0.into()
    });
    let sensor = individual_file(d, "sensor.json", |v| {
        v["nodes"][0]["subnodes"][0]["function"] = 9.into()
    });
    let huge_q = file(
        d,
        "q.json",
        &std::fs::read_to_string(d.join("ok.json"))
            .unwrap()
            .replacen("\"q\":0.0", "\"q\":1e999", 1),
    );
    let inside = config("inside.toml", &ARENA_OK.replace("y = 0.5", "y = 0.01"));
    let empty = config(
        "empty.toml",
        "name = \"none\"\n[start]\nx = 0.5\ny = 0.5\ntheta_deg = 0\n",
    );
    let zero_wall = config(
        "zero.toml",
        &ARENA_OK.replace("b = [1.0, 0.0]", "b = [0.0, 0.0]"),
    );
    let checkpoint_dir = d.join("run");
    std::fs::create_dir_all(&checkpoint_dir).unwrap();
    std::fs::write(
        checkpoint_dir.join("checkpoint.json"),
        "{\"format\": \"gnprl-checkpoint\", \"vers",
    )
    .unwrap();
    let ok = s(&d.join("ok.json"));
    let mut cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![
                "train".into(),
                "--config".into(),
                config("alpha.toml", "[learning]\nalpha = 2.0\n"),
            ],
            "learning.alpha = 2",
        ),
        (
            vec![
                "train".into(),
                "--config".into(),
                config("eps.toml", "[learning]\nepsilon = 1.5\n"),
            ],
            "learning.epsilon = 1.5",
        ),
        (
            vec![
                "train".into(),
                "--config".into(),
                config("gamma.toml", "[learning]\ngamma = nan\n"),
            ],
            "learning.gamma = NaN",
        ),
        (
            vec![
                "train".into(),
                "--config".into(),
                config("gamma1.toml", "[learning]\ngamma = 1.0\n"),
            ],
            "gamma >= 1 lets Q values diverge",
        ),
        (
            vec![
                "train".into(),
                "--config".into(),
                config("inf.toml", "[evolution]\nmutation_rate = inf\n"),
            ],
            "evolution.mutation_rate = inf",
        ),
        (
            vec![
                "train".into(),
                "--config".into(),
                config("pop.toml", "[evolution]\npopulation = 0\n"),
            ],
            "evolution.population = 0",
        ),
        (
            vec![
                "train".into(),
                "--config".into(),
                config("split.toml", "[evolution]\nmutation = 300\n"),
            ],
            "1 + 240 + 300 = 541",
        ),
        (
            vec![
                "train".into(),
                "--config".into(),
                config("key.toml", "[learning]\nalhpa = 0.5\n"),
            ],
            "unknown field `alhpa`",
        ),
        (
            vec![
                "train".into(),
                "--config".into(),
                config("syntax.toml", "[learning\nalpha = 0.5\n"),
            ],
            "syntax.toml",
        ),
        (
            vec![
                "train".into(),
                "--config".into(),
                config("sim.toml", "[sim]\ncontrol_period = -1.0\n"),
            ],
            "sim.control_period must be finite and > 0 s, got -1",
        ),
        (
            vec![
                "train".into(),
                "--config".into(),
                s(&d.join("missing.toml")),
            ],
            "missing.toml: No such file",
        ),
        (
            vec!["train".into(), "--config".into(), s(&d.to_path_buf())],
            "is a directory",
        ),
        (
            vec!["train".into(), "--population".into(), "0".into()],
            "evolution.population = 0",
        ),
        (
            vec!["train".into(), "-m".into(), "0".into()],
            "\"0\" is not a number of subnodes",
        ),
        (
            vec![
                "train".into(),
                "--config".into(),
                config("sub.toml", "[program]\nsubnodes = 0\n"),
            ],
            "subnodes = 0\n  |            ^\n0 is not a number of subnodes (1..=64) or \"adaptive\"",
        ),
        (
            vec!["arena".into(), "check".into(), "nope".into()],
            "arena \"nope\": not a built-in arena (default, square, maze) and no file of that name",
        ),
        (
            vec!["train".into(), "--arena".into(), "nope".into()],
            "arena \"nope\": not a built-in arena (default, square, maze) and no file of that name",
        ),
        (
            vec!["train".into(), "--arena".into(), inside.clone()],
            "start pose overlaps wall 0",
        ),
        (
            vec!["train".into(), "--arena".into(), empty.clone()],
            "arena has no walls or obstacles",
        ),
        (
            vec!["train".into(), "--arena".into(), zero_wall.clone()],
            "wall 0: zero length",
        ),
        (
            vec!["train".into(), "--arena".into(), s(&d.join("nowhere.toml"))],
            "nowhere.toml",
        ),
        (
            vec![
                "train".into(),
                "--resume".into(),
                "--population".into(),
                "12".into(),
                "--out".into(),
                s(&checkpoint_dir),
            ],
            "not a valid checkpoint",
        ),
        (
            vec!["test".into(), "--individual".into(), s(&truncated)],
            "truncated.json: not valid JSON",
        ),
        (
            vec!["test".into(), "--individual".into(), s(&version)],
            "format version 2 is not supported",
        ),
        (
            vec!["test".into(), "--individual".into(), s(&to_start)],
            "points to the start node",
        ),
        (
            vec!["test".into(), "--individual".into(), s(&sensor)],
            "judgment function 9 does not exist",
        ),
        (
            vec!["test".into(), "--individual".into(), s(&huge_q)],
            "q.json",
        ),
        (
            vec![
                "test".into(),
                "--individual".into(),
                s(&d.join("absent.json")),
            ],
            "absent.json: No such file",
        ),
        (
            vec![
                "test".into(),
                "--individual".into(),
                ok.clone(),
                "--faults".into(),
                "100:9".into(),
            ],
            "sensor index 9 out of range",
        ),
        (
            vec![
                "test".into(),
                "--individual".into(),
                ok.clone(),
                "--faults".into(),
                "soon:2".into(),
            ],
            "is not a whole number",
        ),
        (
            vec!["sense".into(), "--pose".into(), "1,2".into()],
            "expected X,Y,THETA_DEG",
        ),
        (
            vec!["sense".into(), "--pose".into(), "nan,0.5,0".into()],
            "expected X,Y,THETA_DEG",
        ),
        (
            vec![
                "sense".into(),
                "--pose".into(),
                "0.001,0.5,0".into(),
                "--arena".into(),
                "square".into(),
            ],
            "overlaps",
        ),
        (
            vec!["arena".into(), "check".into(), s(&d.to_path_buf())],
            "directory",
        ),
        (
            vec!["arena".into(), "check".into(), empty],
            "no walls or obstacles",
        ),
        (
            vec!["reproduce".into(), "--preset".into(), "huge".into()],
            "huge",
        ),
        (
            vec![
                "reproduce".into(),
                "--runs".into(),
                "0".into(),
                "--out".into(),
                out.into(),
            ],
            "--runs 0",
        ),
        (
            vec![
                "reproduce".into(),
                "--subnodes".into(),
                "2,zero".into(),
                "--out".into(),
                out.into(),
            ],
            "\"zero\" is not a number of subnodes",
        ),
    ];
    cases.push((
        vec![
            "reproduce".into(),
            "--subnodes".into(),
            "2,2".into(),
            "--out".into(),
            out.into(),
        ],
        "lists GNP-RL 2sub twice",
    ));
    let adaptive = config(
        "adaptive.toml",
        "[program]\nsubnodes = 4\n[adaptive]\nenabled = true\n",
    );
    cases.push((
        vec![
            "test".into(),
            "--individual".into(),
            ok.clone(),
            "--config".into(),
            adaptive,
        ],
        "keeps 2 selectable",
    ));
    // reproduce's errors name what the user set, not the sweep that runs it.
    for (flags, expected) in [
        (
            ["--subnodes", "70"],
            "invalid value '70' for '--subnodes <LIST>': \"70\" is not a number of subnodes (1..=64) or \"adaptive\"",
        ),
        (
            ["--arena", "nowhere.toml"],
            "arena \"nowhere.toml\": not a built-in arena (default, square, maze) and no file of that name",
        ),
    ] {
        let mut args: Vec<String> = vec!["reproduce".into()];
        args.extend(flags.iter().map(|f| f.to_string()));
        args.extend(["--out".to_string(), out.to_string()]);
        cases.push((args, expected));
    }
    // A picture path the plotter cannot write is refused before the work it would show.
    let jpg = s(&d.join("path.jpg"));
    cases.push((
        vec!["arena".into(), "render".into(), "--out".into(), jpg.clone()],
        "path.jpg: unsupported picture format",
    ));
    cases.push((
        vec![
            "trajectory".into(),
            "--individual".into(),
            ok.clone(),
            "--out".into(),
            jpg,
        ],
        "path.jpg: unsupported picture format",
    ));
    assert!(cases.len() >= 20);
    for (mut args, expected) in cases {
        let needs_out =
            matches!(args[0].as_str(), "train" | "test") && !args.contains(&"--out".to_string());
        if needs_out {
            args.extend(["--out".to_string(), out.to_string()]);
        }
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, _, err) = gnprl(&refs);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(
            err.contains(expected),
            "{args:?}: {err:?} lacks {expected:?}"
        );
        assert!(
            !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
            "{err}"
        );
        // One message (a TOML error adds the offending line and a caret), not a dump.
        assert!(err.trim_end().lines().count() <= 6, "{err}");
        assert!(err.starts_with("error: "), "{err}");
    }
}
