//! A fixed workload for instruction counts: episodes of the benchmark's trivial task, no observer.
//!
//! `valgrind --tool=callgrind target/release/examples/episodes` counts the same instructions on
//! every machine and under any load, which the criterion benchmark's timings cannot; the printed
//! hash of every outcome and every learnt Q value shows that a change to the executor left its
//! results alone. Run with `cargo run --release -p gnp --example episodes [EPISODES]` (default
//! 100 per m, for m = 1, 2 and 5).

use gnp::{ExecParams, GnpConfig, Program, Task, run_episode, seed};
use std::hash::{DefaultHasher, Hash, Hasher};

#[path = "../benches/trivial/mod.rs"]
mod trivial;

use trivial::Trivial;

fn main() {
    let episodes: u64 = match std::env::args().nth(1) {
        None => 100,
        Some(arg) => match arg.parse() {
            Ok(n) => n,
            Err(_) => {
                eprintln!("episodes: EPISODES must be a whole number, got {arg:?}");
                std::process::exit(2);
            }
        },
    };
    let library = Trivial::new().library;
    let mut hasher = DefaultHasher::new();
    let mut transitions = 0u64;
    for m in [1u32, 2, 5] {
        let config = GnpConfig::paper(m);
        let params = ExecParams::from_config(&config);
        let mut program = Program::random(&config.program, &library, &mut seed::rng(m.into()));
        let mut rng = seed::rng(7);
        for episode in 0..episodes {
            let mut task = Trivial {
                library: library.clone(),
                state: 0,
            };
            task.reset(episode);
            let outcome = run_episode(&mut program, &mut task, &params, &mut rng, &mut ());
            outcome.total_reward.to_bits().hash(&mut hasher);
            outcome.transitions.hash(&mut hasher);
            transitions += outcome.transitions;
        }
        for q in program.q_values() {
            q.to_bits().hash(&mut hasher);
        }
    }
    println!(
        "{transitions} transitions, outcomes and Q values hash to {:016x}",
        hasher.finish()
    );
}
