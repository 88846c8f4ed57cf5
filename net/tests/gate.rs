//! `net::Gate` and `net::Party` on a real session (its own puts reach its
//! own subscribers): the gate binds a part to the key of its first token,
//! admits that key's messages into a bounded inbox and counts the ones a
//! full inbox drops (warning once), refuses another key's and unsigned ones
//! by source and counts them; whatever way a bound part puts (`put`,
//! `put_raw`, `publish` on a declared key), its messages are admitted; a
//! party checks a sample the same way and waits for a binding or gives up
//! at its deadline.

use mission_kit::AgentId;
use net::{Delivery, Gate, NetConfig, Party, Refusal, Trust, open_session};
use std::sync::Arc;
use std::time::Duration;
use test_support::log_lines::LogLines;
use tokio::sync::mpsc;
use wire::{Command, Keys, Role, WireMessage};
use zenoh::sample::Sample;

const WAIT: Duration = Duration::from_secs(10);

#[tokio::test(flavor = "multi_thread")]
async fn the_gate_admits_the_owner_counts_a_full_inbox_and_refuses_the_rest() {
    // What the process logs (the inbox's warning comes from Zenoh's
    // callback thread, so the subscriber is global).
    let lines = LogLines::default();
    let out = lines.clone();
    tracing::subscriber::set_global_default(
        tracing_subscriber::fmt()
            .with_max_level(tracing::Level::WARN)
            .with_ansi(false)
            .with_writer(move || out.clone())
            .finish(),
    )
    .unwrap();
    let keys = Keys::new("gate-test").unwrap();
    let session = open_session(&NetConfig::loopback()).await.unwrap();
    // The receiver: a gate bound as agent 9 (so senders tag for it), its
    // commands into an inbox of 2.
    let gate = Gate::new(Trust::new(keys.clone()).unwrap());
    let (bound_tx, mut bound) = mpsc::unbounded_channel();
    let g = gate.clone();
    let _alive = session
        .liveliness()
        .declare_subscriber(keys.all_alive())
        .history(true)
        .callback(move |s: Sample| {
            let _ = bound_tx.send(g.on_token(&s));
        })
        .await
        .unwrap();
    let (inbox_tx, mut inbox) = mpsc::channel::<Vec<u8>>(2);
    // A party checks every command too, as the world would.
    let world = Party::join(&session, &keys).await.unwrap();
    let _world_token = world.declare(Role::World, 0).await.unwrap();
    let world = Arc::new(world);
    let (seen_tx, mut seen) = mpsc::unbounded_channel::<Result<(), Refusal>>();
    let (g, w) = (gate.clone(), world.clone());
    let _cmds = session
        .declare_subscriber(keys.all_agent_cmds())
        .callback(move |s: Sample| {
            g.admit(&s, &inbox_tx, |s| s.payload().to_bytes().into_owned());
            let _ = seen_tx.send(w.check(&s));
        })
        .await
        .unwrap();
    let own_token = session
        .liveliness()
        .declare_token(gate.claim(Role::Agent, 9))
        .await
        .unwrap();
    // Each token handled says what it bound (or `None`), in order.
    let mut until = async |want: Option<(Role, u32)>| loop {
        let got = tokio::time::timeout(WAIT, bound.recv()).await.unwrap();
        if got == Some(want) {
            break;
        }
    };
    // (Its own token binds at the claim: nothing to act on when it shows.)
    until(Some((Role::World, 0))).await;

    // Agent 3's host (a party on the same session) declares its token; a
    // rogue party's token for agent 3 comes second and binds nothing.
    let host = Party::join(&session, &keys).await.unwrap();
    let rogue = Party::join(&session, &keys).await.unwrap();
    for p in [&host, &rogue] {
        assert!(p.wait_bound(Role::Agent, 9, WAIT).await);
        assert!(p.wait_bound(Role::World, 0, WAIT).await);
    }
    let _token = host.declare(Role::Agent, 3).await.unwrap();
    until(Some((Role::Agent, 3))).await;
    assert!(world.wait_bound(Role::Agent, 3, WAIT).await);
    let _rogue_token = rogue.declare(Role::Agent, 3).await.unwrap();
    // The rogue's token for agent 3 binds nothing.
    until(None).await;

    let key = keys.agent_cmd(AgentId(3));
    let cmd = Command {
        id: AgentId(3),
        ..Command::default()
    };
    // Five from the owner, three ways, into an inbox of two; one from the
    // rogue; one unsigned. The third from the owner is the first the full
    // inbox drops, and the warning comes with it.
    let warnings = || {
        let text = lines.text();
        text.lines().filter(|l| l.contains("inbox full")).count()
    };
    for _ in 0..3 {
        host.put(&key, &cmd).await.unwrap();
    }
    let mut checked = Vec::new();
    for _ in 0..3 {
        checked.push(
            tokio::time::timeout(WAIT, seen.recv())
                .await
                .unwrap()
                .unwrap(),
        );
    }
    assert_eq!((gate.counters().inbox_full, warnings()), (1, 1));
    let encoding = net::encoding_of::<Command>();
    (host.put_raw(&key, cmd.encode(), encoding.clone()))
        .await
        .unwrap();
    let own = keys.agent_cmd(AgentId(9));
    let declared = net::declare_key(&session, own.clone()).await.unwrap();
    let cmd9 = Command {
        id: AgentId(9),
        ..Command::default()
    };
    (gate.publish(&session, &declared, &cmd9, Delivery::Each))
        .await
        .unwrap();
    rogue.put(&key, &cmd).await.unwrap();
    net::put_message(&session, &key, &cmd, Delivery::Each)
        .await
        .unwrap();
    for _ in 0..4 {
        checked.push(
            tokio::time::timeout(WAIT, seen.recv())
                .await
                .unwrap()
                .unwrap(),
        );
    }
    // The world's party: the owner's five (agent 9's own is its own key's,
    // bound too) pass, the rogue's and the unsigned one do not.
    assert_eq!(
        checked,
        [
            Ok(()),
            Ok(()),
            Ok(()),
            Ok(()),
            Ok(()),
            Err(Refusal::NotOwner),
            Err(Refusal::Unsigned)
        ]
    );
    let c = gate.counters();
    assert_eq!(c.inbox_full, 3, "{c:?}");
    assert_eq!(c.messages_refused(), 2, "{c:?}");
    assert_eq!(c.tokens_refused, 1, "{c:?}");
    // The two admitted are the owner's first two, intact.
    for _ in 0..2 {
        let bytes = inbox.try_recv().unwrap();
        assert_eq!(Command::decode(&bytes), Ok(cmd));
    }
    assert!(inbox.try_recv().is_err());
    // The later drops are only counted.
    assert_eq!(warnings(), 1);
    drop(own_token);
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
