//! Properties shared by all messages: round trips of random contents, and
//! decoding that never panics on anything a network can deliver.

use super::*;
use ciborium::{Value, cbor};
use mission_kit::geometry::Vec2;
use mission_kit::ids::AgentId;
use mission_kit::pose::Pose;
use proptest::prelude::*;

fn cbor_bytes(v: &Value) -> Vec<u8> {
    let mut out = Vec::new();
    ciborium::into_writer(v, &mut out).unwrap();
    out
}

fn finite() -> impl Strategy<Value = f64> {
    prop_oneof![
        prop::num::f64::NORMAL | prop::num::f64::SUBNORMAL | prop::num::f64::ZERO,
        -100.0..100.0f64,
    ]
}

/// A finite number within ±`max` (the wire refuses larger coordinates,
/// speeds and times: `MAX_COORDINATE`, `MAX_SPEED`, `MAX_TIME`).
fn within(max: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        prop::num::f64::SUBNORMAL | prop::num::f64::ZERO,
        -max..=max,
        -100.0..100.0f64,
    ]
    .prop_map(move |x| x.clamp(-max, max))
}

fn time() -> impl Strategy<Value = f64> {
    within(crate::MAX_TIME).prop_map(f64::abs)
}

/// A position (within `MAX_COORDINATE`).
fn vec2() -> impl Strategy<Value = Vec2> {
    (within(crate::MAX_COORDINATE), within(crate::MAX_COORDINATE))
        .prop_map(|(x, y)| Vec2::new(x, y))
}

/// A velocity (within `MAX_SPEED`).
fn speed2() -> impl Strategy<Value = Vec2> {
    (within(crate::MAX_SPEED), within(crate::MAX_SPEED)).prop_map(|(x, y)| Vec2::new(x, y))
}

fn pose() -> impl Strategy<Value = Pose> {
    (vec2(), finite()).prop_map(|(p, h)| Pose::new(p.x, p.y, h))
}

fn id() -> impl Strategy<Value = AgentId> {
    any::<u32>().prop_map(AgentId)
}

fn phase() -> impl Strategy<Value = Phase> {
    (any::<u32>(), any::<bool>())
        .prop_map(|(k, e)| Phase::new(k, if e { Mode::Execute } else { Mode::Assemble }))
}

fn relayed() -> impl Strategy<Value = RelayedEstimate> {
    (id(), vec2(), speed2(), time(), any::<u32>()).prop_map(|(id, position, velocity, t, hops)| {
        RelayedEstimate {
            id,
            position,
            velocity,
            time_measured: t,
            hops,
        }
    })
}

prop_compose! {
    fn agent_state()(
        id in id(), seq in any::<u64>(), time in time(), pose in pose(),
        velocity in speed2(), phase in phase(), consensus in finite(),
        names in prop::collection::btree_map(".{0,8}", ".{0,12}", 0..4),
        when in finite(),
        relayed in prop::collection::vec(relayed(), 0..6),
    ) -> AgentState {
        let mut facts = mission_kit::Facts::new();
        for (name, value) in names {
            facts.learn(name, mission_kit::Fact {
                value: mission_kit::FactValue::Name(value), learned_at: when, by: id, tracking: false,
            });
        }
        AgentState { id, seq, time, pose, velocity, phase, consensus, facts, relayed,
                     ..AgentState::default() }
    }
}

prop_compose! {
    fn world_tick()(
        tick in any::<u64>(), time in time(),
        poses in prop::collection::vec((id(), pose()).prop_map(|(id, pose)| AgentPose { id, pose }), 0..12),
        links in prop::collection::vec((id(), id()), 0..20),
        agent_agent in any::<u64>(), agent_wall in any::<u64>(),
    ) -> WorldTick {
        WorldTick { tick, time, poses, links,
                    collisions: CollisionCounters { agent_agent, agent_wall },
                    ..WorldTick::default() }
    }
}

prop_compose! {
    fn command()(
        id in id(), tick in any::<u64>(), seq in any::<u64>(), unicycle in any::<bool>(),
        u in speed2(), v in within(crate::MAX_SPEED), omega in within(1e3),
    ) -> Command {
        let control = if unicycle { Control::Unicycle { v, omega } } else { Control::Velocity { u } };
        Command { id, tick, seq, control, ..Command::default() }
    }
}

