//! An environment gnprl does not simulate, as the caller describes it: the sizes its spaces
//! declare ([`Declared`], checked by [`check_declared`] before anything is made of that size),
//! its observation and action spaces ([`ObservationSpace`], [`ActionSpace`]) and the layout
//! made from them ([`Layout::external`]).
//!
//! Invariant: every space gnprl takes is within the limits of `space.rs`
//! (`MAX_OBSERVATION_FEATURES`, `MAX_ACTION_DIMENSIONS`, `MAX_DISCRETE_VALUES`, `MAX_GRID`),
//! checked from the declared sizes first, so that a huge space is refused by name, never
//! allocated.

use crate::error::Error;
use crate::space::{
    Actions, Feature, Layout, MAX_ACTION_DIMENSIONS, MAX_DISCRETE_VALUES, MAX_GRID,
    MAX_OBSERVATION_FEATURES, RangeSource,
};

/// The sizes a space declares, all that [`check_declared`] needs: the caller reads them from
/// the space (a shape, `n`, `nvec`'s length and extremes) without making anything of that size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Declared {
    /// A `Box` of `dimensions` values in all.
    Box { dimensions: u64 },
    /// `Discrete(n)`.
    Discrete { n: u64 },
    /// A one-dimensional `MultiDiscrete` of `dimensions` entries, from `smallest` to `largest`.
    MultiDiscrete {
        dimensions: u64,
        smallest: u64,
        largest: u64,
    },
}

/// Whether a layout can hold a space that declares `declared` as environment `env`'s
/// observation (`action` false) or action space. Called before anything is made from the
/// space, so that memory never grows with what a space declares: a size past a limit is an
/// [`Error::SpaceTooLarge`] naming the space, its size and the limit; an empty space an
/// [`Error::Parse`].
pub fn check_declared(env: &str, action: bool, declared: Declared) -> Result<(), Error> {
    let role = if action { "action" } else { "observation" };
    // Each kind of space as (its name, its dimensions, whether it is empty, its largest
    // discrete value and how to say it); the checks below are the same for every kind.
    let (space, dimensions, empty, largest) = match declared {
        Declared::Box { dimensions } => (
            format!("Box of {dimensions} values"),
            dimensions,
            dimensions == 0,
            None,
        ),
        Declared::Discrete { n } => (
            format!("Discrete({n})"),
            1,
            n == 0,
            Some((n, format!("has {n} values"))),
        ),
        Declared::MultiDiscrete {
            dimensions,
            smallest,
            largest,
        } => {
            let space = format!("MultiDiscrete of {dimensions} entries");
            if !action {
                return Err(Error::Parse {
                    origin: format!("env {env}"),
                    message: format!(
                        "the observation space {space} is not supported: gnprl judges a flat Box or a Discrete observation"
                    ),
                });
            }
            (
                space,
                dimensions,
                dimensions == 0 || smallest == 0,
                Some((largest, format!("has an entry of {largest} values"))),
            )
        }
    };
    if empty {
        return Err(Error::Parse {
            origin: format!("env {env}"),
            message: format!("the {role} space {space} is empty"),
        });
    }
    let too_large = |space: String, size: String, limit: u64, why: &'static str| {
        Err(Error::SpaceTooLarge {
            env: env.to_string(),
            role,
            space,
            size,
            limit,
            why,
        })
    };
    let (most_dimensions, why) = if action {
        (
            MAX_ACTION_DIMENSIONS,
            "each action dimension is a processing function",
        )
    } else {
        (
            MAX_OBSERVATION_FEATURES,
            "each feature is a judgment function",
        )
    };
    if dimensions > most_dimensions {
        return too_large(
            space,
            format!("has {dimensions} dimensions"),
            most_dimensions,
            why,
        );
    }
    if let Some((value, size)) = largest
        && value > MAX_DISCRETE_VALUES
    {
        return too_large(
            space,
            size,
            MAX_DISCRETE_VALUES,
            "a value is a node's parameter, an i32",
        );
    }
    Ok(())
}

/// An observation space as the caller describes it.
#[derive(Clone, Debug, PartialEq)]
pub enum ObservationSpace {
    /// A flat `Box`: each feature's name and range (an unbounded one measured by the caller,
    /// `measured[k]` true).
    Box {
        names: Vec<String>,
        low: Vec<f64>,
        high: Vec<f64>,
        measured: Vec<bool>,
    },
    /// `Discrete(n)`: one feature, its values `0..n`.
    Discrete { n: u64 },
}

/// An action space as the caller describes it.
#[derive(Clone, Debug, PartialEq)]
pub enum ActionSpace {
    Discrete { n: u64 },
    MultiDiscrete { nvec: Vec<u64> },
    Box { low: Vec<f64>, high: Vec<f64> },
}

