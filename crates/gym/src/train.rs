//! Training on a Gymnasium environment, with checkpoints and byte-identical resume: the one
//! trainer, [`train_on`], whose episodes an [`Episodes`] plays (the native task's copies for
//! [`train`], a caller's environments for [`crate::train_external`]).
//!
//! Files in the output directory (all written atomically):
//! * `config.toml` — the run's configuration;
//! * `layout.json` — what the program's functions mean: each feature's range and where it came
//!   from, the action grid;
//! * `generations.csv` — `generation,best,mean,median,worst,validation` (mean returns; the
//!   validation column is empty without `run.stop_at`);
//! * `checkpoint.json` — the population (with Q values) and history, every
//!   `run.checkpoint_every` generations, after the last, and when a stop or an error of the
//!   episodes ends the run;
//! * `best.json` — the champion (the last generation's best, or the validated one), with its Q
//!   values;
//! * `summary.json` — the run's headline numbers ([`GymSummary`]), written last.
//!
//! Invariants: a run is a pure function of its configuration; stopping it (Ctrl-C, or a crash)
//! and resuming gives the same bytes as a run that was never stopped; a run that reached
//! `run.stop_at` stops after that generation.

use crate::config::Champion;
use crate::config::GymConfig;
use crate::error::Error;
use crate::play::{PlayOptions, confirmation_seeds, mean_sd, play, validation_seeds};
use crate::run_dir::{
    GenerationRow, generations_csv, json, read_checkpoint, write, write_checkpoint,
};
use crate::space::Layout;
use crate::task::GymTask;
use gnp::evolution::{GenerationReport, Run};
use gnp::{GnpConfig, Program, ProgramDocument, Subnodes, ValidationDocument};
use gnprl_io::run_dir::Claim;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

/// The false-pass rate of a whole run's confirmations: the chance that a run stops on a
/// program whose 100-episode test mean falls below the target, at most.
pub const RUN_FALSE_PASS: f64 = 0.01;

/// The episodes of the test the confirmation predicts (`gnprl gym test`'s default).
pub const PREDICTED_TEST_EPISODES: u32 = 100;

/// The level of a run's confirmation number `attempt` (0 for its first): `RUN_FALSE_PASS ·
/// 6/(π²·(attempt+1)²)`. These sum to `RUN_FALSE_PASS` over any number of attempts, so by the
/// union bound a run that confirms again and again (a program near the target retried on new
/// seeds each generation) stops on a false pass with probability at most 1 % in all, not 1 %
/// per try: 0.61 % for the first confirmation, 0.15 % for the second, 0.024 % for the fifth.
/// (docs/MODEL.md, "Selection that generalises", says why 1 % and not 5 %.)
pub fn confirmation_level(attempt: u32) -> f64 {
    let k = f64::from(attempt) + 1.0;
    RUN_FALSE_PASS * 6.0 / (std::f64::consts::PI * std::f64::consts::PI * k * k)
}

/// The one-sided lower prediction bound, from a confirmation of `n` episodes, on the mean of a
/// test of [`PREDICTED_TEST_EPISODES`] new episodes: `mean − z·sd·√(1/n + 1/100)` (normal
/// approximation) with `z` the upper quantile of [`confirmation_level`]`(attempt)`. A program
/// whose bound reaches the target scores at least the target on such a test with probability
/// `1 − level` or more, whatever its true mean.
pub fn lower_bound(record: &ValidationDocument, attempt: u32) -> f64 {
    let n = f64::from(record.episodes.max(1));
    let test = f64::from(PREDICTED_TEST_EPISODES);
    let z = gnprl_stats::normal_upper_quantile(confirmation_level(attempt));
    record.mean - z * record.sd * (1.0 / n + 1.0 / test).sqrt()
}

/// The headline numbers of a finished run (`summary.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GymSummary {
    pub env: String,
    pub seed: u64,
    pub subnodes: Subnodes,
    pub population: u32,
    /// Generations evaluated (fewer than configured when `stop_at` was reached).
    pub generations: u32,
    /// Training episodes: generations × (population × episodes per evaluation + the re-scored
    /// individuals' episodes).
    pub episodes: u64,
    /// Environment steps of those episodes.
    pub steps: u64,
    /// Validation episodes played on top (`run.stop_at`).
    pub validation_episodes: u64,
    /// The generation whose best program first averaged `stop_at` in validation.
    pub solved_generation: Option<u32>,
    pub final_best: f64,
    pub final_mean: f64,
    pub final_validation: Option<f64>,
    /// The generation whose best program `best.json` holds, and its mean over every held-out
    /// episode it played (validation and confirmation), when it was validated.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub champion_generation: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub champion_held_out: Option<f64>,
}

