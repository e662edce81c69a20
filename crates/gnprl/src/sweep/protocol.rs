//! The wall task's tests in a sweep: the spec's keys `tests`, `fault_orders` and `[[custom]]`
//! ([`WallTests`]), resolved into the plan's [`Test`]s, and how `plan.json` stores one.
//!
//! Invariants: a test's name is its columns' prefix and unique in a plan (`sim1`, `sim2` in the
//! paper's order; `sim1_<order>` in another; a custom test's own name, which may not look like a
//! built-in one); every test of a plan read from a file was checked as it was read.

use crate::faults::{FaultOrder, FaultSchedule};
use crate::scenario::{Scenario, TestMode, TestOptions};
use gnprl_sweep::Invalid;
use serde::{Deserialize, Serialize};

/// The wall task's keys of a sweep spec.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallTests {
    /// Which tests each trained program gets: `sim1`, `sim2`. Default both.
    #[serde(default = "default_tests")]
    pub tests: Vec<String>,
    /// The orders in which `tests` fail their sensors (`paper`, `mirror`, `matched`, `usage`):
    /// every test runs in each. Default `["paper"]`.
    #[serde(
        default = "default_fault_orders",
        skip_serializing_if = "is_paper_only"
    )]
    pub fault_orders: Vec<String>,
    /// Custom fault schedules, tested after `tests`.
    #[serde(default)]
    pub custom: Vec<CustomTest>,
}

impl Default for WallTests {
    fn default() -> Self {
        WallTests {
            tests: default_tests(),
            fault_orders: default_fault_orders(),
            custom: Vec::new(),
        }
    }
}

fn default_fault_orders() -> Vec<String> {
    vec!["paper".into()]
}
fn is_paper_only(orders: &[String]) -> bool {
    orders == ["paper"]
}
fn default_tests() -> Vec<String> {
    vec!["sim1".into(), "sim2".into()]
}

/// A custom fault schedule test (`[[custom]]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CustomTest {
    /// Column prefix in the summaries: letters, digits and `_`.
    pub name: String,
    /// The schedule, as `gnprl test --faults`: `"1000:2,2000:5+6"`.
    pub faults: String,
    /// Episode length. Default: the last failure + 1000 steps.
    #[serde(default)]
    pub steps: Option<u32>,
}

/// One test of the plan: a scenario, the fault order Simulation I and II run in, and the name
/// its columns carry (`sim1`, `sim2`, `sim1_matched`, or a custom test's name).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "TestFile", into = "TestFile")]
pub struct Test {
    pub name: String,
    pub scenario: Scenario,
    pub order: FaultOrder,
}

/// A [`Test`] as `plan.json` holds it: `{"kind": "sim1"}` (the paper's order),
/// `{"kind": "sim1", "order": "matched"}` or
/// `{"kind": "custom", "name": ..., "faults": ..., "steps": ...}`.
#[derive(Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
enum TestFile {
    Sim1 {
        #[serde(default, skip_serializing_if = "FaultOrder::is_paper")]
        order: FaultOrder,
    },
    Sim2 {
        #[serde(default, skip_serializing_if = "FaultOrder::is_paper")]
        order: FaultOrder,
    },
    Custom {
        name: String,
        faults: String,
        steps: u32,
    },
}

impl TryFrom<TestFile> for Test {
    type Error = Invalid;

    fn try_from(file: TestFile) -> Result<Test, Invalid> {
        Ok(match file {
            TestFile::Sim1 { order } => Test::builtin(Scenario::Sim1, order),
            TestFile::Sim2 { order } => Test::builtin(Scenario::Sim2, order),
            TestFile::Custom {
                name,
                faults,
                steps,
            } => {
                let faults: FaultSchedule = faults
                    .parse()
                    .map_err(|e| format!("custom test {name}: {e}"))?;
                let scenario = Scenario::custom(faults, Some(steps))
                    .map_err(|e| format!("custom test {name}: {e}"))?;
                Test {
                    name,
                    scenario,
                    order: FaultOrder::Paper,
                }
            }
        })
    }
}

