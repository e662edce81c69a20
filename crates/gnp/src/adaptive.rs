//! Choosing the number of subnodes automatically (beyond the paper; docs/ADAPTIVE.md).
//!
//! Every node of a program with `program.subnodes = "adaptive"` carries `m_max` subnodes
//! ([`crate::Subnodes::ADAPTIVE_PER_NODE`]), of which only the first `m_active`
//! are selectable. A [`TroubleDetector`] watches the step rewards: a fast moving average falling
//! well below a slow baseline is *trouble*; then all `m_max` alternatives become selectable, the
//! newly selectable ones get an optimistic Q (the node's best active Q) so that they are tried,
//! and ε is raised for a while. Once the fast average is back near the baseline for a while, the
//! program has *recovered*: each node keeps its `base` most valuable subnodes (highest Q, moved to
//! the front) and the rest are retired again.
//!
//! Invariants: the detector sees only rewards (no task knowledge); for a program of a fixed
//! number of subnodes nothing here runs and execution is exactly the paper's.

use serde::{Deserialize, Serialize};

/// Parameters of the mechanism, used when `program.subnodes = "adaptive"`. Defaults are
/// documented in docs/ADAPTIVE.md.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AdaptiveConfig {
    /// Subnodes selectable in normal times. Default 2 (the paper's best with no fault).
    pub base_subnodes: u32,
    /// Steps of the fast moving average (exponential, rate 1/fast_window). Default 50.
    pub fast_window: u32,
    /// Steps of the slow baseline average. Default 300.
    pub slow_window: u32,
    /// Steps at the start of an episode during which no trouble is declared. Default 200.
    pub warmup: u32,
    /// Trouble when the fast average falls below baseline − drop × |baseline| ((1 − drop) ×
    /// baseline for a positive one). Default 0.3.
    pub trouble_drop: f64,
    /// No trouble is declared while |baseline| is below this (too near 0 to measure a share
    /// of). Default 0.02.
    pub min_baseline: f64,
    /// Recovered when the fast average is at least the pre-trouble baseline less
    /// (1 − recover_ratio) × its size (this fraction of it, for a positive one)...
    /// Default 0.9.
    pub recover_ratio: f64,
    /// ... for this many consecutive steps. Default 100.
    pub recover_hold: u32,
    /// After this many steps in trouble without recovery, the current level becomes the new
    /// baseline (the alternatives stay selectable until it is regained). Default 1000.
    pub patience: u32,
    /// ε while exploring the alternatives. Default 0.2.
    pub epsilon_boost: f64,
    /// Steps of raised ε after trouble is declared. Default 200.
    pub boost_steps: u32,
}

impl Default for AdaptiveConfig {
    fn default() -> Self {
        AdaptiveConfig {
            base_subnodes: 2,
            fast_window: 50,
            slow_window: 300,
            warmup: 200,
            trouble_drop: 0.3,
            min_baseline: 0.02,
            recover_ratio: 0.9,
            recover_hold: 100,
            patience: 1000,
            epsilon_boost: 0.2,
            boost_steps: 200,
        }
    }
}

