//! What a program's functions mean for an environment: each observation feature's range and how
//! a judgment's parameter becomes a threshold in it ([`Feature`]), and what a processing's
//! parameter does to the action ([`Actions`]). Together they make the task's [`gnp::Library`]
//! ([`Layout::library`]).
//!
//! Invariants: a threshold is a pure function of the feature's range and the parameter, the
//! same for every episode and every run; parameter `0` is the range's low end and the last
//! parameter its high end (inclusive); a feature's range is never empty (`low < high`); every
//! processing parameter the library allows maps to an action inside the action space.

use crate::error::Error;
use gnp::{Library, ParamRange};
use gnprl_envs::{Action, Env, Space};
use rand::RngExt;
use serde::{Deserialize, Serialize};

/// Where a feature's range came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RangeSource {
    /// The observation space's bounds.
    Space,
    /// The space is unbounded in this feature: the smallest and largest values seen in
    /// random-action rollouts ([`measure_ranges`]).
    Rollouts,
    /// A `Discrete` observation: its values `0..n`.
    Discrete,
}

/// One observation feature: its name, its range and how many thresholds a judgment has in it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Feature {
    pub name: String,
    pub low: f64,
    pub high: f64,
    /// Judgment parameters `0..levels`: threshold `a` is `low + (high − low) · a / (levels − 1)`.
    pub levels: u32,
    pub source: RangeSource,
}

impl Feature {
    /// The threshold of judgment parameter `a`: the range's low end for 0, its high end for
    /// `levels − 1`, evenly between.
    #[inline]
    pub fn threshold(&self, a: i32) -> f64 {
        let last = f64::from(self.levels - 1);
        self.low + (self.high - self.low) * (f64::from(a) / last)
    }

    /// How a message names feature `k`: `observation[k] (pole angle)`, or `observation[k]`
    /// alone where that is already its name (an environment's own, unnamed features).
    pub fn label(&self, k: usize) -> String {
        let index = format!("observation[{k}]");
        if self.name == index {
            index
        } else {
            format!("{index} ({})", self.name)
        }
    }
}

/// The most observation features a layout holds: each is a judgment function.
pub const MAX_OBSERVATION_FEATURES: u64 = 1024;
/// The most action dimensions a layout holds: each is a processing function.
pub const MAX_ACTION_DIMENSIONS: u64 = 1024;
/// The most values of a discrete observation or action dimension: a value is a node's
/// parameter, an `i32`.
pub const MAX_DISCRETE_VALUES: u64 = i32::MAX as u64;
/// The most values a layout lays over a feature (`thresholds`) or a `Box` action dimension
/// (`action_grid`).
pub const MAX_GRID: u32 = 1 << 20;

/// What processing functions do: set the action (or one of its dimensions) to a value.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Actions {
    /// One processing function, "action = a", `a` in `0..n`; `names[a]` says what it does.
    Discrete { n: u64, names: Vec<String> },
    /// Processing function `d` is "action[d] = a", `a` in `0..nvec[d]`.
    MultiDiscrete { nvec: Vec<u64> },
    /// Processing function `d` is "action[d] = grid[d][a]": each dimension of a `Box` action
    /// over `grid[d].len()` evenly spaced values from its low to its high bound.
    Grid {
        grid: Vec<Vec<f64>>,
        names: Vec<String>,
    },
}

impl Actions {
    /// The processing functions' parameter ranges.
    fn ranges(&self) -> Vec<ParamRange> {
        let last = |n: u64| i32::try_from(n - 1).unwrap_or(i32::MAX);
        match self {
            Actions::Discrete { n, .. } => vec![ParamRange::new(0, last(*n))],
            Actions::MultiDiscrete { nvec } => {
                nvec.iter().map(|&n| ParamRange::new(0, last(n))).collect()
            }
            Actions::Grid { grid, .. } => grid
                .iter()
                .map(|values| ParamRange::new(0, values.len() as i32 - 1))
                .collect(),
        }
    }

    /// The action a step takes before any processing has run: 0, or on a grid the value
    /// nearest to 0 (the middle of a symmetric range), the first of two as near.
    pub fn initial(&self) -> Vec<i32> {
        match self {
            Actions::Discrete { .. } => vec![0],
            Actions::MultiDiscrete { nvec } => vec![0; nvec.len()],
            Actions::Grid { grid, .. } => grid
                .iter()
                .map(|values| {
                    let mut best = 0;
                    for (i, v) in values.iter().enumerate() {
                        if v.abs() < values[best].abs() {
                            best = i;
                        }
                    }
                    best as i32
                })
                .collect(),
        }
    }

