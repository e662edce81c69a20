//! A run whose environments the caller steps: with the native environment and layout, the
//! native run bit for bit (its files), whatever the number of slots, with re-scoring,
//! validation, confirmation and the validated champion; a caller's failure keeps the
//! checkpoint; bad values are errors naming the episode.

use super::{files, quiet, small_config};
use gnprl_envs::{Action, Env};
use gnprl_gym::{
    ActionSpace, EnvPool, Error, GymConfig, Layout, MAX_ACTION_DIMENSIONS, MAX_DISCRETE_VALUES,
    ObservationSpace, PolicyAction, StepOutcome, task_of, train, train_external,
};
use proptest::prelude::*;

/// Copies of a native environment as a caller's pool; it fails (as a Python exception would)
/// at reset number `fail_at_reset`, if given.
struct NativePool {
    envs: Vec<Box<dyn Env>>,
    resets: u64,
    fail_at_reset: Option<u64>,
}

impl NativePool {
    fn new(id: &str, slots: usize) -> NativePool {
        NativePool {
            envs: (0..slots).map(|_| gnprl_envs::make(id).unwrap()).collect(),
            resets: 0,
            fail_at_reset: None,
        }
    }

    fn observation(env: &dyn Env) -> Vec<f64> {
        env.observation().iter().map(|&x| f64::from(x)).collect()
    }
}

impl EnvPool for NativePool {
    fn slots(&self) -> usize {
        self.envs.len()
    }

    fn reset(&mut self, seeds: &[Option<u64>]) -> Result<Vec<Option<Vec<f64>>>, Error> {
        let mut out = Vec::new();
        for (env, seed) in self.envs.iter_mut().zip(seeds) {
            out.push(seed.map(|seed| {
                env.reset(seed);
                NativePool::observation(env.as_ref())
            }));
            if seed.is_some() {
                self.resets += 1;
                if self.fail_at_reset == Some(self.resets) {
                    return Err(Error::Pool {
                        env: "CartPole-v1".into(),
                        message: "the caller's environment raised".into(),
                    });
                }
            }
        }
        Ok(out)
    }

    fn step(
        &mut self,
        actions: &[Option<PolicyAction>],
    ) -> Result<Vec<Option<StepOutcome>>, Error> {
        Ok(self
            .envs
            .iter_mut()
            .zip(actions)
            .map(|(env, action)| {
                let step = match action.as_ref()? {
                    PolicyAction::Discrete(a) => env.step(Action::Discrete(*a)),
                    PolicyAction::Continuous(v) => env.step(Action::Continuous(v)),
                    PolicyAction::MultiDiscrete(_) => unreachable!("no native env has one"),
                }
                .unwrap();
                Some(StepOutcome {
                    observation: NativePool::observation(env.as_ref()),
                    reward: step.reward,
                    terminated: step.terminated,
                    truncated: step.truncated,
                })
            })
            .collect())
    }
}

/// The files of `config`'s run trained natively, and stepped by a caller on `slots` copies.
fn both(config: &GymConfig, slots: usize) -> (Vec<String>, Vec<String>) {
    let native = tempfile::tempdir().unwrap();
    train(config, native.path(), &quiet(false)).unwrap();
    let stepped = tempfile::tempdir().unwrap();
    let layout = task_of(config).unwrap().layout().clone();
    let mut pool = NativePool::new(&config.env, slots);
    train_external(config, stepped.path(), &quiet(false), layout, &mut pool).unwrap();
    (files(native.path()), files(stepped.path()))
}

#[test]
fn an_externally_stepped_run_is_the_native_run_bit_for_bit() {
    for (id, episodes, shared) in [("CartPole-v1", 2, true), ("Pendulum-v1", 1, false)] {
        let mut config = small_config(id, 24, 3);
        config.gnp.episode.episodes = episodes;
        config.gnp.episode.shared_seeds = shared;
        for slots in [1, 5] {
            let (native, stepped) = both(&config, slots);
            assert_eq!(stepped, native, "{id}, {slots} slots");
        }
    }
}