impl GymSummary {
    /// The summary of a run of `config` that evaluated the generations of `history` in `steps`
    /// environment steps.
    pub fn of(
        config: &GymConfig,
        history: &[GenerationRow],
        steps: u64,
        champion: Option<&ProgramDocument>,
    ) -> GymSummary {
        let evaluated = history.len() as u32;
        let last = history.last();
        GymSummary {
            env: config.env.clone(),
            seed: config.seed,
            subnodes: config.gnp.program.subnodes,
            population: config.gnp.evolution.population,
            generations: evaluated,
            episodes: u64::from(evaluated)
                * config
                    .gnp
                    .episode
                    .per_generation(config.gnp.evolution.population),
            steps,
            validation_episodes: history.iter().filter(|r| r.validation.is_some()).count() as u64
                * u64::from(config.run.validation_episodes)
                + history.iter().filter(|r| r.confirmation.is_some()).count() as u64
                    * u64::from(config.run.confirmation_episodes),
            solved_generation: solved_generation(config, history),
            final_best: last.map_or(f64::NAN, |r| r.best),
            final_mean: last.map_or(f64::NAN, |r| r.mean),
            final_validation: last.and_then(|r| r.validation),
            champion_generation: champion
                .and_then(|d| d.validation.first())
                .map(|v| v.generation),
            champion_held_out: champion.and_then(held_out_mean),
        }
    }
}

/// The first generation whose best program reached `run.stop_at` in validation (and, when the
/// run confirms, whose confirmation's lower bound reached it).
fn solved_generation(config: &GymConfig, history: &[GenerationRow]) -> Option<u32> {
    let target = config.run.stop_at?;
    let confirms = config.run.confirmation_episodes > 0;
    history
        .iter()
        .find(|r| {
            r.validation.is_some_and(|v| v >= target)
                && (!confirms || r.confirmation_lower.is_some_and(|c| c >= target))
        })
        .map(|r| r.generation)
}

/// A validated program's mean over all its held-out episodes (validation and confirmation
/// pooled), `None` without a validation record.
fn held_out_mean(doc: &ProgramDocument) -> Option<f64> {
    let episodes: f64 = doc.validation.iter().map(|v| f64::from(v.episodes)).sum();
    (episodes > 0.0).then(|| {
        doc.validation
            .iter()
            .map(|v| v.mean * f64::from(v.episodes))
            .sum::<f64>()
            / episodes
    })
}

/// Progress after one generation.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    pub generation: u32,
    pub generations: u32,
    pub best: f64,
    pub mean: f64,
    pub validation: Option<f64>,
}

/// How [`train`] reports and stops.
pub struct TrainOptions<'a> {
    /// Continue the run in the directory from its checkpoint.
    pub resume: bool,
    pub progress: &'a (dyn Fn(&Progress) + Sync),
    /// Set when the run must stop: it saves a checkpoint and returns [`Error::Interrupted`].
    pub stop: Option<&'a AtomicBool>,
    /// A wall-clock budget: the first generation that ends at or after this instant is the
    /// run's last, finished as if the generations had run out (`best.json`, `summary.json`).
    /// How many generations that buys depends on the machine, so such a run is reproducible
    /// only from its files, not from its seed.
    pub deadline: Option<std::time::Instant>,
}

/// A finished run.
#[derive(Clone, Debug)]
pub struct Trained {
    pub summary: GymSummary,
    pub best: Program,
    pub history: Vec<GenerationRow>,
    pub layout: Layout,
}

/// The task of `config`: its environment, the layout made from it, the reward scale.
pub fn task_of(config: &GymConfig) -> Result<GymTask, Error> {
    if config.external {
        return Err(Error::External {
            env: config.env.clone(),
        });
    }
    let env = gnprl_envs::make(&config.env)?;
    let layout = Layout::of(env.as_ref(), &config.task.layout())?;
    Ok(GymTask::new(env, layout)?.with_reward_scale(config.task.reward_scale))
}

/// Where a run's episodes are played: on copies of the native task ([`train`]), or on
/// environments the caller steps ([`crate::train_external`]). The one trainer, [`train_on`],
/// asks nothing else of a task.
pub trait Episodes {
    /// What the run's functions mean.
    fn layout(&self) -> &Layout;
    /// One generation of `run` ([`Run::advance`] or [`Run::advance_with`]); on an error the
    /// run is where it was.
    fn advance(&mut self, run: &mut Run) -> Result<GenerationReport, Error>;
    /// The return of a copy of `program` on each of `seeds` in *adapting* mode (the mode it
    /// trained in), as [`play`] plays them.
    fn returns(
        &mut self,
        program: &Program,
        config: &GnpConfig,
        seeds: &[u64],
    ) -> Result<Vec<f64>, Error>;
}

/// The native environment's episodes: copies of its task, in parallel.
struct Native(GymTask);

impl Episodes for Native {
    fn layout(&self) -> &Layout {
        self.0.layout()
    }

