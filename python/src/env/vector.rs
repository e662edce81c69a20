//! [`VecSimulator`]: many robots in one arena stepped in one call, the state of
//! `gnprl.KheperaWallVectorEnv`.
//!
//! Invariants: robot `i`'s episodes depend only on its own seed and actions, never on the other
//! robots or the batch size; autoreset follows Gymnasium's "next step" mode (the type's doc).

use super::{Settings, as_f32, observed};
use crate::errors::bad;
use gnprl::FaultSchedule;
use khepera::{Arena, MAX_WHEEL_SPEED, SENSOR_COUNT, SimConfig, World};
use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2};
use pyo3::exceptions::PyRuntimeError;
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use self_cell::self_cell;

/// Many robots' worlds in one arena.
type Worlds<'a> = Vec<World<'a>>;

self_cell!(
    /// Many robots' worlds together with the arena they borrow.
    struct ManyWorlds {
        owner: Arena,
        #[covariant]
        dependent: Worlds,
    }
);

/// Many robots in one arena, each in its own episode: `gnprl.KheperaWallVectorEnv`'s state.
///
/// Autoreset follows Gymnasium's "next step" mode: a robot whose episode was truncated by a
/// step is reset by the next `step` call, which ignores its action and returns its first
/// observation with reward 0. Robot `i`'s `e`-th episode has the noise seed
/// `gnp::seed::derive(seeds[i], [e])`, so a reset with the same seeds gives the same run.
#[pyclass(module = "gnprl._gnprl")]
pub struct VecSimulator {
    worlds: ManyWorlds,
    sim: SimConfig,
    schedule: FaultSchedule,
    max_steps: u32,
    seeds: Vec<u64>,
    episodes: Vec<u64>,
    steps: Vec<u32>,
    /// The robot's episode ended at the last step: the next step resets it.
    done: Vec<bool>,
    started: bool,
}

/// What a vectorised reset or step writes, robot by robot.
struct Batch {
    obs: Vec<f32>,
    truth: Vec<f32>,
    failed: Vec<bool>,
    touching: Vec<bool>,
    rewards: Vec<f64>,
    truncated: Vec<bool>,
}

impl Batch {
    fn new(n: usize) -> Batch {
        Batch {
            obs: Vec::with_capacity(n * SENSOR_COUNT),
            truth: Vec::with_capacity(n * SENSOR_COUNT),
            failed: Vec::with_capacity(n * SENSOR_COUNT),
            touching: Vec::with_capacity(n),
            rewards: Vec::with_capacity(n),
            truncated: Vec::with_capacity(n),
        }
    }

    fn push(&mut self, world: &mut World<'_>, reward: f64, truncated: bool) {
        let truth = world.true_readings();
        let faults = world.faults();
        self.obs.extend(observed(&truth, faults));
        self.truth.extend(as_f32(&truth));
        self.failed
            .extend((0..SENSOR_COUNT).map(|i| faults.contains(i)));
        self.touching.push(world.touching());
        self.rewards.push(reward);
        self.truncated.push(truncated);
    }

    /// `(observations, info)`; the info's arrays have a row per robot.
    fn arrays<'py>(
        self,
        py: Python<'py>,
        n: usize,
    ) -> PyResult<(Bound<'py, PyArray2<f32>>, Bound<'py, PyDict>, Batch2)> {
        let shape = (n, SENSOR_COUNT);
        let bad_shape = |e: numpy::ndarray::ShapeError| PyRuntimeError::new_err(e.to_string());
        let obs = Array2::from_shape_vec(shape, self.obs)
            .map_err(bad_shape)?
            .into_pyarray(py);
        let info = PyDict::new(py);
        info.set_item(
            intern!(py, "true_readings"),
            Array2::from_shape_vec(shape, self.truth)
                .map_err(bad_shape)?
                .into_pyarray(py),
        )?;
        info.set_item(
            intern!(py, "failed_sensors"),
            Array2::from_shape_vec(shape, self.failed)
                .map_err(bad_shape)?
                .into_pyarray(py),
        )?;
        info.set_item(
            intern!(py, "touching"),
            Array1::from_vec(self.touching).into_pyarray(py),
        )?;
        Ok((
            obs,
            info,
            Batch2 {
                rewards: self.rewards,
                truncated: self.truncated,
            },
        ))
    }
}

/// The per-robot scalars of a step.
struct Batch2 {
    rewards: Vec<f64>,
    truncated: Vec<bool>,
}

impl VecSimulator {
    fn check_seeds(&self, seeds: &[u64]) -> PyResult<()> {
        let n = self.seeds.len();
        if seeds.len() != n {
            return Err(bad(
                "seeds",
                format!(
                    "{} seeds for {n} robots: expected one per robot",
                    seeds.len()
                ),
            ));
        }
        Ok(())
    }
}

#[pymethods]
impl VecSimulator {
    /// `num_envs` robots; the other arguments as `Simulator`'s.
    #[new]
    #[pyo3(signature = (num_envs, arena, faults, noise, max_steps))]
    fn new(
        num_envs: i64,
        arena: &str,
        faults: Option<&str>,
        noise: bool,
        max_steps: i64,
    ) -> PyResult<VecSimulator> {
        let n = usize::try_from(num_envs)
            .ok()
            .filter(|n| (1..=1 << 20).contains(n))
            .ok_or_else(|| bad("num_envs", format!("{num_envs}: expected 1..=1048576")))?;
        let Settings {
            arena,
            sim,
            schedule,
            max_steps,
        } = Settings::new(arena, faults, noise, max_steps)?;
        let worlds = ManyWorlds::new(arena, |arena| {
            (0..n).map(|_| World::new(arena, &sim, 0)).collect()
        });
        Ok(VecSimulator {
            worlds,
            sim,
            schedule,
            max_steps,
            seeds: vec![0; n],
            episodes: vec![0; n],
            steps: vec![0; n],
            done: vec![false; n],
            started: false,
        })
    }