#[test]
fn an_externally_stepped_run_selects_its_champion_as_a_native_run_does() {
    // Gymnasium's defaults for a run: the elite re-scored on more episodes, every generation's
    // best validated, confirmed once it passes, the validated champion kept. A low target, so
    // that the confirmation and the stop come within a few generations.
    let mut config = GymConfig::new("CartPole-v1", gnp::Subnodes::Fixed(2)).unwrap();
    config.set_population(30);
    config.gnp.evolution.generations = 6;
    config.gnp.episode.rescore_top = 3;
    config.gnp.episode.rescore_episodes = 2;
    config.run.stop_at = Some(40.0);
    config.run.validation_episodes = 5;
    config.run.confirmation_episodes = 8;
    // Exploration, so that each held-out episode's choices depend on its own stream.
    config.gnp.learning.epsilon = 0.1;
    config.validate().unwrap();
    let (native, stepped) = both(&config, 4);
    assert_eq!(stepped, native);
    assert!(native[2].contains("confirmation_lower"), "{}", native[2]);
    let best: serde_json::Value = serde_json::from_str(&native[4]).unwrap();
    assert!(!best["validation"].as_array().unwrap().is_empty(), "{best}");
}

#[test]
fn an_externally_stepped_adaptive_run_is_the_native_run_bit_for_bit() {
    // Pendulum-v1 pays costs (negative rewards), which the detector watches too; a short
    // warm-up, so that trouble and recoveries happen within its 200-step episodes.
    let mut config = small_config("Pendulum-v1", 16, 2);
    config.gnp.program.subnodes = gnp::Subnodes::Adaptive;
    config.gnp.adaptive.warmup = 20;
    config.gnp.adaptive.fast_window = 5;
    config.gnp.adaptive.slow_window = 40;
    config.gnp.adaptive.recover_hold = 10;
    config.validate().unwrap();
    for slots in [1, 3] {
        let (native, stepped) = both(&config, slots);
        assert_eq!(stepped, native, "{slots} slots");
    }
}

/// `config`'s run stepped on 3 copies that fail (as a Python exception would) at reset number
/// `fail_at`, in its third generation: the error is the pool's, and the directory keeps the
/// two whole generations before it. Returns that directory, the run's layout, and the files of
/// the same run never stopped.
fn failed_in_the_third_generation(
    config: &GymConfig,
    fail_at: u64,
) -> (tempfile::TempDir, Layout, Vec<String>) {
    let straight = tempfile::tempdir().unwrap();
    train(config, straight.path(), &quiet(false)).unwrap();
    let layout = task_of(config).unwrap().layout().clone();
    let dir = tempfile::tempdir().unwrap();
    let mut failing = NativePool::new("CartPole-v1", 3);
    failing.fail_at_reset = Some(fail_at);
    let err = train_external(
        config,
        dir.path(),
        &quiet(false),
        layout.clone(),
        &mut failing,
    )
    .unwrap_err();
    assert!(matches!(err, Error::Pool { .. }), "{err}");
    let csv = std::fs::read_to_string(dir.path().join("generations.csv")).unwrap();
    assert_eq!(
        csv.lines().count(),
        1 + 2,
        "two whole generations kept: {csv}"
    );
    (dir, layout, files(straight.path()))
}

#[test]
fn a_caller_s_failure_keeps_the_checkpoint_and_the_run_resumes_to_the_uninterrupted_one() {
    let mut config = small_config("CartPole-v1", 12, 5);
    // No checkpoint falls due before the failure: what the run keeps, the failure wrote.
    config.run.checkpoint_every = 10;
    // 12 resets a generation: the failure comes in the third generation's evaluation.
    let (dir, layout, straight) = failed_in_the_third_generation(&config, 2 * 12 + 5);
    // Without --resume the run is refused; with it, it ends as if nothing had happened.
    let mut pool = NativePool::new("CartPole-v1", 2);
    let refused = train_external(
        &config,
        dir.path(),
        &quiet(false),
        layout.clone(),
        &mut pool,
    );
    assert!(matches!(refused, Err(Error::Exists { .. })), "{refused:?}");
    train_external(&config, dir.path(), &quiet(true), layout, &mut pool).unwrap();
    assert_eq!(files(dir.path()), straight);
}

