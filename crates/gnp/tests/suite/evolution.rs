//! Evolution operators and their invariants (docs/MODEL.md, "Evolution").

use super::Ring;
use gnp::evolution::{self, Run, crossover, mutate, next_generation};
use gnp::{GnpConfig, Library, NodeId, ParamRange, Program, ProgramConfig, seed};
use proptest::prelude::*;

fn small_config(subnodes: u32, population: u32) -> GnpConfig {
    let mut c = GnpConfig::paper(subnodes);
    c.evolution.population = population;
    c.evolution.elite = 1;
    c.evolution.crossover = population * 2 / 5;
    c.evolution.mutation = population - 1 - population * 2 / 5;
    c.evolution.tournament = 3;
    c.episode.steps = 60;
    c.validate().unwrap();
    c
}

/// The gene of one node as comparable data (the start node's is its connection).
fn gene(p: &Program, node: u32) -> String {
    if node == 0 {
        format!("start->{}", p.start_next().0)
    } else {
        format!("{:?}", p.to_document().nodes[node as usize - 1])
    }
}

#[test]
fn crossover_swaps_whole_nodes_only() {
    let library = Ring::new().library;
    let config = small_config(3, 10);
    for s in 0..20 {
        let a = Program::random(&config.program, &library, &mut seed::rng(2 * s));
        let b = Program::random(&config.program, &library, &mut seed::rng(2 * s + 1));
        let mut a = a;
        // Give the parents distinct Q so that Q swapping is visible too.
        for n in 1..a.node_count() {
            a.set_q(NodeId(n), 0, f64::from(n));
        }
        let (x, y) = crossover(&a, &b, 0.5, &mut seed::rng(100 + s));
        let mut swapped = 0;
        for n in 0..a.node_count() {
            let (ga, gb, gx, gy) = (gene(&a, n), gene(&b, n), gene(&x, n), gene(&y, n));
            if gx == ga && gy == gb {
                continue;
            }
            assert!(gx == gb && gy == ga, "node {n} was not swapped whole");
            swapped += 1;
        }
        x.validate(&library).unwrap();
        y.validate(&library).unwrap();
        if s == 0 {
            assert!(swapped > 0, "Pc = 0.5 swapped nothing");
        }
    }
}

#[test]
fn crossover_rate_zero_and_one() {
    let library = Ring::new().library;
    let config = small_config(2, 10);
    let a = Program::random(&config.program, &library, &mut seed::rng(1));
    let b = Program::random(&config.program, &library, &mut seed::rng(2));
    let (x, y) = crossover(&a, &b, 0.0, &mut seed::rng(3));
    assert_eq!((x, y), (a.clone(), b.clone()));
    let (x, y) = crossover(&a, &b, 1.0, &mut seed::rng(3));
    assert_eq!((x, y), (b, a));
}

#[test]
fn mutation_at_rate_one_changes_every_gene_and_resets_q() {
    let library = Ring::new().library;
    let config = small_config(2, 10);
    let mut parent = Program::random(&config.program, &library, &mut seed::rng(5));
    for n in 1..parent.node_count() {
        for s in 0..2 {
            parent.set_q(NodeId(n), s, 0.5);
        }
    }
    let child = mutate(&parent, 1.0, &library, &mut seed::rng(6));
    child.validate(&library).unwrap();
    assert_ne!(child.start_next(), parent.start_next());
    for n in 1..parent.node_count() {
        let node = NodeId(n);
        for s in 0..2 {
            if n <= parent.judgment_nodes() {
                // two judgment functions: always the other one
                assert_ne!(child.function(node, s), parent.function(node, s));
            }
            assert_eq!(child.q(node, s), 0.0);
            let connections = parent.connection_count(parent.kind(node));
            for b in 0..connections {
                assert_ne!(child.next(node, s, b), parent.next(node, s, b));
            }
        }
    }
}

