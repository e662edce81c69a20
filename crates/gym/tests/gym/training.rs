//! Training: the same bytes on 1 and 2 threads, an interrupted run resumed to the same bytes,
//! stopping at a validation target, the usage order, bad configurations.

use super::{files, on_threads, quiet, small_config};
use gnprl_gym::{Error, GymConfig, PlayOptions, TrainOptions, play, test_seeds, train};
use std::sync::atomic::{AtomicBool, Ordering};

#[test]
fn a_run_gives_the_same_bytes_on_one_and_two_threads() {
    let config = small_config("CartPole-v1", 40, 6);
    let dirs = [tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap()];
    for (threads, dir) in [1, 2].into_iter().zip(&dirs) {
        on_threads(threads, || {
            train(&config, dir.path(), &quiet(false)).unwrap()
        });
    }
    assert_eq!(files(dirs[0].path()), files(dirs[1].path()));
}

#[test]
fn an_interrupted_run_resumes_to_the_bytes_of_one_never_stopped() {
    // With the library's selection for Gymnasium tasks: re-scoring, a validated champion (kept
    // in the checkpoint), a confirmation.
    let mut config = small_config("Acrobot-v1", 20, 5);
    config.run.checkpoint_every = 2;
    config.gnp.episode.rescore_top = 2;
    config.gnp.episode.rescore_episodes = 2;
    config.run.champion = gnprl_gym::Champion::Validated;
    config.run.stop_at = Some(1e9);
    config.run.validation_episodes = 3;
    config.run.confirmation_episodes = 2;
    let straight = tempfile::tempdir().unwrap();
    train(&config, straight.path(), &quiet(false)).unwrap();

    let stopped = tempfile::tempdir().unwrap();
    let stop = AtomicBool::new(false);
    let seen = std::sync::atomic::AtomicU32::new(0);
    let progress = |_: &gnprl_gym::Progress| {
        if seen.fetch_add(1, Ordering::SeqCst) == 2 {
            stop.store(true, Ordering::SeqCst);
        }
    };
    let interrupted = train(
        &config,
        stopped.path(),
        &TrainOptions {
            resume: false,
            progress: &progress,
            stop: Some(&stop),
            deadline: None,
        },
    );
    assert!(matches!(interrupted, Err(Error::Interrupted)));
    assert!(!stopped.path().join("summary.json").exists());
    // Without --resume the directory is refused, not overwritten.
    let refused = train(&config, stopped.path(), &quiet(false)).unwrap_err();
    assert!(refused.to_string().contains("--resume"), "{refused}");
    train(&config, stopped.path(), &quiet(true)).unwrap();
    assert_eq!(files(straight.path()), files(stopped.path()));

    // Another configuration in the same directory is refused.
    let mut other = config.clone();
    other.seed += 1;
    let message = train(&other, stopped.path(), &quiet(true))
        .unwrap_err()
        .to_string();
    assert!(message.contains("another configuration"), "{message}");
}

#[test]
fn a_run_stops_at_the_generation_whose_best_reaches_the_validation_target() {
    // A target every program reaches: Pendulum's returns are negative.
    let mut config = small_config("Pendulum-v1", 20, 10);
    config.run.stop_at = Some(-1e9);
    config.run.validation_episodes = 3;
    let dir = tempfile::tempdir().unwrap();
    let trained = train(&config, dir.path(), &quiet(false)).unwrap();
    assert_eq!(trained.summary.generations, 1);
    assert_eq!(trained.summary.solved_generation, Some(0));
    assert_eq!(trained.summary.episodes, 20);
    assert_eq!(trained.summary.validation_episodes, 3);
    assert_eq!(trained.summary.steps, 20 * 200);
    // The validation is the best program's mean return on the validation seeds.
    let validation = play(
        &trained.best,
        &gnprl_gym::task_of(&config).unwrap(),
        &config.gnp,
        &gnprl_gym::validation_seeds(3),
        &PlayOptions::default(),
    )
    .unwrap();
    let mean = validation.iter().map(|e| e.total).sum::<f64>() / 3.0;
    assert_eq!(trained.history[0].validation, Some(mean));
}

