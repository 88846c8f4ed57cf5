//! Binding and checking between a world, two hosts and a rogue, without
//! a network: tokens and messages are handed over by hand.

use super::*;
use mission_kit::AgentId;

fn keys() -> Keys {
    Keys::new("t").unwrap()
}

fn trust() -> Trust {
    Trust::new(keys()).unwrap()
}

/// Every session hears every token, its own included.
fn meet(parties: &mut [&mut Trust], tokens: &[String]) {
    for p in parties.iter_mut() {
        for t in tokens {
            p.on_token(t, true);
        }
    }
}

#[test]
fn a_part_is_spoken_for_by_its_first_key_only() {
    let k = keys();
    let (mut world, mut host, mut rogue) = (trust(), trust(), trust());
    let tokens = [world.token(Role::World, 0), host.token(Role::Agent, 3)];
    meet(&mut [&mut world, &mut host, &mut rogue], &tokens);

    let cmd_key = k.agent_cmd(AgentId(3));
    let payload = b"command".to_vec();
    let real = host.attachment(&cmd_key, &payload);
    assert_eq!(world.check(&cmd_key, &payload, Some(&real)), Ok(()));

    // The rogue signs with its own key: not agent 3's.
    let forged = rogue.attachment(&cmd_key, &payload);
    assert_eq!(
        world.check(&cmd_key, &payload, Some(&forged)),
        Err(Refusal::NotOwner)
    );
    // Unsigned, or a real attachment on altered bytes or another key.
    assert_eq!(
        world.check(&cmd_key, &payload, None),
        Err(Refusal::Unsigned)
    );
    assert_eq!(
        world.check(&cmd_key, b"commanD", Some(&real)),
        Err(Refusal::BadTag)
    );
    let state_key = k.agent_state(AgentId(3));
    assert_eq!(
        world.check(&state_key, &payload, Some(&real)),
        Err(Refusal::BadTag)
    );
    // The real host's attachment claims agent 3, not agent 4.
    let other = k.agent_cmd(AgentId(4));
    assert_eq!(
        world.check(&other, &payload, Some(&real)),
        Err(Refusal::NotOwner)
    );
    // A rogue copying the sender's key in its header cannot make the tag.
    let mut spoofed = forged.clone();
    spoofed[3..35].copy_from_slice(host.public_key());
    assert_eq!(
        world.check(&cmd_key, &payload, Some(&spoofed)),
        Err(Refusal::BadTag)
    );
    assert_eq!(world.counters().messages_refused(), 6);

    // The rogue's own token for agent 3 is refused, and so is its going.
    let rogue_token = rogue.token(Role::Agent, 3);
    assert_eq!(world.on_token(&rogue_token, true), None);
    assert_eq!(world.on_token(&rogue_token, false), None);
    assert_eq!(world.counters().tokens_refused, 2);
    assert_eq!(world.check(&cmd_key, &payload, Some(&real)), Ok(()));
}

#[test]
fn the_world_is_heard_by_every_host_and_a_session_by_itself() {
    let k = keys();
    let (mut world, mut a, mut b) = (trust(), trust(), trust());
    let tokens = [
        world.token(Role::World, 0),
        a.token(Role::Agent, 1),
        a.token(Role::Agent, 2),
        b.token(Role::Agent, 3),
    ];
    meet(&mut [&mut world, &mut a, &mut b], &tokens);
    let tick = k.world_tick();
    let att = world.attachment(&tick, b"tick");
    assert_eq!(a.check(&tick, b"tick", Some(&att)), Ok(()));
    assert_eq!(b.check(&tick, b"tick", Some(&att)), Ok(()));
    // A host hears its own agents' states (co-hosted neighbours).
    let state = k.agent_state(AgentId(2));
    let att = a.attachment(&state, b"s");
    assert_eq!(a.check(&state, b"s", Some(&att)), Ok(()));
    assert_eq!(b.check(&state, b"s", Some(&att)), Ok(()));
    // Events come from any bound session.
    let att = b.attachment(&k.events(), b"e");
    assert_eq!(world.check(&k.events(), b"e", Some(&att)), Ok(()));
    // A host cannot put world ticks.
    let att = a.attachment(&tick, b"tick");
    assert_eq!(b.check(&tick, b"tick", Some(&att)), Err(Refusal::NotOwner));
}

