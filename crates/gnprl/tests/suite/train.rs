//! Training: improvement, files, checkpoints and byte-identical resume.

use super::{is_timing, snapshot, tiny_config};
use gnprl::{
    Error, ExperimentConfig, TrainOptions, TrainProgress as Progress, load_arena, load_individual,
    train,
};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

fn small() -> ExperimentConfig {
    let mut c = tiny_config();
    c.set_population(16);
    c.evolution.generations = 5;
    c.run.checkpoint_every = 2;
    c.run.seed = 11;
    c
}

#[test]
fn a_few_generations_raise_the_best_fitness_above_the_initial_population() {
    let mut c = tiny_config();
    c.set_population(60);
    c.evolution.generations = 8;
    c.episode.steps = 300;
    c.run.seed = 5;
    let arena = load_arena("default").unwrap();
    let dir = tempfile::tempdir().unwrap();
    let outcome = train(&c, &arena, dir.path(), &TrainOptions::default()).unwrap();
    let first = outcome.history[0].best;
    let last = outcome.history.last().unwrap().best;
    assert!(last > first, "best fitness {first} -> {last}");
    assert!(outcome.history.last().unwrap().mean > outcome.history[0].mean);
}

#[test]
fn training_writes_its_files_and_the_best_individual_loads() {
    let c = small();
    let arena = load_arena("default").unwrap();
    let dir = tempfile::tempdir().unwrap();
    let outcome = train(&c, &arena, dir.path(), &TrainOptions::default()).unwrap();
    for f in [
        "config.toml",
        "generations.csv",
        "timing.csv",
        "checkpoint.json",
        "best.json",
        "summary.json",
    ] {
        assert!(dir.path().join(f).is_file(), "{f} missing");
    }
    let csv = std::fs::read_to_string(dir.path().join("generations.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 5);
    assert!(csv.starts_with("generation,best,mean,median,worst\n"));
    let best = load_individual(&dir.path().join("best.json")).unwrap();
    assert_eq!(best, outcome.best);
    assert_eq!(best.subnodes(), c.program.subnodes.per_node());
    let written = std::fs::read_to_string(dir.path().join("config.toml")).unwrap();
    assert_eq!(
        ExperimentConfig::from_toml_str(&written, "config.toml").unwrap(),
        c
    );
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left behind");
}

/// Trains `config` into a fresh directory, stopping after each generation in `stops`, resuming
/// each time; returns the directory.
fn train_with_stops(config: &ExperimentConfig, stops: &[u32]) -> tempfile::TempDir {
    train_with_stops_editing(config, stops, &|_| {})
}

/// [`train_with_stops`], calling `edit` on the directory after each stop.
fn train_with_stops_editing(
    config: &ExperimentConfig,
    stops: &[u32],
    edit: &dyn Fn(&Path),
) -> tempfile::TempDir {
    let arena = load_arena(&config.task.arena).unwrap();
    let dir = tempfile::tempdir().unwrap();
    for (i, &stop_after) in stops.iter().enumerate() {
        let stop = AtomicBool::new(false);
        let progress = |p: &Progress| {
            if p.generation + 1 == stop_after {
                stop.store(true, Ordering::SeqCst);
            }
        };
        let options = TrainOptions {
            resume: i > 0,
            progress: &progress,
            stop: Some(&stop),
        };
        let result = train(config, &arena, dir.path(), &options);
        assert!(
            matches!(result, Err(Error::Interrupted)),
            "stop after {stop_after}: {result:?}"
        );
        edit(dir.path());
    }
    train(
        config,
        &arena,
        dir.path(),
        &TrainOptions {
            resume: !stops.is_empty(),
            ..TrainOptions::default()
        },
    )
    .unwrap();
    dir
}

#[test]
fn interrupted_and_resumed_training_gives_byte_identical_files() {
    let c = small();
    let straight = snapshot(train_with_stops(&c, &[]).path(), &is_timing);
    // Stops between checkpoints (1, 3) and right on them (2, 4).
    for stops in [vec![1], vec![2], vec![3, 4], vec![1, 2, 3]] {
        let resumed = snapshot(train_with_stops(&c, &stops).path(), &is_timing);
        assert_eq!(
            straight.iter().map(|(n, _)| n).collect::<Vec<_>>(),
            resumed.iter().map(|(n, _)| n).collect::<Vec<_>>()
        );
        for ((name, a), (_, b)) in straight.iter().zip(&resumed) {
            assert!(a == b, "{name} differs after stops {stops:?}");
        }
    }
}

/// A sweep derives seeds from all of `u64`, but TOML integers stop at `i64::MAX`: such a run's
/// `config.toml` and checkpoint must still read back, so that it can resume.
#[test]
fn a_seed_above_i64_max_survives_config_toml_and_a_resume() {
    let mut c = small();
    c.run.seed = 11_774_779_724_171_252_956;
    let text = c.to_toml();
    assert!(text.contains("seed = \"11774779724171252956\""), "{text}");
    assert!(c.same_as_toml(&text));
    let back: ExperimentConfig = toml::from_str(&text).unwrap();
    assert_eq!(back, c);
    // Small seeds stay plain integers, and a quoted one is read too.
    assert!(small().to_toml().contains("seed = 11\n"));
    let quoted: ExperimentConfig = toml::from_str("[run]\nseed = \"11\"\n").unwrap();
    assert_eq!(quoted.run.seed, 11);
    for bad in [
        "seed = -1",
        "seed = \"x\"",
        "seed = \"18446744073709551616\"",
    ] {
        let err = toml::from_str::<ExperimentConfig>(&format!("[run]\n{bad}\n")).unwrap_err();
        assert!(err.to_string().contains("whole number"), "{bad}: {err}");
    }
    let straight = snapshot(train_with_stops(&c, &[]).path(), &is_timing);
    let resumed = snapshot(train_with_stops(&c, &[1, 3]).path(), &is_timing);
    assert_eq!(straight, resumed);
}

#[test]
fn a_run_stopped_by_a_version_that_wrote_big_seeds_unquoted_resumes() {
    let mut c = small();
    c.run.seed = 11_774_779_724_171_252_956;
    let straight = snapshot(train_with_stops(&c, &[]).path(), &is_timing);
    // Stopped after generation 3, then its files rewritten as versions before the quoted seed
    // wrote them: a bare integer above i64::MAX. The TOML reader hands such an integer to the
    // seed's visitor as a u64, so the run resumes, and ends with the files of a straight run
    // (config.toml rewritten quoted).
    let unquote = |dir: &Path| {
        for (file, quoted, bare) in [
            (
                "config.toml",
                "seed = \"11774779724171252956\"",
                "seed = 11774779724171252956",
            ),
            (
                "checkpoint.json",
                "seed = \\\"11774779724171252956\\\"",
                "seed = 11774779724171252956",
            ),
        ] {
            let path = dir.join(file);
            let text = std::fs::read_to_string(&path).unwrap();
            assert!(text.contains(quoted), "{file}: {text}");
            std::fs::write(&path, text.replace(quoted, bare)).unwrap();
        }
        let legacy = std::fs::read_to_string(dir.join("config.toml")).unwrap();
        assert_eq!(
            ExperimentConfig::from_toml_str(&legacy, "config.toml").unwrap(),
            c
        );
        assert!(c.same_as_toml(&legacy));
    };
    let resumed = snapshot(
        train_with_stops_editing(&c, &[3], &unquote).path(),
        &is_timing,
    );
    assert_eq!(straight, resumed);
}

#[test]
fn an_existing_run_is_not_overwritten_without_resume() {
    let c = small();
    let arena = load_arena("default").unwrap();
    let dir = tempfile::tempdir().unwrap();
    train(&c, &arena, dir.path(), &TrainOptions::default()).unwrap();
    let err = train(&c, &arena, dir.path(), &TrainOptions::default()).unwrap_err();
    assert!(err.to_string().contains("pass --resume"), "{err}");
    let mut other = c.clone();
    other.learning.alpha = 0.5;
    let options = TrainOptions {
        resume: true,
        ..TrainOptions::default()
    };
    let err = train(&other, &arena, dir.path(), &options).unwrap_err();
    assert!(err.to_string().contains("different configuration"), "{err}");
}

/// A run killed before its first checkpoint leaves `config.toml` alone: the directory holds a
/// run (gnprl-io's one rule for every trainer), so it takes `--resume`, which trains it again
/// into the files of an uninterrupted run.
#[test]
fn a_run_killed_before_its_first_checkpoint_resumes_into_an_uninterrupted_one() {
    let c = small();
    let straight = snapshot(train_with_stops(&c, &[]).path(), &is_timing);
    let arena = load_arena("default").unwrap();
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("config.toml"), c.to_toml()).unwrap();
    let err = train(&c, &arena, dir.path(), &TrainOptions::default()).unwrap_err();
    assert!(err.to_string().contains("pass --resume"), "{err}");
    let resume = TrainOptions {
        resume: true,
        ..TrainOptions::default()
    };
    train(&c, &arena, dir.path(), &resume).unwrap();
    assert_eq!(straight, snapshot(dir.path(), &is_timing));
}

/// A checkpoint edited into an impossible state is refused with the file named, never a panic:
/// a finished run without its best, or a population of another size than the configuration's.
#[test]
fn an_inconsistent_checkpoint_is_refused_on_resume() {
    let c = small();
    let arena = load_arena("default").unwrap();
    let dir = tempfile::tempdir().unwrap();
    train(&c, &arena, dir.path(), &TrainOptions::default()).unwrap();
    let path = dir.path().join("checkpoint.json");
    let original: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let options = TrainOptions {
        resume: true,
        ..TrainOptions::default()
    };
    type Edit = fn(&mut serde_json::Value);
    let edits: [(&str, Edit); 2] = [
        ("last_best", |v| v["last_best"] = serde_json::Value::Null),
        ("population 16", |v| {
            v["population"].as_array_mut().unwrap().pop();
        }),
    ];
    for (expected, edit) in edits {
        let mut edited = original.clone();
        edit(&mut edited);
        std::fs::write(&path, edited.to_string()).unwrap();
        let err = train(&c, &arena, dir.path(), &options).unwrap_err();
        assert!(matches!(err, Error::InFile { .. }), "{err:?}");
        let message = err.to_string();
        assert!(message.contains("checkpoint.json"), "{message}");
        assert!(message.contains(expected), "{message}");
    }
}

/// A finished run is whole without its checkpoint: `config.toml`, `generations.csv`,
/// `best.json` and `summary.json` (what `docs/results/` commits) resume to the same outcome
/// without training again; without `--resume` the directory is not overwritten; files that
/// disagree with each other are refused, naming the file.
#[test]
fn a_finished_run_in_its_committed_form_resumes_without_training() {
    let c = small();
    let arena = load_arena("default").unwrap();
    let dir = tempfile::tempdir().unwrap();
    let trained = train(&c, &arena, dir.path(), &TrainOptions::default()).unwrap();
    for f in ["checkpoint.json", "timing.csv"] {
        std::fs::remove_file(dir.path().join(f)).unwrap();
    }
    let committed = snapshot(dir.path(), &|_| false);
    let generations = std::sync::atomic::AtomicU32::new(0);
    let count = |_: &Progress| {
        generations.fetch_add(1, Ordering::Relaxed);
    };
    let options = TrainOptions {
        resume: true,
        progress: &count,
        stop: None,
    };
    let again = train(&c, &arena, dir.path(), &options).unwrap();
    assert_eq!(generations.load(Ordering::Relaxed), 0, "trained again");
    assert_eq!(again.best, trained.best);
    assert_eq!(
        again.history, trained.history,
        "the CSV reads back bit for bit"
    );
    assert_eq!(again.summary, trained.summary);
    assert_eq!(
        snapshot(dir.path(), &|_| false),
        committed,
        "nothing rewritten"
    );

    let err = train(&c, &arena, dir.path(), &TrainOptions::default()).unwrap_err();
    assert!(
        err.to_string().contains("already holds a finished run"),
        "{err}"
    );
    let mut other = c.clone();
    other.learning.alpha = 0.5;
    let err = train(&other, &arena, dir.path(), &options).unwrap_err();
    assert!(err.to_string().contains("different configuration"), "{err}");
    let csv = dir.path().join("generations.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    let cut: String = text.lines().take(3).map(|l| format!("{l}\n")).collect();
    std::fs::write(&csv, cut).unwrap();
    let err = train(&c, &arena, dir.path(), &options).unwrap_err();
    assert!(err.is_bad_input(), "{err:?}");
    assert!(
        err.to_string()
            .contains("generations.csv: 2 generations recorded for a run of 5"),
        "{err}"
    );
}

/// A checkpoint written by an earlier version, whose configuration says `[adaptive] enabled`,
/// still resumes: an adaptive run's (`enabled = true` beside `subnodes = 4`) and a fixed one's.
#[test]
fn an_earlier_versions_checkpoint_resumes() {
    let arena = load_arena("default").unwrap();
    let options = TrainOptions {
        resume: true,
        ..TrainOptions::default()
    };
    for adaptive in [false, true] {
        let mut c = small();
        if adaptive {
            c.program.subnodes = gnprl::Subnodes::Adaptive;
        }
        let dir = tempfile::tempdir().unwrap();
        let straight = train(&c, &arena, dir.path(), &TrainOptions::default()).unwrap();
        let path = dir.path().join("checkpoint.json");
        let mut checkpoint: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let text = checkpoint["config"].as_str().unwrap().to_string();
        let old = if adaptive {
            text.replace("subnodes = \"adaptive\"", "subnodes = 4")
                .replace("[adaptive]\n", "[adaptive]\nenabled = true\n")
        } else {
            text.replace("[adaptive]\n", "[adaptive]\nenabled = false\n")
        };
        assert_ne!(old, text);
        checkpoint["config"] = serde_json::Value::String(old);
        std::fs::write(&path, checkpoint.to_string()).unwrap();
        let resumed = train(&c, &arena, dir.path(), &options).unwrap();
        assert_eq!(resumed.history, straight.history, "adaptive: {adaptive}");
    }
}