#[test]
fn connection_mutation_keeps_q() {
    // Ring's library has one processing function with range [-2, 2]; with Pm = 0 nothing changes.
    let library = Ring::new().library;
    let config = small_config(1, 10);
    let mut parent = Program::random(&config.program, &library, &mut seed::rng(8));
    parent.set_q(NodeId(1), 0, 0.25);
    let child = mutate(&parent, 0.0, &library, &mut seed::rng(9));
    assert_eq!(child, parent);
}

fn arbitrary_library(branches: usize, judgments: usize, processings: usize) -> Library {
    Library::new(
        (0..judgments)
            .map(|i| ParamRange::new(-(i as i32), i as i32 * 3))
            .collect(),
        (0..processings)
            .map(|i| ParamRange::new(i as i32, i as i32 + 1))
            .collect(),
        branches,
    )
    .unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn operators_never_break_an_invariant(
        judgment_nodes in 0u32..6, processing_nodes in 1u32..6, subnodes in 1u32..6,
        branches in 2usize..6, judgments in 1usize..4, processings in 1usize..4,
        rate in prop_oneof![Just(0.0), Just(0.01), Just(0.5), Just(1.0), 0.0f64..=1.0],
        s in any::<u64>(),
    ) {
        prop_assume!(judgment_nodes + processing_nodes >= 2);
        let library = arbitrary_library(branches, judgments, processings);
        let shape = ProgramConfig { judgment_nodes, processing_nodes, subnodes: gnp::Subnodes::Fixed(subnodes) };
        let a = Program::random(&shape, &library, &mut seed::rng(s));
        let b = Program::random(&shape, &library, &mut seed::rng(s ^ 1));
        a.validate(&library).unwrap();
        let m = mutate(&a, rate, &library, &mut seed::rng(s ^ 2));
        prop_assert!(m.validate(&library).is_ok(), "{:?}", m.validate(&library));
        let (x, y) = crossover(&a, &m, rate, &mut seed::rng(s ^ 3));
        prop_assert!(x.validate(&library).is_ok());
        prop_assert!(y.validate(&library).is_ok());
        let (u, v) = crossover(&a, &b, rate, &mut seed::rng(s ^ 4));
        prop_assert!(u.validate(&library).is_ok() && v.validate(&library).is_ok());
    }
}

#[test]
fn elite_is_copied_unchanged_with_its_q() {
    let ring = Ring::new();
    let config = small_config(2, 20);
    let mut population = evolution::initial_population(&config, &ring.library, 4);
    let outcomes = evolution::evaluate_population(&mut population, &ring, &config, 4, 0);
    let fitness: Vec<f64> = outcomes.iter().map(|o| o.fitness).collect();
    let best = evolution::FitnessStats::of(&fitness).best_index;
    let next = next_generation(
        &population,
        &fitness,
        &config,
        &ring.library,
        &mut seed::rng(1),
    );
    assert_eq!(next.len(), 20);
    assert_eq!(next[0], population[best]);
    assert!(
        next[0].q_values().iter().any(|&q| q != 0.0),
        "the elite's Q was learned"
    );
}

#[test]
fn tournament_of_the_whole_population_picks_the_best_mostly() {
    let fitness = [0.1, 0.9, 0.3, 0.2];
    let mut rng = seed::rng(11);
    let wins = (0..1000)
        .filter(|_| evolution::tournament(&fitness, 4, &mut rng) == 1)
        .count();
    // P(best in 4 draws with replacement) = 1 - (3/4)^4 = 0.684
    assert!((620..=750).contains(&wins), "{wins}");
    // Size 1 is a uniform draw: every individual wins sometimes.
    let mut seen = [false; 4];
    for _ in 0..100 {
        seen[evolution::tournament(&fitness, 1, &mut rng)] = true;
    }
    assert_eq!(seen, [true; 4]);
}

