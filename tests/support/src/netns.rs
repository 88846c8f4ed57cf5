//! [`Hosts`]: machines made of Linux network namespaces on one switch, for
//! tests that run Baton's parts on several "hosts" (they need root, as CI
//! runs; `ip` from iproute2).
//!
//! `Hosts::create(3)` makes a switch namespace holding a bridge and, for
//! each host i = 1..=n, a namespace with loopback up and an `eth0` at
//! `10.77.0.i/24` cabled to the bridge. Names carry the process id and a
//! counter, so parallel tests and runs never share a namespace; each set
//! of hosts has its own switch, so they may reuse the addresses. Dropping
//! the `Hosts` deletes every namespace it made (and with them the cables).

use std::process::Command;
use std::sync::atomic::{AtomicU32, Ordering};

static NEXT: AtomicU32 = AtomicU32::new(0);

/// The subnet every set of hosts uses (each set on a switch of its own).
pub const SUBNET: &str = "10.77.0";

/// One host: its namespace and address.
#[derive(Clone, Debug)]
pub struct Host {
    /// The namespace (`ip netns exec <netns> …`).
    pub netns: String,
    /// Its address, `10.77.0.<i>`.
    pub ip: String,
    /// Its cable's name on the switch.
    port: String,
}

/// Hosts on one switch; dropped, every namespace goes.
#[derive(Debug)]
pub struct Hosts {
    switch: String,
    pub hosts: Vec<Host>,
    made: Vec<String>,
}

/// Runs `ip args`; `Err` with its stderr.
pub fn ip(args: &[&str]) -> Result<(), String> {
    let out = Command::new("ip")
        .args(args)
        .output()
        .map_err(|e| format!("running `ip {}`: {e} (iproute2 installed?)", args.join(" ")))?;
    if out.status.success() {
        Ok(())
    } else {
        Err(format!(
            "`ip {}` failed: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        ))
    }
}

/// Whether this process may make network namespaces (it runs as root, as
/// CI does); if not, says on stderr that `test` is skipped and why. A
/// test that needs [`Hosts`] returns early when this is false:
///
/// ```ignore
/// if !test_support::netns::may_make_hosts("multi_host::robotarium_5") { return; }
/// ```
pub fn may_make_hosts(test: &str) -> bool {
    // SAFETY: geteuid(2) has no preconditions and cannot fail.
    let root = unsafe { libc::geteuid() } == 0;
    if !root {
        eprintln!(
            "skipped {test}: it makes network namespaces (`ip netns`), which needs root; \
             run the tests as root (CI does) to include it"
        );
    }
    root
}

impl Hosts {
    /// Makes `n` hosts (1 ≤ n ≤ 200) on a fresh switch.
    pub fn create(n: usize) -> Result<Hosts, String> {
        assert!((1..=200).contains(&n));
        let tag = format!(
            "bt{}x{}",
            std::process::id(),
            NEXT.fetch_add(1, Ordering::Relaxed)
        );
        let mut hosts = Hosts {
            switch: format!("{tag}-sw"),
            hosts: Vec::new(),
            made: Vec::new(),
        };
        let sw = hosts.switch.clone();
        ip(&["netns", "add", &sw]).map_err(|e| {
            format!("{e}\n(the multi-host tests make network namespaces: run them as root)")
        })?;
        hosts.made.push(sw.clone());
        ip(&["-n", &sw, "link", "add", "br0", "type", "bridge"])?;
        ip(&["-n", &sw, "link", "set", "br0", "up"])?;
        ip(&["-n", &sw, "link", "set", "lo", "up"])?;
        for i in 1..=n {
            let netns = format!("{tag}-h{i}");
            ip(&["netns", "add", &netns])?;
            hosts.made.push(netns.clone());
            let port = format!("h{i}");
            ip(&[
                "link", "add", "eth0", "netns", &netns, "type", "veth", "peer", "name", &port,
                "netns", &sw,
            ])?;
            let addr = format!("{SUBNET}.{i}");
            ip(&[
                "-n",
                &netns,
                "addr",
                "add",
                &format!("{addr}/24"),
                "dev",
                "eth0",
            ])?;
            ip(&["-n", &netns, "link", "set", "eth0", "up"])?;
            ip(&["-n", &netns, "link", "set", "lo", "up"])?;
            ip(&["-n", &sw, "link", "set", &port, "master", "br0"])?;
            ip(&["-n", &sw, "link", "set", &port, "up"])?;
            hosts.hosts.push(Host {
                netns,
                ip: addr,
                port,
            });
        }
        Ok(hosts)
    }

    /// Host `i` (1-based, as in its address).
    pub fn host(&self, i: usize) -> &Host {
        &self.hosts[i - 1]
    }

    /// `program args` to run on host `i`: `ip netns exec <ns> program args`
    /// (which execs the program: its pid is the program's).
    pub fn command(&self, i: usize, program: &str, args: &[&str]) -> Command {
        let mut c = Command::new("ip");
        c.args(["netns", "exec", &self.host(i).netns, program])
            .args(args);
        c
    }

    /// Cuts host `i`'s cable at the switch (`ip link set … down`): packets
    /// to and from it are lost, its own interface stays up (as when a
    /// robot drives out of a Wi-Fi cell).
    pub fn cut(&self, i: usize) -> Result<(), String> {
        ip(&[
            "-n",
            &self.switch,
            "link",
            "set",
            &self.host(i).port,
            "down",
        ])
    }
}

impl Drop for Hosts {
    fn drop(&mut self) {
        for ns in self.made.iter().rev() {
            let _ = ip(&["netns", "delete", ns]);
        }
    }
}

/// Runs `f` on a new thread inside namespace `netns` (sockets it makes
/// belong to that host); returns the thread's handle.
pub fn spawn_in<T: Send + 'static>(
    netns: &str,
    f: impl FnOnce() -> T + Send + 'static,
) -> Result<std::thread::JoinHandle<T>, String> {
    let path = format!("/var/run/netns/{netns}");
    let file = std::fs::File::open(&path).map_err(|e| format!("{path}: {e}"))?;
    let (tx, rx) = std::sync::mpsc::channel();
    let handle = std::thread::spawn(move || {
        use std::os::fd::AsRawFd;
        // SAFETY: setns on a valid namespace fd; it changes only this
        // thread's network namespace.
        let rc = unsafe { libc::setns(file.as_raw_fd(), libc::CLONE_NEWNET) };
        let entered = if rc == 0 {
            Ok(())
        } else {
            Err(std::io::Error::last_os_error().to_string())
        };
        let ok = entered.is_ok();
        let _ = tx.send(entered);
        assert!(ok, "setns failed");
        f()
    });
    match rx.recv() {
        Ok(Ok(())) => Ok(handle),
        Ok(Err(e)) => Err(format!("entering {netns}: {e}")),
        Err(_) => Err(format!("entering {netns}: the thread died")),
    }
}
