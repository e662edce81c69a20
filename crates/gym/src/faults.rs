//! Observation faults for any environment: [`FeatureSchedule`], when which features fail during
//! an episode (the CLI's text form `100:2,200:0+3`), [`FaultMode`], what a failed feature reads,
//! and the paper's two protocols over a feature order ([`Protocol`]).
//!
//! Invariants: failures accumulate (a feature never recovers within an episode); a schedule's
//! entries are sorted by step with equal steps merged; its text form reads back to the same
//! schedule; at most [`MAX_FEATURES`] features (a schedule is a set of bits).

use crate::error::Error;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Features a schedule can name: 0..64.
pub const MAX_FEATURES: usize = 64;

/// A set of feature indices `0..64`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct FeatureSet(pub u64);

impl FeatureSet {
    pub const EMPTY: FeatureSet = FeatureSet(0);

    pub fn of(features: &[usize]) -> FeatureSet {
        FeatureSet(features.iter().fold(0, |bits, &f| bits | 1 << f))
    }

    #[inline]
    pub fn contains(self, feature: usize) -> bool {
        feature < MAX_FEATURES && self.0 >> feature & 1 == 1
    }

    pub fn union(self, other: FeatureSet) -> FeatureSet {
        FeatureSet(self.0 | other.0)
    }

    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    pub fn len(self) -> usize {
        self.0.count_ones() as usize
    }

    /// The features in increasing order.
    pub fn iter(self) -> impl Iterator<Item = usize> {
        (0..MAX_FEATURES).filter(move |&f| self.contains(f))
    }
}

/// What features failed in the `noise` mode read: a stream of the episode's seed, each reading
/// uniform over the feature's range and held at an observation's precision (an `f32`, as every
/// environment's observations are here). The one noise model: the native task draws from it,
/// and so does Python's `gnprl.wrappers.ObservationFaults` (through the binding), so that a
/// program sees the same noise either way for the same schedule and seed.
#[derive(Clone, Debug)]
pub struct NoiseStream(gnp::seed::GnpRng);

impl NoiseStream {
    /// The stream of the episode whose reset seed is `seed`.
    pub fn new(seed: u64) -> NoiseStream {
        NoiseStream(gnp::seed::rng(gnp::seed::derive(
            seed,
            &[crate::purpose::NOISE],
        )))
    }

    /// The next reading of a feature whose range is `[low, high]`.
    pub fn reading(&mut self, low: f64, high: f64) -> f64 {
        use rand::RngExt;
        let value = low + (high - low) * self.0.random::<f64>();
        f64::from(value as f32)
    }
}

/// The one place the fault model is applied: what a program sees of each observation under a
/// [`FeatureSchedule`] and a [`FaultMode`]. The native task ([`crate::GymTask`]) and Python's
/// `gnprl.wrappers.ObservationFaults` (through the binding) both see observations through one,
/// so the same schedule, mode and seed give the same readings in either.
///
/// Invariant: [`FaultedView::observe`] allocates nothing; failures accumulate until
/// [`FaultedView::reset`]; a frozen feature reads what it was seen reading at the step before it
/// failed (its first reading, failing from step 0).
#[derive(Clone, Debug)]
pub struct FaultedView {
    schedule: FeatureSchedule,
    mode: FaultMode,
    /// Each feature's `(low, high)`: the range `noise` draws over.
    ranges: Vec<(f64, f64)>,
    noise: NoiseStream,
    failed: FeatureSet,
    frozen: Vec<f64>,
    seen: Vec<f64>,
}

impl FaultedView {
    /// A view of observations of `ranges.len()` features.
    pub fn new(schedule: FeatureSchedule, mode: FaultMode, ranges: Vec<(f64, f64)>) -> FaultedView {
        let n = ranges.len();
        FaultedView {
            schedule,
            mode,
            ranges,
            noise: NoiseStream::new(0),
            failed: FeatureSet::EMPTY,
            frozen: vec![0.0; n],
            seen: vec![0.0; n],
        }
    }

    pub fn schedule(&self) -> &FeatureSchedule {
        &self.schedule
    }

    pub fn mode(&self) -> FaultMode {
        self.mode
    }

