//! Shared helpers: a scripted toy task whose every call is logged.

mod adaptive;
mod config;
mod evolution;
mod exec;
mod serial;

use gnp::{EpisodeEnd, Library, ParamRange, Task};

/// What the scripted task saw, in order.
#[derive(Clone, Debug, PartialEq)]
pub enum Event {
    Judge { function: usize, param: i32 },
    Process { function: usize, param: i32 },
    EndStep { speed: i32 },
}

/// A task for hand-built programs: judgment function `f` returns branch `param` (so the program
/// scripts its own path); processing sets `speed = param`; step `k` pays `rewards[k]` (0 after);
/// with `end = Some((k, how))` the episode is over once `k` steps have ended.
#[derive(Clone, Debug)]
pub struct Script {
    pub library: Library,
    pub log: Vec<Event>,
    pub rewards: Vec<f64>,
    pub steps: usize,
    pub speed: i32,
    pub end: Option<(usize, EpisodeEnd)>,
}

impl Script {
    pub fn new(judgment_functions: usize, processing_functions: usize, branches: usize) -> Self {
        Script {
            library: Library::new(
                vec![ParamRange::new(0, branches as i32 - 1); judgment_functions],
                vec![ParamRange::new(-10, 10); processing_functions],
                branches,
            )
            .unwrap(),
            log: Vec::new(),
            rewards: Vec::new(),
            steps: 0,
            speed: 0,
            end: None,
        }
    }

    /// The events of each step, split at `EndStep`.
    pub fn steps_log(&self) -> Vec<Vec<Event>> {
        let mut out = vec![Vec::new()];
        for e in &self.log {
            out.last_mut().unwrap().push(e.clone());
            if matches!(e, Event::EndStep { .. }) {
                out.push(Vec::new());
            }
        }
        out.pop();
        out
    }
}

impl Task for Script {
    fn library(&self) -> &Library {
        &self.library
    }
    fn reset(&mut self, _seed: u64) {
        self.log.clear();
        self.steps = 0;
        self.speed = 0;
    }
    fn judge(&mut self, _agent: usize, function: usize, param: i32) -> usize {
        self.log.push(Event::Judge { function, param });
        param as usize
    }
    fn process(&mut self, _agent: usize, function: usize, param: i32) {
        self.log.push(Event::Process { function, param });
        self.speed = param;
    }
    fn end_step(&mut self, _agent: usize) -> f64 {
        self.log.push(Event::EndStep { speed: self.speed });
        let r = self.rewards.get(self.steps).copied().unwrap_or(0.0);
        self.steps += 1;
        r
    }
    fn episode_over(&self) -> Option<EpisodeEnd> {
        self.end
            .and_then(|(after, how)| (self.steps >= after).then_some(how))
    }
}

/// A task with real state for evolution tests: a walker on a ring of 32 cells must reach cell 0
/// and stay; judgments read the distance, processings move. Deterministic given its seed.
#[derive(Clone, Debug)]
pub struct Ring {
    pub library: Library,
    pub position: i32,
    pub velocity: i32,
}

impl Ring {
    pub fn new() -> Self {
        Ring {
            library: Library::new(
                vec![ParamRange::new(0, 31), ParamRange::new(-2, 2)],
                vec![ParamRange::new(-2, 2)],
                2,
            )
            .unwrap(),
            position: 0,
            velocity: 0,
        }
    }
}

impl Task for Ring {
    fn library(&self) -> &Library {
        &self.library
    }
    fn reset(&mut self, seed: u64) {
        self.position = (seed % 32) as i32;
        self.velocity = 0;
    }
    fn judge(&mut self, _agent: usize, function: usize, param: i32) -> usize {
        let value = if function == 0 {
            self.position
        } else {
            self.velocity
        };
        usize::from(value < param)
    }
    fn process(&mut self, _agent: usize, _function: usize, param: i32) {
        self.velocity = param;
    }
    fn end_step(&mut self, _agent: usize) -> f64 {
        self.position = (self.position + self.velocity).rem_euclid(32);
        f64::from(u8::from(self.position == 0))
    }
}
