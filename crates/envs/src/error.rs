//! [`EnvError`], the one error type of the crate.
//!
//! Every variant names the environment it came from (or the id asked for), so a message read on
//! its own says where it arose. Nothing in the crate panics on a caller's input: an action the
//! action space does not hold, a state of the wrong length, a step before the first reset and an
//! unknown id are all an `EnvError`.

/// What went wrong in [`make`](crate::make), a `step` or a `set_state`.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EnvError {
    /// [`make`](crate::make) was asked for an id that is not one of [`IDS`](crate::IDS).
    #[error("unknown environment id {id:?}; the known ids are {}", known.join(", "))]
    UnknownId {
        /// The id asked for.
        id: String,
        /// The ids there are ([`IDS`](crate::IDS)).
        known: &'static [&'static str],
    },
    /// A discrete action at or past the number of actions.
    #[error("{id}: action {action} is outside the action space Discrete({n}) (0 to {})", n - 1)]
    ActionOutOfRange {
        /// The environment's id.
        id: &'static str,
        /// The action given.
        action: u64,
        /// The number of actions.
        n: u64,
    },
    /// A discrete action for a continuous action space, or the other way round.
    #[error("{id}: a {given} action, but the action space is {expected}")]
    ActionKind {
        /// The environment's id.
        id: &'static str,
        /// "discrete" or "continuous": what the action space takes.
        expected: &'static str,
        /// "discrete" or "continuous": what was given.
        given: &'static str,
    },
    /// A continuous action with a number of values other than the action space's dimension.
    #[error("{id}: a continuous action of {given} values, but the action space has {expected}")]
    ActionLength {
        /// The environment's id.
        id: &'static str,
        /// The action space's dimension.
        expected: usize,
        /// The number of values given.
        given: usize,
    },
    /// A continuous action that is NaN. Gymnasium would carry the NaN into the state for good;
    /// here it is refused instead (the one place this crate is stricter than Gymnasium).
    #[error("{id}: the action is NaN")]
    NanAction {
        /// The environment's id.
        id: &'static str,
    },
    /// `step` before the first `reset`, which Gymnasium's `OrderEnforcing` wrapper refuses too
    /// (`ResetNeeded`).
    #[error("{id}: step before reset (call reset first, as Gymnasium's OrderEnforcing demands)")]
    ResetNeeded {
        /// The environment's id.
        id: &'static str,
    },
    /// `set_state` with a number of values other than the state's.
    #[error("{id}: a state of {given} values, but the state has {expected}")]
    StateLength {
        /// The environment's id.
        id: &'static str,
        /// The state's length.
        expected: usize,
        /// The number of values given.
        given: usize,
    },
}