impl From<Test> for TestFile {
    fn from(test: Test) -> TestFile {
        match test.scenario {
            Scenario::Sim1 => TestFile::Sim1 { order: test.order },
            Scenario::Sim2 => TestFile::Sim2 { order: test.order },
            Scenario::Custom { faults, steps } => TestFile::Custom {
                name: test.name,
                faults: faults.to_string(),
                steps,
            },
        }
    }
}

impl Test {
    /// Simulation I or II in `order`, named `sim1` (the paper's order) or `sim1_<order>`.
    pub fn builtin(scenario: Scenario, order: FaultOrder) -> Test {
        let name = if order.is_paper() {
            scenario.name().to_string()
        } else {
            format!("{}_{order}", scenario.name())
        };
        Test {
            name,
            scenario,
            order,
        }
    }

    /// How the test runs its scenario (Sarsa on, as the paper's tests).
    pub fn options(&self) -> TestOptions {
        TestOptions {
            order: self.order,
            mode: TestMode::Learning,
        }
    }
}

impl WallTests {
    /// The keys as a spec's task section, in the order they are declared here (what `sweep.toml`
    /// shows).
    pub fn section(&self) -> gnprl_sweep::Section {
        fn value<T: Serialize>(v: &T) -> toml::Value {
            toml::Value::try_from(v).expect("a test key serialises")
        }
        let mut keys = vec![("tests".to_string(), value(&self.tests))];
        if !is_paper_only(&self.fault_orders) {
            keys.push(("fault_orders".to_string(), value(&self.fault_orders)));
        }
        keys.push(("custom".to_string(), value(&self.custom)));
        gnprl_sweep::Section(keys)
    }

    /// The tests: each of `tests` in each of `fault_orders` (the paper's order first, as
    /// listed), then the custom ones. An error names the spec's key.
    pub fn resolve(&self) -> Result<Vec<Test>, Invalid> {
        let mut scenarios: Vec<Scenario> = Vec::new();
        for name in &self.tests {
            let scenario: Scenario = name.parse().map_err(|_| {
                format!(
                    "tests: {name:?} is not a test; expected \"sim1\" or \"sim2\" (custom schedules go in [[custom]])"
                )
            })?;
            if scenarios.contains(&scenario) {
                return Err(format!("tests lists {name:?} twice").into());
            }
            scenarios.push(scenario);
        }
        let mut orders: Vec<FaultOrder> = Vec::new();
        for name in &self.fault_orders {
            let order: FaultOrder = name.parse().map_err(|e| format!("fault_orders: {e}"))?;
            if orders.contains(&order) {
                return Err(format!("fault_orders lists {name:?} twice").into());
            }
            orders.push(order);
        }
        let mut tests: Vec<Test> = Vec::new();
        for &order in &orders {
            for scenario in &scenarios {
                tests.push(Test::builtin(scenario.clone(), order));
            }
        }
        for (i, c) in self.custom.iter().enumerate() {
            tests.push(custom_test(i, c, &self.custom[..i])?);
        }
        Ok(tests)
    }
}

/// The `i`th `[[custom]]` test, checked against the ones before it.
fn custom_test(i: usize, c: &CustomTest, before: &[CustomTest]) -> Result<Test, Invalid> {
    let name = &c.name;
    if name.is_empty()
        || !name
            .chars()
            .all(|ch| ch.is_ascii_alphanumeric() || ch == '_')
    {
        return Err(format!("custom[{i}].name = {name:?}: expected letters, digits and _").into());
    }
    if ["train", "sim1", "sim2"].contains(&name.as_str())
        || name.starts_with("sim1_")
        || name.starts_with("sim2_")
    {
        return Err(format!(
            "custom[{i}].name = {name:?}: reserved for the built-in columns; choose another name"
        )
        .into());
    }
    if before.iter().any(|o| &o.name == name) {
        return Err(format!("custom[{i}].name = {name:?}: used twice").into());
    }
    let faults: FaultSchedule = c
        .faults
        .parse()
        .map_err(|e| format!("custom[{i}].faults: {e}"))?;
    let scenario = Scenario::custom(faults, c.steps).map_err(|e| match c.steps {
        Some(_) => format!("custom[{i}].steps: {e}"),
        None => format!("custom[{i}].faults: {e}"),
    })?;
    Ok(Test {
        name: name.clone(),
        scenario,
        order: FaultOrder::Paper,
    })
}