    /// Starts an episode for every robot, robot `i` with the noise seeds derived from `seeds[i]`.
    /// Returns `(observations, info)`.
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seeds: Vec<u64>,
    ) -> PyResult<(Bound<'py, PyArray2<f32>>, Bound<'py, PyDict>)> {
        self.check_seeds(&seeds)?;
        let n = seeds.len();
        let sim = &self.sim;
        let faults = self.schedule.faults_at(0);
        let mut batch = Batch::new(n);
        self.worlds.with_dependent_mut(|arena, worlds| {
            for (world, &seed) in worlds.iter_mut().zip(&seeds) {
                *world = World::new(arena, sim, gnp::seed::derive(seed, &[0]));
                world.set_faults(faults);
                batch.push(world, 0.0, false);
            }
        });
        self.seeds = seeds;
        self.episodes.iter_mut().for_each(|e| *e = 0);
        self.steps.iter_mut().for_each(|s| *s = 0);
        self.done.iter_mut().for_each(|d| *d = false);
        self.started = true;
        let (obs, info, _) = batch.arrays(py, n)?;
        Ok((obs, info))
    }

    /// One step of every robot with wheel speeds `actions[i] = (left, right)` (an int64 array of
    /// shape `(num_envs, 2)`). Returns `(observations, rewards, terminated, truncated, info)`.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, i64>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let n = self.seeds.len();
        let shape = actions.as_array().shape().to_vec();
        if shape != [n, 2] {
            return Err(bad(
                "actions",
                format!("shape {shape:?}: expected ({n}, 2), a (left, right) pair per robot"),
            ));
        }
        if !self.started {
            return Err(PyRuntimeError::new_err(
                "step() before reset(): call reset() first",
            ));
        }
        let actions = actions.as_array();
        let max = i64::from(MAX_WHEEL_SPEED);
        if let Some((i, _)) = actions
            .iter()
            .enumerate()
            .find(|(_, v)| !(-max..=max).contains(*v))
        {
            let (robot, wheel) = (i / 2, i % 2);
            return Err(bad(
                "actions",
                format!(
                    "robot {robot}'s {} wheel speed {}: expected -{MAX_WHEEL_SPEED}..={MAX_WHEEL_SPEED}",
                    ["left", "right"][wheel],
                    actions[[robot, wheel]]
                ),
            ));
        }
        let speeds: Vec<(i32, i32)> = actions
            .outer_iter()
            .map(|row| (row[0] as i32, row[1] as i32))
            .collect();
        let sim = &self.sim;
        let schedule = &self.schedule;
        let max_steps = self.max_steps;
        let (seeds, episodes, steps, done) = (
            &self.seeds,
            &mut self.episodes,
            &mut self.steps,
            &mut self.done,
        );
        let batch = py.detach(|| {
            let mut batch = Batch::new(n);
            self.worlds.with_dependent_mut(|arena, worlds| {
                for (i, world) in worlds.iter_mut().enumerate() {
                    if done[i] {
                        episodes[i] += 1;
                        *world =
                            World::new(arena, sim, gnp::seed::derive(seeds[i], &[episodes[i]]));
                        world.set_faults(schedule.faults_at(0));
                        steps[i] = 0;
                        done[i] = false;
                        batch.push(world, 0.0, false);
                        continue;
                    }
                    let (left, right) = speeds[i];
                    world.set_wheel_speeds(left, right);
                    world.step();
                    let reward = gnprl::reward(right, left, &world.true_readings());
                    steps[i] += 1;
                    if !schedule.is_empty() {
                        world.set_faults(schedule.faults_at(steps[i]));
                    }
                    let truncated = steps[i] >= max_steps;
                    done[i] = truncated;
                    batch.push(world, reward, truncated);
                }
            });
            batch
        });
        let (obs, info, scalars) = batch.arrays(py, n)?;
        PyTuple::new(
            py,
            [
                obs.into_any(),
                Array1::from_vec(scalars.rewards)
                    .into_pyarray(py)
                    .into_any(),
                Array1::from_vec(vec![false; n]).into_pyarray(py).into_any(),
                Array1::from_vec(scalars.truncated)
                    .into_pyarray(py)
                    .into_any(),
                info.into_any(),
            ],
        )
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.seeds.len()
    }

    /// Steps of each robot's current episode.
    #[getter]
    fn steps(&self) -> Vec<u32> {
        self.steps.clone()
    }

    /// The noise seed of each robot's current episode.
    #[getter]
    fn noise_seeds(&self) -> Vec<u64> {
        self.seeds
            .iter()
            .zip(&self.episodes)
            .map(|(&s, &e)| gnp::seed::derive(s, &[e]))
            .collect()
    }

    /// Each robot's pose `(x, y, theta)`, an array of shape `(num_envs, 3)`.
    fn poses<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let flat: Vec<f64> = self
            .worlds
            .borrow_dependent()
            .iter()
            .flat_map(|w| {
                let p = w.pose();
                [p.x, p.y, p.theta]
            })
            .collect();
        Array2::from_shape_vec((self.seeds.len(), 3), flat)
            .map(|a| a.into_pyarray(py))
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }

    #[getter]
    fn schedule(&self) -> String {
        self.schedule.to_string()
    }
}
