//! The tests' seeded random source.

use rand::SeedableRng;
pub use rand::rngs::ChaCha8Rng;

/// A generator for `seed`: the same numbers on every machine and with
/// every `rand` version (ChaCha8's stream is fixed by its specification,
/// unlike `StdRng`, which rand documents as free to change).
pub fn seeded(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}