    fn advance(&mut self, run: &mut Run) -> Result<GenerationReport, Error> {
        Ok(run.advance(&self.0))
    }

    fn returns(
        &mut self,
        program: &Program,
        config: &GnpConfig,
        seeds: &[u64],
    ) -> Result<Vec<f64>, Error> {
        let played = play(program, &self.0, config, seeds, &PlayOptions::default())?;
        Ok(played.iter().map(|e| e.total).collect())
    }
}

/// The mean and sample sd of `program`'s returns over `seeds` in *adapting* mode (the mode it
/// trained in), as a held-out record of `role`.
fn held_out(
    program: &Program,
    episodes: &mut dyn Episodes,
    config: &GymConfig,
    seeds: &[u64],
    role: &str,
    generation: u32,
) -> Result<ValidationDocument, Error> {
    let returns = episodes.returns(program, &config.gnp, seeds)?;
    let (mean, sd) = mean_sd(&returns);
    Ok(ValidationDocument {
        role: role.to_string(),
        first_seed: seeds.first().copied().unwrap_or(0),
        episodes: seeds.len() as u32,
        mode: crate::TestMode::Adapting.name().to_string(),
        mean,
        sd,
        generation,
    })
}

/// Trains the run of `config` into `out` (resuming its checkpoint with `options.resume`).
pub fn train(config: &GymConfig, out: &Path, options: &TrainOptions) -> Result<Trained, Error> {
    config.validate()?;
    train_on(config, out, options, &mut Native(task_of(config)?))
}

