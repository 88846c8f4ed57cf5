//! `net::Gate` and `net::Party` on a real session (its own puts reach its
//! own subscribers): the gate binds a part to the key of its first token,
//! admits that key's messages into a bounded inbox and counts the ones a
//! full inbox drops, refuses another key's and unsigned ones by source and
//! counts them, and a party waits for a binding or gives up at its
//! deadline.

use mission_kit::AgentId;
use net::{Gate, NetConfig, Party, Trust, open_session};
use std::time::Duration;
use tokio::sync::mpsc;
use wire::{Command, Keys, Role};
use zenoh::sample::Sample;

const WAIT: Duration = Duration::from_secs(10);

#[tokio::test(flavor = "multi_thread")]
async fn the_gate_admits_the_owner_counts_a_full_inbox_and_refuses_the_rest() {
    let keys = Keys::new("gate-test").unwrap();
    let session = open_session(&NetConfig::loopback()).await.unwrap();
    // The world's gate: tokens bind keys, commands go to an inbox of 2.
    let gate = Gate::new(Trust::new(keys.clone()).unwrap());
    let (bound_tx, mut bound) = mpsc::unbounded_channel();
    let g = gate.clone();
    let _alive = session
        .liveliness()
        .declare_subscriber(keys.alive_of_role(Role::Agent))
        .history(true)
        .callback(move |s: Sample| {
            let _ = bound_tx.send(g.on_token(&s));
        })
        .await
        .unwrap();
    let (inbox_tx, mut inbox) = mpsc::channel::<Vec<u8>>(2);
    let (seen_tx, mut seen) = mpsc::unbounded_channel::<()>();
    let g = gate.clone();
    let _cmds = session
        .declare_subscriber(keys.all_agent_cmds())
        .callback(move |s: Sample| {
            g.admit(&s, &inbox_tx, |s| s.payload().to_bytes().into_owned());
            let _ = seen_tx.send(());
        })
        .await
        .unwrap();

    // The world's token carries its key: parties tag for it once bound.
    let world_token = session
        .liveliness()
        .declare_token(gate.claim(Role::World, 0))
        .await
        .unwrap();
    // Agent 3's host (a party on the same session) declares its token;
    // a rogue party's token for agent 3 comes second and binds nothing.
    let host = Party::join(&session, &keys).await.unwrap();
    let rogue = Party::join(&session, &keys).await.unwrap();
    for p in [&host, &rogue] {
        assert!(p.wait_bound(Role::World, 0, WAIT).await);
    }
    let _token = host.declare(Role::Agent, 3).await.unwrap();
    let first = tokio::time::timeout(WAIT, bound.recv()).await.unwrap();
    assert_eq!(first, Some(Some((Role::Agent, 3))));
    let _rogue_token = rogue.declare(Role::Agent, 3).await.unwrap();
    let second = tokio::time::timeout(WAIT, bound.recv()).await.unwrap();
    assert_eq!(second, Some(None), "the rogue's token binds nothing");

    let key = keys.agent_cmd(AgentId(3));
    let cmd = Command {
        id: AgentId(3),
        ..Command::default()
    };
    // Five from the owner into an inbox of two; one from the rogue; one
    // unsigned.
    for _ in 0..5 {
        host.put(&key, &cmd).await.unwrap();
    }
    rogue.put(&key, &cmd).await.unwrap();
    net::put_message(&session, &key, &cmd, net::Delivery::Each)
        .await
        .unwrap();
    for _ in 0..7 {
        tokio::time::timeout(WAIT, seen.recv()).await.unwrap();
    }
    let c = gate.counters();
    assert_eq!(c.inbox_full, 3, "{c:?}");
    assert_eq!(c.messages_refused(), 2, "{c:?}");
    assert_eq!(c.tokens_refused, 1, "{c:?}");
    // The two admitted are the owner's, intact.
    for _ in 0..2 {
        let bytes = inbox.try_recv().unwrap();
        assert_eq!(<Command as wire::WireMessage>::decode(&bytes), Ok(cmd));
    }
    assert!(inbox.try_recv().is_err());
    drop(world_token);
}

#[tokio::test(flavor = "multi_thread")]
async fn a_party_waits_for_a_binding_or_its_deadline() {
    let keys = Keys::new("party-test").unwrap();
    let session = open_session(&NetConfig::loopback()).await.unwrap();
    let world = Party::join(&session, &keys).await.unwrap();
    let agent = Party::join(&session, &keys).await.unwrap();
    assert!(
        !world
            .wait_bound(Role::Agent, 1, Duration::from_millis(200))
            .await
    );
    let _token = agent.declare(Role::Agent, 1).await.unwrap();
    assert!(world.wait_bound(Role::Agent, 1, WAIT).await);
    // Its own part is bound on its side too.
    assert!(agent.wait_bound(Role::Agent, 1, WAIT).await);
    assert!(
        !world
            .wait_bound(Role::Agent, 2, Duration::from_millis(200))
            .await
    );
}
