//! What is fuzzed: every decoder of bytes from the network or a file, each
//! with valid seeds and the mutation that suits its format.

use crate::mutate::Mutator;
use ciborium::Value;
use mission_kit::facts::{Fact, FactValue};
use mission_kit::map::Map;
use mission_kit::{AgentId, Facts, Mode, Phase, Pose, Vec2};
use wire::{
    AgentPose, AgentState, Command, Control, Event, EventKind, Keys, PlanAsk, PlanMap, PlanOffer,
    RelayedEstimate, Telemetry, WireMessage, WorldTick,
};

/// How a target's inputs are made from its seeds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// CBOR values, mutated as values and as bytes.
    Cbor,
    /// UTF-8 text, mutated by lines and tokens (and sometimes as bytes).
    Text,
}

/// Decodes one input; `true` when it was accepted. Must not panic.
pub type Decode = Box<dyn Fn(&[u8]) -> bool + Send + Sync>;

/// One decoder under test.
pub struct Target {
    pub name: &'static str,
    pub format: Format,
    pub seeds: Vec<Vec<u8>>,
    pub run: Decode,
}

impl Target {
    /// The `i`-th input of this target from `m` (every input a mutation of
    /// a seed; one in ten a seed spliced with another).
    pub fn input(&self, m: &mut Mutator, i: u64) -> Vec<u8> {
        let seed = &self.seeds[(i as usize) % self.seeds.len()];
        let others: Vec<&[u8]> = self.seeds.iter().map(Vec::as_slice).collect();
        match self.format {
            Format::Cbor if i % 10 != 9 => {
                let value: Value = ciborium::from_reader(seed.as_slice()).expect("seeds are CBOR");
                m.cbor(&value)
            }
            Format::Text if i % 10 != 9 => m
                .text(std::str::from_utf8(seed).expect("seeds are UTF-8"))
                .into_bytes(),
            _ => m.bytes(seed, &others),
        }
    }
}

fn wire<M: WireMessage + 'static>(name: &'static str, seeds: Vec<M>) -> Target {
    Target {
        name,
        format: Format::Cbor,
        seeds: seeds.iter().map(WireMessage::encode).collect(),
        run: Box::new(|b| M::decode(b).is_ok()),
    }
}

fn text(name: &'static str, seeds: &[&str], run: Decode) -> Target {
    Target {
        name,
        format: Format::Text,
        seeds: seeds.iter().map(|s| s.as_bytes().to_vec()).collect(),
        run,
    }
}

const ROBOTARIUM_5: &str = include_str!("../../../missions/robotarium-5.toml");
const SECURING: &str = include_str!("../../../missions/securing-a-building.toml");
const MAP: &str = include_str!("../../../missions/maps/securing-a-building.toml");
const LINE_UP: &str = include_str!("../../../missions/custom-behavior/line-up.toml");
const ZENOH: [&str; 3] = [
    include_str!("../../../deploy/zenoh/client.json5"),
    include_str!("../../../deploy/zenoh/peer.json5"),
    include_str!("../../../deploy/zenoh/router.json5"),
];

fn facts() -> Facts {
    let mut f = Facts::new();
    f.learn(
        "target",
        Fact {
            value: FactValue::Name("north".into()),
            learned_at: 3.5,
            by: AgentId(2),
            tracking: false,
        },
    );
    f.learn(
        "subject",
        Fact {
            value: FactValue::Point([1.0, -2.0]),
            learned_at: 9.0,
            by: AgentId(4),
            tracking: true,
        },
    );
    f
}

fn states() -> Vec<AgentState> {
    let relayed = (1..=4)
        .map(|i| RelayedEstimate {
            id: AgentId(i),
            position: Vec2::new(0.1 * f64::from(i), -0.3),
            velocity: Vec2::new(0.05, 0.0),
            time_measured: 1.25,
            hops: i,
        })
        .collect();
    vec![
        AgentState::default(),
        AgentState {
            id: AgentId(3),
            seq: 120,
            time: 1.2,
            pose: Pose::new(0.5, -0.25, 1.0),
            velocity: Vec2::new(0.1, 0.05),
            phase: Phase {
                k: 1,
                mode: Mode::Execute,
            },
            consensus: 0.75,
            facts: facts(),
            relayed,
            ..AgentState::default()
        },
    ]
}

