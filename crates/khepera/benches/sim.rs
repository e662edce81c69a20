//! Steps per second of one robot in the default arena under a simple reactive controller:
//! (a) reading all eight sensors every step, (b) reading only the three the controller uses
//! (2, 3 and 0), and for reference (c) constant speeds without sensing (motion and collisions only).
//! Goal for (a): >= 5 million steps/s on one core (the C++ Enki simulator does about 0.49 million
//! in the same setup).
//!
//! Each iteration is one episode as the evolution runs them: a fresh [`World`] at the start pose,
//! then `STEPS` steps. The noise seed changes per episode, so the trajectories differ a little.
//! Throughput is per step (world creation included).

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use khepera::{Arena, SimConfig, World};

const STEPS: u64 = 1000;

/// Left-hand wall following from the front (2, 3) and left (0) sensors: turn right on the spot when
/// something is ahead, curve left when no wall is seen, else steer to keep sensor 0 near 500.
fn controller(front: u16, left: u16) -> (i32, i32) {
    if front > 300 {
        (6, -6)
    } else if left == 0 {
        (6, 10)
    } else {
        let turn = ((i32::from(left) - 500) / 100).clamp(-5, 5);
        if turn >= 0 {
            (10, 10 - turn)
        } else {
            (10 + turn, 10)
        }
    }
}

/// Runs one episode with `sense` choosing which sensors to read; returns the final pose's x.
fn episode(arena: &Arena, config: &SimConfig, seed: u64, all_eight: bool) -> f64 {
    let mut world = World::new(arena, config, seed);
    for _ in 0..STEPS {
        let (front, left) = if all_eight {
            let r = world.readings();
            black_box(&r);
            (r[2].max(r[3]), r[0])
        } else {
            (world.reading(2).max(world.reading(3)), world.reading(0))
        };
        let (l, r) = controller(front, left);
        world.set_wheel_speeds(l, r);
        world.step();
    }
    world.pose().x
}

fn bench(c: &mut Criterion) {
    let arena = Arena::builtin("default").expect("built-in arena");
    let config = SimConfig::default();
    let mut group = c.benchmark_group("default_arena");
    group.throughput(Throughput::Elements(STEPS));
    let mut seed = 0;
    group.bench_function("a_eight_sensors", |b| {
        b.iter(|| {
            seed += 1;
            episode(&arena, &config, seed, true)
        })
    });
    group.bench_function("b_three_sensors", |b| {
        b.iter(|| {
            seed += 1;
            episode(&arena, &config, seed, false)
        })
    });
    group.bench_function("c_no_sensing", |b| {
        b.iter(|| {
            let mut world = World::new(&arena, &config, 1);
            world.set_wheel_speeds(9, 10);
            for _ in 0..STEPS {
                world.step();
            }
            black_box(world.pose())
        })
    });
    group.finish();

    // What the controller meets, so that the numbers above can be read against it.
    let (mut seen, mut lit, mut contact, episodes) = (0u64, 0u64, 0u64, 20u64);
    for seed in 0..episodes {
        let mut world = World::new(&arena, &config, seed);
        for _ in 0..STEPS {
            let r = world.readings();
            seen += u64::from(r.iter().any(|&v| v > 0));
            lit += r.iter().filter(|&&v| v > 0).count() as u64;
            contact += u64::from(world.clearance().is_some_and(|c| c < 0.005));
            let (l, rr) = controller(r[2].max(r[3]), r[0]);
            world.set_wheel_speeds(l, rr);
            world.step();
        }
    }
    let n = (episodes * STEPS) as f64;
    println!(
        "controller: {:.0}% of steps with a wall in sensor range, {:.2} non-zero readings per step, {:.0}% within 5 mm of a wall",
        100.0 * seen as f64 / n,
        lit as f64 / n,
        100.0 * contact as f64 / n
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
