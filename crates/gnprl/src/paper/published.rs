//! The paper's own numbers: Table 3 (Simulation I) and Table 4 (Simulation II), rows 0..=5
//! faulty sensors, columns SGNP and GNP-RL with 2, 3, 4 and 5 subnodes.

use crate::config::Subnodes;
use crate::scenario::Scenario;

/// The paper's Table 3 (Simulation I): rows 0..=5 faulty sensors, columns SGNP, 2..=5 subnodes.
pub(super) const PAPER_TABLE3: [[f64; 5]; 6] = [
    [0.224, 0.198, 0.188, 0.147, 0.111],
    [0.096, 0.143, 0.162, 0.136, 0.111],
    [0.060, 0.111, 0.147, 0.128, 0.109],
    [0.055, 0.086, 0.135, 0.129, 0.098],
    [0.033, 0.063, 0.084, 0.116, 0.071],
    [0.033, 0.058, 0.076, 0.112, 0.067],
];

/// The paper's Table 4 (Simulation II).
pub(super) const PAPER_TABLE4: [[f64; 5]; 6] = [
    [0.212, 0.210, 0.162, 0.137, 0.113],
    [0.131, 0.173, 0.165, 0.121, 0.103],
    [0.097, 0.160, 0.147, 0.125, 0.113],
    [0.099, 0.187, 0.150, 0.142, 0.114],
    [0.067, 0.135, 0.090, 0.126, 0.070],
    [0.064, 0.091, 0.098, 0.123, 0.060],
];

/// The published table of Simulation I or II.
pub(super) fn table(scenario: &Scenario) -> Option<&'static [[f64; 5]; 6]> {
    match scenario {
        Scenario::Sim1 => Some(&PAPER_TABLE3),
        Scenario::Sim2 => Some(&PAPER_TABLE4),
        Scenario::Custom { .. } => None,
    }
}

/// The published value of `row` for a configuration the paper ran.
pub(super) fn value(table: &[[f64; 5]; 6], row: usize, subnodes: Subnodes) -> Option<f64> {
    match subnodes {
        Subnodes::Fixed(m) => table.get(row)?.get(m.checked_sub(1)? as usize).copied(),
        Subnodes::Adaptive => None,
    }
}