fn event_kind() -> impl Strategy<Value = EventKind> {
    prop_oneof![
        (any::<u32>(), any::<bool>(), ".{0,16}").prop_map(|(k, e, behavior)| {
            EventKind::PhaseEntered {
                k,
                mode: if e { Mode::Execute } else { Mode::Assemble },
                behavior,
            }
        }),
        (".{0,12}", vec2()).prop_map(|(what, position)| EventKind::Detection { what, position }),
        id().prop_map(|id| EventKind::AgentLost { id }),
        ".{0,40}".prop_map(|text| EventKind::Note { text }),
    ]
}

prop_compose! {
    fn event()(time in time(), agent in id(), kind in event_kind()) -> Event {
        Event { time, agent, kind, ..Event::default() }
    }
}

prop_compose! {
    fn telemetry()(
        id in id(), tick in any::<u64>(), rows in any::<u32>(),
        active in prop::collection::vec("(connectivity|collision|wall):[0-9]{1,3}", 0..5),
        solve_ns in any::<u64>(), status in 0usize..3, max_slack in within(1e3).prop_map(f64::abs),
        relaxed in any::<u64>(), braked in any::<u64>(), nominal in speed2(),
        unheard in prop::collection::vec(id(), 0..3),
        cell in prop::option::of(prop::collection::vec(prop::collection::vec(vec2(), 3..6), 1..3)),
    ) -> Telemetry {
        Telemetry {
            id, tick, rows, active, solve_ns, status: FILTER_STATUSES[status].to_owned(),
            max_slack, relaxed, braked, nominal, unheard_required: unheard, cell,
            ..Telemetry::default()
        }
    }
}

prop_compose! {
    fn plan_offer()(
        scenario in "[a-z0-9-]{1,12}", file in ".{0,20}", text in ".{0,200}",
        maps in prop::collection::vec((".{0,10}", ".{0,40}").prop_map(|(name, text)| PlanMap { name, text }), 0..3),
        seed in any::<u64>(), hash in "[0-9a-f]{64}",
    ) -> PlanOffer {
        PlanOffer { version: PlanOffer::VERSION, scenario, file, text, maps, seed, hash }
    }
}

prop_compose! {
    fn plan_ask()(
        part in ".{0,20}", scenario in prop::option::of("[a-z0-9-]{1,12}"),
        hash in prop::option::of("[0-9a-f]{64}"), seed in prop::option::of(any::<u64>()),
    ) -> PlanAsk {
        PlanAsk { version: PlanAsk::VERSION, part, scenario, hash, seed }
    }
}

/// `value` with its `n`-th float (in CBOR order) replaced by `to`; `None`
/// when it has fewer floats.
fn with_float(value: &mut Value, n: usize, to: f64) -> bool {
    fn visit(v: &mut Value, left: &mut usize, to: f64) -> bool {
        match v {
            Value::Float(x) => {
                if *left == 0 {
                    *x = to;
                    return true;
                }
                *left -= 1;
                false
            }
            Value::Array(items) => items.iter_mut().any(|i| visit(i, left, to)),
            Value::Map(entries) => entries.iter_mut().any(|(_, i)| visit(i, left, to)),
            _ => false,
        }
    }
    visit(value, &mut { n }, to)
}

/// `value` with its `n`-th unsigned integer made negative (−1); false when
/// it has fewer.
fn with_negative_count(value: &mut Value, n: usize) -> bool {
    fn visit(v: &mut Value, left: &mut usize) -> bool {
        match v {
            Value::Integer(i) if i128::from(*i) >= 0 => {
                if *left == 0 {
                    *v = Value::Integer((-1).into());
                    return true;
                }
                *left -= 1;
                false
            }
            Value::Array(items) => items.iter_mut().any(|i| visit(i, left)),
            Value::Map(entries) => entries.iter_mut().any(|(_, i)| visit(i, left)),
            _ => false,
        }
    }
    visit(value, &mut { n })
}

