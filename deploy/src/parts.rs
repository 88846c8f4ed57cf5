//! Running a part of the swarm (`baton world|agent|viz|router`) from the
//! command line: a tokio runtime, Ctrl-C and SIGTERM as the part's
//! interrupt, stdout for what it says, and its end as the exit code.

use crate::logging::say;
use engine::parts::{Interrupt, PartError};
use std::future::Future;
use std::process::ExitCode;

/// An interrupt fired by the first Ctrl-C (SIGINT) or SIGTERM (what
/// `docker stop` and systemd send); a second one exits at once (code 130).
/// The signals are awaited on a thread of their own, so this serves a
/// loop without a runtime (`baton run --transport local`) as well as the
/// parts.
pub fn interrupt_on_signals(what: &'static str) -> Interrupt {
    let (trigger, interrupt) = Interrupt::channel();
    let spawned = std::thread::Builder::new()
        .name("signals".into())
        .spawn(move || {
            let runtime = match tokio::runtime::Builder::new_current_thread()
                .enable_all()
                .build()
            {
                Ok(rt) => rt,
                Err(e) => {
                    tracing::warn!(target: "baton", "no signal handling: {e}");
                    return;
                }
            };
            runtime.block_on(async move {
                use tokio::signal::unix::{SignalKind, signal};
                let (Ok(mut int), Ok(mut term)) = (
                    signal(SignalKind::interrupt()),
                    signal(SignalKind::terminate()),
                ) else {
                    tracing::warn!(target: "baton", "no signal handling: cannot install handlers");
                    return;
                };
                for n in 0.. {
                    let name = tokio::select! {
                        _ = int.recv() => "Ctrl-C",
                        _ = term.recv() => "SIGTERM",
                    };
                    if n == 0 {
                        tracing::info!(target: "baton", "{what} interrupted ({name}); stopping");
                        trigger.interrupt();
                    } else {
                        tracing::warn!(target: "baton", "{what}: second {name}; exiting now");
                        std::process::exit(130);
                    }
                }
            });
        });
    if let Err(e) = spawned {
        tracing::warn!(target: "baton", "no signal handling: {e}");
    }
    interrupt
}

/// Runs a part's future on a fresh multi-threaded runtime; Ctrl-C or
/// SIGTERM fires its interrupt. `Err` prints `baton <part>: <message>` on
/// stderr and exits 1 (did not finish) or 2 (could not start).
pub fn block_on<F, Fut>(part: &'static str, run: F) -> ExitCode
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
    let interrupt = interrupt_on_signals(part);
    let outcome = runtime.block_on(run(interrupt));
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
