//! gnprl-gym's tests in one binary: the layout of an environment's spaces, the task against the
//! environment stepped by hand, faults, training (determinism, resume, stopping at a target) and
//! the test protocols.

mod diagnosis;
mod external;
mod faults;
mod layout;
mod policy;
mod task;
mod training;

use gnp::{NodeId, Program, ProgramConfig, Subnodes};
use gnprl_gym::{GymConfig, GymTask, Layout, LayoutOptions};

/// The files of a finished run directory, in a fixed order.
pub const FILES: [&str; 6] = [
    "config.toml",
    "layout.json",
    "generations.csv",
    "checkpoint.json",
    "best.json",
    "summary.json",
];

/// The text of each of a run directory's [`FILES`].
pub fn files(dir: &std::path::Path) -> Vec<String> {
    FILES
        .iter()
        .map(|f| std::fs::read_to_string(dir.join(f)).unwrap())
        .collect()
}

/// Training options that report nothing and never stop early.
pub fn quiet(resume: bool) -> gnprl_gym::TrainOptions<'static> {
    gnprl_gym::TrainOptions {
        resume,
        progress: &|_| {},
        stop: None,
        deadline: None,
    }
}

/// The task of `id` with the default layout.
pub fn task(id: &str) -> GymTask {
    let env = gnprl_envs::make(id).unwrap();
    let layout = Layout::of(env.as_ref(), &LayoutOptions::default()).unwrap();
    GymTask::new(env, layout).unwrap()
}

/// A program of two processing nodes that set the action to `param` and hand on to each other:
/// every step runs both (5 + 5 time units) and keeps the action `param`.
pub fn constant_program(task: &GymTask, param: i32) -> Program {
    let library = task.layout().library();
    let shape = ProgramConfig {
        judgment_nodes: 0,
        processing_nodes: 2,
        subnodes: Subnodes::Fixed(1),
    };
    let mut p = Program::blank(&shape, &library);
    p.set_subnode(NodeId(1), 0, 0, param, &[NodeId(2)]);
    p.set_subnode(NodeId(2), 0, 0, param, &[NodeId(1)]);
    p.set_start_next(NodeId(1));
    p.validate(&library).unwrap();
    p
}

/// `f` on a pool of `threads` threads.
pub fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

/// A small, quick configuration for `id`: one episode per evaluation, no validation target,
/// the paper's selection (no re-scoring, the last generation's best kept, no confirmation).
pub fn small_config(id: &str, population: u32, generations: u32) -> GymConfig {
    let mut config = GymConfig::new(id, Subnodes::Fixed(2)).unwrap();
    config.gnp.episode.episodes = 1;
    config.gnp.episode.rescore_top = 0;
    config.gnp.episode.rescore_episodes = 0;
    config.run.stop_at = None;
    config.run.champion = gnprl_gym::Champion::LastBest;
    config.run.confirmation_episodes = 0;
    let e = &mut config.gnp.evolution;
    e.population = population;
    e.elite = 1;
    e.crossover = population * 2 / 5;
    e.mutation = population - 1 - e.crossover;
    e.generations = generations;
    config.validate().unwrap();
    config
}
