//! [`Subnodes`]: which kind of program a configuration evolves — standard GNP (1 subnode per
//! node), GNP-RL with a fixed number of subnodes, or GNP-RL with the adaptive number of subnodes
//! (beyond the paper, [`crate::adaptive`]). The one form of this choice everywhere: the command
//! line, configuration files, plans, summaries and tables.
//!
//! Invariants: serialised one way — a number (`3`) or the string `"adaptive"` — and printed the
//! same way ([`Display`](fmt::Display)); [`FromStr`] and [`Deserialize`] read back exactly what
//! [`Display`](fmt::Display) and [`Serialize`] write.

use serde::de::{self, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::str::FromStr;

/// Subnodes per node of the programs a configuration evolves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Subnodes {
    /// `m` subnodes per node, all selectable; `Fixed(1)` is standard GNP (SGNP).
    Fixed(u32),
    /// Nodes carry [`Subnodes::ADAPTIVE_PER_NODE`] subnodes, of which
    /// `adaptive.base_subnodes` (2) are selectable until the trouble detector opens the rest
    /// ([`crate::adaptive`]).
    Adaptive,
}

impl Default for Subnodes {
    /// Two subnodes per node.
    fn default() -> Self {
        Subnodes::Fixed(2)
    }
}

impl Subnodes {
    /// The paper's configurations: SGNP and GNP-RL with 2, 3, 4 and 5 subnodes.
    pub const PAPER: [Subnodes; 5] = [
        Subnodes::Fixed(1),
        Subnodes::Fixed(2),
        Subnodes::Fixed(3),
        Subnodes::Fixed(4),
        Subnodes::Fixed(5),
    ];

    /// Subnodes per node of an adaptive program (the paper's best with five faults).
    pub const ADAPTIVE_PER_NODE: u32 = 4;

    /// Most subnodes per node a program may have.
    pub const MAX: u32 = 64;

    /// The paper's five and the adaptive one.
    pub fn paper_and_adaptive() -> Vec<Subnodes> {
        Subnodes::PAPER
            .iter()
            .copied()
            .chain([Subnodes::Adaptive])
            .collect()
    }

    /// How many subnodes each node of such a program carries.
    pub fn per_node(self) -> u32 {
        match self {
            Subnodes::Fixed(m) => m,
            Subnodes::Adaptive => Subnodes::ADAPTIVE_PER_NODE,
        }
    }

    pub fn is_adaptive(self) -> bool {
        self == Subnodes::Adaptive
    }

    /// The column name of the paper's tables: `GNP`, `GNP-RL 3sub`, `GNP-RL adaptive`.
    pub fn column_name(self) -> String {
        match self {
            Subnodes::Fixed(1) => "GNP".to_string(),
            Subnodes::Fixed(m) => format!("GNP-RL {m}sub"),
            Subnodes::Adaptive => "GNP-RL adaptive".to_string(),
        }
    }

    /// `"1 subnode"`, `"3 subnodes"`, `"adaptive subnodes"`: for sentences.
    pub fn phrase(self) -> String {
        match self {
            Subnodes::Fixed(1) => "1 subnode".to_string(),
            Subnodes::Fixed(m) => format!("{m} subnodes"),
            Subnodes::Adaptive => "adaptive subnodes".to_string(),
        }
    }
}

/// `3` or `adaptive`.
impl fmt::Display for Subnodes {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Subnodes::Fixed(m) => write!(f, "{m}"),
            Subnodes::Adaptive => f.write_str("adaptive"),
        }
    }
}

/// Why a text or value is not a [`Subnodes`].
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0} is not a number of subnodes (1..=64) or \"adaptive\"")]
pub struct SubnodesError(pub String);

impl FromStr for Subnodes {
    type Err = SubnodesError;

    /// A number of subnodes (1, 2, ...) or `adaptive`.
    fn from_str(text: &str) -> Result<Subnodes, SubnodesError> {
        match text.trim() {
            "adaptive" => Ok(Subnodes::Adaptive),
            t => match t.parse::<u32>() {
                Ok(m) if (1..=Subnodes::MAX).contains(&m) => Ok(Subnodes::Fixed(m)),
                _ => Err(SubnodesError(format!("{t:?}"))),
            },
        }
    }
}

impl Subnodes {
    /// From a whole number, as files hold a fixed number.
    pub fn from_count(count: i128) -> Result<Subnodes, SubnodesError> {
        match u32::try_from(count) {
            Ok(m) if (1..=Subnodes::MAX).contains(&m) => Ok(Subnodes::Fixed(m)),
            _ => Err(SubnodesError(count.to_string())),
        }
    }
}

/// A number, or the string `"adaptive"`.
impl Serialize for Subnodes {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            Subnodes::Fixed(m) => serializer.serialize_u32(*m),
            Subnodes::Adaptive => serializer.serialize_str("adaptive"),
        }
    }
}

impl<'de> Deserialize<'de> for Subnodes {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Subnodes, D::Error> {
        struct SubnodesVisitor;
        impl Visitor<'_> for SubnodesVisitor {
            type Value = Subnodes;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number of subnodes (1..=64) or \"adaptive\"")
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Subnodes, E> {
                Subnodes::from_count(i128::from(v)).map_err(E::custom)
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Subnodes, E> {
                Subnodes::from_count(i128::from(v)).map_err(E::custom)
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Subnodes, E> {
                v.parse().map_err(E::custom)
            }
        }
        deserializer.deserialize_any(SubnodesVisitor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_form_reads_back() {
        for s in Subnodes::paper_and_adaptive() {
            assert_eq!(s.to_string().parse::<Subnodes>(), Ok(s));
            let json = serde_json::to_string(&s).unwrap();
            assert_eq!(serde_json::from_str::<Subnodes>(&json).unwrap(), s);
        }
        assert_eq!(
            serde_json::to_string(&Subnodes::Adaptive).unwrap(),
            "\"adaptive\""
        );
        assert_eq!(serde_json::to_string(&Subnodes::Fixed(3)).unwrap(), "3");
    }

    #[test]
    fn bad_values_are_refused() {
        for bad in ["0", "two", "65", "-1", ""] {
            assert!(bad.parse::<Subnodes>().is_err(), "{bad}");
        }
        assert!(serde_json::from_str::<Subnodes>("0").is_err());
        assert!(serde_json::from_str::<Subnodes>("\"many\"").is_err());
        assert_eq!(Subnodes::Fixed(1).phrase(), "1 subnode");
        assert_eq!(Subnodes::Fixed(4).phrase(), "4 subnodes");
    }
}
