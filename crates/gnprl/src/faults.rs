//! Sensor faults: [`FaultSchedule`], when which sensors fail during an episode, and the orders in
//! which Simulation I and II fail them ([`FaultOrder`]).
//!
//! Invariants: failures accumulate (a sensor never recovers within an episode); a schedule's
//! entries are sorted by step with equal steps merged; its text form (`1000:2,2000:5+6`) reads
//! back to the same schedule.

use khepera::SensorSet;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::str::FromStr;

/// When sensors fail: entry `(s, set)` makes the sensors of `set` faulty from 0-based step `s` on
/// (the paper's step `s + 1`). Failures accumulate; a sensor never recovers within an episode.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FaultSchedule {
    entries: Vec<(u32, SensorSet)>,
}

/// The order in which the paper's sensors fail (§3.5).
pub const PAPER_FAULT_ORDER: [usize; 5] = [2, 5, 6, 4, 7];

/// Each sensor's mirror image across the robot's long axis: 0↔5, 1↔4, 2↔3, 6↔7.
pub const MIRROR: [usize; 8] = [5, 4, 3, 2, 1, 0, 7, 6];

/// The order in which Simulation I and II fail five sensors (docs/MODEL.md, "Tests").
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum FaultOrder {
    /// The paper's: 2, 5, 6, 4, 7 — the right side and the front-left sensor.
    #[default]
    Paper,
    /// Each of the paper's sensors replaced by its mirror image: 3, 0, 7, 1, 6.
    Mirror,
    /// The program's own wall side, measured in a fault-free episode, decides: `paper` for a
    /// right-hand follower, `mirror` for a left-hand one, so that every program loses the
    /// sensors of the side it follows.
    Matched,
    /// The five sensors the program's judgments read most in a fault-free episode, most-read
    /// first.
    Usage,
}

impl FaultOrder {
    pub const ALL: [FaultOrder; 4] = [
        FaultOrder::Paper,
        FaultOrder::Mirror,
        FaultOrder::Matched,
        FaultOrder::Usage,
    ];

    pub fn is_paper(&self) -> bool {
        *self == FaultOrder::Paper
    }

    pub fn name(self) -> &'static str {
        match self {
            FaultOrder::Paper => "paper",
            FaultOrder::Mirror => "mirror",
            FaultOrder::Matched => "matched",
            FaultOrder::Usage => "usage",
        }
    }

    /// The sensors of an order that does not depend on the program.
    pub fn fixed(self) -> Option<[usize; 5]> {
        match self {
            FaultOrder::Paper => Some(PAPER_FAULT_ORDER),
            FaultOrder::Mirror => Some(PAPER_FAULT_ORDER.map(|s| MIRROR[s])),
            FaultOrder::Matched | FaultOrder::Usage => None,
        }
    }
}

impl fmt::Display for FaultOrder {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Why a text is not a fault order or a fault schedule; the message quotes the text at fault.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum FaultsError {
    #[error("{0:?} is not a fault order; expected paper, mirror, matched or usage")]
    Order(String),
    #[error("fault entry {entry:?}: expected STEP:SENSORS, e.g. \"1000:2\" or \"500:2+5\"")]
    Entry { entry: String },
    #[error("fault entry {entry:?}: step {step:?} is not a whole number")]
    Step { entry: String, step: String },
    #[error("fault entry {entry:?}: sensor {sensor:?} is not a number")]
    SensorText { entry: String, sensor: String },
    #[error("fault entry {entry:?}: {source}")]
    Sensor {
        entry: String,
        source: khepera::SensorIndexError,
    },
}

impl FromStr for FaultOrder {
    type Err = FaultsError;

    fn from_str(text: &str) -> Result<FaultOrder, FaultsError> {
        FaultOrder::ALL
            .into_iter()
            .find(|o| o.name() == text.trim())
            .ok_or_else(|| FaultsError::Order(text.to_string()))
    }
}

impl FaultSchedule {
    pub fn none() -> Self {
        FaultSchedule::default()
    }

    /// Entries in any order; equal steps merge.
    pub fn new(mut entries: Vec<(u32, SensorSet)>) -> Self {
        entries.sort_by_key(|&(s, _)| s);
        let mut merged: Vec<(u32, SensorSet)> = Vec::with_capacity(entries.len());
        for (s, set) in entries {
            match merged.last_mut() {
                Some((last, acc)) if *last == s => *acc = acc.union(set),
                _ => merged.push((s, set)),
            }
        }
        FaultSchedule { entries: merged }
    }

    /// Simulation I: sensors 2, 5, 6, 4, 7 fail one more every `segment` steps (paper: 1000).
    pub fn simulation_one(segment: u32) -> Self {
        FaultSchedule::simulation_one_in(&PAPER_FAULT_ORDER, segment)
    }

