//! Steps per second of native CartPole-v1 on one core: a fixed action pattern, the environment
//! reset (without a seed, continuing its generator, as a training loop does) whenever an episode
//! ends (about every 33 steps). Goal: at least 50 million steps per second.
//!
//! Measured on the development VM (2 vCPUs of an AMD EPYC, another job using one of them):
//! about 23 million steps per second. The floor is the step's exact arithmetic: one libm
//! `sincos` (merged by LLVM from the `sin` and `cos`; about half the time) and three dependent
//! divisions, which the bit-for-bit equality with Gymnasium leaves no way around (no reciprocal
//! multiplication, no faster sine).

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use gnprl_envs::CartPole;

const STEPS: u64 = 100_000;

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("cartpole_v1");
    group
        .throughput(Throughput::Elements(STEPS))
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    let mut env = CartPole::new();
    env.reset(0);
    let mut step_index = 0u64;
    group.bench_function("steps", |b| {
        b.iter(|| {
            for _ in 0..STEPS {
                // Left, left, right, right, ...: keeps the pole up for a while, so episodes end
                // both by termination and now and then by truncation.
                let action = (step_index >> 1) & 1;
                step_index += 1;
                let step = env.step(black_box(action)).expect("a valid action");
                if step.terminated || step.truncated {
                    env.reset_unseeded();
                }
            }
            black_box(env.observation());
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
