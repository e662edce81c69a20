//! The gnprl test suite: one binary, one module per area.

mod suite;
