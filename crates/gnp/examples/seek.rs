//! A task of our own, not a robot: show that the GNP-RL core is generic.
//!
//! An agent on a track of 31 cells must find a beacon at a random cell and stay on it. Judgments
//! have three branches (left / here / right), unlike Khepera's two. Run with
//! `cargo run --release -p gnp --example seek`.

use gnp::evolution::Run;
use gnp::{GnpConfig, Library, ParamRange, Task};

#[derive(Clone)]
struct Seek {
    library: Library,
    position: i32,
    beacon: i32,
    step: i32,
}

impl Seek {
    fn new() -> Self {
        Seek {
            library: Library::new(
                // J0: where is the beacon (param unused); J1: position compared with a.
                vec![ParamRange::new(0, 0), ParamRange::new(0, 30)],
                // P0: step by a cells.
                vec![ParamRange::new(-2, 2)],
                3,
            )
            .expect("a valid library"),
            position: 15,
            beacon: 0,
            step: 0,
        }
    }
}

fn three_way(a: i32, b: i32) -> usize {
    match a.cmp(&b) {
        std::cmp::Ordering::Less => 0,
        std::cmp::Ordering::Equal => 1,
        std::cmp::Ordering::Greater => 2,
    }
}

impl Task for Seek {
    fn library(&self) -> &Library {
        &self.library
    }
    fn reset(&mut self, seed: u64) {
        self.position = 15;
        // Never under the agent's start cell: the agent must move to earn anything.
        let cell = (seed % 30) as i32;
        self.beacon = if cell >= 15 { cell + 1 } else { cell };
        self.step = 0;
    }
    fn judge(&mut self, _agent: usize, function: usize, param: i32) -> usize {
        match function {
            0 => three_way(self.beacon, self.position),
            _ => three_way(self.position, param),
        }
    }
    fn process(&mut self, _agent: usize, _function: usize, param: i32) {
        self.position = (self.position + param).clamp(0, 30);
    }
    fn end_step(&mut self, _agent: usize) -> f64 {
        self.step += 1;
        f64::from(u8::from(self.position == self.beacon))
    }
}

fn main() {
    let mut config = GnpConfig::paper(2);
    config.program.judgment_nodes = 4;
    config.program.processing_nodes = 4;
    config.evolution.population = 100;
    config.evolution.crossover = 40;
    config.evolution.mutation = 59;
    config.evolution.generations = 30;
    config.evolution.mutation_rate = 0.05;
    config.episode.steps = 40;
    config.validate().expect("a valid configuration");
    let task = Seek::new();
    let mut run = Run::new(config, task.library.clone(), 42);
    println!("generation  best   mean");
    while !run.is_finished() {
        let report = run.advance(&task);
        println!(
            "{:>10}  {:.3}  {:.3}",
            report.generation, report.stats.best, report.stats.mean
        );
    }
}