/// One generation's fitness vector and serialised population under a rayon pool of `threads`.
fn one_generation(threads: usize) -> (Vec<f64>, Vec<String>) {
    let ring = Ring::new();
    let config = small_config(3, 40);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut run = Run::new(config, ring.library.clone(), 77);
        let report = run.advance(&ring);
        let fitness = report.outcomes.iter().map(|o| o.fitness).collect();
        let population = run
            .population()
            .iter()
            .map(Program::to_json_string)
            .collect();
        (fitness, population)
    })
}

#[test]
fn one_and_two_threads_give_identical_generations() {
    let (f1, p1) = one_generation(1);
    let (f2, p2) = one_generation(2);
    assert_eq!(
        f1.iter().map(|f| f.to_bits()).collect::<Vec<_>>(),
        f2.iter().map(|f| f.to_bits()).collect::<Vec<_>>()
    );
    assert_eq!(p1, p2);
}

#[test]
fn stopping_and_resuming_a_run_changes_nothing() {
    let ring = Ring::new();
    let mut config = small_config(2, 30);
    config.evolution.generations = 4;
    let mut straight = Run::new(config.clone(), ring.library.clone(), 5);
    let mut best_straight = Vec::new();
    while !straight.is_finished() {
        best_straight.push(straight.advance(&ring).stats.best);
    }
    let mut first = Run::new(config.clone(), ring.library.clone(), 5);
    let mut best_split = vec![
        first.advance(&ring).stats.best,
        first.advance(&ring).stats.best,
    ];
    let saved: Vec<String> = first
        .population()
        .iter()
        .map(Program::to_json_string)
        .collect();
    let population = saved
        .iter()
        .map(|s| Program::from_json_str(s, &ring.library).unwrap())
        .collect();
    let mut second = Run::resume(
        config,
        ring.library.clone(),
        5,
        first.generation(),
        population,
    );
    while !second.is_finished() {
        best_split.push(second.advance(&ring).stats.best);
    }
    assert_eq!(best_straight, best_split);
    assert_eq!(straight.population(), second.population());
}

#[test]
fn evolution_improves_on_the_ring() {
    let ring = Ring::new();
    let mut config = small_config(2, 60);
    config.evolution.generations = 15;
    let mut run = Run::new(config, ring.library.clone(), 3);
    let first = run.advance(&ring).stats;
    let mut last = first;
    while !run.is_finished() {
        last = run.advance(&ring).stats;
    }
    assert!(
        last.mean > first.mean,
        "mean fitness {} -> {}",
        first.mean,
        last.mean
    );
}

/// A task whose every step pays the episode's seed modulo 1000, whatever the program does.
#[derive(Clone)]
struct PaysItsSeed {
    library: Library,
    seed: u64,
}

impl gnp::Task for PaysItsSeed {
    fn library(&self) -> &Library {
        &self.library
    }
    fn reset(&mut self, seed: u64) {
        self.seed = seed;
    }
    fn judge(&mut self, _: usize, _: usize, _: i32) -> usize {
        0
    }
    fn process(&mut self, _: usize, _: usize, _: i32) {}
    fn end_step(&mut self, _: usize) -> f64 {
        (self.seed % 1000) as f64
    }
}

#[test]
fn with_shared_seeds_every_individual_of_a_generation_meets_the_same_episodes() {
    let task = PaysItsSeed {
        library: Library::new(vec![ParamRange::new(0, 1)], vec![ParamRange::new(0, 1)], 2).unwrap(),
        seed: 0,
    };
    let mut config = small_config(2, 30);
    config.episode.steps = 3;
    config.episode.episodes = 2;
    let fitness = |config: &GnpConfig, generation| -> Vec<f64> {
        let mut population = evolution::initial_population(config, &task.library, 9);
        evolution::evaluate_population(&mut population, &task, config, 9, generation)
            .iter()
            .map(|o| o.fitness)
            .collect()
    };
    let own = fitness(&config, 0);
    assert!(own.iter().any(|&f| f != own[0]), "{own:?}");
    config.episode.shared_seeds = true;
    let shared = fitness(&config, 0);
    assert!(shared.iter().all(|&f| f == shared[0]), "{shared:?}");
    // Individual 0's episodes, and a new draw in the next generation.
    assert_eq!(shared[0], own[0]);
    assert_ne!(fitness(&config, 1)[0], shared[0]);
}

