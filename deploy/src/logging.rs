//! What the `baton` binary shows besides its plain-text output on stdout:
//! log lines (the libraries' `tracing` events, Baton's and Zenoh's alike)
//! on stderr, and `baton run`'s progress line.
//!
//! The log filter is `RUST_LOG` when set (e.g. `RUST_LOG=debug`,
//! `RUST_LOG=baton=debug,zenoh=info`), else `-v`/`-q`: warnings by default,
//! `-v` Baton's info, `-vv` Baton's debug and Zenoh's info, `-vvv`
//! everything at debug, `-q` errors only.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::{IsTerminal, Write};
use tracing_subscriber::EnvFilter;

/// Zenoh warnings that secure mode raises on every link by design, kept
/// below `-vv`: "Skipping name verification of QUIC server" (secure mode
/// turns name checks off, docs/security.md) and the access control's
/// "Transport returned multiple network interfaces" (its rules match
/// certificate names, not interfaces). A refused handshake ("QUIC
/// acceptor failed: …") is still shown.
const QUIET_ZENOH: &str =
    "zenoh_link_commons::quic::utils=error,zenoh::net::routing::interceptor::access_control=error";

/// Installs the log subscriber (once, at start-up).
pub fn init(verbose: u8, quiet: bool) {
    let fallback = match (quiet, verbose) {
        (true, _) => "error".to_string(),
        (false, 0) => format!("warn,{QUIET_ZENOH}"),
        (false, 1) => format!("warn,baton=info,{QUIET_ZENOH}"),
        (false, 2) => "info,baton=debug".to_string(),
        _ => "debug".to_string(),
    };
    let filter = EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new(fallback));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::stderr().is_terminal())
        .try_init();
}

/// Prints a line on stdout and flushes it (other programs parse it).
pub fn say(line: &str) {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{line}");
    let _ = out.flush();
}

/// `baton run`'s progress line: simulated time of the time limit and the
/// current phase; hidden (and every line printed plainly) when stdout is
/// not a terminal.
pub struct Progress {
    bar: ProgressBar,
    max_time: f64,
    phase: String,
}

impl Progress {
    pub fn new(max_time: f64) -> Self {
        let bar = if std::io::stdout().is_terminal() {
            let bar = ProgressBar::with_draw_target(
                Some((max_time * 100.0).ceil() as u64),
                ProgressDrawTarget::stdout(),
            );
            let style = ProgressStyle::with_template("{bar:30} {msg}")
                .unwrap_or_else(|_| ProgressStyle::default_bar());
            bar.set_style(style);
            bar
        } else {
            ProgressBar::hidden()
        };
        Progress {
            bar,
            max_time,
            phase: String::new(),
        }
    }

    /// Simulated time so far (s).
    pub fn time(&self, t: f64) {
        if !self.bar.is_hidden() {
            self.bar.set_position((t * 100.0) as u64);
            self.bar.set_message(format!(
                "{t:.1} / {:.0} s sim time  {}",
                self.max_time, self.phase
            ));
        }
    }

    /// The phase the team entered (shown after the time).
    pub fn phase(&mut self, label: &str) {
        self.phase = label.to_string();
    }

    /// A line above the progress line (or plainly, when it is hidden).
    pub fn println(&self, line: &str) {
        if self.bar.is_hidden() {
            say(line);
        } else {
            self.bar.println(line);
        }
    }

    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