/// The one trainer: the run of `config` into `out`, its episodes played by `episodes`.
/// Each generation: evaluate and breed ([`Episodes::advance`]); validate the generation's best,
/// and confirm it when it passes; keep the champion; report progress; checkpoint; stop at the
/// target, the budget or the caller's signal. An error of the episodes while a generation is
/// evaluated or validated writes the checkpoint of every generation before it, then returns.
pub fn train_on(
    config: &GymConfig,
    out: &Path,
    options: &TrainOptions,
    episodes: &mut dyn Episodes,
) -> Result<Trained, Error> {
    config.validate()?;
    let library = episodes.layout().library();
    let config_toml = config.to_toml();
    // The one rule of every trainer (gnprl_io::run_dir): a run is never overwritten, and is
    // resumed only with its own configuration.
    let claim = gnprl_io::run_dir::claim(out, options.resume, |text| config.same_as_toml(text))?;
    let config_path = out.join(gnprl_io::run_dir::CONFIG_FILE);
    let checkpoint_path = out.join(gnprl_io::run_dir::CHECKPOINT_FILE);
    let (mut run, mut history, mut steps, mut last_best, mut last_records, mut champion) =
        if claim == Claim::Resume && checkpoint_path.is_file() {
            let restored = read_checkpoint(out, config, &library)?;
            (
                Run::resume(
                    config.gnp.clone(),
                    library.clone(),
                    config.seed,
                    restored.generation,
                    restored.population,
                ),
                restored.history,
                restored.steps,
                restored.last_best,
                restored.last_records,
                restored.champion,
            )
        } else {
            (
                Run::new(config.gnp.clone(), library.clone(), config.seed),
                Vec::new(),
                0,
                None,
                Vec::new(),
                None,
            )
        };
    write(config_path, &config_toml)?;
    write(out.join("layout.json"), &json(episodes.layout()))?;

    let confirms = config.run.confirmation_episodes > 0;
    let save = |run: &Run,
                history: &[GenerationRow],
                steps: u64,
                best: &Option<Program>,
                records: &[ValidationDocument],
                champion: &Option<ProgramDocument>| {
        write_checkpoint(
            out,
            &config_toml,
            run.generation(),
            history,
            steps,
            best.as_ref().map(|b| (b, records)),
            run.population(),
            champion.as_ref(),
        )?;
        write(
            out.join("generations.csv"),
            &generations_csv(history, confirms),
        )
    };
    let solved = |history: &[GenerationRow]| solved_generation(config, history);
    // A generation's held-out records: its best validated, and confirmed when it passes.
    let validate = |report: &GenerationReport,
                    episodes: &mut dyn Episodes,
                    attempt: u32|
     -> Result<Vec<ValidationDocument>, Error> {
        let mut records = Vec::new();
        if !config.run.validates() {
            return Ok(records);
        }
        let seeds = validation_seeds(config.run.validation_episodes);
        let role = "validation";
        records.push(held_out(
            &report.best,
            episodes,
            config,
            &seeds,
            role,
            report.generation,
        )?);
        if let Some(target) = config.run.stop_at
            && confirms
            && records[0].mean >= target
        {
            let seeds = confirmation_seeds(attempt, config.run.confirmation_episodes);
            let role = "confirmation";
            records.push(held_out(
                &report.best,
                episodes,
                config,
                &seeds,
                role,
                report.generation,
            )?);
        }
        Ok(records)
    };
    let generations = config.gnp.evolution.generations;
    while !run.is_finished() && solved(&history).is_none() {
        if options.stop.is_some_and(|s| s.load(Ordering::SeqCst)) {
            save(&run, &history, steps, &last_best, &last_records, &champion)?;
            return Err(Error::Interrupted);
        }
        // Validation can fail too (an environment's error in a held-out episode): the run
        // before this generation is then what is kept.
        let before = config.run.validates().then(|| run.clone());
        let report = match episodes.advance(&mut run) {
            Ok(report) => report,
            Err(e) => {
                // The run is where it was before this generation: keep what it did.
                save(&run, &history, steps, &last_best, &last_records, &champion)?;
                return Err(e);
            }
        };
        // This generation's confirmation, if it has one, is the run's number `attempt`: it
        // picks the confirmation's seeds and the level of its bound.
        let attempt = history.iter().filter(|r| r.confirmation.is_some()).count() as u32;
        let records = match validate(&report, &mut *episodes, attempt) {
            Ok(records) => records,
            Err(e) => {
                if let Some(before) = &before {
                    save(
                        before,
                        &history,
                        steps,
                        &last_best,
                        &last_records,
                        &champion,
                    )?;
                }
                return Err(e);
            }
        };
        steps += report
            .outcomes
            .iter()
            .map(|o| u64::from(o.steps))
            .sum::<u64>();
        let validation = records.first().map(|v| v.mean);
        let confirmation = records.get(1).map(|v| v.mean);
        let confirmation_lower = records.get(1).map(|r| lower_bound(r, attempt));
        let s = report.stats;
        let row = GenerationRow {
            generation: report.generation,
            best: s.best,
            mean: s.mean,
            median: s.median,
            worst: s.worst,
            validation,
            confirmation,
            confirmation_lower,
        };
        history.push(row);
        let now_solved = solved(&history).is_some();
        if config.run.champion == Champion::Validated && !records.is_empty() {
            let mut doc = report.best.to_document();
            doc.validation = records.clone();
            let better = match champion.as_ref().and_then(held_out_mean) {
                None => true,
                Some(kept) => held_out_mean(&doc).is_some_and(|m| m > kept),
            };
            if now_solved || better {
                champion = Some(doc);
            }
        }
        last_records = records;
        last_best = Some(report.best);
        (options.progress)(&Progress {
            generation: row.generation,
            generations,
            best: row.best,
            mean: row.mean,
            validation,
        });
        let out_of_time = options
            .deadline
            .is_some_and(|d| std::time::Instant::now() >= d);
        let done = run.is_finished() || now_solved || out_of_time;
        if done || run.generation() % config.run.checkpoint_every == 0 {
            save(&run, &history, steps, &last_best, &last_records, &champion)?;
        }
        if out_of_time {
            break;
        }
    }
    let last = last_best.ok_or_else(|| Error::Checkpoint {
        path: checkpoint_path.clone(),
        message: "the run has no evaluated generation".into(),
    })?;
    let kept = match champion {
        Some(doc) => doc,
        None => {
            let mut doc = last.to_document();
            doc.validation = last_records;
            doc
        }
    };
    let best = kept
        .clone()
        .into_program(&library)
        .map_err(|e| Error::Checkpoint {
            path: checkpoint_path.clone(),
            message: format!("the champion: {e}"),
        })?;
    let summary = GymSummary::of(config, &history, steps, Some(&kept));
    write(out.join("best.json"), &kept.to_json_string())?;
    write(out.join("summary.json"), &json(&summary))?;
    Ok(Trained {
        summary,
        best,
        history,
        layout: episodes.layout().clone(),
    })
}

/// Draws `program` as its graph into `path` (.dot, .svg or .png), its nodes named by the
/// layout's features and actions ("pole angle ≥ 0.031", "push left").
pub fn write_graph(
    path: &Path,
    program: &Program,
    layout: &Layout,
    title: &str,
) -> Result<(), Error> {
    let view = gnp_graph::View::new(program, layout).with_title(title);
    Ok(gnp_graph::write(path, &view)?)
}

/// The layout of the run whose program is `program` (a `best.json`): a native run's is made from
/// its environment, an external run's read from its `layout.json`.
pub fn layout_beside(program: &Path, config: &GymConfig) -> Result<Layout, Error> {
    if !config.external {
        return Ok(task_of(config)?.layout().clone());
    }
    let path = program.with_file_name("layout.json");
    let text = gnprl_io::read_text(&path)?;
    let layout: Layout = serde_json::from_str(&text).map_err(|e| Error::Parse {
        origin: path.display().to_string(),
        message: e.to_string(),
    })?;
    layout.validate()?;
    Ok(layout)
}
