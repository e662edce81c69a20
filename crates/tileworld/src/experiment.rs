//! The committed experiment: SGNP (m = 1) against GNP-RL (m = 2) on Tileworld.
//!
//! Procedure ([`experiment`]), a sweep of [`TileSweep`] over `subnodes = [1, 2]` in `out/sweep/`:
//! 1. for each configuration and each of `R` runs (run seed `derive(MASTER_SEED, [run])`, the same
//!    for both configurations — paired runs), evolve with `gnp::evolution::Run` on the three fixed
//!    layouts (`episode.episodes = 3`, episode `e` plays layout `e % 3`, fitness = the mean);
//! 2. take the best individual of the last generation, with the Q values it learned, and play it
//!    once on each of `N` unseen random layouts (12 × 12, [`TEST_OBSTACLES`] obstacles, seeds
//!    derived from the master seed; the same layouts for every run), each from a fresh copy,
//!    Sarsa on (ε = 0.1), and once on each fixed layout the same way (tiles dropped on training);
//! 3. write into `out/`: `table.md`, `fitness.svg`, `fitness.png`, `results.json`,
//!    `generations.csv` — every file atomically (temp file in `out/`, then rename).
//!
//! Parameters (decisions; the paper's Tileworld values are not all available): judgment nodes
//! [`JUDGMENT_NODES`], processing nodes [`PROCESSING_NODES`], elite 1, crossover 40 % and mutation
//! the rest of the population (the paper's 240/359 split), tournament 6, `Pc` 0.1, `Pm` 0.01,
//! α 0.9, γ 0.3, ε 0.1, Q values inherited (Lamarckian), timing of [`crate::task::timing`].
//!
//! Invariant: every number written is a pure function of the [`ExperimentSize`] (thread count
//! and clock never enter; no timing file is written).

use crate::Error;
use crate::layout::Layout;
pub use crate::setup::{
    ExperimentSize, JUDGMENT_NODES, MASTER_SEED, PROCESSING_NODES, SizeParams, TEST_OBSTACLES,
    TEST_SIDE, gnp_config, play, test_layout_seeds, write_atomic,
};
use crate::sweep::{SweepError, TileRow, TileSweep};
use crate::task::EPISODE_STEPS;
use gnprl_plot::{LineChart, Series, line_chart};
pub use gnprl_stats::MeanSd;
use gnprl_sweep::{RunOptions, Section, Selection, SweepSpec, merge, run_plan};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::Path;

/// `mean ± sd` with one decimal, as the table shows fitness.
fn one_decimal(v: &MeanSd) -> String {
    format!("{:.1} ± {:.1}", v.mean, v.sd)
}

/// One run of one configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    pub run: u32,
    pub seed: u64,
    /// Best fitness of the last generation (mean over the fixed layouts).
    pub train_fitness: f64,
    /// Best fitness of any generation.
    pub best_ever: f64,
    /// Tiles dropped (of 3) by the final best, mean over the fixed layouts (re-played).
    pub train_tiles: f64,
    /// Fitness of the final best, mean over the random test layouts.
    pub test_fitness: f64,
    /// Tiles dropped (of 3), mean over the random test layouts.
    pub test_tiles: f64,
    /// Test layouts on which all three tiles dropped.
    pub test_solved: u32,
    /// Best fitness per generation.
    pub best_per_generation: Vec<f64>,
}

/// One configuration (SGNP or GNP-RL) over its runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ConfigurationSummary {
    pub name: String,
    pub subnodes: u32,
    pub runs: Vec<RunResult>,
    pub train_fitness: MeanSd,
    pub train_tiles: MeanSd,
    pub test_fitness: MeanSd,
    pub test_tiles: MeanSd,
    /// Best fitness per generation, mean over runs (the plotted curve).
    pub mean_best_per_generation: Vec<f64>,
}

/// Everything the experiment found (`results.json`); `Display` prints `table.md`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExperimentSummary {
    pub size: ExperimentSize,
    pub params: SizeParams,
    pub master_seed: u64,
    pub judgment_nodes: u32,
    pub processing_nodes: u32,
    pub episode_steps: u32,
    pub training_layouts: Vec<String>,
    pub test_layout_seeds: Vec<u64>,
    pub configurations: Vec<ConfigurationSummary>,
}