impl ObservationSpace {
    /// The sizes the space declares.
    pub fn declared(&self) -> Declared {
        match self {
            ObservationSpace::Box { low, .. } => Declared::Box {
                dimensions: low.len() as u64,
            },
            ObservationSpace::Discrete { n } => Declared::Discrete { n: *n },
        }
    }
}

impl ActionSpace {
    /// The sizes the space declares.
    pub fn declared(&self) -> Declared {
        match self {
            ActionSpace::Discrete { n } => Declared::Discrete { n: *n },
            ActionSpace::MultiDiscrete { nvec } => Declared::MultiDiscrete {
                dimensions: nvec.len() as u64,
                smallest: nvec.iter().copied().min().unwrap_or(0),
                largest: nvec.iter().copied().max().unwrap_or(0),
            },
            ActionSpace::Box { low, .. } => Declared::Box {
                dimensions: low.len() as u64,
            },
        }
    }
}

impl Layout {
    /// The layout of an environment outside this crate, named `env`, with `thresholds` values
    /// per bounded feature and `action_grid` values per `Box` action dimension.
    pub fn external(
        env: &str,
        observation: ObservationSpace,
        action: ActionSpace,
        thresholds: u32,
        action_grid: u32,
    ) -> Result<Layout, Error> {
        let space = |message: String| Error::Parse {
            origin: format!("env {env}"),
            message,
        };
        // Each is a count of values made per feature or per action dimension.
        for (key, value) in [("thresholds", thresholds), ("action_grid", action_grid)] {
            if !(2..=MAX_GRID).contains(&value) {
                return Err(space(format!("{key} = {value}: expected 2 to {MAX_GRID}")));
            }
        }
        // Every size is checked before anything is made from it.
        check_declared(env, false, observation.declared())?;
        check_declared(env, true, action.declared())?;
        let features = match observation {
            ObservationSpace::Box {
                names,
                low,
                high,
                measured,
            } => {
                if low.is_empty()
                    || low.len() != high.len()
                    || low.len() != names.len()
                    || low.len() != measured.len()
                {
                    return Err(space(format!(
                        "an observation of {} features needs as many names, lows, highs and flags",
                        low.len()
                    )));
                }
                let mut out = Vec::new();
                for k in 0..low.len() {
                    let (lo, hi) = (low[k], high[k]);
                    if !(lo.is_finite() && hi.is_finite()) {
                        return Err(space(format!(
                            "observation feature {k} ({}) has the range [{lo}, {hi}]: measure an unbounded feature's range first",
                            names[k]
                        )));
                    }
                    out.push(Feature {
                        name: names[k].clone(),
                        low: lo,
                        high: if hi > lo { hi } else { lo + 1.0 },
                        levels: thresholds,
                        source: if measured[k] {
                            RangeSource::Rollouts
                        } else {
                            RangeSource::Space
                        },
                    });
                }
                out
            }
            ObservationSpace::Discrete { n } => {
                vec![Feature {
                    name: "observation".into(),
                    low: 0.0,
                    high: (n.max(2) - 1) as f64,
                    levels: u32::try_from(n.max(2)).unwrap_or(u32::MAX),
                    source: RangeSource::Discrete,
                }]
            }
        };
        let actions = match action {
            // No name per value: an unnamed value reads "action = a" (memory is O(1) in n).
            ActionSpace::Discrete { n } => Actions::Discrete {
                n,
                names: Vec::new(),
            },
            ActionSpace::MultiDiscrete { nvec } => Actions::MultiDiscrete { nvec },
            ActionSpace::Box { low, high } => {
                if low.len() != high.len() {
                    return Err(space("a Box action needs as many lows as highs".into()));
                }
                let mut grid = Vec::new();
                for (d, (&lo, &hi)) in low.iter().zip(&high).enumerate() {
                    if !(lo.is_finite() && hi.is_finite() && lo.abs() < 1e30 && hi.abs() < 1e30) {
                        return Err(Error::UnboundedAction {
                            env: env.to_string(),
                            dimension: d,
                        });
                    }
                    let last = f64::from(action_grid - 1);
                    grid.push(
                        (0..action_grid)
                            .map(|i| lo + (hi - lo) * (f64::from(i) / last))
                            .collect(),
                    );
                }
                Actions::Grid {
                    names: (0..low.len()).map(|d| format!("action[{d}]")).collect(),
                    grid,
                }
            }
        };
        let layout = Layout {
            env: env.to_string(),
            features,
            actions,
        };
        layout.validate()?;
        Ok(layout)
    }
}
