//! The trivial task of the execution benchmark, shared with `examples/episodes.rs` (by a
//! `#[path]` module) so that its timings and its instruction counts measure the same work.
//!
//! Its judgments look at a counter and its processings set it: the task does next to nothing, so
//! what is measured is the executor itself (ε-greedy choice, Sarsa update, branch following).

use gnp::{Library, ParamRange, Task};

/// A task whose judgments look at a counter and whose processings set it.
#[derive(Clone)]
pub struct Trivial {
    pub library: Library,
    pub state: i32,
}

impl Trivial {
    /// The task with the paper's shape of library: eight judgments over 0..=1023, two
    /// processings over −10..=10, two branches per judgment.
    pub fn new() -> Trivial {
        let library = Library::new(
            vec![ParamRange::new(0, 1023); 8],
            vec![ParamRange::new(-10, 10); 2],
            2,
        )
        .expect("a valid library");
        Trivial { library, state: 0 }
    }
}

impl Task for Trivial {
    fn library(&self) -> &Library {
        &self.library
    }
    fn reset(&mut self, seed: u64) {
        self.state = seed as i32 & 0xff;
    }
    #[inline]
    fn judge(&mut self, _agent: usize, function: usize, param: i32) -> usize {
        self.state = self.state.wrapping_mul(1_103_515_245).wrapping_add(12_345);
        usize::from(((self.state >> 16) & 0x3ff) + function as i32 >= param)
    }
    #[inline]
    fn process(&mut self, _agent: usize, function: usize, param: i32) {
        self.state ^= param << function;
    }
    #[inline]
    fn end_step(&mut self, _agent: usize) -> f64 {
        f64::from(self.state & 1)
    }
}
