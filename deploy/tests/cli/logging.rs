//! What `baton` logs: with `RUST_LOG=debug` a part shows Baton's own
//! events and Zenoh's (Zenoh logs through `tracing`, which the binary's
//! subscriber receives); without it, no debug line at all.

use std::time::Duration;
use test_support::process::Part;

const BATON: &str = env!("CARGO_BIN_EXE_baton");

/// Starts `baton world robotarium-5` with `rust_log`, waits until it
/// listens, interrupts it (SIGINT, as Ctrl-C) and returns its stderr.
fn world_log(rust_log: Option<&str>, swarm: &str) -> Vec<String> {
    let mut command = std::process::Command::new(BATON);
    command.args(["world", "robotarium-5", "--swarm", swarm]);
    match rust_log {
        Some(filter) => command.env("RUST_LOG", filter),
        None => command.env_remove("RUST_LOG"),
    };
    let mut world = Part::spawn_command("world", &mut command);
    world.wait_line("listening on", Duration::from_secs(20));
    let status = std::process::Command::new("kill")
        .args(["-INT", &world.id().to_string()])
        .status()
        .expect("kill -INT");
    assert!(status.success());
    let exit = world.wait_exit(Duration::from_secs(20));
    assert_eq!(
        exit.code(),
        Some(1),
        "interrupted: exit 1\n{}",
        world.transcript()
    );
    world.err.clone()
}

#[test]
fn rust_log_shows_batons_and_zenohs_events() {
    let swarm = format!("log-{}", std::process::id());
    let debug = world_log(Some("debug"), &swarm);
    let from = |target: &str| debug.iter().filter(|l| l.contains(target)).count();
    assert!(
        from(" zenoh") > 0,
        "Zenoh's own events:\n{}",
        debug.join("\n")
    );
    assert!(
        from(" baton::") > 0,
        "Baton's events:\n{}",
        debug.join("\n")
    );
    assert!(
        debug.iter().any(|l| l.contains("DEBUG")),
        "debug level lines:\n{}",
        debug.join("\n")
    );
    let quiet = world_log(None, &format!("{swarm}-quiet"));
    assert!(
        !quiet
            .iter()
            .any(|l| l.contains("DEBUG") || l.contains(" INFO ")),
        "no debug or info lines without RUST_LOG:\n{}",
        quiet.join("\n")
    );
}