#[test]
fn shared_seeds_are_saved_only_when_on() {
    let mut config = GnpConfig::default();
    let text = toml::to_string(&config).unwrap();
    assert!(!text.contains("shared_seeds"), "{text}");
    config.episode.shared_seeds = true;
    let text = toml::to_string(&config).unwrap();
    assert!(text.contains("shared_seeds = true"), "{text}");
    assert_eq!(toml::from_str::<GnpConfig>(&text).unwrap(), config);
}

#[test]
fn rescoring_gives_the_fittest_few_the_mean_of_all_their_episodes() {
    let task = PaysItsSeed {
        library: Library::new(vec![ParamRange::new(0, 1)], vec![ParamRange::new(0, 1)], 2).unwrap(),
        seed: 0,
    };
    let mut config = small_config(2, 30);
    config.episode.steps = 3;
    let mut population = evolution::initial_population(&config, &task.library, 9);
    let before = evolution::evaluate_population(&mut population, &task, &config, 9, 0);
    // Off (the paper's procedure): nothing changes.
    let mut off = before.clone();
    evolution::rescore(&mut population.clone(), &mut off, &task, &config, 9, 0);
    assert_eq!(off, before);

    config.episode.rescore_top = 3;
    config.episode.rescore_episodes = 4;
    config.validate().unwrap();
    let mut after = before.clone();
    evolution::rescore(&mut population, &mut after, &task, &config, 9, 0);
    let mut order: Vec<usize> = (0..30).collect();
    order.sort_by(|&a, &b| before[b].fitness.total_cmp(&before[a].fitness));
    let mut top = order[..3].to_vec();
    top.sort_unstable();
    let changed: Vec<usize> = (0..30).filter(|&i| after[i] != before[i]).collect();
    assert_eq!(changed, top, "only the three fittest are re-scored");
    // Each played 4 more episodes of 3 steps on seeds they share: the same extra mean for all.
    let extra: Vec<f64> = top
        .iter()
        .map(|&i| (after[i].fitness * 5.0 - before[i].fitness) / 4.0)
        .collect();
    for (&i, x) in top.iter().zip(&extra) {
        assert_eq!(after[i].steps, before[i].steps + 12);
        assert!((x - extra[0]).abs() < 1e-9, "{extra:?}");
    }
    // The re-scoring's seeds are not the generation's: the extra mean is another draw.
    assert!(
        top.iter()
            .any(|&i| (extra[0] - before[i].fitness).abs() > 1e-9)
    );
}

#[test]
fn rescoring_is_checked_and_saved_only_when_on() {
    let mut config = small_config(2, 30);
    let text = toml::to_string(&config).unwrap();
    assert!(!text.contains("rescore"), "{text}");
    config.episode.rescore_top = 31;
    config.episode.rescore_episodes = 2;
    let error = config.validate().unwrap_err().to_string();
    assert!(error.contains("episode.rescore_top = 31"), "{error}");
    config.episode.rescore_top = 3;
    config.episode.rescore_episodes = 0;
    let error = config.validate().unwrap_err().to_string();
    assert!(error.contains("episode.rescore_episodes = 0"), "{error}");
    config.episode.rescore_episodes = 2;
    let text = toml::to_string(&config).unwrap();
    assert!(
        text.contains("rescore_top = 3") && text.contains("rescore_episodes = 2"),
        "{text}"
    );
    assert_eq!(toml::from_str::<GnpConfig>(&text).unwrap(), config);
    assert_eq!(config.episode.per_generation(30), 30 + 3 * 2);
}