#[test]
fn training_solves_cartpole_and_the_champion_holds_up_on_unseen_seeds() {
    // 300 individuals × 3 episodes, to a validation mean of 475 (Gymnasium's "solved"): this
    // seed gets there at generation 118 (a run is a pure function of its configuration).
    let mut config = small_config("CartPole-v1", 300, 150);
    config.seed = 5;
    config.gnp.episode.episodes = 3;
    config.run.stop_at = Some(475.0);
    let dir = tempfile::tempdir().unwrap();
    let trained = train(&config, dir.path(), &quiet(false)).unwrap();
    let first = trained.history[0];
    let last = trained.history.last().unwrap();
    assert!(last.mean > 5.0 * first.mean, "{first:?} → {last:?}");
    let solved = trained.summary.solved_generation.expect("solved");
    assert_eq!(solved + 1, trained.summary.generations);
    assert!(last.validation.unwrap() >= 475.0);
    let task = gnprl_gym::task_of(&config).unwrap();
    let tested = play(
        &trained.best,
        &task,
        &config.gnp,
        &test_seeds(100),
        &PlayOptions::default(),
    )
    .unwrap();
    let mean = tested.iter().map(|e| e.total).sum::<f64>() / 100.0;
    // A random policy averages about 22 and a constant push about 9.
    assert!(mean > 400.0, "{mean}");
    let order = gnprl_gym::usage_order(&trained.best, &task, &config.gnp, &test_seeds(3)).unwrap();
    let mut sorted = order.clone();
    sorted.sort();
    assert_eq!(sorted, vec![0, 1, 2, 3]);
}

#[test]
fn a_bad_configuration_is_an_error_naming_the_key_and_value() {
    let message = GymConfig::new("CartPole-v9", gnp::Subnodes::Fixed(2))
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("CartPole-v9") && message.contains("CartPole-v1"),
        "{message}"
    );
    let mut config = small_config("CartPole-v1", 10, 1);
    config.task.reward_scale = f64::NAN;
    let message = config.validate().unwrap_err().to_string();
    assert!(message.contains("task.reward_scale = NaN"), "{message}");
    let text = small_config("CartPole-v1", 10, 1).to_toml();
    let bad = text.replace("[task]", "[task]\ntresholds = 3");
    let message = GymConfig::from_toml(&bad, "run.toml")
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("run.toml") && message.contains("tresholds"),
        "{message}"
    );
    assert_eq!(
        GymConfig::from_toml(&text, "run.toml").unwrap(),
        small_config("CartPole-v1", 10, 1)
    );
}

#[test]
fn another_environment_brings_its_time_limit_and_solved_return_unless_they_were_changed() {
    let mut config = GymConfig::new("CartPole-v1", gnp::Subnodes::Fixed(2)).unwrap();
    assert_eq!(
        (config.gnp.episode.steps, config.run.stop_at),
        (500, Some(475.0))
    );
    config.set_env("MountainCar-v0").unwrap();
    assert_eq!(
        (config.gnp.episode.steps, config.run.stop_at),
        (200, Some(-110.0))
    );
    config.gnp.episode.steps = 150;
    config.run.stop_at = Some(-150.0);
    config.set_env("Acrobot-v1").unwrap();
    assert_eq!(
        (config.gnp.episode.steps, config.run.stop_at),
        (150, Some(-150.0))
    );
    let mut pendulum = GymConfig::new("Pendulum-v1", gnp::Subnodes::Fixed(1)).unwrap();
    assert_eq!(pendulum.run.stop_at, None);
    assert!(pendulum.set_env("Pendulum-v9").is_err());
    assert_eq!(pendulum.env, "Pendulum-v1");
}

#[test]
fn the_validated_champion_is_the_generation_best_with_the_highest_held_out_mean() {
    // A target nobody reaches: every generation is validated, none stops the run.
    let mut config = small_config("CartPole-v1", 20, 6);
    config.run.stop_at = Some(1e9);
    config.run.validation_episodes = 5;
    config.run.confirmation_episodes = 7;
    config.run.champion = gnprl_gym::Champion::Validated;
    let dir = tempfile::tempdir().unwrap();
    let trained = train(&config, dir.path(), &quiet(false)).unwrap();
    assert_eq!(trained.summary.generations, 6);
    assert_eq!(trained.summary.solved_generation, None);
    let (argmax, max) = trained
        .history
        .iter()
        .map(|r| (r.generation, r.validation.unwrap()))
        .fold((0, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a });
    // No validation reached 1e9, so nothing was confirmed.
    assert!(trained.history.iter().all(|r| r.confirmation.is_none()));
    let records = gnprl_gym::held_out_records(&dir.path().join("best.json")).unwrap();
    assert_eq!(records.len(), 1, "{records:?}");
    let v = &records[0];
    assert_eq!(
        (v.role.as_str(), v.generation, v.mean),
        ("validation", argmax, max)
    );
    assert_eq!(
        (v.first_seed, v.episodes, v.mode.as_str()),
        (2_000_000, 5, "adapting")
    );
    assert_eq!(trained.summary.champion_generation, Some(argmax));
    assert_eq!(trained.summary.champion_held_out, Some(max));
    // The champion is that generation's best: its validation replays to the same mean.
    let replay = play(
        &trained.best,
        &gnprl_gym::task_of(&config).unwrap(),
        &config.gnp,
        &gnprl_gym::validation_seeds(5),
        &PlayOptions::default(),
    )
    .unwrap();
    assert_eq!(
        gnprl_gym::mean_sd(&replay.iter().map(|e| e.total).collect::<Vec<_>>()).0,
        max
    );
}

