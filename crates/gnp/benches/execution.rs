//! Program execution speed against a trivial task: node transitions per second on one core.
//!
//! Goal (issue 2): >= 50 million node transitions per second. The task does next to nothing, so
//! the figure measures the executor itself: ε-greedy choice, Sarsa update, branch following.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use gnp::{ExecParams, GnpConfig, Program, Task, evolution, run_episode, seed};
use std::hint::black_box;

#[path = "trivial/mod.rs"]
mod trivial;

use trivial::Trivial;

fn bench(c: &mut Criterion) {
    let library = Trivial::new().library;
    let template = Trivial {
        library: library.clone(),
        state: 0,
    };
    let mut group = c.benchmark_group("execution");
    for m in [1u32, 2, 5] {
        let config = GnpConfig::paper(m);
        let params = ExecParams::from_config(&config);
        let mut program = Program::random(&config.program, &library, &mut seed::rng(m.into()));
        // Count transitions of one episode to report throughput in transitions.
        let mut probe = template.clone();
        probe.reset(1);
        let transitions = run_episode(
            &mut program.clone(),
            &mut probe,
            &params,
            &mut seed::rng(1),
            &mut (),
        )
        .transitions;
        group.throughput(Throughput::Elements(transitions));
        group.bench_function(format!("episode_1000_steps_m{m}"), |b| {
            let mut rng = seed::rng(7);
            b.iter(|| {
                let mut task = template.clone();
                task.reset(1);
                black_box(run_episode(
                    &mut program,
                    &mut task,
                    &params,
                    &mut rng,
                    &mut (),
                ))
            })
        });
    }
    group.finish();

    let config = GnpConfig::paper(2);
    let population = evolution::initial_population(&config, &library, 3);
    let fitness: Vec<f64> = (0..population.len()).map(|i| i as f64).collect();
    c.bench_function("breed_600", |b| {
        let mut rng = seed::rng(9);
        b.iter(|| {
            black_box(evolution::next_generation(
                &population,
                &fitness,
                &config,
                &library,
                &mut rng,
            ))
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