    /// A new episode whose first observation is `raw`: nothing failed yet, the noise stream
    /// that of reset seed `seed` (`None` goes on with the stream as it is, as an environment
    /// reset without a seed goes on with its own). Returns the view of step 0.
    pub fn reset(&mut self, seed: Option<u64>, raw: impl IntoIterator<Item = f64>) -> &[f64] {
        if let Some(seed) = seed {
            self.noise = NoiseStream::new(seed);
        }
        for (s, x) in self.seen.iter_mut().zip(raw) {
            *s = x;
        }
        // Before the first reading there is nothing to freeze at: a feature failed from step 0
        // reads its first value.
        let now = self.schedule.failed_at(0);
        let features = self.seen.len();
        for k in now.iter().take_while(|&k| k < features) {
            self.frozen[k] = self.seen[k];
            self.seen[k] = self.failed_reading(k);
        }
        self.failed = now;
        &self.seen
    }

    /// The view of `raw`, the observation after `step` steps of the episode.
    pub fn observe(&mut self, step: u32, raw: impl IntoIterator<Item = f64>) -> &[f64] {
        let now = self.schedule.failed_at(step);
        if now.is_empty() {
            // No fault (every training episode): the observation as it is.
            for (s, x) in self.seen.iter_mut().zip(raw) {
                *s = x;
            }
        } else {
            let newly = FeatureSet(now.0 & !self.failed.0);
            for (k, x) in raw.into_iter().enumerate().take(self.seen.len()) {
                if newly.contains(k) {
                    // The stuck value is the last one read before the failure.
                    self.frozen[k] = self.seen[k];
                }
                self.seen[k] = if now.contains(k) {
                    self.failed_reading(k)
                } else {
                    x
                };
            }
        }
        self.failed = now;
        &self.seen
    }

    /// What failed feature `k` reads now.
    fn failed_reading(&mut self, k: usize) -> f64 {
        match self.mode {
            FaultMode::Zero => 0.0,
            FaultMode::Freeze => self.frozen[k],
            FaultMode::Noise => {
                let (low, high) = self.ranges[k];
                self.noise.reading(low, high)
            }
        }
    }

    /// The view as it stands.
    pub fn seen(&self) -> &[f64] {
        &self.seen
    }

    /// The features failed now.
    pub fn failed(&self) -> FeatureSet {
        self.failed
    }
}

/// What a failed feature reads.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FaultMode {
    /// 0, as the paper's broken sensors read.
    #[default]
    Zero,
    /// The last value it read before it failed (a stuck sensor).
    Freeze,
    /// A uniformly random value of its range (its judgments' range) at every step: a sensor
    /// that returns noise.
    Noise,
}

impl FaultMode {
    pub const ALL: [FaultMode; 3] = [FaultMode::Zero, FaultMode::Freeze, FaultMode::Noise];

    pub fn name(self) -> &'static str {
        match self {
            FaultMode::Zero => "zero",
            FaultMode::Freeze => "freeze",
            FaultMode::Noise => "noise",
        }
    }
}

impl std::str::FromStr for FaultMode {
    type Err = gnprl_sweep::UnknownName;
    fn from_str(s: &str) -> Result<Self, gnprl_sweep::UnknownName> {
        FaultMode::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| gnprl_sweep::UnknownName {
                what: "fault mode",
                value: s.to_string(),
                expected: "zero, freeze or noise",
            })
    }
}

/// When features fail: entry `(s, set)` makes the features of `set` fail from 0-based step `s`
/// on. Failures accumulate.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FeatureSchedule {
    entries: Vec<(u32, FeatureSet)>,
}

impl FeatureSchedule {
    pub fn none() -> Self {
        FeatureSchedule::default()
    }

    /// Entries in any order; equal steps are merged and empty sets dropped.
    pub fn new(mut entries: Vec<(u32, FeatureSet)>) -> Self {
        entries.retain(|(_, set)| !set.is_empty());
        entries.sort_by_key(|(step, _)| *step);
        let mut merged: Vec<(u32, FeatureSet)> = Vec::new();
        for (step, set) in entries {
            match merged.last_mut() {
                Some((last, acc)) if *last == step => *acc = acc.union(set),
                _ => merged.push((step, set)),
            }
        }
        FeatureSchedule { entries: merged }
    }

