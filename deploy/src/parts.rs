//! Running a part of the swarm (`baton world|agent|viz|router`) from the
//! command line: a tokio runtime, Ctrl-C as the part's interrupt, stdout
//! for what it says, and its end as the exit code.

use crate::logging::say;
use engine::parts::{Interrupt, PartError};
use std::future::Future;
use std::process::ExitCode;

/// Runs a part's future on a fresh multi-threaded runtime; Ctrl-C fires
/// its interrupt. `Err` prints `baton <part>: <message>` on stderr and
/// exits 1 (did not finish) or 2 (could not start).
pub fn block_on<F, Fut>(part: &str, run: F) -> ExitCode
where
    F: FnOnce(Interrupt) -> Fut,
    Fut: Future<Output = Result<(), PartError>>,
{
    let runtime = match tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
    {
        Ok(rt) => rt,
        Err(e) => {
            eprintln!("baton {part}: tokio runtime: {e}");
            return ExitCode::from(2);
        }
    };
    let outcome = runtime.block_on(async move {
        let (trigger, interrupt) = Interrupt::channel();
        tokio::spawn(async move {
            if tokio::signal::ctrl_c().await.is_ok() {
                tracing::info!(target: "baton", "interrupted (Ctrl-C)");
                trigger.interrupt();
            }
        });
        run(interrupt).await
    });
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("baton {part}: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

/// What a part says goes to stdout, a line at a time, flushed.
pub fn stdout(line: &str) {
    say(line);
}