impl fmt::Display for ExperimentSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let p = &self.params;
        writeln!(f, "# Tileworld: SGNP vs GNP-RL ({} size)", self.size)?;
        writeln!(f)?;
        writeln!(
            f,
            "Population {}, {} generations, {} runs per configuration (master seed {}); {} judgment + {} processing nodes; {} steps per episode.",
            p.population,
            p.generations,
            p.runs,
            self.master_seed,
            self.judgment_nodes,
            self.processing_nodes,
            self.episode_steps
        )?;
        writeln!(
            f,
            "Trained on the fixed layouts {}; tested on {} unseen random {TEST_SIDE}×{TEST_SIDE} layouts ({TEST_OBSTACLES} obstacles), Sarsa on. Mean ± sd over runs.",
            self.training_layouts.join(", "),
            p.test_layouts
        )?;
        writeln!(f)?;
        writeln!(
            f,
            "| configuration | training fitness | tiles dropped, training (of 3) | test fitness, random layouts | tiles dropped, test (of 3) | test layouts solved |"
        )?;
        writeln!(f, "|---|---|---|---|---|---|")?;
        for c in &self.configurations {
            let solved: u32 = c.runs.iter().map(|r| r.test_solved).sum();
            let total = c.runs.len() as u32 * p.test_layouts;
            writeln!(
                f,
                "| {} | {} | {:.2} ± {:.2} | {} | {:.2} ± {:.2} | {solved}/{total} |",
                c.name,
                one_decimal(&c.train_fitness),
                c.train_tiles.mean,
                c.train_tiles.sd,
                one_decimal(&c.test_fitness),
                c.test_tiles.mean,
                c.test_tiles.sd
            )?;
        }
        writeln!(f)?;
        writeln!(
            f,
            "Fitness = 100 × tiles dropped + 20 × (initial − final tile–hole distance sum) + steps left after the last drop."
        )
    }
}

/// The names of the experiment's two configurations, by subnodes.
const CONFIGURATIONS: [(&str, u32); 2] = [("SGNP (m=1)", 1), ("GNP-RL (m=2)", 2)];