    /// Reads `100:2,200:0+3` (from step 100 feature 2 fails, from step 200 features 0 and 3
    /// too) for an observation of `features` features; `""` or `none` is no fault. Errors name
    /// the entry at fault.
    pub fn parse(text: &str, features: usize) -> Result<Self, Error> {
        let text = text.trim();
        if text.is_empty() || text == "none" {
            return Ok(FeatureSchedule::none());
        }
        let bad = |entry: &str, expected: String| Error::Schedule {
            schedule: text.to_string(),
            entry: entry.to_string(),
            expected,
        };
        let mut entries = Vec::new();
        for entry in text.split(',') {
            let entry = entry.trim();
            let (step, list) = entry.split_once(':').ok_or_else(|| {
                bad(
                    entry,
                    "STEP:FEATURE[+FEATURE...], e.g. 100:2 or 200:0+3".into(),
                )
            })?;
            let step: u32 = step
                .trim()
                .parse()
                .map_err(|_| bad(entry, format!("a step number, not {:?}", step.trim())))?;
            let mut set = FeatureSet::EMPTY;
            for f in list.split('+') {
                let f = f.trim();
                let k: usize = f
                    .parse()
                    .ok()
                    .filter(|&k| k < features && k < MAX_FEATURES)
                    .ok_or_else(|| {
                        bad(
                            entry,
                            format!(
                                "a feature index 0..{} (the observation has {features} features), not {f:?}",
                                features.min(MAX_FEATURES)
                            ),
                        )
                    })?;
                set = set.union(FeatureSet::of(&[k]));
            }
            entries.push((step, set));
        }
        Ok(FeatureSchedule::new(entries))
    }

    /// The features failed at 0-based step `step`.
    #[inline]
    pub fn failed_at(&self, step: u32) -> FeatureSet {
        self.entries
            .iter()
            .take_while(|(s, _)| *s <= step)
            .fold(FeatureSet::EMPTY, |acc, (_, set)| acc.union(*set))
    }

    pub fn entries(&self) -> &[(u32, FeatureSet)] {
        &self.entries
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The largest feature index named, if any.
    pub fn largest_feature(&self) -> Option<usize> {
        self.entries.iter().flat_map(|(_, set)| set.iter()).max()
    }
}

impl fmt::Display for FeatureSchedule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.entries.is_empty() {
            return f.write_str("none");
        }
        for (i, (step, set)) in self.entries.iter().enumerate() {
            if i > 0 {
                f.write_str(",")?;
            }
            let list: Vec<String> = set.iter().map(|k| k.to_string()).collect();
            write!(f, "{step}:{}", list.join("+"))?;
        }
        Ok(())
    }
}

/// The paper's two fault protocols, for an episode of `steps` steps and a feature order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Protocol {
    /// Simulation I: the episode in `n + 1` equal segments; at the start of segment `i`
    /// (`i ≥ 1`) feature `order[i − 1]` fails too, so segment `i` runs with `i` failed features.
    Sim1,
    /// Simulation II: one episode per `k = 0..=n`, each with the first `k` features of the order
    /// failed from half way.
    Sim2,
}

impl Protocol {
    /// The length of Simulation I's segments for an episode of `steps` steps and `n` features.
    pub fn segment(steps: u32, n: usize) -> u32 {
        (steps / (n as u32 + 1)).max(1)
    }

    /// Simulation I's schedule: `order[i]` fails from step `(i + 1) · segment`.
    pub fn sim1(order: &[usize], steps: u32) -> FeatureSchedule {
        let segment = Protocol::segment(steps, order.len());
        FeatureSchedule::new(
            order
                .iter()
                .enumerate()
                .map(|(i, &f)| ((i as u32 + 1) * segment, FeatureSet::of(&[f])))
                .collect(),
        )
    }

    /// Simulation II's schedule for `k`: the first `k` features of `order` fail at `steps / 2`.
    pub fn sim2(order: &[usize], k: usize, steps: u32) -> FeatureSchedule {
        FeatureSchedule::new(vec![(
            steps / 2,
            FeatureSet::of(&order[..k.min(order.len())]),
        )])
    }
}

/// A feature order given as text: `usage` (most-read first, measured), `index` (0, 1, 2, …) or a
/// list `2,0,3,1`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FeatureOrder {
    Usage,
    Index,
    Given(Vec<usize>),
}

impl FeatureOrder {
    /// Reads the text form for an observation of `features` features.
    pub fn parse(text: &str, features: usize) -> Result<FeatureOrder, Error> {
        match text.trim() {
            "usage" => Ok(FeatureOrder::Usage),
            "index" => Ok(FeatureOrder::Index),
            list => {
                let bad = |expected: String| Error::Order {
                    order: text.to_string(),
                    expected,
                };
                let mut order = Vec::new();
                for f in list.split(',') {
                    let k: usize = f
                        .trim()
                        .parse()
                        .ok()
                        .filter(|&k| k < features && k < MAX_FEATURES)
                        .ok_or_else(|| {
                            bad(format!(
                                "usage, index, or feature indices 0..{features} separated by commas; {:?} is none of them",
                                f.trim()
                            ))
                        })?;
                    if order.contains(&k) {
                        return Err(bad(format!("each feature at most once; {k} repeats")));
                    }
                    order.push(k);
                }
                Ok(FeatureOrder::Given(order))
            }
        }
    }
}