    /// Simulation I in another order: `order[i]` fails after `segment × (i + 1)` steps.
    pub fn simulation_one_in(order: &[usize; 5], segment: u32) -> Self {
        FaultSchedule::new(
            order
                .iter()
                .enumerate()
                .map(|(i, &s)| (segment * (i as u32 + 1), SensorSet::from_bits(1 << s)))
                .collect(),
        )
    }

    /// Simulation II: the first `k` sensors of the paper's order fail together at step `at`
    /// (paper: 500, i.e. from the 501st step).
    pub fn simulation_two(k: usize, at: u32) -> Self {
        FaultSchedule::simulation_two_in(&PAPER_FAULT_ORDER, k, at)
    }

    /// Simulation II in another order: its first `k` sensors fail together at step `at`.
    pub fn simulation_two_in(order: &[usize; 5], k: usize, at: u32) -> Self {
        let set = order[..k.min(order.len())]
            .iter()
            .fold(SensorSet::empty(), |acc, &s| {
                acc.union(SensorSet::from_bits(1 << s))
            });
        FaultSchedule::new(vec![(at, set)])
    }

    /// The faulty sensors during 0-based step `step`.
    pub fn faults_at(&self, step: u32) -> SensorSet {
        self.entries
            .iter()
            .take_while(|&&(s, _)| s <= step)
            .fold(SensorSet::empty(), |acc, &(_, set)| acc.union(set))
    }

    /// The entries: (first faulty step, sensors added).
    pub fn entries(&self) -> &[(u32, SensorSet)] {
        &self.entries
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The 0-based step of the last failure, if any.
    pub fn last_step(&self) -> Option<u32> {
        self.entries.last().map(|&(s, _)| s)
    }
}

/// Parses `"1000:2,2000:5"` or `"500:2+5+6"`: after `STEP` steps, the listed sensors fail too.
impl FromStr for FaultSchedule {
    type Err = FaultsError;

    fn from_str(text: &str) -> Result<Self, FaultsError> {
        let text = text.trim();
        if text.is_empty() || text == "none" {
            return Ok(FaultSchedule::none());
        }
        let mut entries = Vec::new();
        for entry in text.split(',') {
            let (step, sensors) = entry.split_once(':').ok_or_else(|| FaultsError::Entry {
                entry: entry.to_string(),
            })?;
            let step: u32 = step.trim().parse().map_err(|_| FaultsError::Step {
                entry: entry.to_string(),
                step: step.to_string(),
            })?;
            let mut set = SensorSet::empty();
            for s in sensors.split('+') {
                let s = s.trim();
                let index: usize = s.parse().map_err(|_| FaultsError::SensorText {
                    entry: entry.to_string(),
                    sensor: s.to_string(),
                })?;
                set = set.with(index).map_err(|source| FaultsError::Sensor {
                    entry: entry.to_string(),
                    source,
                })?;
            }
            entries.push((step, set));
        }
        Ok(FaultSchedule::new(entries))
    }
}

impl fmt::Display for FaultSchedule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.entries.is_empty() {
            return f.write_str("none");
        }
        for (i, (step, set)) in self.entries.iter().enumerate() {
            if i > 0 {
                f.write_str(",")?;
            }
            write!(f, "{step}:")?;
            for (k, s) in set.iter().enumerate() {
                if k > 0 {
                    f.write_str("+")?;
                }
                write!(f, "{s}")?;
            }
        }
        Ok(())
    }
}

/// Written as its text form (`"1000:2,2000:5+6"`), the form `--faults` and sweep specs take.
impl Serialize for FaultSchedule {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for FaultSchedule {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<FaultSchedule, D::Error> {
        let text = String::deserialize(deserializer)?;
        text.parse().map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use khepera::SENSOR_MOUNTS;

    /// The mirror map is an involution and maps the sensor table onto itself by reflection
    /// across the long axis (y → −y, direction → −direction).
    #[test]
    fn the_mirror_map_reflects_the_sensor_table_and_undoes_itself() {
        for (s, &m) in MIRROR.iter().enumerate() {
            assert_eq!(MIRROR[m], s, "involution");
            let (a, b) = (SENSOR_MOUNTS[s], SENSOR_MOUNTS[m]);
            assert_eq!(a.position[0], b.position[0], "sensor {s}");
            assert_eq!(a.position[1], -b.position[1], "sensor {s}");
            let reflected = (-a.direction_deg).rem_euclid(360.0);
            assert_eq!(reflected, b.direction_deg.rem_euclid(360.0), "sensor {s}");
        }
        assert_eq!(FaultOrder::Mirror.fixed(), Some([3, 0, 7, 1, 6]));
        assert_eq!(FaultOrder::Paper.fixed(), Some([2, 5, 6, 4, 7]));
        for order in FaultOrder::ALL {
            assert_eq!(order.name().parse::<FaultOrder>(), Ok(order));
        }
        assert!("left".parse::<FaultOrder>().is_err());
    }
}