/// Runs the experiment of `size` and writes its files into `out` (created if missing); `progress`
/// receives a line per finished run. The runs are a sweep of [`TileSweep`] over `subnodes = [1,
/// 2]` in `out/sweep/`: finished runs are kept when the experiment is run again, and a directory
/// holding another size's runs is refused before anything is written.
pub fn experiment(
    out: &Path,
    size: ExperimentSize,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<ExperimentSummary, SweepError> {
    std::fs::create_dir_all(out).map_err(|e| Error::Io {
        path: out.to_path_buf(),
        source: e,
    })?;
    let params = size.params();
    let fixed = Layout::fixed();
    let seeds = test_layout_seeds(params.test_layouts);
    let task = TileSweep;
    let mut grid = toml::Table::new();
    grid.insert(
        "subnodes".into(),
        toml::Value::Array(
            CONFIGURATIONS
                .iter()
                .map(|&(_, m)| toml::Value::Integer(i64::from(m)))
                .collect(),
        ),
    );
    let spec = SweepSpec {
        name: format!("tileworld ({size} size)"),
        task: Some("tileworld".into()),
        preset: Some(size.name().into()),
        base: None,
        seed: MASTER_SEED,
        runs: params.runs,
        section: Section::default(),
        set: toml::Table::new(),
        grid,
        report: None,
    };
    let dir = out.join("sweep");
    let plan = spec
        .plan(&task, &TileSweep::base(&params), out)
        .map_err(|e| SweepError::Config {
            origin: "the tileworld sweep".into(),
            message: e.to_string(),
        })?;
    // Another size's runs in `out` would fail at the first look; refuse them before anything
    // is written.
    for index in 0..plan.total_runs() {
        let job = plan.job(&task, &dir, index)?;
        if job.config_file().is_file() {
            job.check_config_file(&task)?;
        }
    }
    plan.write(&task, &dir, Some(&spec.to_toml()), true)?;
    let last_runs = std::sync::atomic::AtomicU64::new(0);
    let report = |p: &gnprl_sweep::Progress| {
        if last_runs.swap(p.runs_done, std::sync::atomic::Ordering::Relaxed) != p.runs_done {
            progress(&format!(
                "tileworld: {}/{} runs, {}/{} generations",
                p.runs_done, p.runs_total, p.generations_done, p.generations_total
            ));
        }
    };
    let ran = run_plan(
        &task,
        &plan,
        &dir,
        Selection::ALL,
        &RunOptions {
            progress: &report,
            log: progress,
            ..RunOptions::default()
        },
    )?;
    if let Some((index, message)) = ran.failed.first() {
        return Err(SweepError::Config {
            origin: format!("run {index}"),
            message: message.clone(),
        });
    }
    let merged = merge(&task, &dir)?;
    if !merged.complete() {
        return Err(SweepError::Config {
            origin: dir.display().to_string(),
            message: format!(
                "runs {} did not finish (another worker may hold them)",
                gnprl_sweep::ranges(&merged.missing)
            ),
        });
    }

    let mut csv =
        String::from("configuration,subnodes,run,seed,generation,best,mean,median,worst\n");
    let mut configurations = Vec::new();
    for (name, subnodes) in CONFIGURATIONS {
        let mut results: Vec<&gnprl_sweep::RunResult<TileSweep>> = merged
            .results
            .iter()
            .map(|(_, r)| r)
            .filter(|r| r.trained.subnodes == gnp::Subnodes::Fixed(subnodes))
            .collect();
        results.sort_by_key(|r| r.run);
        let mut runs = Vec::new();
        for r in results {
            for (g, [best, mean, median, worst]) in r.trained.history.iter().enumerate() {
                csv.push_str(&format!(
                    "{name},{subnodes},{},{},{g},{best},{mean},{median},{worst}\n",
                    r.run, r.seed
                ));
            }
            runs.push(run_result(r));
        }
        let of = |f: &dyn Fn(&RunResult) -> f64| MeanSd::of(runs.iter().map(f));
        let mean_best_per_generation = (0..params.generations as usize)
            .map(|g| runs.iter().map(|r| r.best_per_generation[g]).sum::<f64>() / runs.len() as f64)
            .collect();
        configurations.push(ConfigurationSummary {
            name: name.to_string(),
            subnodes,
            train_fitness: of(&|r| r.train_fitness),
            train_tiles: of(&|r| r.train_tiles),
            test_fitness: of(&|r| r.test_fitness),
            test_tiles: of(&|r| r.test_tiles),
            mean_best_per_generation,
            runs,
        });
    }
    let summary = ExperimentSummary {
        size,
        params,
        master_seed: MASTER_SEED,
        judgment_nodes: JUDGMENT_NODES,
        processing_nodes: PROCESSING_NODES,
        episode_steps: EPISODE_STEPS,
        training_layouts: fixed.iter().map(|l| l.name().to_string()).collect(),
        test_layout_seeds: seeds,
        configurations,
    };

    write_atomic(&out.join("generations.csv"), csv.as_bytes())?;
    write_atomic(&out.join("table.md"), summary.to_string().as_bytes())?;
    let json = serde_json::to_string_pretty(&summary).expect("a summary serialises");
    write_atomic(&out.join("results.json"), format!("{json}\n").as_bytes())?;
    let chart = LineChart {
        title: format!(
            "Tileworld: best fitness per generation (mean of {} runs)",
            params.runs
        ),
        x_label: "generation".into(),
        y_label: "best fitness (mean over the fixed layouts)".into(),
        series: summary
            .configurations
            .iter()
            .map(|c| Series {
                name: c.name.clone(),
                points: c
                    .mean_best_per_generation
                    .iter()
                    .enumerate()
                    .map(|(g, &y)| (g as f64, y))
                    .collect(),
            })
            .collect(),
        y_range: None,
        vertical_markers: vec![],
        band: vec![],
    };
    for file in ["fitness.svg", "fitness.png"] {
        line_chart(&out.join(file), &chart, (900, 600)).map_err(Error::from)?;
    }
    Ok(summary)
}

/// A finished sweep run as the experiment tabulates it.
fn run_result(r: &gnprl_sweep::RunResult<TileSweep>) -> RunResult {
    let best_per_generation: Vec<f64> = r.trained.history.iter().map(|h| h[0]).collect();
    let mean = |rows: &[TileRow], f: &dyn Fn(&TileRow) -> f64| {
        rows.iter().map(f).sum::<f64>() / rows.len().max(1) as f64
    };
    let (test, train) = (r.rows("test"), r.rows("fixed"));
    RunResult {
        run: r.run,
        seed: r.seed,
        train_fitness: best_per_generation.last().copied().unwrap_or(0.0),
        best_ever: best_per_generation
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max),
        train_tiles: mean(train, &|row| f64::from(row.tiles)),
        test_fitness: mean(test, &|row| row.fitness),
        test_tiles: mean(test, &|row| f64::from(row.tiles)),
        test_solved: test.iter().filter(|row| row.tiles == 3).count() as u32,
        best_per_generation,
    }
}