    /// "push left", "torque = 0.4": what processing `function` with parameter `param` does.
    pub fn describe(&self, function: u32, param: i32) -> String {
        match self {
            Actions::Discrete { names, .. } => names
                .get(param as usize)
                .cloned()
                .unwrap_or_else(|| format!("action = {param}")),
            Actions::MultiDiscrete { .. } => format!("action[{function}] = {param}"),
            Actions::Grid { grid, names } => {
                let value = grid
                    .get(function as usize)
                    .and_then(|g| g.get(param as usize))
                    .copied()
                    .unwrap_or(f64::NAN);
                let name = names
                    .get(function as usize)
                    .cloned()
                    .unwrap_or_else(|| format!("action[{function}]"));
                format!("{name} = {}", short(value))
            }
        }
    }
}

/// A number in at most 4 significant digits, without trailing zeros: 0.031, -1.2, 0.
pub fn short(value: f64) -> String {
    if value == 0.0 {
        return "0".into();
    }
    let digits = (3 - value.abs().log10().floor() as i32).clamp(0, 12) as usize;
    let text = format!("{value:.digits$}");
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    };
    if text == "-0" { "0".into() } else { text }
}

/// An environment's features and actions: everything the task's functions mean.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Layout {
    pub env: String,
    pub features: Vec<Feature>,
    pub actions: Actions,
}

/// How a layout is made from an environment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LayoutOptions {
    /// Thresholds per bounded feature (judgment parameters `0..thresholds`).
    pub thresholds: u32,
    /// Values per dimension of a `Box` action.
    pub action_grid: u32,
    /// Random-action episodes that measure an unbounded feature's range.
    pub range_rollouts: u32,
}

impl Default for LayoutOptions {
    fn default() -> Self {
        LayoutOptions {
            thresholds: 1024,
            action_grid: 21,
            range_rollouts: 100,
        }
    }
}

/// Bounds beyond this magnitude are "unbounded" (Gymnasium writes `np.inf` or float32's largest
/// value, 3.4e38, for a feature without bounds).
const UNBOUNDED: f64 = 1e30;

impl Layout {
    /// The layout of `env` under `options`. Errors name the field at fault.
    pub fn of(env: &dyn Env, options: &LayoutOptions) -> Result<Layout, Error> {
        if options.thresholds < 2 {
            return Err(Error::Option {
                key: "task.thresholds",
                value: options.thresholds.to_string(),
                expected: "at least 2 (a judgment needs a low and a high threshold)",
            });
        }
        if options.action_grid < 2 {
            return Err(Error::Option {
                key: "task.action_grid",
                value: options.action_grid.to_string(),
                expected: "at least 2 values per action dimension",
            });
        }
        if options.range_rollouts == 0 {
            return Err(Error::Option {
                key: "task.range_rollouts",
                value: "0".into(),
                expected: "at least 1 episode",
            });
        }
        let names = env.feature_names();
        let name = |k: usize| {
            names
                .get(k)
                .map_or_else(|| format!("observation[{k}]"), |n| n.to_string())
        };
        let mut features = match env.observation_space() {
            Space::Box { low, high } => low
                .iter()
                .zip(&high)
                .enumerate()
                .map(|(k, (&low, &high))| Feature {
                    name: name(k),
                    low,
                    high,
                    levels: options.thresholds,
                    source: if is_unbounded(low, high) {
                        RangeSource::Rollouts
                    } else {
                        RangeSource::Space
                    },
                })
                .collect::<Vec<_>>(),
            Space::Discrete { n } => vec![Feature {
                name: name(0),
                low: 0.0,
                high: (n.max(2) - 1) as f64,
                levels: u32::try_from(n.max(2)).unwrap_or(u32::MAX),
                source: RangeSource::Discrete,
            }],
        };
        if features.iter().any(|f| f.source == RangeSource::Rollouts) {
            let measured = measure_ranges(env, options.range_rollouts)?;
            for (feature, (low, high)) in features.iter_mut().zip(measured) {
                if feature.source == RangeSource::Rollouts {
                    feature.low = low;
                    feature.high = if high > low { high } else { low + 1.0 };
                }
            }
        }
        let action_names = env.action_names();
        let actions = match env.action_space() {
            Space::Discrete { n } => Actions::Discrete {
                n,
                names: (0..n)
                    .map(|a| {
                        action_names
                            .get(a as usize)
                            .map_or_else(|| format!("action = {a}"), |s| s.to_string())
                    })
                    .collect(),
            },
            Space::Box { low, high } => {
                let mut grid = Vec::new();
                for (d, (&lo, &hi)) in low.iter().zip(&high).enumerate() {
                    if is_unbounded(lo, hi) {
                        return Err(Error::UnboundedAction {
                            env: env.id().to_string(),
                            dimension: d,
                        });
                    }
                    let last = f64::from(options.action_grid - 1);
                    grid.push(
                        (0..options.action_grid)
                            .map(|i| lo + (hi - lo) * (f64::from(i) / last))
                            .collect(),
                    );
                }
                Actions::Grid {
                    grid,
                    names: (0..low.len())
                        .map(|d| {
                            action_names
                                .get(d)
                                .map_or_else(|| format!("action[{d}]"), |s| s.to_string())
                        })
                        .collect(),
                }
            }
        };
        Ok(Layout {
            env: env.id().to_string(),
            features,
            actions,
        })
    }

