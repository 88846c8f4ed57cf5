//! # fuzz: structure-aware fuzzing on stable Rust
//!
//! cargo-fuzz needs a nightly compiler; this crate needs none. Each
//! [`targets::Target`] is a decoder of bytes that come from the network or
//! a file (every wire message, the key parser, the plan and map parsers,
//! the Zenoh config loader), with valid seeds; [`run`] feeds it inputs made
//! by [`mutate::Mutator`] from those seeds and catches every panic. A panic
//! is a bug: the decoder must answer `Err` (and the caller count and drop).
//!
//! `cargo run --release -p baton-fuzz -- --inputs 1000000` is the long run
//! (figures per target); `tests/short.rs` runs a short one with every test.
//!
//! # Layout
//! - [`mutate`]: the mutator (CBOR values, text, bytes).
//! - [`targets`]: what is fuzzed, with its seeds.
//! - this file: [`run`], [`Outcome`].

pub mod mutate;
pub mod targets;

use mutate::Mutator;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::{Duration, Instant};
use targets::Target;

/// One thread's share: inputs accepted, the first panics, panics in all.
type Share = (u64, Vec<(u64, Vec<u8>)>, u64);

/// What one target did with its inputs.
#[derive(Debug)]
pub struct Outcome {
    pub name: &'static str,
    pub inputs: u64,
    /// Inputs the decoder accepted (the rest it refused with an error).
    pub accepted: u64,
    /// Inputs that made it panic (index and bytes, at most 10 kept) and
    /// how many there were.
    pub panics: Vec<(u64, Vec<u8>)>,
    pub panic_count: u64,
    pub wall: Duration,
}

/// Feeds `target` inputs `0..inputs` (input i is made by a mutator seeded
/// with `seed` and the thread's share, so a run is reproduced by its seed
/// and thread count), on `threads` threads. Panics are caught and kept;
/// the panic hook is silenced meanwhile (and restored).
pub fn run(target: &Target, inputs: u64, seed: u64, threads: usize) -> Outcome {
    let threads = threads.max(1) as u64;
    let started = Instant::now();
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let shares: Vec<Share> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                scope.spawn(move || {
                    let mut m = Mutator::new(seed ^ t.wrapping_mul(0x9E37_79B9_7F4A_7C15));
                    let (mut accepted, mut panics, mut count) = (0, Vec::new(), 0);
                    let mut i = t;
                    while i < inputs {
                        let input = target.input(&mut m, i);
                        match catch_unwind(AssertUnwindSafe(|| (target.run)(&input))) {
                            Ok(ok) => accepted += u64::from(ok),
                            Err(_) => {
                                count += 1;
                                if panics.len() < 10 {
                                    panics.push((i, input));
                                }
                            }
                        }
                        i += threads;
                    }
                    (accepted, panics, count)
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a fuzzing thread catches its panics"))
            .collect()
    });
    std::panic::set_hook(hook);
    let mut outcome = Outcome {
        name: target.name,
        inputs,
        accepted: 0,
        panics: Vec::new(),
        panic_count: 0,
        wall: started.elapsed(),
    };
    for (accepted, panics, count) in shares {
        outcome.accepted += accepted;
        outcome.panic_count += count;
        outcome.panics.extend(panics);
    }
    outcome.panics.truncate(10);
    outcome
}
