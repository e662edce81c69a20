//! The gnp test suite: one binary, one module per area (ripgrep's layout).

mod suite;