    /// Checks what a layout read from a file must hold for the task to use it: 1 to 1024
    /// features, each with a finite range `low < high` and 2 to 2^20 thresholds; a discrete
    /// action of 1 to 2^31 − 1 values; a grid of 2 to 2^20 finite values per dimension. Errors
    /// name the feature or dimension.
    pub fn validate(&self) -> Result<(), Error> {
        let bad = |message: String| Error::Parse {
            origin: format!("layout of {}", self.env),
            message,
        };
        if self.features.is_empty() || self.features.len() as u64 > MAX_OBSERVATION_FEATURES {
            return Err(bad(format!(
                "{} features: expected 1 to {}",
                self.features.len(),
                MAX_OBSERVATION_FEATURES
            )));
        }
        for (k, f) in self.features.iter().enumerate() {
            if !(f.low.is_finite() && f.high.is_finite() && f.low < f.high) {
                return Err(bad(format!(
                    "feature {k} ({}): range [{}, {}]",
                    f.name, f.low, f.high
                )));
            }
            // A discrete feature judges each of its values; a measured one a grid over its range.
            let most = if f.source == RangeSource::Discrete {
                MAX_DISCRETE_VALUES
            } else {
                u64::from(MAX_GRID)
            };
            if !(2..=most).contains(&u64::from(f.levels)) {
                return Err(bad(format!(
                    "feature {k} ({}): {} thresholds, expected 2 to {most}",
                    f.name, f.levels
                )));
            }
        }
        let count = |n: u64| (1..=MAX_DISCRETE_VALUES).contains(&n);
        let dimensions = match &self.actions {
            Actions::Discrete { .. } => 1,
            Actions::MultiDiscrete { nvec } => nvec.len(),
            Actions::Grid { grid, .. } => grid.len(),
        };
        if dimensions as u64 > MAX_ACTION_DIMENSIONS {
            return Err(bad(format!(
                "{dimensions} action dimensions: expected at most {}",
                MAX_ACTION_DIMENSIONS
            )));
        }
        match &self.actions {
            Actions::Discrete { n, .. } if !count(*n) => Err(bad(format!(
                "Discrete({n}) actions: expected 1 to 2147483647 values"
            ))),
            Actions::MultiDiscrete { nvec }
                if nvec.is_empty() || !nvec.iter().all(|&n| count(n)) =>
            {
                Err(bad(format!("MultiDiscrete({nvec:?}) actions")))
            }
            Actions::Grid { grid, .. } => {
                if grid.is_empty() {
                    return Err(bad("a Box action of no dimension".into()));
                }
                for (d, values) in grid.iter().enumerate() {
                    if !(2..=1 << 20).contains(&values.len())
                        || !values.iter().all(|v| v.is_finite())
                    {
                        return Err(bad(format!(
                            "action dimension {d}: {} grid values, expected 2 to 1048576 finite ones",
                            values.len()
                        )));
                    }
                }
                Ok(())
            }
            _ => Ok(()),
        }
    }

    /// The task's library: judgment `k` judges feature `k` (branch A: at least the threshold,
    /// B: below), processing `d` sets action dimension `d`. For a layout of [`Layout::of`] or
    /// [`Layout::external`], or one that passed [`Layout::validate`].
    pub fn library(&self) -> Library {
        let judgments = self
            .features
            .iter()
            .map(|f| ParamRange::new(0, f.levels as i32 - 1))
            .collect();
        Library::new(judgments, self.actions.ranges(), 2)
            .expect("a layout's ranges are non-empty and its counts small")
    }

