//! Secure mode on Zenoh itself (docs/security.md): certificates from
//! [`net::secure::certs::issue`], a router, the world and agent 2 as
//! clients, all on `quic/` loopback links (TLS 1.3 inside QUIC).
//!
//! - agent 2's own command reaches the world; the same session's command
//!   on agent 3's key, published first, never does (the router's access
//!   control drops it: one link keeps order, so had it passed it would
//!   have arrived first);
//! - a session that trusts the CA but has no certificate of its own
//!   cannot link to the router;
//! - a plain `tcp/` endpoint in secure mode is refused, naming it.

use mission_kit::AgentId;
use net::secure::{Identity, Secure, certs};
use net::{NetConfig, SessionMode, free_loopback_endpoint_for, open_session};
use std::path::PathBuf;
use std::time::Duration;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("baton-secure-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn part(dir: &PathBuf, who: Identity, hub: &str) -> NetConfig {
    NetConfig::client_of(hub).with_secure(Some(Secure::new(dir, who)))
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn access_control_keeps_agent_2_off_agent_3s_keys_and_strangers_out() {
    let dir = scratch("acl");
    certs::issue(&dir, &[AgentId(2), AgentId(3)], false).unwrap();
    let hub = free_loopback_endpoint_for("quic").unwrap();
    let router = open_session(
        &NetConfig::router(vec![hub.clone()])
            .with_secure(Some(Secure::new(&dir, Identity::Router))),
    )
    .await
    .unwrap();
    let world = open_session(&part(&dir, Identity::World, &hub))
        .await
        .unwrap();
    let cmds = world
        .declare_subscriber("baton/t/agent/*/cmd")
        .await
        .unwrap();
    let _token = world
        .liveliness()
        .declare_token("baton/t/alive/world/0")
        .await
        .unwrap();

    let agent2 = open_session(&part(&dir, Identity::Agent(AgentId(2)), &hub))
        .await
        .unwrap();
    // The world's token comes after its subscription on the same link, so
    // once agent 2 sees it the router knows where commands go.
    let seen = agent2
        .liveliness()
        .declare_subscriber("baton/t/alive/world/*")
        .history(true)
        .await
        .unwrap();
    tokio::time::timeout(Duration::from_secs(20), seen.recv_async())
        .await
        .expect("agent 2 sees the world")
        .unwrap();
    agent2.put("baton/t/agent/3/cmd", "spoofed").await.unwrap();
    agent2.put("baton/t/agent/2/cmd", "own").await.unwrap();
    let first = tokio::time::timeout(Duration::from_secs(20), cmds.recv_async())
        .await
        .expect("agent 2's own command arrives")
        .unwrap();
    assert_eq!(first.key_expr().as_str(), "baton/t/agent/2/cmd");
    assert_eq!(first.payload().try_to_string().unwrap(), "own");
    assert!(cmds.try_recv().unwrap().is_none());

    // Trusts the CA, presents no certificate: the router refuses the link.
    // The open client of the hub, trusting the CA (so its only fault is
    // having no certificate of its own).
    let mut stranger = NetConfig::client_of(&hub).to_zenoh().unwrap();
    let ca = format!("{:?}", dir.join("ca.pem").display().to_string());
    stranger
        .insert_json5("transport/link/tls/root_ca_certificate", &ca)
        .unwrap();
    stranger
        .insert_json5("transport/link/tls/verify_name_on_connect", "false")
        .unwrap();
    // One try, not a client's minute of retries.
    stranger.insert_json5("connect/timeout_ms", "0").unwrap();
    assert!(
        zenoh::open(stranger).await.is_err(),
        "a client without a certificate must not get a session"
    );

    let plain = part(&dir, Identity::Viz, "tcp/127.0.0.1:7447");
    let e = plain.to_zenoh().map(|_| ()).unwrap_err().to_string();
    assert!(
        e.contains("tcp/127.0.0.1:7447") && e.contains("quic/127.0.0.1:7447"),
        "{e}"
    );

    for s in [agent2, world, router] {
        s.close().await.unwrap();
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Why secure mode links by QUIC and not by Zenoh's `tls/` (see
/// `net::secure`): zenoh-link-tls 1.10.2 lets a link's reader and writer
/// work on one rustls connection at once, and under traffic both ways a
/// write meets the state the reader parked ("handshake not complete"):
/// the link closes. Two sessions over mutual TLS echo puts back and forth;
/// the test passes when the link drops (the client's liveliness token
/// vanishes at the router) within 60 s, and prints when. Should it fail,
/// a newer Zenoh has fixed the race and `tls/` may come back.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn zenoh_tls_links_drop_under_duplex_load() {
    let dir = scratch("tls-race");
    certs::issue(&dir, &[AgentId(1)], false).unwrap();
    let tls = |who: Identity, mode: SessionMode, ep: &str| {
        let mut cfg = zenoh::Config::default();
        let (cert, key) = who.files(&dir);
        let q = |p: &std::path::Path| format!("{:?}", p.display().to_string());
        for (k, v) in [
            ("mode", format!("{:?}", mode.as_str())),
            ("scouting/multicast/enabled", "false".into()),
            (
                "transport/link/tls/root_ca_certificate",
                q(&dir.join("ca.pem")),
            ),
            ("transport/link/tls/listen_certificate", q(&cert)),
            ("transport/link/tls/listen_private_key", q(&key)),
            ("transport/link/tls/connect_certificate", q(&cert)),
            ("transport/link/tls/connect_private_key", q(&key)),
            ("transport/link/tls/enable_mtls", "true".into()),
            ("transport/link/tls/verify_name_on_connect", "false".into()),
        ] {
            cfg.insert_json5(k, &v).unwrap();
        }
        let which = if mode == SessionMode::Router {
            "listen/endpoints"
        } else {
            "connect/endpoints"
        };
        cfg.insert_json5(which, &format!("[{ep:?}]")).unwrap();
        cfg
    };
    let ep = free_loopback_endpoint_for("tls").unwrap();
    let router = zenoh::open(tls(Identity::Router, SessionMode::Router, &ep))
        .await
        .unwrap();
    let gone = router
        .liveliness()
        .declare_subscriber("race/alive")
        .await
        .unwrap();
    let client = zenoh::open(tls(Identity::Agent(AgentId(1)), SessionMode::Client, &ep))
        .await
        .unwrap();
    let _token = client
        .liveliness()
        .declare_token("race/alive")
        .await
        .unwrap();
    let up = tokio::time::timeout(Duration::from_secs(20), gone.recv_async())
        .await
        .expect("the token arrives")
        .unwrap();
    assert_eq!(up.kind(), zenoh::sample::SampleKind::Put);
    // Both ends answer every sample they hear, and keep a stream of their
    // own going, so reads and writes overlap on both ends of the link.
    async fn echo(
        s: &zenoh::Session,
        hear: &'static str,
        say: &'static str,
    ) -> zenoh::pubsub::Subscriber<()> {
        let t = s.clone();
        s.declare_subscriber(hear)
            .callback(move |_| {
                use zenoh::Wait;
                let _ = t.put(say, vec![0u8; 512]).wait();
            })
            .await
            .unwrap()
    }
    let _a = echo(&router, "race/up", "race/down").await;
    let _b = echo(&client, "race/down", "race/up").await;
    let pump = |s: zenoh::Session, key: &'static str| {
        tokio::spawn(async move {
            loop {
                if s.put(key, vec![1u8; 2048]).await.is_err() {
                    break;
                }
                tokio::task::yield_now().await;
            }
        })
    };
    let p1 = pump(router.clone(), "race/down");
    let p2 = pump(client.clone(), "race/up");
    let dropped = tokio::time::timeout(Duration::from_secs(60), async {
        loop {
            match gone.recv_async().await {
                Ok(s) if s.kind() == zenoh::sample::SampleKind::Delete => break,
                Ok(_) => {}
                Err(_) => break,
            }
        }
    })
    .await;
    p1.abort();
    p2.abort();
    assert!(
        dropped.is_ok(),
        "the tls/ link held for 60 s under duplex load: Zenoh's TLS race may be fixed"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