#[test]
fn a_session_that_joins_late_is_not_tagged_for_until_its_token_is_heard() {
    let k = keys();
    let (mut world, mut host) = (trust(), trust());
    let w = world.token(Role::World, 0);
    meet(&mut [&mut world, &mut host], std::slice::from_ref(&w));
    let mut late = trust();
    late.on_token(&w, true);
    let tick = k.world_tick();
    let att = world.attachment(&tick, b"x");
    assert_eq!(late.check(&tick, b"x", Some(&att)), Err(Refusal::NotForUs));
    world.on_token(&late.token(Role::Agent, 9), true);
    let att = world.attachment(&tick, b"x");
    assert_eq!(late.check(&tick, b"x", Some(&att)), Ok(()));
}

#[test]
fn a_restarted_part_binds_its_new_key_once_the_old_token_is_gone() {
    let k = keys();
    let (mut world, old, new) = (trust(), trust(), trust());
    let cmd = k.agent_cmd(AgentId(5));
    world.on_token(&old.token(Role::Agent, 5), true);
    world.on_token(&world.token(Role::World, 0), true);
    assert_eq!(world.on_token(&new.token(Role::Agent, 5), true), None);
    assert_eq!(
        world.on_token(&old.token(Role::Agent, 5), false),
        Some((Role::Agent, 5))
    );
    assert_eq!(
        world.on_token(&new.token(Role::Agent, 5), true),
        Some((Role::Agent, 5))
    );
    let mut new = new;
    new.on_token(&world.token(Role::World, 0), true);
    let att = new.attachment(&cmd, b"c");
    assert_eq!(world.check(&cmd, b"c", Some(&att)), Ok(()));
}

#[test]
fn a_session_trusts_its_own_messages_from_its_claim_on() {
    let k = keys();
    let mut host = trust();
    let state = k.agent_state(AgentId(4));
    host.claim(Role::Agent, 4);
    let att = host.attachment(&state, b"s");
    assert_eq!(host.check(&state, b"s", Some(&att)), Ok(()));
    // Its own token coming back changes nothing.
    assert_eq!(
        host.on_token(&host.token(Role::Agent, 4), true),
        Some((Role::Agent, 4))
    );
}

#[test]
fn tokens_without_a_key_or_with_a_bad_one_are_refused_viz_passes() {
    let k = keys();
    let mut world = trust();
    assert_eq!(world.on_token(&k.alive(Role::Agent, 1), true), None);
    assert_eq!(
        world.on_token(&k.alive(Role::Viz, 1), true),
        Some((Role::Viz, 1))
    );
    assert_eq!(world.on_token("baton/other/alive/agent/1", true), None);
    assert_eq!(world.counters().tokens_refused, 1);
}

#[test]
fn refusals_say_what_they_are() {
    let said: Vec<String> = [
        Refusal::Unsigned,
        Refusal::NotOwner,
        Refusal::NotForUs,
        Refusal::BadTag,
    ]
    .iter()
    .map(Refusal::to_string)
    .collect();
    assert_eq!(
        said,
        [
            "no trust attachment",
            "sent by a session that does not own the key",
            "no tag for this session",
            "a tag that does not verify",
        ]
    );
}

#[test]
fn counters_add_up_by_kind_and_merge_field_by_field() {
    let a = TrustCounters {
        unsigned: 1,
        not_owner: 2,
        not_for_us: 4,
        bad_tag: 8,
        tokens_refused: 16,
        inbox_full: 32,
    };
    assert_eq!(a.messages_refused(), 15);
    let mut total = TrustCounters {
        unsigned: 100,
        not_owner: 200,
        not_for_us: 300,
        bad_tag: 400,
        tokens_refused: 500,
        inbox_full: 600,
    };
    total.merge(&a);
    total.merge(&a);
    assert_eq!(
        total,
        TrustCounters {
            unsigned: 102,
            not_owner: 204,
            not_for_us: 308,
            bad_tag: 416,
            tokens_refused: 532,
            inbox_full: 664,
        }
    );
    assert_eq!(
        a.summary(),
        "15 messages (1 unsigned, 2 from another session's key, 4 not tagged for this one, \
         8 bad tags), 16 tokens; 32 dropped at a full inbox"
    );
}

