//! [`Simulator`]: one robot in one arena, the state of `gnprl.KheperaWallEnv`.
//!
//! Invariants: `step` before `reset` is an error, not a panic; the observation a step returns
//! hides the sensors faulty during the next step (the module `super`'s account of a step).

use super::{Settings, as_f32, observed, plus, wheel_speeds};
use crate::errors::bad;
use gnprl::FaultSchedule;
use khepera::{Arena, SENSOR_COUNT, SensorSet, SimConfig, World};
use numpy::{IntoPyArray, PyArray1, PyArray3};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use pyo3::{IntoPyObjectExt, intern};
use self_cell::self_cell;

self_cell!(
    /// One robot's world together with the arena it borrows.
    struct OneWorld {
        owner: Arena,
        #[covariant]
        dependent: World,
    }
);

/// One robot in one arena: `gnprl.KheperaWallEnv`'s state.
#[pyclass(module = "gnprl._gnprl")]
pub struct Simulator {
    world: OneWorld,
    sim: SimConfig,
    schedule: FaultSchedule,
    max_steps: u32,
    /// Steps of this episode so far.
    steps: u32,
    /// Whether `reset` has been called.
    started: bool,
    noise_seed: u64,
    /// The faulty sensors during the next step.
    faults: SensorSet,
    /// `faults` as a Python tuple, built when it changes.
    faults_tuple: Py<PyTuple>,
    /// The centre after every step of this episode, kept when `record_path` (for pictures).
    path: Option<Vec<[f64; 2]>>,
    /// Where each failure happened, for pictures.
    failures: Vec<([f64; 2], String)>,
}

impl Simulator {
    /// The observation and `info` at the current pose, for the faults of the next step.
    fn observe<'py>(
        &mut self,
        py: Python<'py>,
        truth: &[u16; SENSOR_COUNT],
        touching: bool,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyDict>)> {
        let obs = PyArray1::from_slice(py, &observed(truth, self.faults));
        let info = PyDict::new(py);
        info.set_item(
            intern!(py, "true_readings"),
            PyArray1::from_slice(py, &as_f32(truth)),
        )?;
        info.set_item(intern!(py, "failed_sensors"), self.faults_tuple.bind(py))?;
        info.set_item(intern!(py, "touching"), touching)?;
        Ok((obs, info))
    }

    /// Sets the faults of the next step (after `steps` steps) when they change.
    fn update_faults(&mut self, py: Python<'_>) -> PyResult<()> {
        let faults = self.schedule.faults_at(self.steps);
        if faults != self.faults {
            let pose = self.world.borrow_dependent().pose();
            let new = SensorSet::from_bits(faults.bits() & !self.faults.bits());
            self.failures.push((
                [pose.x, pose.y],
                format!("sensor {} fails", plus(new).replace('+', ", ")),
            ));
            self.faults = faults;
            self.faults_tuple = PyTuple::new(py, faults.iter().collect::<Vec<_>>())?.unbind();
            self.world
                .with_dependent_mut(|_, world| world.set_faults(faults));
        }
        Ok(())
    }
}

#[pymethods]
impl Simulator {
    /// `arena`: a built-in name or the path of an arena file; `faults`: a schedule or a fault
    /// order (see `parse_faults`); `noise`: sensor noise on or off; `max_steps`: the episode's
    /// length; `record_path`: keep the robot's path for pictures.
    #[new]
    #[pyo3(signature = (arena, faults, noise, max_steps, record_path))]
    fn new(
        py: Python<'_>,
        arena: &str,
        faults: Option<&str>,
        noise: bool,
        max_steps: i64,
        record_path: bool,
    ) -> PyResult<Simulator> {
        let Settings {
            arena,
            sim,
            schedule,
            max_steps,
        } = Settings::new(arena, faults, noise, max_steps)?;
        let world = OneWorld::new(arena, |arena| World::new(arena, &sim, 0));
        Ok(Simulator {
            world,
            sim,
            schedule,
            max_steps,
            steps: 0,
            started: false,
            noise_seed: 0,
            faults: SensorSet::empty(),
            faults_tuple: PyTuple::empty(py).unbind(),
            path: record_path.then(Vec::new),
            failures: Vec::new(),
        })
    }

