//! [`Space`], what an environment observes and accepts, and [`Action`], one action given to a
//! step.
//!
//! Gymnasium's classic-control spaces are `Discrete(n)` and float32 `Box`es. A `Box`'s bounds
//! here are Gymnasium's float32 bounds widened to f64, exactly (CartPole's 4.8 is
//! 4.800000190734863, float32's nearest), with ±∞ where Gymnasium has `np.inf`.

/// An observation or action space, as Gymnasium declares it.
#[derive(Clone, Debug, PartialEq)]
pub enum Space {
    /// A float32 box: one `[low, high]` interval per dimension (`gymnasium.spaces.Box`).
    Box {
        /// The lower bound of each dimension (may be `-∞`).
        low: Vec<f64>,
        /// The upper bound of each dimension (may be `+∞`).
        high: Vec<f64>,
    },
    /// The integers `0..n` (`gymnasium.spaces.Discrete(n)`, start 0).
    Discrete {
        /// The number of values.
        n: u64,
    },
}

impl Space {
    /// The number of values an element has: a box's dimension, or 1 for a discrete space.
    pub fn dim(&self) -> usize {
        match self {
            Space::Box { low, .. } => low.len(),
            Space::Discrete { .. } => 1,
        }
    }

    /// Whether this is a discrete space.
    pub fn is_discrete(&self) -> bool {
        matches!(self, Space::Discrete { .. })
    }
}

/// One action, as `step` takes it.
///
/// A continuous action's values are rounded to float32 before the environment sees them, as
/// `np.asarray(action, dtype=np.float32)` would: Gymnasium's continuous action spaces are
/// float32 boxes, and a float64 array is not even a member of one (`Box.contains` refuses it),
/// so the float32 array is the action Gymnasium's arithmetic is mirrored for. Values outside the
/// bounds are clipped by the environment, as Gymnasium's are; a NaN is refused
/// ([`EnvError::NanAction`](crate::EnvError::NanAction)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Action<'a> {
    /// An action of a discrete space: `0..n`.
    Discrete(u64),
    /// An action of a box: one value per dimension.
    Continuous(&'a [f64]),
}

impl Action<'_> {
    /// "discrete" or "continuous", for error messages.
    pub(crate) fn kind(&self) -> &'static str {
        match self {
            Action::Discrete(_) => "discrete",
            Action::Continuous(_) => "continuous",
        }
    }
}