impl AdaptiveConfig {
    /// Checks the values of an adaptive program's configuration; `subnodes` is how many
    /// subnodes each of its nodes carries.
    pub fn validate(&self, subnodes: u32) -> Result<(), crate::error::ConfigError> {
        use crate::error::ConfigError as E;
        if self.base_subnodes == 0 || self.base_subnodes >= subnodes {
            return Err(E::new(
                "adaptive.base_subnodes",
                self.base_subnodes,
                format!(
                    "expected 1..{subnodes} (fewer than the {subnodes} subnodes of an adaptive program's node)"
                ),
            ));
        }
        for (key, v) in [
            ("adaptive.fast_window", self.fast_window),
            ("adaptive.slow_window", self.slow_window),
            ("adaptive.recover_hold", self.recover_hold),
            ("adaptive.patience", self.patience),
        ] {
            if v == 0 {
                return Err(E::new(key, v, "expected at least 1"));
            }
        }
        if self.fast_window >= self.slow_window {
            return Err(E::new(
                "adaptive.fast_window",
                self.fast_window,
                format!(
                    "expected less than adaptive.slow_window = {}",
                    self.slow_window
                ),
            ));
        }
        for (key, v) in [
            ("adaptive.trouble_drop", self.trouble_drop),
            ("adaptive.recover_ratio", self.recover_ratio),
            ("adaptive.epsilon_boost", self.epsilon_boost),
        ] {
            if !(v.is_finite() && (0.0..=1.0).contains(&v)) {
                return Err(E::new(key, v, "expected a number in [0, 1]"));
            }
        }
        if !self.min_baseline.is_finite() {
            return Err(E::new(
                "adaptive.min_baseline",
                self.min_baseline,
                "expected a finite number",
            ));
        }
        Ok(())
    }
}

/// What the detector concluded from one step's reward.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Signal {
    /// Nothing changes.
    Steady,
    /// The reward has dropped: make the alternatives selectable.
    Trouble,
    /// The reward is back: retire the alternatives.
    Recovered,
}

/// Detects trouble and recovery from a stream of step rewards.
#[derive(Clone, Debug)]
pub struct TroubleDetector {
    config: AdaptiveConfig,
    steps: u32,
    fast: f64,
    slow: f64,
    in_trouble: bool,
    /// The baseline frozen when trouble was declared.
    reference: f64,
    trouble_steps: u32,
    recovered_for: u32,
}

impl TroubleDetector {
    pub fn new(config: AdaptiveConfig) -> Self {
        TroubleDetector {
            config,
            steps: 0,
            fast: 0.0,
            slow: 0.0,
            in_trouble: false,
            reference: 0.0,
            trouble_steps: 0,
            recovered_for: 0,
        }
    }

    pub fn in_trouble(&self) -> bool {
        self.in_trouble
    }

    /// Steps since trouble was declared (0 when not in trouble).
    pub fn trouble_steps(&self) -> u32 {
        self.trouble_steps
    }

    /// The fast and slow averages.
    pub fn averages(&self) -> (f64, f64) {
        (self.fast, self.slow)
    }

    /// Feeds one step's reward.
    pub fn observe(&mut self, reward: f64) -> Signal {
        let c = &self.config;
        self.steps += 1;
        // Averages start as plain means, so that the first steps are not biased towards 0.
        let rate = |window: u32, steps: u32| 1.0 / f64::from(window.min(steps));
        self.fast += (reward - self.fast) * rate(c.fast_window, self.steps);
        self.slow += (reward - self.slow) * rate(c.slow_window, self.steps);
        // Drops and recoveries are measured in the baseline's own size, |baseline|, so that a
        // task whose rewards are negative (−1 a step, a cost) is watched as one whose rewards
        // are positive: for a positive baseline these are the ratios "fast < (1 − drop) ×
        // baseline" and "fast ≥ ratio × reference".
        if !self.in_trouble {
            if self.steps > c.warmup
                && self.slow.abs() >= c.min_baseline
                && self.fast < self.slow - c.trouble_drop * self.slow.abs()
            {
                self.in_trouble = true;
                self.reference = self.slow;
                self.trouble_steps = 0;
                self.recovered_for = 0;
                return Signal::Trouble;
            }
            return Signal::Steady;
        }
        self.trouble_steps += 1;
        if self.fast >= self.reference - (1.0 - c.recover_ratio) * self.reference.abs() {
            self.recovered_for += 1;
            if self.recovered_for >= c.recover_hold {
                self.in_trouble = false;
                self.trouble_steps = 0;
                self.recovered_for = 0;
                return Signal::Recovered;
            }
        } else {
            self.recovered_for = 0;
        }
        if self.trouble_steps.is_multiple_of(c.patience) {
            // A lasting change: judge recovery against the level reached since.
            self.reference = self.slow;
        }
        Signal::Steady
    }
}
