//! Two Zenoh peers on 127.0.0.1 (no multicast): a wire message published
//! by one reaches the other with its schema, decodes, and a garbage
//! payload on the same key is dropped and counted. A third peer that only
//! knows the first one's address hears the second one directly (gossip).

use mission_kit::{AgentId, Pose};
use net::{
    Delivery, NetConfig, decode_sample, encoding_of, free_loopback_endpoint, open_session,
    put_message,
};
use std::time::Duration;
use wire::{AgentState, DecodeCounters, Keys, Role, WireMessage};

fn state(id: u32, seq: u64) -> AgentState {
    AgentState {
        id: AgentId(id),
        seq,
        pose: Pose::new(0.5, -0.25, 0.0),
        ..AgentState::default()
    }
}

#[tokio::test(flavor = "multi_thread")]
async fn a_state_crosses_between_peers_and_garbage_is_counted() {
    let keys = Keys::new("net-test").unwrap();
    let hub = free_loopback_endpoint().unwrap();
    let a = open_session(&NetConfig::listening_on(&hub)).await.unwrap();
    let b = open_session(&NetConfig::loopback_connecting_to(&hub))
        .await
        .unwrap();
    let c = open_session(&NetConfig::loopback_connecting_to(&hub))
        .await
        .unwrap();

    let sub_a = a.declare_subscriber(keys.all_agent_states()).await.unwrap();
    let sub_c = c.declare_subscriber(keys.all_agent_states()).await.unwrap();
    // Each listener announces itself after its subscriber: declarations
    // travel in order on a link, so once b sees both tokens it knows both
    // subscribers (no sleep).
    let _ta = a
        .liveliness()
        .declare_token(keys.alive(Role::Viz, 1))
        .await
        .unwrap();
    let _tc = c
        .liveliness()
        .declare_token(keys.alive(Role::Viz, 2))
        .await
        .unwrap();
    let tokens = b
        .liveliness()
        .declare_subscriber(keys.alive_of_role(Role::Viz))
        .history(true)
        .await
        .unwrap();
    let mut seen = std::collections::BTreeSet::new();
    while seen.len() < 2 {
        let t = tokio::time::timeout(Duration::from_secs(10), tokens.recv_async())
            .await
            .expect("both listeners announced themselves")
            .unwrap();
        seen.insert(t.key_expr().to_string());
    }
    let publisher = b
        .declare_publisher(keys.agent_state(AgentId(7)))
        .encoding(encoding_of::<AgentState>())
        .await
        .unwrap();
    publisher.put(b"\xff\x00garbage".to_vec()).await.unwrap();
    put_message(
        &b,
        &keys.agent_state(AgentId(7)),
        &state(7, 3),
        Delivery::Each,
    )
    .await
    .unwrap();

    for (name, sub) in [("a", &sub_a), ("c", &sub_c)] {
        let mut counters = DecodeCounters::default();
        let mut got = None;
        while got.is_none() {
            let sample = tokio::time::timeout(Duration::from_secs(10), sub.recv_async())
                .await
                .unwrap_or_else(|_| panic!("peer {name} heard nothing"))
                .unwrap();
            if let Some(s) = decode_sample::<AgentState>(&sample, &mut counters) {
                assert_eq!(
                    sample.encoding().to_string(),
                    encoding_of::<AgentState>().to_string()
                );
                got = Some(s);
            }
        }
        let s = got.unwrap();
        assert_eq!((s.id, s.seq), (AgentId(7), 3), "peer {name}");
        assert_eq!(
            counters.dropped(),
            1,
            "peer {name}: the garbage payload is counted"
        );
        assert_eq!(AgentState::SCHEMA, "baton.AgentState");
    }
}
