//! Directions: the compass [`Heading`] an agent faces and the [`Relative`] direction of a cell as
//! an agent sees it, with the turns between them. Both the world ([`crate::grid`]) and the layouts
//! that start it ([`crate::layout`]) use them; they depend on neither.
//!
//! Invariants: [`Heading::ALL`] runs clockwise from north, so that `right`, `left` and `back` are
//! steps of 1, 3 and 2 along it; north is row `y − 1`. The discriminant of a [`Relative`] is the
//! branch a judgment takes, and [`Relative::SIDES`] lists the four sides in that order.

use serde::{Deserialize, Serialize};

/// A compass heading; north is row `y − 1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Heading {
    North,
    East,
    South,
    West,
}

impl Heading {
    /// Clockwise from north.
    pub const ALL: [Heading; 4] = [Heading::North, Heading::East, Heading::South, Heading::West];

    /// The unit offset `(dx, dy)` of one cell ahead.
    pub fn offset(self) -> (i32, i32) {
        match self {
            Heading::North => (0, -1),
            Heading::East => (1, 0),
            Heading::South => (0, 1),
            Heading::West => (-1, 0),
        }
    }

    /// 90° clockwise.
    pub fn right(self) -> Heading {
        Heading::ALL[(self as usize + 1) % 4]
    }

    /// 90° counter-clockwise.
    pub fn left(self) -> Heading {
        Heading::ALL[(self as usize + 3) % 4]
    }

    pub fn back(self) -> Heading {
        Heading::ALL[(self as usize + 2) % 4]
    }

    /// The compass heading of `relative` seen from this heading (`Nothing` stays this heading).
    pub fn turn(self, relative: Relative) -> Heading {
        match relative {
            Relative::Forward | Relative::Nothing => self,
            Relative::Backward => self.back(),
            Relative::Left => self.left(),
            Relative::Right => self.right(),
        }
    }
}

/// A direction relative to an agent's heading. The discriminant is the judgment's branch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Relative {
    Forward = 0,
    Backward = 1,
    Left = 2,
    Right = 3,
    /// No such object (e.g. no tile left).
    Nothing = 4,
}

impl Relative {
    /// The four directions a cell can lie in, in branch order.
    pub const SIDES: [Relative; 4] = [
        Relative::Forward,
        Relative::Backward,
        Relative::Left,
        Relative::Right,
    ];
}