#[test]
fn a_run_stops_only_when_the_confirmation_s_lower_bound_reaches_the_target() {
    // Pendulum's returns are negative: a target of −1e9 every validation and every
    // confirmation reaches, so the run stops after its first generation, confirmed on new seeds.
    let mut config = small_config("Pendulum-v1", 20, 10);
    config.run.stop_at = Some(-1e9);
    config.run.validation_episodes = 3;
    config.run.confirmation_episodes = 4;
    let dir = tempfile::tempdir().unwrap();
    let trained = train(&config, dir.path(), &quiet(false)).unwrap();
    assert_eq!(trained.summary.solved_generation, Some(0));
    assert_eq!(trained.summary.validation_episodes, 3 + 4);
    let records = gnprl_gym::held_out_records(&dir.path().join("best.json")).unwrap();
    let roles: Vec<(&str, u64, u32)> = records
        .iter()
        .map(|r| (r.role.as_str(), r.first_seed, r.episodes))
        .collect();
    assert_eq!(
        roles,
        [("validation", 2_000_000, 3), ("confirmation", 3_000_000, 4)]
    );
    let row = trained.history[0];
    assert_eq!(row.confirmation, Some(records[1].mean));
    assert_eq!(
        row.confirmation_lower,
        Some(gnprl_gym::lower_bound(&records[1], 0))
    );
    let csv = std::fs::read_to_string(dir.path().join("generations.csv")).unwrap();
    assert!(
        csv.starts_with(
            "generation,best,mean,median,worst,validation,confirmation,confirmation_lower\n"
        ),
        "{csv}"
    );

    // The bound: mean − z·sd·√(1/n + 1/100), z the upper quantile of 1 %·6/(π²k²) at the
    // run's k-th confirmation (levels that sum to 1 % over a run). A confirmation whose mean
    // reaches the target but whose bound does not, does not stop the run.
    let record = gnp::ValidationDocument {
        role: "confirmation".into(),
        first_seed: 3_000_000,
        episodes: 200,
        mode: "adapting".into(),
        mean: 490.0,
        sd: 40.0,
        generation: 0,
    };
    let spread = 40.0 * (0.005f64 + 0.01).sqrt();
    let first = gnprl_gym::lower_bound(&record, 0);
    // Q(2.5075) = 0.00608 = 0.01·6/π² (the normal table).
    assert!(
        (first - (490.0 - 2.507_51 * spread)).abs() < 1e-3,
        "{first}"
    );
    assert!(first > 475.0);
    // The fifth try of the same figures no longer passes: its level is 0.024 %.
    let fifth = gnprl_gym::lower_bound(&record, 4);
    assert!(
        (fifth - (490.0 - 3.488_17 * spread)).abs() < 1e-3,
        "{fifth}"
    );
    assert!(fifth < 475.0);
    let total: f64 = (0..100_000).map(gnprl_gym::confirmation_level).sum();
    assert!(
        total < gnprl_gym::RUN_FALSE_PASS && total > 0.009_99,
        "{total}"
    );
}

#[test]
fn a_deadline_ends_the_run_after_the_generation_it_falls_in_as_a_finished_run() {
    // A deadline already past: the first generation is the last, and the run's files are those
    // of a finished run (best.json, summary.json), not of an interrupted one.
    let config = small_config("CartPole-v1", 20, 50);
    let dir = tempfile::tempdir().unwrap();
    let options = TrainOptions {
        deadline: Some(std::time::Instant::now()),
        ..quiet(false)
    };
    let trained = train(&config, dir.path(), &options).unwrap();
    assert_eq!(trained.summary.generations, 1);
    assert_eq!(trained.history.len(), 1);
    let summary = std::fs::read_to_string(dir.path().join("summary.json")).unwrap();
    assert!(summary.contains("\"generations\": 1"), "{summary}");
    assert!(dir.path().join("best.json").exists());
    // A deadline far off changes nothing: the same bytes as a run without one.
    let far = tempfile::tempdir().unwrap();
    let plain = tempfile::tempdir().unwrap();
    let options = TrainOptions {
        deadline: Some(std::time::Instant::now() + std::time::Duration::from_secs(3600)),
        ..quiet(false)
    };
    let short = small_config("CartPole-v1", 20, 3);
    train(&short, far.path(), &options).unwrap();
    train(&short, plain.path(), &quiet(false)).unwrap();
    assert_eq!(files(far.path()), files(plain.path()));
}