    /// "pole angle ≥ 0.031": what judgment `function` with parameter `param` asks.
    pub fn describe_judgment(&self, function: u32, param: i32) -> String {
        match self.features.get(function as usize) {
            Some(f) => format!("{} ≥ {}", f.name, short(f.threshold(param))),
            None => format!("observation[{function}] ≥ #{param}"),
        }
    }
}

/// Labels for pictures of a program ([`gnp_graph`]): the features' and actions' names.
impl gnp_graph::Labels for Layout {
    fn judgment(&self, function: u32, param: i32) -> String {
        self.describe_judgment(function, param)
    }

    fn processing(&self, function: u32, param: i32) -> String {
        self.actions.describe(function, param)
    }
}

/// The smallest and largest value of each observation feature over `episodes` episodes of
/// uniformly random actions (reset seeds `0..episodes`, actions from a fixed stream), whole
/// episodes up to the time limit. Deterministic: the same numbers for every run.
pub fn measure_ranges(env: &dyn Env, episodes: u32) -> Result<Vec<(f64, f64)>, Error> {
    let mut env = env.clone_box();
    let mut meter = RangeMeter::new(env.observation_space().dim());
    let mut rng = gnp::seed::rng(crate::purpose::RANGE_ROLLOUTS);
    let space = env.action_space();
    let mut values = vec![0.0; space.dim()];
    for episode in 0..episodes {
        meter.see(env.reset(u64::from(episode)).iter().map(|&x| f64::from(x)));
        loop {
            let action = match &space {
                Space::Discrete { n } => Action::Discrete(rng.random_range(0..*n)),
                Space::Box { low, high } => {
                    for (v, (lo, hi)) in values.iter_mut().zip(low.iter().zip(high)) {
                        *v = lo + (hi - lo) * rng.random::<f64>();
                    }
                    Action::Continuous(&values)
                }
            };
            let step = env.step(action).map_err(|source| Error::Env {
                env: env.id().to_string(),
                source,
            })?;
            meter.see(env.observation().iter().map(|&x| f64::from(x)));
            if step.terminated || step.truncated {
                break;
            }
        }
    }
    Ok(meter.ranges())
}

/// Whether a feature whose space gives it `[low, high]` has no usable bounds, so that its range
/// is measured on rollouts instead (Gymnasium writes `np.inf` or float32's largest value).
pub fn is_unbounded(low: f64, high: f64) -> bool {
    !(low.abs() < UNBOUNDED && high.abs() < UNBOUNDED)
}

/// The smallest and largest finite value each feature took over the observations it has seen:
/// the one measurement of an unbounded feature's range, for a native environment's rollouts
/// ([`measure_ranges`]) and for one stepped in Python (`gnprl.evolve`'s outside path), so that
/// both measure alike.
#[derive(Clone, Debug)]
pub struct RangeMeter {
    seen: Vec<(f64, f64)>,
}

impl RangeMeter {
    /// A meter of `features` features that has seen nothing.
    pub fn new(features: usize) -> RangeMeter {
        RangeMeter {
            seen: vec![(f64::INFINITY, f64::NEG_INFINITY); features],
        }
    }

    /// Takes in one observation; a NaN or infinite value is not a range's end.
    pub fn see(&mut self, observation: impl IntoIterator<Item = f64>) {
        for (r, x) in self.seen.iter_mut().zip(observation) {
            if x.is_finite() {
                r.0 = r.0.min(x);
                r.1 = r.1.max(x);
            }
        }
    }

    /// Each feature's `(smallest, largest)` seen; `(0, 1)` for one that never had a finite value.
    pub fn ranges(&self) -> Vec<(f64, f64)> {
        self.seen
            .iter()
            .map(|&(lo, hi)| if lo <= hi { (lo, hi) } else { (0.0, 1.0) })
            .collect()
    }
}

/// The environment action of processing parameters `params` (one per dimension), into `values`
/// for a grid.
#[inline]
pub(crate) fn to_action<'a>(
    actions: &Actions,
    params: &[i32],
    values: &'a mut [f64],
) -> Action<'a> {
    match actions {
        Actions::Discrete { .. } => Action::Discrete(params[0] as u64),
        Actions::MultiDiscrete { .. } => Action::Discrete(params[0] as u64),
        Actions::Grid { grid, .. } => {
            for ((v, g), &p) in values.iter_mut().zip(grid).zip(params) {
                *v = g[p as usize];
            }
            Action::Continuous(values)
        }
    }
}
