//! The `rover-sim` binary: parse, run, map the result to an exit code: 0 ok, 2 bad input or
//! failure, 130 interrupted (Ctrl-C, SIGTERM) after keeping what had finished. A closed
//! stdout (`rover-sim ... | head`) ends quietly with 0.
use std::process::ExitCode;

use rover_sim::error::Interrupted;

fn main() -> ExitCode {
    match rover_sim::cli::run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) if is_broken_pipe(&err) => ExitCode::SUCCESS,
        Err(err) if err.downcast_ref::<Interrupted>().is_some() => {
            eprintln!("rover-sim: {err}");
            ExitCode::from(130)
        }
        Err(err) => {
            eprintln!("rover-sim: error: {err:#}");
            ExitCode::from(2)
        }
    }
}

/// The reader of stdout went away (`head`, a closed pipe).
fn is_broken_pipe(err: &anyhow::Error) -> bool {
    err.chain().any(|cause| {
        cause
            .downcast_ref::<std::io::Error>()
            .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
    })
}
