//! Runs the Tileworld experiment: `cargo run --release -p tileworld --example run -- OUT_DIR [tiny|quick|full]`.

use std::path::PathBuf;
use std::time::Instant;
use tileworld::{ExperimentSize, experiment};

fn main() {
    let mut args = std::env::args().skip(1);
    let out = PathBuf::from(args.next().unwrap_or_else(|| "tileworld-out".into()));
    let size: ExperimentSize = match args.next().as_deref().unwrap_or("quick").parse() {
        Ok(size) => size,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let start = Instant::now();
    match experiment(&out, size, &|line| eprintln!("{line}")) {
        Ok(summary) => {
            println!("{summary}");
            eprintln!(
                "wrote {} in {:.1} s",
                out.display(),
                start.elapsed().as_secs_f64()
            );
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
