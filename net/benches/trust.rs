//! What open-mode trust costs per message (`net::trust`).
//!
//! - `tag/<n>`: the attachment of one message for n bound sessions (a
//!   world ticking n agent hosts, or a host's state heard by n sessions);
//! - `check/<n>`: one receiver checking such a message.
//!
//! The payload is a 600-byte stand-in for a world tick of 8 robots. Run:
//! `cargo bench --workspace --bench trust`; medians in
//! `$CARGO_TARGET_DIR/criterion/{tag,check}/<n>/new/estimates.json`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use net::Trust;
use std::hint::black_box;
use wire::{Keys, Role};

fn sessions(n: u32) -> (Trust, Vec<Trust>) {
    let keys = Keys::new("bench").unwrap();
    let mut world = Trust::new(keys.clone()).unwrap();
    let mut hosts: Vec<Trust> = (0..n).map(|_| Trust::new(keys.clone()).unwrap()).collect();
    let world_token = world.token(Role::World, 0);
    for (i, h) in hosts.iter_mut().enumerate() {
        world.on_token(&h.token(Role::Agent, i as u32 + 1), true);
        h.on_token(&world_token, true);
    }
    (world, hosts)
}

fn tag_and_check(c: &mut Criterion) {
    let key = Keys::new("bench").unwrap().world_tick();
    let payload = vec![0x5au8; 600];
    let mut tag = c.benchmark_group("tag");
    for n in [1u32, 8, 64] {
        let (world, _) = sessions(n);
        tag.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| black_box(world.attachment(&key, black_box(&payload))))
        });
    }
    tag.finish();
    let mut check = c.benchmark_group("check");
    for n in [1u32, 8, 64] {
        let (world, mut hosts) = sessions(n);
        let attachment = world.attachment(&key, &payload);
        let last = hosts.last_mut().unwrap();
        assert!(last.check(&key, &payload, Some(&attachment)).is_ok());
        check.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| black_box(last.check(&key, black_box(&payload), Some(&attachment))))
        });
    }
    check.finish();
}

criterion_group!(benches, tag_and_check);
criterion_main!(benches);