/// Poisons one float of `m` (NaN, ±∞, or 1e300: beyond every range the wire
/// accepts) or makes one count negative, and checks the decoder refuses it
/// with the reason the poison calls for, and the counters count it there.
fn refuses_poison<M: WireMessage + std::fmt::Debug>(
    m: &M,
    which: usize,
    poison: u8,
) -> Result<(), TestCaseError> {
    let mut value: Value = ciborium::from_reader(m.encode().as_slice()).unwrap();
    let (changed, reason) = match poison {
        0 => (
            with_float(&mut value, which, f64::NAN),
            DropReason::NonFinite,
        ),
        1 => (
            with_float(&mut value, which, f64::INFINITY),
            DropReason::NonFinite,
        ),
        2 => (with_float(&mut value, which, 1e300), DropReason::OutOfRange),
        _ => (
            with_negative_count(&mut value, which),
            DropReason::WrongShape,
        ),
    };
    if !changed {
        return Ok(());
    }
    let bytes = cbor_bytes(&value);
    let mut c = DecodeCounters::default();
    match M::decode(&bytes) {
        Ok(back) => {
            // A float the wire does not range-check (a heading, a
            // consensus value) may hold 1e300; NaN and ∞ never pass.
            prop_assert_eq!(poison, 2, "accepted {:?}", back);
        }
        Err(e) => {
            // The first integer is the version: a negative one is a
            // version this build does not read.
            let version = poison == 3 && which == 0;
            let expected = if version {
                DropReason::UnsupportedVersion
            } else {
                reason
            };
            prop_assert_eq!(e.reason(), expected, "{}", e);
            prop_assert!(c.decode::<M>(&bytes).is_none());
            prop_assert_eq!((c.received, c.dropped()), (1, 1));
        }
    }
    Ok(())
}

/// Decodes `bytes` as every message type; none may panic.
fn decode_all(bytes: &[u8]) -> [bool; 5] {
    [
        AgentState::decode(bytes).is_ok(),
        Command::decode(bytes).is_ok(),
        WorldTick::decode(bytes).is_ok(),
        Telemetry::decode(bytes).is_ok(),
        Event::decode(bytes).is_ok(),
    ]
}

proptest! {
    #[test]
    fn agent_state_round_trips(s in agent_state()) {
        prop_assert_eq!(AgentState::decode(&s.encode()), Ok(s));
    }

    #[test]
    fn world_tick_round_trips(t in world_tick()) {
        prop_assert_eq!(WorldTick::decode(&t.encode()), Ok(t));
    }

    #[test]
    fn command_round_trips(c in command()) {
        prop_assert_eq!(Command::decode(&c.encode()), Ok(c));
    }

    #[test]
    fn event_round_trips(e in event()) {
        prop_assert_eq!(Event::decode(&e.encode()), Ok(e));
    }

    #[test]
    fn telemetry_round_trips(t in telemetry()) {
        prop_assert_eq!(Telemetry::decode(&t.encode()), Ok(t));
    }

    #[test]
    fn plan_messages_round_trip(o in plan_offer(), a in plan_ask()) {
        prop_assert_eq!(PlanOffer::decode(&o.encode()), Ok(o));
        prop_assert_eq!(PlanAsk::decode(&a.encode()), Ok(a));
    }

    #[test]
    fn poisoned_messages_are_refused_and_counted_by_reason(
        s in agent_state(), t in world_tick(), c in command(), e in event(), m in telemetry(),
        which in 0usize..24, poison in 0u8..4,
    ) {
        refuses_poison(&s, which, poison)?;
        refuses_poison(&t, which, poison)?;
        refuses_poison(&c, which, poison)?;
        refuses_poison(&e, which, poison)?;
        refuses_poison(&m, which, poison)?;
    }

    #[test]
    fn random_bytes_are_always_an_error(bytes in prop::collection::vec(any::<u8>(), 0..512)) {
        prop_assert_eq!(decode_all(&bytes), [false; 5]);
    }

    #[test]
    fn every_truncation_is_an_error(s in agent_state(), t in world_tick()) {
        for bytes in [s.encode(), t.encode()] {
            for cut in 0..bytes.len() {
                prop_assert_eq!(decode_all(&bytes[..cut]), [false; 5], "cut at {}", cut);
            }
        }
    }

    #[test]
    fn corrupted_bytes_never_panic(s in agent_state(), flips in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..8)) {
        let mut bytes = s.encode();
        for (at, byte) in flips {
            let i = at.index(bytes.len());
            bytes[i] ^= byte;
        }
        if let Ok(back) = AgentState::decode(&bytes) {
            prop_assert!(back.check().is_ok());
        }
    }
}

