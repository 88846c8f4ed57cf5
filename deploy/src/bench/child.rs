//! The bench's runs as child processes of this same `baton`, with their
//! peak resident memory: the kernel's own count (`ru_maxrss` of `wait4`),
//! taken as each child is reaped. A child's stderr goes to `<report>.log`.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// Longest a run may take before it is killed.
const DEADLINE: Duration = Duration::from_secs(3600);

/// How often the children are looked at.
const POLL: Duration = Duration::from_millis(20);

fn baton() -> Result<Command, String> {
    let exe = std::env::current_exe().map_err(|e| format!("where is this baton? {e}"))?;
    let mut c = Command::new(exe);
    c.arg("-q").stdin(Stdio::null());
    Ok(c)
}

/// Reaps child `pid` if it has exited: its exit code (`None` if a
/// signal ended it) and peak resident memory (MiB); `Ok(None)` while it
/// runs.
fn reap(pid: u32) -> std::io::Result<Option<(Option<i32>, f64)>> {
    let mut status: libc::c_int = 0;
    // SAFETY: plain out-parameters, zeroed; wait4 writes them or nothing.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let pid = pid as libc::pid_t;
    // SAFETY: waits only for our own child `pid`, without blocking.
    let r = unsafe { libc::wait4(pid, &mut status, libc::WNOHANG, &mut usage) };
    match r {
        0 => Ok(None),
        r if r == pid => {
            let code = libc::WIFEXITED(status).then(|| libc::WEXITSTATUS(status));
            // Linux gives ru_maxrss in KiB.
            Ok(Some((code, usage.ru_maxrss as f64 / 1024.0)))
        }
        _ => Err(std::io::Error::last_os_error()),
    }
}

/// Children that are killed if the bench stops early.
struct Running {
    /// Name, process, and its peak memory once reaped.
    children: Vec<(String, Child, Option<f64>)>,
}

impl Running {
    fn new() -> Running {
        Running {
            children: Vec::new(),
        }
    }

    fn add(&mut self, name: String, child: Child) {
        self.children.push((name, child, None));
    }

    /// Waits for child `k` to exit: its exit code, or an error past the
    /// deadline.
    fn wait(&mut self, k: usize, began: Instant) -> Result<Option<i32>, String> {
        loop {
            let (name, c, peak) = &mut self.children[k];
            match reap(c.id()) {
                Ok(Some((code, mib))) => {
                    *peak = Some(mib);
                    return Ok(code);
                }
                Ok(None) => {}
                Err(e) => return Err(format!("{name}: {e}")),
            }
            if began.elapsed() > DEADLINE {
                return Err(format!("{name} still running after {DEADLINE:?}"));
            }
            std::thread::sleep(POLL);
        }
    }

    fn peak_sum(&self) -> f64 {
        self.children.iter().filter_map(|(_, _, p)| *p).sum()
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        // Only those not reaped: a reaped child's pid may be another's now.
        for (_, c, _) in self.children.iter_mut().filter(|(_, _, p)| p.is_none()) {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

/// Starts `command`, its stderr appended to `log`.
fn spawn(command: &mut Command, name: &str, log: &Path) -> Result<Child, String> {
    let file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(log)
        .map_err(|e| format!("cannot open {}: {e}", log.display()))?;
    command
        .stderr(file)
        .spawn()
        .map_err(|e| format!("cannot start {name}: {e}"))
}

/// Where a run's processes' stderr goes: beside its report.
fn log_of(report: &Path) -> std::path::PathBuf {
    report.with_extension("log")
}

/// `baton run swarm-N` on `transport` ("local" or "zenoh", not recorded),
/// its report written to `report`; the process's peak memory (MiB).
pub fn run(n: usize, transport: &str, max_time: Option<f64>, report: &Path) -> Result<f64, String> {
    let scenario = format!("swarm-{n}");
    let mut c = baton()?;
    c.args(["run", &scenario, "--transport", transport, "--report"])
        .arg(report)
        .stdout(Stdio::null());
    if transport == "zenoh" {
        c.arg("--no-recording");
    }
    if let Some(t) = max_time {
        c.args(["--max-time", &t.to_string()]);
    }
    let name = format!("baton run {scenario} --transport {transport}");
    let mut running = Running::new();
    let log = log_of(report);
    let _ = std::fs::remove_file(&log);
    running.add(name.clone(), spawn(&mut c, &name, &log)?);
    let code = running.wait(0, Instant::now())?;
    // 1: the run did not finish (e.g. at --max-time): still measured.
    match code {
        Some(0 | 1) => Ok(running.peak_sum()),
        other => Err(format!(
            "{name} failed (exit {other:?}; see {})",
            log.display()
        )),
    }
}

/// A name no other swarm on this host uses.
fn swarm_name(n: usize) -> String {
    format!("bench-{}-{n}", std::process::id())
}

/// `baton world swarm-N` and `processes` `baton agent --ids` processes
/// hosting N/processes agents each (the last takes the rest); the world's
/// report written to `report`; every process's peak memory, summed (MiB).
pub fn world_and_agents(
    n: usize,
    processes: usize,
    max_time: Option<f64>,
    report: &Path,
) -> Result<f64, String> {
    let scenario = format!("swarm-{n}");
    let swarm = swarm_name(n);
    let began = Instant::now();
    let mut running = Running::new();
    let mut w = baton()?;
    w.args(["world", &scenario, "--swarm", &swarm, "--report"])
        .arg(report)
        .stdout(Stdio::piped());
    if let Some(t) = max_time {
        w.args(["--max-time", &t.to_string()]);
    }
    let log = log_of(report);
    let _ = std::fs::remove_file(&log);
    let mut world = spawn(&mut w, "baton world", &log)?;
    let stdout = world.stdout.take().expect("piped");
    running.add(format!("baton world {scenario}"), world);
    // The world prints `listening on <endpoint>` first; its other lines
    // are read and dropped so that it never blocks on a full pipe.
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            if let Some(ep) = line.strip_prefix("listening on ") {
                let _ = tx.send(ep.trim().to_string());
            }
        }
    });
    let endpoint = rx
        .recv_timeout(Duration::from_secs(60))
        .map_err(|_| "the world printed no endpoint within 60 s".to_string())?;
    let per = n / processes;
    for k in 0..processes {
        let first = 1 + k * per;
        let end = if k + 1 == processes {
            n + 1
        } else {
            first + per
        };
        let ids = format!("{first}..{end}");
        let mut a = baton()?;
        a.args([
            "agent",
            &scenario,
            "--swarm",
            &swarm,
            "--ids",
            &ids,
            "--connect",
            &endpoint,
        ])
        .stdout(Stdio::null());
        let name = format!("baton agent --ids {ids}");
        running.add(name.clone(), spawn(&mut a, &name, &log)?);
    }
    let code = running.wait(0, began)?;
    if !matches!(code, Some(0 | 1)) {
        return Err(format!(
            "baton world {scenario} failed (exit {code:?}; see {})",
            log.display()
        ));
    }
    for k in 1..=processes {
        running.wait(k, Instant::now())?;
    }
    Ok(running.peak_sum())
}
