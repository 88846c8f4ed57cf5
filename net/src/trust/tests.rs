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