fn ticks() -> Vec<WorldTick> {
    let poses = (1..=5)
        .map(|i| AgentPose {
            id: AgentId(i),
            pose: Pose::new(f64::from(i) * 0.3, 0.0, 0.5),
        })
        .collect();
    vec![
        WorldTick::default(),
        WorldTick {
            tick: 77,
            time: 0.77,
            poses,
            links: vec![(AgentId(1), AgentId(2)), (AgentId(2), AgentId(5))],
            ..WorldTick::default()
        },
    ]
}

fn commands() -> Vec<Command> {
    vec![
        Command::default(),
        Command {
            id: AgentId(4),
            tick: 9,
            seq: 9,
            control: Control::Unicycle {
                v: 0.1,
                omega: -0.5,
            },
            ..Command::default()
        },
    ]
}

fn telemetry() -> Vec<Telemetry> {
    vec![
        Telemetry::default(),
        Telemetry {
            id: AgentId(2),
            tick: 40,
            rows: 7,
            active: vec!["collision(3)".into(), "connectivity(1)".into()],
            unheard_required: vec![AgentId(5)],
            cell: Some(vec![vec![
                Vec2::new(0.0, 0.0),
                Vec2::new(1.0, 0.0),
                Vec2::new(0.0, 1.0),
            ]]),
            ..Telemetry::default()
        },
    ]
}

fn events() -> Vec<Event> {
    [
        EventKind::PhaseEntered {
            k: 2,
            mode: Mode::Assemble,
            behavior: "rendezvous".into(),
        },
        EventKind::Detection {
            what: "target".into(),
            position: Vec2::new(2.0, 1.0),
        },
        EventKind::AgentLost { id: AgentId(7) },
        EventKind::Note {
            text: "hello".into(),
        },
    ]
    .into_iter()
    .map(|kind| Event {
        time: 4.5,
        agent: AgentId(1),
        kind,
        ..Event::default()
    })
    .collect()
}

fn offers() -> Vec<PlanOffer> {
    vec![PlanOffer {
        version: PlanOffer::VERSION,
        scenario: "securing-a-building".into(),
        file: "missions/securing-a-building.toml".into(),
        text: SECURING.into(),
        maps: vec![PlanMap {
            name: "maps/securing-a-building.toml".into(),
            text: MAP.into(),
        }],
        seed: 3,
        hash: "ab".repeat(32),
    }]
}

fn asks() -> Vec<PlanAsk> {
    vec![
        PlanAsk::default(),
        PlanAsk {
            version: PlanAsk::VERSION,
            part: "agents 1, 2".into(),
            scenario: Some("robotarium-5".into()),
            hash: Some("cd".repeat(32)),
            seed: Some(0),
        },
    ]
}

/// Every target, in a fixed order.
pub fn all() -> Vec<Target> {
    let map = Map::from_toml_str("missions/maps/securing-a-building.toml", MAP)
        .expect("the shipped map parses");
    let keys = Keys::new("demo").expect("a valid swarm name");
    let key_seeds = [
        "baton/demo/agent/3/state",
        "baton/demo/agent/12/cmd",
        "baton/demo/world/tick",
        "baton/demo/alive/agent/4",
        "baton/demo/ready/viz/0",
        "baton/demo/plan",
    ];
    vec![
        wire("AgentState", states()),
        wire("WorldTick", ticks()),
        wire("Command", commands()),
        wire("Telemetry", telemetry()),
        wire("Event", events()),
        wire("PlanOffer", offers()),
        wire("PlanAsk", asks()),
        text(
            "keys",
            &key_seeds,
            Box::new(move |b| std::str::from_utf8(b).is_ok_and(|k| keys.parse(k).is_some())),
        ),
        text(
            "plan",
            &[ROBOTARIUM_5, SECURING, LINE_UP],
            Box::new(move |b| {
                let Ok(text) = std::str::from_utf8(b) else {
                    return false;
                };
                let m = map.clone();
                plan_file::Compiler::new()
                    .compile_with_maps("fuzzed.toml", text, &move |_: &str| Ok(m.clone()))
                    .is_ok()
            }),
        ),
        text(
            "map",
            &[MAP],
            Box::new(|b| {
                std::str::from_utf8(b)
                    .is_ok_and(|t| Map::from_toml_str("fuzzed-map.toml", t).is_ok())
            }),
        ),
        text(
            "zenoh-config",
            &ZENOH,
            Box::new(|b| {
                std::str::from_utf8(b)
                    .is_ok_and(|t| net::NetConfig::default().file_text_to_zenoh(t).is_ok())
            }),
        ),
    ]
}