#[test]
fn a_trust_shows_its_bindings_and_counters_but_no_key() {
    let mut t = trust();
    let token = t.token(Role::World, 0);
    t.on_token(&token, true);
    let shown = format!("{t:?}");
    assert!(
        shown.starts_with("Trust { owners: 1, counters: TrustCounters {"),
        "{shown}"
    );
    let public: String = t.public_key().iter().map(|b| format!("{b:02x}")).collect();
    assert!(!shown.contains(&public[..16]), "{shown}");
}

/// The first refused token is a warning, the next ones debug lines (a
/// flood of rogue tokens must not flood the log); each is counted.
#[test]
fn the_first_refused_token_warns_and_the_rest_are_debug() {
    let mut world = trust();
    let (host, rogue) = (trust(), trust());
    let text = logged(|| {
        world.on_token(&host.token(Role::Agent, 3), true);
        for _ in 0..3 {
            world.on_token(&rogue.token(Role::Agent, 3), true);
        }
    });
    let refused: Vec<&str> = text
        .lines()
        .filter(|l| l.contains("refused token"))
        .collect();
    assert_eq!(refused.len(), 3, "{text}");
    assert!(refused[0].contains("WARN"), "{text}");
    assert!(refused[1..].iter().all(|l| l.contains("DEBUG")), "{text}");
    assert_eq!(world.counters().tokens_refused, 3);
}

/// Events may come from any bound part (agents and the world all put
/// them), never from a session that binds none.
#[test]
fn events_are_taken_from_any_bound_part_only() {
    let k = keys();
    let (mut world, mut host, rogue) = (trust(), trust(), trust());
    let tokens = [world.token(Role::World, 0), host.token(Role::Agent, 3)];
    meet(&mut [&mut world, &mut host], &tokens);
    let payload = b"event".to_vec();
    let from_host = host.attachment(&k.events(), &payload);
    assert_eq!(world.check(&k.events(), &payload, Some(&from_host)), Ok(()));
    let from_rogue = rogue.attachment(&k.events(), &payload);
    assert_eq!(
        world.check(&k.events(), &payload, Some(&from_rogue)),
        Err(Refusal::NotOwner)
    );
    // A listener that binds the host alone takes the host's event too.
    let mut listener = trust();
    host.on_token(&listener.token(Role::Agent, 7), true);
    listener.on_token(&host.token(Role::Agent, 3), true);
    let tagged = host.attachment(&k.events(), &payload);
    assert_eq!(listener.check(&k.events(), &payload, Some(&tagged)), Ok(()));
}

/// The first refused message is a warning, the next ones debug lines.
#[test]
fn the_first_refused_message_warns_and_the_rest_are_debug() {
    let k = keys();
    let mut world = trust();
    let rogue = trust();
    let t = world.token(Role::World, 0);
    world.on_token(&t, true);
    let payload = b"x".to_vec();
    let forged = rogue.attachment(&k.agent_cmd(AgentId(3)), &payload);
    let text = logged(|| {
        for _ in 0..3 {
            let _ = world.check(&k.agent_cmd(AgentId(3)), &payload, Some(&forged));
        }
    });
    let refused: Vec<&str> = text
        .lines()
        .filter(|l| l.contains("refused a message"))
        .collect();
    assert_eq!(refused.len(), 3, "{text}");
    assert!(refused[0].contains("WARN"), "{text}");
    assert!(refused[1..].iter().all(|l| l.contains("DEBUG")), "{text}");
}

/// What `f` logs at debug and above on this thread, as text.
fn logged(f: impl FnOnce()) -> String {
    let lines = test_support::log_lines::LogLines::default();
    let out = lines.clone();
    let subscriber = tracing_subscriber::fmt()
        .with_max_level(tracing::Level::DEBUG)
        .with_ansi(false)
        .without_time()
        .with_writer(move || out.clone())
        .finish();
    tracing::subscriber::with_default(subscriber, f);
    lines.text()
}