#[test]
fn a_failure_in_a_validation_keeps_the_generations_before_it() {
    let mut config = small_config("CartPole-v1", 12, 5);
    config.run.checkpoint_every = 10;
    config.run.champion = gnprl_gym::Champion::Validated;
    config.run.validation_episodes = 3;
    // 12 evaluation and 3 validation resets a generation: the failure comes in the third
    // generation's validation, after its evaluation.
    let (dir, layout, straight) = failed_in_the_third_generation(&config, 2 * 15 + 12 + 2);
    let checkpoint: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("checkpoint.json")).unwrap())
            .unwrap();
    assert_eq!(
        checkpoint["generation"], 2,
        "the population of generation 2, not 3"
    );
    let mut pool = NativePool::new("CartPole-v1", 2);
    train_external(&config, dir.path(), &quiet(true), layout, &mut pool).unwrap();
    assert_eq!(files(dir.path()), straight);
}

/// A caller's environment of two features that gives the observations and rewards of a script.
struct Scripted {
    reset: Vec<f64>,
    steps: Vec<(Vec<f64>, f64)>,
    at: usize,
    seed: Option<u64>,
}

impl EnvPool for Scripted {
    fn slots(&self) -> usize {
        1
    }
    fn reset(&mut self, seeds: &[Option<u64>]) -> Result<Vec<Option<Vec<f64>>>, Error> {
        self.seed = seeds[0];
        self.at = 0;
        Ok(vec![Some(self.reset.clone())])
    }
    fn step(&mut self, _: &[Option<PolicyAction>]) -> Result<Vec<Option<StepOutcome>>, Error> {
        let (observation, reward) = self.steps[self.at.min(self.steps.len() - 1)].clone();
        self.at += 1;
        Ok(vec![Some(StepOutcome {
            observation,
            reward,
            terminated: false,
            truncated: false,
        })])
    }
}

fn mine() -> (GymConfig, Layout) {
    let layout = Layout::external(
        "Mine-v0",
        ObservationSpace::Box {
            names: vec!["x".into(), "v".into()],
            low: vec![-1.0, -3.0],
            high: vec![1.0, 3.0],
            measured: vec![false, false],
        },
        ActionSpace::Discrete { n: 2 },
        1024,
        21,
    )
    .unwrap();
    let mut config = GymConfig::external("Mine-v0", gnp::Subnodes::Fixed(2), 50, None);
    config.set_population(10);
    config.gnp.evolution.generations = 1;
    config.validate().unwrap();
    (config, layout)
}

#[test]
fn a_bad_value_of_a_caller_s_environment_names_the_episode_its_steps_and_the_slot() {
    let (config, layout) = mine();
    let run = |script: Scripted| {
        let mut script = script;
        let dir = tempfile::tempdir().unwrap();
        let err = train_external(
            &config,
            dir.path(),
            &quiet(false),
            layout.clone(),
            &mut script,
        )
        .unwrap_err();
        assert!(err.is_bad_input(), "{err}");
        (err.to_string(), script.seed.unwrap())
    };
    let fine = vec![0.0, 0.0];
    let (message, seed) = run(Scripted {
        reset: vec![0.0],
        steps: vec![(fine.clone(), 1.0)],
        at: 0,
        seed: None,
    });
    assert_eq!(
        message,
        format!(
            "env Mine-v0: an observation of 1 values, for 2 features, after 0 steps of the episode with seed {seed} (slot 0)"
        )
    );
    let (message, seed) = run(Scripted {
        reset: fine.clone(),
        steps: vec![(fine.clone(), 1.0), (vec![0.0, f64::INFINITY], 1.0)],
        at: 0,
        seed: None,
    });
    assert_eq!(
        message,
        format!(
            "env Mine-v0: observation[1] (v) is inf, after 2 steps of the episode with seed {seed} (slot 0)"
        )
    );
    let (message, seed) = run(Scripted {
        reset: fine.clone(),
        steps: vec![(fine.clone(), 1.0), (fine.clone(), f64::NAN)],
        at: 0,
        seed: None,
    });
    assert_eq!(
        message,
        format!(
            "env Mine-v0: the reward is NaN, after 2 steps of the episode with seed {seed} (slot 0)"
        )
    );
}

