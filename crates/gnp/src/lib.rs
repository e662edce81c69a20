//! # gnp — Genetic Network Programming with Reinforcement Learning
//!
//! The algorithm of Mabu, Tjahjadi, Sendari and Hirasawa, "Adaptability analysis of genetic network
//! programming with reinforcement learning in dynamically changing environments", as a library that
//! knows nothing about the task it controls.
//!
//! ## Where to start
//! * [`Task`] — implement it for what a program controls: its [`Library`] ([`Library::new`]),
//!   executing judgments and processings, each step's reward (`examples/seek.rs` is one).
//! * [`GnpConfig::paper`] — the paper's Table 2 values, to adjust; [`GnpConfig::validate`] before
//!   use.
//! * [`evolution::Run`] — a training run: [`Run::new`](evolution::Run::new), then
//!   [`Run::advance`](evolution::Run::advance) once per generation until
//!   [`Run::is_finished`](evolution::Run::is_finished); each returns the generation's best program.
//! * [`run_episode`] — one episode of one program, e.g. a trained one on a test task, with
//!   [`ExecParams::from_config`] and a stream from [`seed::rng`]; [`Stepper`] — the same episode
//!   one step at a time, when the caller makes the steps (an environment in Python).
//! * [`Program::to_json_string`] and [`Program::from_json_str`] — saving and loading a program.
//!
//! ## Brief overview
//!
//! * [`Program`] — one individual: a directed graph of a start node, judgment nodes and processing
//!   nodes, each judgment/processing node a *macro node* of `m` subnodes holding a function ID, a
//!   parameter `a`, a Q value and its connections. Stored as flat vectors for the hot loop.
//! * [`Task`] — what a program controls. The task declares its function [`Library`] (how many judgment
//!   and processing functions, the integer range of each parameter, how many branches a judgment has),
//!   executes functions, ends a step and returns the step's reward.
//! * [`run_episode`] — execution: the time-unit step rule, ε-greedy choice of subnodes and Sarsa, exactly
//!   as the paper's §2.3-2.4.1.
//! * [`evolution`] — how programs change: initialisation, tournament selection, node-exchange
//!   crossover, the three mutations, one generation ([`evolution::next_generation`]) and parallel,
//!   deterministic evaluation ([`evolution::evaluate_population`]).
//! * [`EpisodeObserver`] — what is recorded: a callback that sees every step's reward and,
//!   if it asks, every node executed ([`NodeRecord`]).
//!
//! ## Invariants
//!
//! * This crate never does IO and never names a sensor, a wheel or a robot.
//! * All randomness comes from an explicit [`GnpRng`] argument; a run is a pure function of
//!   (configuration, task, seed). Evaluation seeds are derived from (run seed, generation, index), so
//!   1 thread and N threads give bit-identical results.
//! * A [`Program`] that passed [`Program::validate`] stays valid under every operator of this crate.

pub mod adaptive;
pub mod config;
mod error;
mod evaluation;
pub mod evolution;
mod exec;
mod program;
pub mod seed;
mod serial;
mod subnodes;
mod task;

pub use adaptive::{AdaptiveConfig, Signal, TroubleDetector};
pub use config::{
    ConfigError, EpisodeConfig, EvolutionConfig, GnpConfig, LearningConfig, ProgramConfig,
    TimingConfig,
};
pub use exec::{
    EpisodeObserver, EpisodeOutcome, ExecParams, NodeRecord, StepRecord, Stepper, run_episode,
};
pub use program::{NodeId, NodeKind, Program, ProgramError};
pub use seed::GnpRng;
pub use serial::{FORMAT_VERSION, LoadError, ProgramDocument, ValidationDocument};
pub use subnodes::{Subnodes, SubnodesError};
pub use task::{EpisodeEnd, Library, LibraryError, ParamRange, Task};
