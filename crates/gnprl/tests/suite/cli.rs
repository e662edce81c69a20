//! The binary: exit codes, messages, the small commands.

use std::process::Command;

fn gnprl(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_gnprl"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn sense_prints_eight_integers() {
    let (code, out, err) = gnprl(&[
        "sense",
        "--arena",
        "square",
        "--pose",
        "0.5,0.05,0",
        "--noise",
        "off",
    ]);
    assert_eq!(code, 0, "{err}");
    let values: Vec<u16> = out.split_whitespace().map(|v| v.parse().unwrap()).collect();
    assert_eq!(values.len(), 8);
    assert!(
        values[5] > 100,
        "the right side sensor sees the bottom wall: {values:?}"
    );
    assert_eq!(values[0], 0);
}

#[test]
fn bad_input_exits_with_code_2_and_a_message() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[learning]\nalpha = 2.0\n").unwrap();
    let out = dir.path().join("o");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec![
                "train",
                "--config",
                bad.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ],
            "learning.alpha = 2",
        ),
        (
            vec!["train", "--population", "0", "--out", out.to_str().unwrap()],
            "evolution.population = 0",
        ),
        (
            vec![
                "train",
                "--arena",
                "nowhere.toml",
                "--out",
                out.to_str().unwrap(),
            ],
            "nowhere.toml",
        ),
        (
            vec![
                "test",
                "--individual",
                "missing.json",
                "--out",
                out.to_str().unwrap(),
            ],
            "missing.json",
        ),
        (
            vec!["sense", "--pose", "1,2", "--arena", "square"],
            "expected X,Y,THETA_DEG",
        ),
        (
            vec!["sense", "--pose", "0.001,0.5,0", "--arena", "square"],
            "overlaps",
        ),
        (
            vec!["arena", "check", dir.path().to_str().unwrap()],
            "directory",
        ),
        (vec!["reproduce", "--preset", "huge"], "huge"),
    ];
    for (args, expected) in cases {
        let (code, _, err) = gnprl(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(
            err.contains(expected),
            "{args:?}: {err:?} lacks {expected:?}"
        );
        assert!(
            !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
            "{err}"
        );
    }
}

#[test]
fn arena_check_accepts_a_shipped_file_and_list_names_them() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../khepera/arenas/maze.toml");
    let (code, out, err) = gnprl(&["arena", "check", path]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("ok:"), "{out}");
    let (code, out, _) = gnprl(&["arena", "list"]);
    assert_eq!(code, 0);
    for name in ["default", "square", "maze"] {
        assert!(out.contains(name));
    }
}

#[test]
fn train_then_test_then_trajectory_from_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let run_s = run.to_str().unwrap();
    let (code, out, err) = gnprl(&[
        "train",
        "-m",
        "2",
        "--population",
        "12",
        "--generations",
        "2",
        "--steps",
        "100",
        "--out",
        run_s,
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("final best fitness"), "{out}");
    let best = run.join("best.json");
    let test_dir = dir.path().join("test");
    let (code, out, err) = gnprl(&[
        "test",
        "--individual",
        best.to_str().unwrap(),
        "--scenario",
        "sim2",
        "--out",
        test_dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("5 faulty sensors"), "{out}");
    let csv = std::fs::read_to_string(test_dir.join("rewards.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 5 * 1000);
    let picture = dir.path().join("path.svg");
    let (code, _, err) = gnprl(&[
        "trajectory",
        "--individual",
        best.to_str().unwrap(),
        "--faults",
        "200:2+5",
        "--length",
        "400",
        "--out",
        picture.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let svg = std::fs::read_to_string(&picture).unwrap();
    assert!(svg.contains("<svg") && svg.contains("sensor 2+5 fails"));
}