#[test]
fn an_external_layout_comes_from_the_spaces_and_bad_spaces_are_refused() {
    let layout = Layout::external(
        "Mine-v0",
        ObservationSpace::Box {
            names: vec!["x".into(), "v".into()],
            low: vec![-1.0, -3.0],
            high: vec![1.0, 3.0],
            measured: vec![false, true],
        },
        ActionSpace::MultiDiscrete { nvec: vec![3, 2] },
        1024,
        21,
    )
    .unwrap();
    let library = layout.library();
    assert_eq!(library.judgments().len(), 2);
    assert_eq!(library.processings().len(), 2);
    assert_eq!(
        (library.processings()[1].min, library.processings()[1].max),
        (0, 1)
    );
    assert_eq!(layout.actions.describe(1, 1), "action[1] = 1");
    let unbounded = Layout::external(
        "Mine-v0",
        ObservationSpace::Box {
            names: vec!["x".into()],
            low: vec![f64::NEG_INFINITY],
            high: vec![1.0],
            measured: vec![false],
        },
        ActionSpace::Discrete { n: 2 },
        1024,
        21,
    )
    .unwrap_err()
    .to_string();
    assert!(
        unbounded.contains("measure an unbounded feature"),
        "{unbounded}"
    );
}

#[test]
fn a_layout_that_could_not_drive_a_program_is_refused_not_a_panic() {
    let huge = Layout::external(
        "Huge-v0",
        ObservationSpace::Discrete { n: 1 << 40 },
        ActionSpace::Discrete { n: 2 },
        1024,
        21,
    )
    .unwrap_err()
    .to_string();
    assert!(
        huge.contains("Discrete(1099511627776) has 1099511627776 values")
            && huge.contains("at most 2147483647"),
        "{huge}"
    );
    let good = task_of(&small_config("Pendulum-v1", 10, 1))
        .unwrap()
        .layout()
        .clone();
    assert!(good.validate().is_ok());
    let mut text = serde_json::to_value(&good).unwrap();
    text["features"][0]["levels"] = 1.into();
    let bad: Layout = serde_json::from_value(text).unwrap();
    let message = bad.validate().unwrap_err().to_string();
    assert!(
        message.contains("feature 0") && message.contains("1 thresholds"),
        "{message}"
    );
    let mut text = serde_json::to_value(&good).unwrap();
    text["actions"]["grid"]["grid"][0] = serde_json::json!([]);
    let bad: Layout = serde_json::from_value(text).unwrap();
    let message = bad.validate().unwrap_err().to_string();
    assert!(
        message.contains("action dimension 0: 0 grid values"),
        "{message}"
    );
    let config = small_config("Pendulum-v1", 10, 1);
    let dir = tempfile::tempdir().unwrap();
    let mut pool = NativePool::new("Pendulum-v1", 1);
    let err = train_external(&config, dir.path(), &quiet(false), bad, &mut pool).unwrap_err();
    assert!(err.to_string().contains("grid values"), "{err}");
}