#[test]
fn newer_versions_are_refused() {
    let s = AgentState {
        version: 2,
        ..AgentState::default()
    };
    let err = AgentState::decode(&s.encode()).unwrap_err();
    assert_eq!(
        err,
        DecodeError::UnsupportedVersion {
            schema: "baton.AgentState",
            found: 2,
            supported: 1
        }
    );
    assert_eq!(err.reason(), DropReason::UnsupportedVersion);
    assert!(err.to_string().starts_with("baton.AgentState: version 2"));

    // A newer layout is refused for its version, not its shape.
    let newer = cbor_bytes(&cbor!({"version" => 3, "pose" => "somewhere else"}).unwrap());
    assert!(matches!(
        AgentState::decode(&newer),
        Err(DecodeError::UnsupportedVersion { found: 3, .. })
    ));
    // Beyond u16 and zero are unknown versions too.
    for v in [70_000u64, 0] {
        let mut m: Value = Value::serialized(&Command::default()).unwrap();
        m.as_map_mut().unwrap()[0].1 = Value::Integer(v.into());
        assert_eq!(
            Command::decode(&cbor_bytes(&m)),
            Err(DecodeError::UnsupportedVersion {
                schema: "baton.Command",
                found: v,
                supported: 1
            })
        );
    }
}

#[test]
fn shape_errors_name_the_field() {
    let mut m = Value::serialized(&AgentState::default()).unwrap();
    let entries = m.as_map_mut().unwrap();
    let seq = entries
        .iter_mut()
        .find(|(k, _)| k.as_text() == Some("seq"))
        .unwrap();
    seq.1 = Value::Text("seven".into());
    let err = AgentState::decode(&cbor_bytes(&m)).unwrap_err();
    match &err {
        DecodeError::WrongShape { field, .. } => assert_eq!(field.as_deref(), Some("seq")),
        other => panic!("{other:?}"),
    }
    assert_eq!(
        err.to_string(),
        "baton.AgentState: field `seq`: invalid type: string \"seven\", expected integer"
    );

    // A float field given as an integer (a common Python slip) is named.
    let mut m = Value::serialized(&WorldTick::default()).unwrap();
    m.as_map_mut().unwrap()[2].1 = Value::Integer(1.into());
    let err = WorldTick::decode(&cbor_bytes(&m)).unwrap_err();
    assert_eq!(
        err.to_string(),
        "baton.WorldTick: field `time`: invalid type: integer `1`, expected f64"
    );

    // A missing field is named.
    let mut m = Value::serialized(&Event::default()).unwrap();
    m.as_map_mut()
        .unwrap()
        .retain(|(k, _)| k.as_text() != Some("agent"));
    let err = Event::decode(&cbor_bytes(&m)).unwrap_err();
    assert_eq!(err.to_string(), "baton.Event: field `agent`: missing");

    let no_version = cbor_bytes(&cbor!({"id" => 1}).unwrap());
    assert!(
        Telemetry::decode(&no_version)
            .unwrap_err()
            .to_string()
            .contains("field `version`: missing")
    );

    let err = Event::decode(&cbor_bytes(&Value::Integer(5.into()))).unwrap_err();
    assert_eq!(
        err.to_string(),
        "baton.Event: expected a map, found an integer"
    );
}

#[test]
fn framing_errors() {
    let mut bytes = Command::default().encode();
    bytes.push(0);
    let err = Command::decode(&bytes).unwrap_err();
    assert_eq!(err.reason(), DropReason::Malformed);
    assert!(
        err.to_string()
            .starts_with("baton.Command: not a well-formed CBOR item")
    );

    let err = Command::decode(&bytes[..bytes.len() - 3]).unwrap_err();
    assert!(err.to_string().contains("truncated"), "{err}");

    let deep = [vec![0x81u8; 10_000], vec![0]].concat();
    assert_eq!(
        AgentState::decode(&deep).unwrap_err().reason(),
        DropReason::Malformed
    );

    let huge = vec![0u8; MAX_PAYLOAD_BYTES + 1];
    assert_eq!(
        WorldTick::decode(&huge).unwrap_err().reason(),
        DropReason::TooLarge
    );

    assert_eq!(
        AgentState::decode(&[]).unwrap_err().reason(),
        DropReason::Malformed
    );
}

