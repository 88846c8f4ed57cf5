//! [`DelayRelay`]: a TCP relay that adds a fixed latency to every byte in
//! both directions, for tests of links slower than loopback or a bridge
//! (this kernel has no `netem`).
//!
//! Each accepted connection is paired with one to the target; per
//! direction one thread reads chunks and stamps them, another writes each
//! chunk once its stamp plus the delay has passed, in order. Throughput is
//! unchanged; only latency is added.

use std::io::{Read, Write};
use std::net::{Shutdown, SocketAddr, TcpListener, TcpStream};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// A running relay: `listen` → `target`, `delay` each way.
pub struct DelayRelay {
    /// Where it accepts connections.
    pub addr: SocketAddr,
    stop: Arc<AtomicBool>,
}

impl DelayRelay {
    /// Starts a relay listening on `listen` (in the calling thread's
    /// network namespace, see [`crate::netns::spawn_in`]) that forwards to
    /// `target` with `delay` added in each direction.
    pub fn start(
        listen: SocketAddr,
        target: SocketAddr,
        delay: Duration,
    ) -> std::io::Result<DelayRelay> {
        let listener = TcpListener::bind(listen)?;
        let addr = listener.local_addr()?;
        let stop = Arc::new(AtomicBool::new(false));
        let s = stop.clone();
        std::thread::spawn(move || {
            for inbound in listener.incoming() {
                if s.load(Ordering::Relaxed) {
                    break;
                }
                let Ok(inbound) = inbound else { continue };
                // Threads made here stay in the listener's namespace.
                let Ok(outbound) = TcpStream::connect(target) else {
                    let _ = inbound.shutdown(Shutdown::Both);
                    continue;
                };
                let _ = inbound.set_nodelay(true);
                let _ = outbound.set_nodelay(true);
                pipe(&inbound, &outbound, delay);
                pipe(&outbound, &inbound, delay);
            }
        });
        Ok(DelayRelay { addr, stop })
    }
}

impl Drop for DelayRelay {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        // Wake the accept loop so it sees the flag.
        let _ = TcpStream::connect_timeout(&self.addr, Duration::from_millis(200));
    }
}

/// Copies `from` to `to`, each chunk `delay` after it was read.
fn pipe(from: &TcpStream, to: &TcpStream, delay: Duration) {
    let (Ok(mut from), Ok(mut to)) = (from.try_clone(), to.try_clone()) else {
        return;
    };
    let (tx, rx) = mpsc::channel::<(Instant, Vec<u8>)>();
    std::thread::spawn(move || {
        let mut buf = vec![0u8; 64 << 10];
        loop {
            match from.read(&mut buf) {
                Ok(0) | Err(_) => break,
                Ok(n) => {
                    if tx
                        .send((Instant::now() + delay, buf[..n].to_vec()))
                        .is_err()
                    {
                        break;
                    }
                }
            }
        }
        // Dropping `tx` ends the writer after the chunks in flight.
    });
    std::thread::spawn(move || {
        for (due, chunk) in rx {
            let now = Instant::now();
            if due > now {
                // The added latency itself (the relay's purpose), not a
                // wait for some other thread.
                std::thread::sleep(due - now);
            }
            if to.write_all(&chunk).is_err() {
                break;
            }
        }
        let _ = to.shutdown(Shutdown::Write);
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bytes_arrive_in_order_and_not_before_the_delay() {
        let echo = TcpListener::bind("127.0.0.1:0").unwrap();
        let target = echo.local_addr().unwrap();
        std::thread::spawn(move || {
            let (mut s, _) = echo.accept().unwrap();
            let mut buf = [0u8; 1024];
            loop {
                match s.read(&mut buf) {
                    Ok(0) | Err(_) => break,
                    Ok(n) => s.write_all(&buf[..n]).unwrap(),
                }
            }
        });
        let delay = Duration::from_millis(30);
        let relay = DelayRelay::start("127.0.0.1:0".parse().unwrap(), target, delay).unwrap();
        let mut c = TcpStream::connect(relay.addr).unwrap();
        let sent = Instant::now();
        c.write_all(b"hello, relay").unwrap();
        let mut got = vec![0u8; 12];
        c.read_exact(&mut got).unwrap();
        assert_eq!(&got, b"hello, relay");
        // There and back: at least the delay twice.
        assert!(sent.elapsed() >= 2 * delay, "{:?}", sent.elapsed());
    }
}