/// A discrete size as a space may declare it: anywhere up to 2^63, and often near the limit.
fn declared_size() -> impl Strategy<Value = u64> {
    prop_oneof![
        0u64..=1 << 63,
        (0u32..=63).prop_map(|k| 1u64 << k),
        (0u64..4).prop_map(|d| MAX_DISCRETE_VALUES - 1 + d),
        0u64..5,
    ]
}

/// `Discrete(n)` as the action (`action`) or the observation of an outside environment.
fn discrete_layout(n: u64, action: bool) -> Result<Layout, gnprl_gym::Error> {
    let (observation, action_space) = if action {
        (
            ObservationSpace::Box {
                names: vec!["x".into()],
                low: vec![0.0],
                high: vec![1.0],
                measured: vec![false],
            },
            ActionSpace::Discrete { n },
        )
    } else {
        (
            ObservationSpace::Discrete { n },
            ActionSpace::Discrete { n: 2 },
        )
    };
    Layout::external("Big-v0", observation, action_space, 16, 5)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Any `Discrete(n)` an environment declares, `n` up to 2^63, is either held in memory
    /// that does not grow with `n` (the layout is the same few hundred bytes) or refused with an
    /// error naming the space and the limit; never an allocation of `n` of anything.
    #[test]
    fn any_discrete_size_is_held_in_bounded_memory_or_refused_by_name(
        n in declared_size(),
        action in any::<bool>(),
    ) {
        match discrete_layout(n, action) {
            Ok(layout) => {
                prop_assert!((1..=MAX_DISCRETE_VALUES).contains(&n));
                let bytes = serde_json::to_string(&layout).unwrap().len();
                prop_assert!(bytes < 1000, "Discrete({}): a layout of {} bytes", n, bytes);
                let library = layout.library();
                // An action takes each of the n values; a judgment's threshold splits at least two.
                let (range, values) = if action {
                    (library.processings()[0], n)
                } else {
                    (library.judgments()[0], n.max(2))
                };
                prop_assert_eq!((range.min, range.max as u64), (0, values - 1));
            }
            Err(e) => {
                let message = e.to_string();
                prop_assert!(e.is_bad_input(), "{}", message);
                let role = if action { "action" } else { "observation" };
                let space = format!("env Big-v0: the {role} space Discrete({n})");
                prop_assert!(message.starts_with(&space), "{}", message);
                if n == 0 {
                    prop_assert!(message.ends_with("is empty"), "{}", message);
                } else {
                    prop_assert!(n > MAX_DISCRETE_VALUES, "{}", message);
                    prop_assert!(message.contains("at most 2147483647"), "{}", message);
                }
            }
        }
    }
}

#[test]
fn too_many_dimensions_are_refused_before_anything_is_made_of_them() {
    let wide = MAX_ACTION_DIMENSIONS as usize + 1;
    let message = Layout::external(
        "Wide-v0",
        ObservationSpace::Discrete { n: 3 },
        ActionSpace::MultiDiscrete {
            nvec: vec![2; wide],
        },
        16,
        5,
    )
    .unwrap_err()
    .to_string();
    assert_eq!(
        message,
        "env Wide-v0: the action space MultiDiscrete of 1025 entries has 1025 dimensions; gnprl takes at most 1024 (each action dimension is a processing function)"
    );
    let message = Layout::external(
        "Wide-v0",
        ObservationSpace::Discrete { n: 3 },
        ActionSpace::MultiDiscrete {
            nvec: vec![3, 1 << 40],
        },
        16,
        5,
    )
    .unwrap_err()
    .to_string();
    assert!(
        message.contains("has an entry of 1099511627776 values; gnprl takes at most 2147483647"),
        "{message}"
    );
    let message = Layout::external(
        "Wide-v0",
        ObservationSpace::Discrete { n: 3 },
        ActionSpace::Box {
            low: vec![0.0],
            high: vec![1.0],
        },
        16,
        u32::MAX,
    )
    .unwrap_err()
    .to_string();
    assert!(
        message.contains("action_grid = 4294967295: expected 2 to 1048576"),
        "{message}"
    );
}
