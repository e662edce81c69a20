//! Progress on long runs: a bar on a terminal, plain log lines otherwise (a Slurm log, a pipe),
//! the message that says how to continue after an interrupt, and counted nouns ("1 generation").

use gnprl::{Error, SweepProgress as Progress};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;

/// A progress bar on stderr if it is a terminal.
pub fn progress_bar(len: u64, template: &str) -> Option<ProgressBar> {
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = ProgressBar::new(len);
    bar.set_style(ProgressStyle::with_template(template).expect("a valid progress template"));
    Some(bar)
}

/// One run's progress after generation `generation` (0-based) of `generations`: the bar moved
/// on with `message`, or without a terminal a line `generation G/N message`.
pub fn generation_done(
    bar: &Option<ProgressBar>,
    generation: u32,
    generations: u32,
    message: &str,
) {
    match bar {
        Some(bar) => {
            bar.set_position(u64::from(generation + 1));
            bar.set_message(message.to_string());
        }
        None => eprintln!("generation {}/{generations} {message}", generation + 1),
    }
}

/// Progress of many runs: the bar, or (without a terminal, as in a Slurm log) a line per run and
/// per twentieth of the generations.
pub fn experiment_reporter(bar: Option<ProgressBar>) -> impl Fn(&Progress) + Sync {
    let last_logged = std::sync::Mutex::new((0u64, 0u64));
    move |p: &Progress| match &bar {
        Some(bar) => {
            bar.set_position(p.generations_done);
            bar.set_message(format!("runs {}/{}", p.runs_done, p.runs_total));
        }
        None => {
            let mut last = last_logged.lock().unwrap_or_else(|e| e.into_inner());
            let twentieth = p.generations_done * 20 / p.generations_total.max(1);
            if p.runs_done != last.0 || twentieth != last.1 {
                *last = (p.runs_done, twentieth);
                eprintln!(
                    "progress: runs {}/{}, generations {}/{}",
                    p.runs_done, p.runs_total, p.generations_done, p.generations_total
                );
            }
        }
    }
}

/// Clears the progress bar and, when the run was interrupted, says how to continue.
pub fn finished<T>(
    bar: Option<ProgressBar>,
    result: Result<T, Error>,
    how_to_resume: impl FnOnce() -> String,
) -> anyhow::Result<T> {
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    match result {
        Err(Error::Interrupted) => {
            eprintln!("{}", how_to_resume());
            Err(Error::Interrupted.into())
        }
        other => Ok(other?),
    }
}

/// [`finished`] for a result of any task: an interruption is the wall's or a gym run's.
pub fn finished_any<T>(
    bar: Option<ProgressBar>,
    result: anyhow::Result<T>,
    how_to_resume: impl FnOnce() -> String,
) -> anyhow::Result<T> {
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    match result {
        Err(e) if crate::is_interrupted(&e) => {
            eprintln!("{}", how_to_resume());
            Err(e)
        }
        other => other,
    }
}

/// `n` and its noun, singular for one: "1 generation", "3 generations".
pub fn count(n: impl Into<u64>, noun: &str) -> String {
    let n = n.into();
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}
