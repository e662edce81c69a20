//! The `gnprl` command-line tool: parses flags into a validated configuration, then calls the
//! library. Exit codes: 0 success, 1 failure, 2 bad input (flags or files), 130 interrupted.

mod cli;

use std::process::ExitCode;

fn main() -> ExitCode {
    cli::main()
}