#[test]
fn schema_strings() {
    assert_eq!(AgentState::schema_string(), "baton.AgentState/v1");
    assert_eq!(Command::schema_string(), "baton.Command/v1");
    assert_eq!(WorldTick::schema_string(), "baton.WorldTick/v1");
    assert_eq!(Telemetry::schema_string(), "baton.Telemetry/v1");
    assert_eq!(Event::schema_string(), "baton.Event/v1");
    assert!(AgentState::check_schema("baton.AgentState/v1").is_ok());
    for bad in [
        "baton.AgentState/v2",
        "baton.AgentState/v0",
        "baton.Command/v1",
        "baton.AgentStateX/v1",
        "",
    ] {
        let err = AgentState::check_schema(bad).unwrap_err();
        assert_eq!(err.reason(), DropReason::WrongSchema, "{bad}");
    }
}

#[test]
fn counters_count_by_reason() {
    let mut c = DecodeCounters::default();
    let good = AgentState::default().encode();
    assert!(c.decode::<AgentState>(&good).is_some());
    assert!(c.decode::<AgentState>(&good[..5]).is_none());
    assert!(
        c.decode::<AgentState>(&Command::default().encode())
            .is_none()
    );
    let nan = AgentState {
        time: f64::NAN,
        ..AgentState::default()
    };
    assert!(c.decode::<AgentState>(&nan.encode()).is_none());
    c.record(&AgentState::check_schema("text/plain"));
    assert_eq!(c.received, 5);
    assert_eq!(c.accepted(), 1);
    assert_eq!(c.dropped(), 4);
    assert_eq!(c.malformed, 1);
    assert_eq!(c.wrong_shape, 1);
    assert_eq!(c.non_finite, 1);
    assert_eq!(c.dropped_for(DropReason::WrongSchema), 1);
    let mut total = DecodeCounters::default();
    total.merge(&c);
    total.merge(&c);
    assert_eq!(total.received, 10);
    assert_eq!(total.dropped(), 8);
}

#[test]
fn every_message_is_a_string_keyed_map() {
    let payloads = [
        AgentState::default().encode(),
        Command::default().encode(),
        WorldTick::default().encode(),
        Telemetry::default().encode(),
        Event::default().encode(),
    ];
    for bytes in payloads {
        let v: Value = ciborium::from_reader(bytes.as_slice()).unwrap();
        let map = v.as_map().unwrap();
        assert!(map.iter().all(|(k, _)| k.is_text()));
        assert_eq!(
            map[0],
            (Value::Text("version".into()), Value::Integer(1.into()))
        );
    }
}

#[test]
fn values_no_robot_can_have_are_refused_and_counted_by_field() {
    use mission_kit::geometry::Vec2;
    let mut c = DecodeCounters::default();
    let far = AgentState {
        pose: mission_kit::Pose::new(1.0e300, 0.0, 0.0),
        ..AgentState::default()
    };
    let e = AgentState::decode(&far.encode()).unwrap_err();
    assert_eq!(e.reason(), DropReason::OutOfRange);
    assert!(e.to_string().contains("`pose`"), "{e}");
    let fast = Command {
        control: Control::Velocity {
            u: Vec2::new(0.0, 4.0e9),
        },
        ..Command::default()
    };
    let e = Command::decode(&fast.encode()).unwrap_err();
    assert!(
        e.to_string().contains("control.u") && e.to_string().contains("100 m/s"),
        "{e}"
    );
    let relayed = AgentState {
        relayed: vec![crate::RelayedEstimate {
            id: mission_kit::AgentId(2),
            position: Vec2::new(0.0, 0.0),
            velocity: Vec2::zeros(),
            time_measured: -5.0,
            hops: 1,
        }],
        ..AgentState::default()
    };
    let e = AgentState::decode(&relayed.encode()).unwrap_err();
    assert!(e.to_string().contains("relayed[0].time_measured"), "{e}");
    let tick = WorldTick {
        time: 2.0e9,
        ..WorldTick::default()
    };
    assert_eq!(
        WorldTick::decode(&tick.encode()).unwrap_err().reason(),
        DropReason::OutOfRange
    );
    // The edges still pass: the largest coordinate and speed there are.
    let edge = AgentState {
        pose: mission_kit::Pose::new(crate::MAX_COORDINATE, -crate::MAX_COORDINATE, 0.0),
        velocity: Vec2::new(crate::MAX_SPEED, 0.0),
        ..AgentState::default()
    };
    assert!(c.decode::<AgentState>(&edge.encode()).is_some());
    assert!(c.decode::<AgentState>(&far.encode()).is_none());
    assert_eq!((c.out_of_range, c.dropped()), (1, 1));
}
