//! [`Part`]: a child process whose output lines arrive through a channel.

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

/// A line a child printed on stdout (`true`) or stderr.
type Line = (bool, String);

/// A child process whose stdout and stderr lines come through a channel
/// (read by a thread each); killed when dropped. Every wait has a deadline
/// and a failed wait panics with the whole transcript.
pub struct Part {
    pub name: String,
    child: Child,
    lines: Receiver<Line>,
    /// Lines read so far.
    pub out: Vec<String>,
    pub err: Vec<String>,
}

impl Part {
    /// Starts `program args`, named `name` in messages.
    pub fn spawn(program: &str, name: &str, args: &[&str]) -> Part {
        Part::spawn_command(name, Command::new(program).args(args))
    }

    /// Starts `command` (stdin closed, stdout and stderr read).
    pub fn spawn_command(name: &str, command: &mut Command) -> Part {
        let mut child = command
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap_or_else(|e| panic!("{name}: spawning {command:?}: {e}"));
        let (tx, lines) = mpsc::channel();
        let out = child.stdout.take().expect("stdout is piped");
        let t = tx.clone();
        std::thread::spawn(move || {
            for l in BufReader::new(out).lines().map_while(Result::ok) {
                let _ = t.send((true, l));
            }
        });
        let err = child.stderr.take().expect("stderr is piped");
        std::thread::spawn(move || {
            for l in BufReader::new(err).lines().map_while(Result::ok) {
                let _ = tx.send((false, l));
            }
        });
        Part {
            name: name.to_string(),
            child,
            lines,
            out: Vec::new(),
            err: Vec::new(),
        }
    }

    /// The process id.
    pub fn id(&self) -> u32 {
        self.child.id()
    }

    /// Takes lines for up to `timeout`; false once both streams closed.
    pub fn pump(&mut self, timeout: Duration) -> bool {
        let mut take = |(out, l): Line| {
            if out {
                self.out.push(l)
            } else {
                self.err.push(l)
            }
        };
        match self.lines.recv_timeout(timeout) {
            Ok(l) => take(l),
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => return false,
        }
        while let Ok(l) = self.lines.try_recv() {
            take(l);
        }
        true
    }

    /// Waits for a stdout line starting with `prefix` (looking at lines
    /// not yet returned by an earlier wait first); returns its rest.
    pub fn wait_line(&mut self, prefix: &str, within: Duration) -> String {
        let until = Instant::now() + within;
        let mut seen = 0;
        loop {
            if let Some(l) = self.out[seen..].iter().find(|l| l.starts_with(prefix)) {
                return l[prefix.len()..].trim().to_string();
            }
            seen = self.out.len();
            let left = until.saturating_duration_since(Instant::now());
            assert!(
                !left.is_zero() && self.pump(left.min(Duration::from_millis(200))),
                "{}: no line {prefix:?} within {within:?}\n{}",
                self.name,
                self.transcript()
            );
        }
    }

    /// Waits for a stderr line containing `text` (from the start of the
    /// transcript); returns the line.
    pub fn wait_err_line(&mut self, text: &str, within: Duration) -> String {
        let until = Instant::now() + within;
        loop {
            if let Some(l) = self.err.iter().find(|l| l.contains(text)) {
                return l.clone();
            }
            let left = until.saturating_duration_since(Instant::now());
            assert!(
                !left.is_zero() && self.pump(left.min(Duration::from_millis(200))),
                "{}: no stderr line with {text:?} within {within:?}\n{}",
                self.name,
                self.transcript()
            );
        }
    }

    /// Sends SIGTERM (what `docker stop` sends).
    pub fn terminate(&mut self) {
        // SAFETY: kill(2) on our own child's pid.
        let rc = unsafe { libc::kill(self.child.id() as libc::pid_t, libc::SIGTERM) };
        assert_eq!(
            rc,
            0,
            "{}: SIGTERM: {}",
            self.name,
            std::io::Error::last_os_error()
        );
    }

    /// Sends SIGINT (Ctrl-C).
    pub fn interrupt(&mut self) {
        // SAFETY: kill(2) on our own child's pid.
        let rc = unsafe { libc::kill(self.child.id() as libc::pid_t, libc::SIGINT) };
        assert_eq!(
            rc,
            0,
            "{}: SIGINT: {}",
            self.name,
            std::io::Error::last_os_error()
        );
    }

    /// Waits for the process to exit, at most `within`.
    pub fn wait_exit(&mut self, within: Duration) -> ExitStatus {
        let until = Instant::now() + within;
        loop {
            // Reading the streams to their end is how the exit is awaited.
            let open = self.pump(Duration::from_millis(100));
            if let Some(status) = self.child.try_wait().expect("try_wait") {
                while self.pump(Duration::from_millis(100)) {}
                return status;
            }
            if !open {
                // Both streams closed: the process is exiting; wait for it.
                let status = self.child.wait().expect("wait");
                return status;
            }
            assert!(
                Instant::now() < until,
                "{}: still running after {within:?}\n{}",
                self.name,
                self.transcript()
            );
        }
    }

    /// Kills the process now (SIGKILL).
    pub fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    /// Everything it printed so far.
    pub fn transcript(&self) -> String {
        format!(
            "--- stdout\n{}\n--- stderr\n{}",
            self.out.join("\n"),
            self.err.join("\n")
        )
    }
}

impl Drop for Part {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