    /// Starts an episode: the robot at the arena's start pose, wheels stopped, the schedule's
    /// faults of step 0, sensor noise from `noise_seed`. Returns `(observation, info)`.
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        noise_seed: u64,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyDict>)> {
        let sim = &self.sim;
        let faults = self.schedule.faults_at(0);
        let (truth, touching) = self.world.with_dependent_mut(|arena, world| {
            *world = World::new(arena, sim, noise_seed);
            world.set_faults(faults);
            (world.true_readings(), world.touching())
        });
        self.noise_seed = noise_seed;
        self.steps = 0;
        self.started = true;
        self.faults = faults;
        self.faults_tuple = PyTuple::new(py, faults.iter().collect::<Vec<_>>())?.unbind();
        self.failures.clear();
        if let Some(path) = &mut self.path {
            path.clear();
            let p = self.world.borrow_dependent().pose();
            path.push([p.x, p.y]);
        }
        self.observe(py, &truth, touching)
    }

    /// One step with wheel speeds `action = (left, right)`: returns
    /// `(observation, reward, terminated, truncated, info)`.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let (left, right) = wheel_speeds(action)?;
        if !self.started {
            return Err(PyRuntimeError::new_err(
                "step() before reset(): call reset() first",
            ));
        }
        if self.steps >= self.max_steps {
            return Err(PyRuntimeError::new_err(format!(
                "step() after the episode ended (truncated after max_steps = {} steps): call reset()",
                self.max_steps
            )));
        }
        let (truth, touching, reward, centre) = self.world.with_dependent_mut(|_, world| {
            world.set_wheel_speeds(left, right);
            world.step();
            let truth = world.true_readings();
            let pose = world.pose();
            (
                truth,
                world.touching(),
                gnprl::reward(right, left, &truth),
                [pose.x, pose.y],
            )
        });
        self.steps += 1;
        if let Some(path) = &mut self.path {
            path.push(centre);
        }
        if !self.schedule.is_empty() {
            self.update_faults(py)?;
        }
        let (obs, info) = self.observe(py, &truth, touching)?;
        let truncated = self.steps >= self.max_steps;
        PyTuple::new(
            py,
            [
                obs.into_any(),
                reward.into_bound_py_any(py)?,
                false.into_bound_py_any(py)?,
                truncated.into_bound_py_any(py)?,
                info.into_any(),
            ],
        )
    }

    /// The pose `(x, y, theta)`: metres and radians, heading in `(-pi, pi]`.
    #[getter]
    fn pose(&self) -> (f64, f64, f64) {
        let p = self.world.borrow_dependent().pose();
        (p.x, p.y, p.theta)
    }

    /// Steps of the current episode so far.
    #[getter]
    fn steps(&self) -> u32 {
        self.steps
    }

    /// The noise seed of the current episode (`World`'s; give it to `wall_task_rewards` to redo
    /// the episode in Rust).
    #[getter]
    fn noise_seed(&self) -> u64 {
        self.noise_seed
    }

    #[getter]
    fn max_steps(&self) -> u32 {
        self.max_steps
    }

    /// The fault schedule in the command line's syntax (`"none"` without faults).
    #[getter]
    fn schedule(&self) -> String {
        self.schedule.to_string()
    }

    /// The arena's name.
    #[getter]
    fn arena_name(&self) -> String {
        self.world.borrow_owner().name().to_string()
    }

    /// The arena as a TOML document (the file format of `gnprl arena`).
    fn arena_toml(&self) -> String {
        self.world.borrow_owner().to_toml_string()
    }

    /// A picture of the arena with the robot, its sensor rays, its path this episode and where
    /// sensors failed: a `(height, width, 3)` uint8 array.
    fn render<'py>(
        &mut self,
        py: Python<'py>,
        width: i64,
        height: i64,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let size = |v: i64, name: &str| {
            u32::try_from(v)
                .ok()
                .filter(|&n| (16..=4096).contains(&n))
                .ok_or_else(|| bad(name, format!("{v}: expected 16..=4096 pixels")))
        };
        let (w, h) = (size(width, "width")?, size(height, "height")?);
        let steps = self.steps;
        let faults = self.faults;
        let path = self.path.clone().unwrap_or_default();
        let failures = self.failures.clone();
        let rgb = self.world.with_dependent_mut(|arena, world| {
            let pose = world.pose();
            let rays = (0..SENSOR_COUNT)
                .filter(|&i| !faults.contains(i))
                .map(|i| {
                    let ray = world.sensor_ray(i);
                    (ray.origin, ray.point_at(ray.hit.unwrap_or(0.0)))
                })
                .collect();
            let title = if faults.is_empty() {
                format!("{}: step {steps}", arena.name())
            } else {
                format!("{}: step {steps}, faulty {}", arena.name(), plus(faults))
            };
            let plan = gnprl::floor_plan(arena);
            let picture = gnprl_plot::ArenaPicture {
                arena: &plan,
                title,
                trajectory: path,
                markers: failures,
                robot: Some(gnprl::placement(pose)),
                rays,
            };
            gnprl_plot::arena_rgb(&picture, (w, h))
        });
        let rgb = rgb.map_err(|e| PyRuntimeError::new_err(format!("render: {e}")))?;
        let array = numpy::ndarray::Array3::from_shape_vec((h as usize, w as usize, 3), rgb)
            .map_err(|e| PyRuntimeError::new_err(format!("render: {e}")))?;
        Ok(array.into_pyarray(py))
    }
}
