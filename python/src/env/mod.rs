//! The environment's simulator: [`Simulator`], one robot, and [`VecSimulator`], many robots in
//! one arena stepped in one call. The Python classes `gnprl.KheperaWallEnv` and
//! `gnprl.KheperaWallVectorEnv` wrap them.
//!
//! A step is the wall-following task's end of step (`gnprl::WallTask`, docs/MODEL.md, "The
//! task") with the wheel speeds given from outside instead of by a program's processing nodes:
//! the speeds are set, the robot moves one control period (`khepera::World::step`), and the
//! reward is Eq. 1 for the speeds used with `C` from the true readings
//! (`gnprl::reward`, the task's default `task.reward_from_true_sensors`). Then the fault
//! schedule gives the sensors that are faulty during the next step, and the observation is what
//! a program would judge in it: the readings with the faulty sensors at 0. So the fault `s:k` of
//! a schedule makes sensor `k` read 0 in the observation returned by the `s`-th step (the one the
//! controller acts on in step `s + 1`, the paper's numbering), exactly when `gnprl test` starts
//! hiding it from a program.
//!
//! Episodes end by truncation after `max_steps` steps (there is no terminal state). The noise of
//! an episode is fixed by the seed `reset` takes, which is the `khepera::World`'s noise seed.
//!
//! Here: the settings both take, checked ([`Settings`]), fault schedules from Python's strings,
//! actions and observations; the one-robot simulator is in `single`, the vector one in `vector`.

mod single;
mod vector;

pub use single::Simulator;
pub use vector::VecSimulator;

use crate::errors::bad;
use gnprl::{FaultOrder, FaultSchedule};
use khepera::{Arena, MAX_WHEEL_SPEED, SENSOR_COUNT, SensorSet, SimConfig};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;

/// The settings both simulators take, checked: the arena, the simulator's configuration, the
/// fault schedule and the episode length.
struct Settings {
    arena: Arena,
    sim: SimConfig,
    schedule: FaultSchedule,
    max_steps: u32,
}

impl Settings {
    fn new(arena: &str, faults: Option<&str>, noise: bool, max_steps: i64) -> PyResult<Settings> {
        let max_steps = u32::try_from(max_steps)
            .ok()
            .filter(|&n| n >= 1)
            .ok_or_else(|| bad("max_steps", format!("{max_steps}: expected 1..=4294967295")))?;
        let arena = gnprl::load_arena(arena).map_err(|e| bad("arena", e))?;
        let schedule = match faults {
            None => FaultSchedule::none(),
            Some(text) => schedule_for(text, max_steps)?,
        };
        let sim = SimConfig {
            sensor_noise: noise,
            ..SimConfig::default()
        };
        Ok(Settings {
            arena,
            sim,
            schedule,
            max_steps,
        })
    }
}

/// The schedule `text` names for an episode of `max_steps` steps: the command line's syntax
/// (`"1000:2,2000:5+6"`, `"none"`), or a fault order that does not depend on a program
/// (`"paper"`, `"mirror"`): Simulation I's schedule in that order, with `max_steps / 6` steps per
/// segment, so that the episode has six segments with 0 to 5 faulty sensors (`max_steps = 6000`
/// is Simulation I itself). A failure at or after the episode's end is refused: it would never
/// show.
/// Errors are Python's `ValueError`, naming the argument `faults`.
fn schedule_for(text: &str, max_steps: u32) -> PyResult<FaultSchedule> {
    let trimmed = text.trim();
    let schedule = match trimmed.parse::<FaultOrder>() {
        Ok(order) => {
            let sensors = order.fixed().ok_or_else(|| {
                bad("faults", format!(
                    "{trimmed:?} is a fault order chosen from a program's own fault-free episode, so an environment cannot use it; give \"paper\", \"mirror\" or a schedule such as \"1000:2,2000:5+6\""
                ))
            })?;
            FaultSchedule::simulation_one_in(&sensors, (max_steps / 6).max(1))
        }
        Err(_) => trimmed.parse::<FaultSchedule>().map_err(|e| {
            bad("faults", format!(
                "{text:?}: {e} (a schedule is STEP:SENSORS[+SENSORS],... such as \"1000:2,2000:5+6\", or a fault order: \"paper\", \"mirror\")"
            ))
        })?,
    };
    if let Some(&(step, sensors)) = schedule.entries().iter().find(|&&(s, _)| s >= max_steps) {
        return Err(bad(
            "faults",
            format!(
                "{text:?}: the failure {step}:{} is outside the episode of max_steps = {max_steps} steps (a failure after s steps needs max_steps above s)",
                plus(sensors)
            ),
        ));
    }
    Ok(schedule)
}

/// Sensors as `2+5`.
fn plus(sensors: SensorSet) -> String {
    sensors
        .iter()
        .map(|s| s.to_string())
        .collect::<Vec<_>>()
        .join("+")
}

/// The schedule that `faults` gives for an episode of `max_steps` steps, in the command line's
/// syntax (`"none"` for none): what the environment will do, for `repr` and the docs.
#[pyfunction]
#[pyo3(signature = (faults, max_steps))]
pub fn parse_faults(faults: &str, max_steps: i64) -> PyResult<String> {
    Ok(Settings::new("default", Some(faults), false, max_steps)?
        .schedule
        .to_string())
}

/// Two wheel speeds from any pair of whole numbers in `-10..=10`: a NumPy int64 array (the fast
/// path), or any sequence of two integers.
fn wheel_speeds(action: &Bound<'_, PyAny>) -> PyResult<(i32, i32)> {
    let pair: [i64; 2] = if let Ok(array) = action.cast::<PyArray1<i64>>() {
        let view = array.readonly();
        match view.as_slice() {
            Ok(&[left, right]) => [left, right],
            _ => return Err(bad_action(action)),
        }
    } else {
        let items: Vec<Bound<'_, PyAny>> = action.extract().map_err(|_| bad_action(action))?;
        match items.as_slice() {
            [left, right] => [
                left.extract().map_err(|_| bad_action(action))?,
                right.extract().map_err(|_| bad_action(action))?,
            ],
            _ => return Err(bad_action(action)),
        }
    };
    let max = i64::from(MAX_WHEEL_SPEED);
    if pair.iter().any(|v| !(-max..=max).contains(v)) {
        return Err(bad_action(action));
    }
    Ok((pair[0] as i32, pair[1] as i32))
}

fn bad_action(action: &Bound<'_, PyAny>) -> PyErr {
    let shown = action
        .repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "?".into());
    bad(
        "action",
        format!(
            "{shown}: expected two whole wheel speeds (left, right), each in -{MAX_WHEEL_SPEED}..={MAX_WHEEL_SPEED}"
        ),
    )
}

/// The observed readings: the true ones with the faulty sensors at 0, as `f32`.
fn observed(readings: &[u16; SENSOR_COUNT], faults: SensorSet) -> [f32; SENSOR_COUNT] {
    std::array::from_fn(|i| {
        if faults.contains(i) {
            0.0
        } else {
            f32::from(readings[i])
        }
    })
}

fn as_f32(readings: &[u16; SENSOR_COUNT]) -> [f32; SENSOR_COUNT] {
    readings.map(f32::from)
}
