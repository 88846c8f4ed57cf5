//! The Zenoh config files shipped in `deploy/zenoh/` load, and work: a
//! router from `router.json5`, a client from `client.json5` and a peer from
//! `peer.json5` (endpoints moved to free loopback ports, as a part's
//! `--listen`/`--connect` do) exchange a message through the router.

use net::{NetConfig, SessionMode, free_loopback_endpoint, open_session};
use std::path::PathBuf;
use std::time::Duration;

fn shipped(name: &str) -> PathBuf {
    test_support::repo::package()
        .join("../deploy/zenoh")
        .join(name)
}

#[test]
fn every_shipped_file_is_one_of_the_three() {
    let mut names: Vec<String> = std::fs::read_dir(shipped(""))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".json5"))
        .collect();
    names.sort();
    // A new file needs its own case in the test below.
    assert_eq!(names, ["client.json5", "peer.json5", "router.json5"]);
    for name in names {
        let config = NetConfig {
            config_file: Some(shipped(&name)),
            ..NetConfig::default()
        }
        .to_zenoh()
        .unwrap_or_else(|e| panic!("{name}: {e}"));
        let text = format!("{config}");
        assert!(
            text.contains(&format!("\"{}\"", name.trim_end_matches(".json5"))),
            "{name} sets its mode: {text}"
        );
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_router_a_client_and_a_peer_from_the_files_talk() {
    let hub = free_loopback_endpoint().unwrap();
    let router = open_session(&NetConfig {
        mode: SessionMode::Router,
        listen: vec![hub.clone()],
        config_file: Some(shipped("router.json5")),
        ..NetConfig::default()
    })
    .await
    .unwrap();
    let client = open_session(&NetConfig {
        connect: vec![hub.clone()],
        config_file: Some(shipped("client.json5")),
        ..NetConfig::default()
    })
    .await
    .unwrap();
    let peer = open_session(&NetConfig {
        listen: vec!["tcp/127.0.0.1:0".into()],
        connect: vec![hub.clone()],
        config_file: Some(shipped("peer.json5")),
        ..NetConfig::default()
    })
    .await
    .unwrap();
    let sub = peer.declare_subscriber("baton/test/config").await.unwrap();
    let got = tokio::time::timeout(Duration::from_secs(20), async {
        loop {
            // Repeated until the subscription has reached the client.
            client.put("baton/test/config", "hello").await.unwrap();
            if let Ok(Ok(s)) =
                tokio::time::timeout(Duration::from_millis(200), sub.recv_async()).await
            {
                break s.payload().try_to_string().unwrap().into_owned();
            }
        }
    })
    .await
    .expect("the peer hears the client through the router");
    assert_eq!(got, "hello");
    for s in [client, peer, router] {
        s.close().await.unwrap();
    }
}