/// A run directory tells its own run from another by the configuration's values, as the wall
/// task's does: a `config.toml` reformatted by hand (its keys reordered, comments added) still
/// resumes, and one whose values changed is another run's.
#[test]
fn a_run_is_known_by_its_configuration_s_values_not_its_text() {
    let config = small_config("CartPole-v1", 10, 4);
    assert!(config.same_as_toml(&config.to_toml()));
    let dir = tempfile::tempdir().unwrap();
    let stop = AtomicBool::new(false);
    let seen = std::sync::atomic::AtomicU32::new(0);
    let progress = |_: &gnprl_gym::Progress| {
        if seen.fetch_add(1, Ordering::SeqCst) == 1 {
            stop.store(true, Ordering::SeqCst);
        }
    };
    let options = TrainOptions {
        resume: false,
        progress: &progress,
        stop: Some(&stop),
        deadline: None,
    };
    assert!(matches!(
        train(&config, dir.path(), &options),
        Err(Error::Interrupted)
    ));
    // The same values, another text: a comment first, the top-level keys in reverse order,
    // no spaces around `=`.
    let text = config.to_toml();
    let first_table = text.find("\n[").unwrap();
    let mut top: Vec<&str> = text[..first_table].lines().collect();
    top.reverse();
    let reformatted = format!(
        "# edited by hand\n{}\n{}",
        top.join("\n"),
        &text[first_table..]
    )
    .replace(" = ", "=");
    assert_ne!(reformatted, text);
    assert!(config.same_as_toml(&reformatted));
    std::fs::write(dir.path().join("config.toml"), &reformatted).unwrap();
    train(&config, dir.path(), &quiet(true)).unwrap();

    let mut other = config.clone();
    other.gnp.learning.alpha /= 2.0;
    assert!(!other.same_as_toml(&reformatted));
    let refused = train(&other, dir.path(), &quiet(true)).unwrap_err();
    assert!(matches!(refused, Error::OtherRun { .. }), "{refused}");
}

/// The front ends' one overlay: no option leaves the configuration as it was; each option sets
/// its value (the population in the paper's shares); TOML keys lay over the tables key by key,
/// and a key no configuration has is an error naming its origin.
#[test]
fn options_and_toml_keys_lay_over_a_configuration_one_way() {
    let config = GymConfig::new("CartPole-v1", gnp::Subnodes::Fixed(2)).unwrap();
    let mut same = config.clone();
    gnprl_gym::Overrides::default().apply(&mut same);
    assert_eq!(same, config);

    let mut set = config.clone();
    gnprl_gym::Overrides {
        population: Some(100),
        epsilon: Some(0.05),
        stop_at: Some(None),
        seed: Some(9),
        ..Default::default()
    }
    .apply(&mut set);
    let e = &set.gnp.evolution;
    assert_eq!(
        (e.population, e.elite, e.crossover, e.mutation),
        (100, 1, 40, 59)
    );
    assert_eq!(set.gnp.learning.epsilon, 0.05);
    assert_eq!((set.run.stop_at, set.seed), (None, 9));
    set.validate().unwrap();

    let overlaid = config
        .overlaid("[gnp.learning]\nepsilon = 0.2\n", "config")
        .unwrap();
    assert_eq!(overlaid.gnp.learning.epsilon, 0.2);
    assert_eq!(overlaid.gnp.learning.alpha, config.gnp.learning.alpha);
    let error = config
        .overlaid("[gnp.learning]\ntresholds = 3\n", "config")
        .unwrap_err()
        .to_string();
    assert!(
        error.starts_with("config: ") && error.contains("tresholds"),
        "{error}"
    );
}

#[test]
fn a_run_directory_removed_under_a_running_run_is_not_made_again() {
    // A worker's orphan watch (gnprl._orphans) or a user removes the directory mid-run: the
    // run's next write fails naming the path instead of making an empty directory anew.
    let mut config = small_config("CartPole-v1", 12, 6);
    config.run.checkpoint_every = 1;
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("removed").join("run");
    let remove = |p: &gnprl_gym::Progress| {
        if p.generation == 1 {
            std::fs::remove_dir_all(root.path().join("removed")).unwrap();
        }
    };
    let options = TrainOptions {
        resume: false,
        progress: &remove,
        stop: None,
        deadline: None,
    };
    let err = train(&config, &out, &options).unwrap_err();
    assert!(matches!(err, Error::Io(_)), "{err}");
    assert!(err.to_string().contains("removed/run"), "{err}");
    assert!(!root.path().join("removed").exists());
}
