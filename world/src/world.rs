//! [`World`]: robots, walls and one tick of physical truth.
//!
//! [`World::new`] validates the config and the starting poses and builds
//! the rapier bodies (see the `physics` module for how). [`World::step`]
//! first moves the teams whose hand-over asks are complete
//! ([`World::ask_hand_over`], [`crate::hand_over`]), then takes each
//! agent's latest command and:
//! 1. limits it for the robot's dynamics ([`crate::command::limit`]),
//!    counting clipped, non-finite and mismatched commands; a robot with no
//!    command this tick stops (and is counted as missing);
//! 2. turns it into a velocity for the tick (a unicycle's exact arc chord)
//!    and steps physics by dt, where contacts stop what pushes into a wall
//!    or another robot;
//! 3. reads the poses, finds contacts, updates the collision counters and
//!    the minimum inter-robot distance, builds the link graph and runs the
//!    sensors, and returns it all as a [`TickReport`].
//!
//! Robots are kept in id order whatever order they were given in, so the
//! same robots and commands give bit-identical reports.

use crate::command::{Command, CommandIssue, limit, unicycle_motion, wrap_angle};
use crate::config::{Dynamics, WorldConfig};
use crate::contacts::{Contact, ContactCounters};
use crate::error::WorldError;
use crate::hand_over::{HandOverStats, HandedOver, complete_groups};
use crate::links::{LinkWork, link_graph_counted};
use crate::physics::{Physics, Touched};
use crate::sensor::{Detection, Sensor, WorldView};
use crate::start::{check_robots, check_start};
use crate::statics::StaticGeometry;
use mission_kit::map::HandOverAsk;
use mission_kit::spatial::closest_pair;
use mission_kit::{AgentId, Graph, Pose, Vec2};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};

/// How many commands of each kind of trouble, in one tick or in total.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct CommandStats {
    /// Over a limit and scaled down.
    pub clipped: u64,
    /// NaN or infinite, replaced by zero.
    pub non_finite: u64,
    /// Wrong kind for the robot's dynamics, replaced by zero.
    pub mismatched: u64,
    /// Robots that got no command (they stop).
    pub missing: u64,
    /// Commands for ids that are not robots of this world (ignored).
    pub unknown_agent: u64,
}

impl CommandStats {
    fn add(&mut self, other: &CommandStats) {
        self.clipped += other.clipped;
        self.non_finite += other.non_finite;
        self.mismatched += other.mismatched;
        self.missing += other.missing;
        self.unknown_agent += other.unknown_agent;
    }
}

/// Everything that happened in one tick.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TickReport {
    /// Ticks stepped so far (0 before the first step).
    pub tick: u64,
    /// Simulated time, tick × dt (s).
    pub time: f64,
    pub poses: BTreeMap<AgentId, Pose>,
    /// The link graph at these poses; every robot is a node.
    pub links: Graph,
    /// Pairs touching at these poses, sorted.
    pub contacts: Vec<Contact>,
    /// What the sensors reported this tick.
    pub detections: Vec<Detection>,
    /// This tick's command trouble.
    pub commands: CommandStats,
    /// Where the mission's subject is (the truth, not a detection), if a
    /// sensor simulates one ([`Sensor::subject`]).
    #[serde(default)]
    pub subject: Option<Vec2>,
    /// Teams handed over at the start of this tick ([`crate::hand_over`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub hand_overs: Vec<HandedOver>,
}

/// Totals since the world started.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WorldCounters {
    pub ticks: u64,
    pub commands: CommandStats,
    pub contacts: ContactCounters,
    /// What the link graphs of the steps cost.
    #[serde(default)]
    pub work: WorldWork,
    #[serde(default)]
    pub hand_overs: HandOverStats,
}

/// The world's geometric work since it started, counted (not timed): what
/// a complexity test holds to linear growth in the number of robots.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct WorldWork {
    /// Robot pairs whose distance was computed for the link graph.
    pub link_pairs_examined: u64,
    /// Line-of-sight ray casts for the link graph.
    pub ray_casts: u64,
}

struct Robot {
    id: AgentId,
    dynamics: Dynamics,
    /// Heading, integrated here in f64 (bodies do not rotate).
    heading: f64,
}

/// The simulated world.
pub struct World {
    config: WorldConfig,
    statics: StaticGeometry,
    physics: Physics,
    /// In id order; index i is body i of `physics`.
    robots: Vec<Robot>,
    index: BTreeMap<AgentId, usize>,
    tick: u64,
    counters: WorldCounters,
    touching: BTreeSet<Contact>,
    sensors: Vec<Box<dyn Sensor>>,
    /// This tick's hand-over asks, taken by the next step.
    asks: BTreeMap<AgentId, HandOverAsk>,
    /// Robots whose agents were lost ([`World::mark_lost`]): bodies that
    /// stand still, which the sensors know are no one's escort.
    lost: BTreeSet<AgentId>,
}

impl World {
    /// Builds a world with `robots` at their starting poses. Fails on an
    /// invalid config, a duplicate id, a non-finite pose, a robot not wholly
    /// inside the arena, inside a building, overlapping a wall or building
    /// edge, or overlapping another robot; the error names the agent.
    pub fn new(config: WorldConfig, robots: &[(AgentId, Pose)]) -> Result<World, WorldError> {
        config.validate()?;
        let statics = StaticGeometry::from_config(&config);
        let sorted = check_robots(&config, &statics, robots)?;

        let positions: Vec<Vec2> = sorted.iter().map(|(_, p)| p.position).collect();
        let physics = Physics::new(&config, &statics, &positions);
        let robots = sorted
            .iter()
            .map(|&(id, pose)| Robot {
                id,
                dynamics: config.dynamics_of(id),
                heading: wrap_angle(pose.heading),
            })
            .collect::<Vec<_>>();
        let index = robots.iter().enumerate().map(|(i, r)| (r.id, i)).collect();
        let mut world = World {
            config,
            statics,
            physics,
            robots,
            index,
            tick: 0,
            counters: WorldCounters::default(),
            touching: BTreeSet::new(),
            sensors: Vec::new(),
            asks: BTreeMap::new(),
            lost: BTreeSet::new(),
        };
        let start = world.contacts();
        world.counters.contacts.record(&BTreeSet::new(), &start);
        world.touching = start.into_iter().collect();
        let d = world.min_robot_distance(&world.poses());
        world.counters.contacts.record_distance(d);
        Ok(world)
    }

    /// Adds a sensor, run every tick after the ones added before it.
    pub fn add_sensor(&mut self, sensor: impl Sensor + 'static) {
        self.sensors.push(Box::new(sensor));
    }

    pub fn config(&self) -> &WorldConfig {
        &self.config
    }

    pub fn geometry(&self) -> &StaticGeometry {
        &self.statics
    }

    /// Ticks stepped so far.
    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.tick as f64 * self.config.dt
    }

    pub fn counters(&self) -> &WorldCounters {
        &self.counters
    }

    /// The robots' ids, in order.
    pub fn agents(&self) -> impl Iterator<Item = AgentId> + '_ {
        self.robots.iter().map(|r| r.id)
    }

    /// Current poses.
    pub fn poses(&self) -> BTreeMap<AgentId, Pose> {
        self.robots
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let p = self.physics.position(i);
                (r.id, Pose::new(p.x, p.y, r.heading))
            })
            .collect()
    }

    /// Whether no wall or building edge cuts the segment from `a` to `b`
    /// (rapier ray cast against the static colliders).
    pub fn line_of_sight(&self, a: Vec2, b: Vec2) -> bool {
        self.physics.line_of_sight(a, b)
    }

    /// The link graph at the given poses under this world's Δ and occlusion.
    pub fn link_graph(&self, poses: &BTreeMap<AgentId, Pose>) -> Graph {
        self.counted_link_graph(poses).0
    }

    /// [`World::link_graph`], and what it cost (no ray cast is counted
    /// without occlusion).
    fn counted_link_graph(&self, poses: &BTreeMap<AgentId, Pose>) -> (Graph, LinkWork) {
        let positions: BTreeMap<AgentId, Vec2> =
            poses.iter().map(|(&id, p)| (id, p.position)).collect();
        if self.config.occlusion {
            link_graph_counted(&positions, self.config.radio_range, |a, b| {
                self.physics.line_of_sight(a, b)
            })
        } else {
            let (graph, work) =
                link_graph_counted(&positions, self.config.radio_range, |_, _| true);
            (
                graph,
                LinkWork {
                    ray_casts: 0,
                    ..work
                },
            )
        }
    }

    /// The state now, as a report without sensor output or command stats
    /// (what agents need before the first tick).
    pub fn snapshot(&self) -> TickReport {
        let poses = self.poses();
        TickReport {
            tick: self.tick,
            time: self.time(),
            links: self.link_graph(&poses),
            poses,
            contacts: self.touching.iter().copied().collect(),
            detections: Vec::new(),
            commands: CommandStats::default(),
            subject: self.subject(),
            hand_overs: Vec::new(),
        }
    }

    /// Records `agent`'s hand-over ask for the next step (the module docs
    /// of [`crate::hand_over`]); a later ask of the same agent replaces it.
    pub fn ask_hand_over(&mut self, agent: AgentId, ask: HandOverAsk) {
        self.asks.insert(agent, ask);
    }

    /// Moves robots to new poses at once, between ticks (what a hand-over
    /// does). Refused with nothing moved if an id is unknown, a pose
    /// breaks a rule of [`World::new`]'s starting poses (finite, inside
    /// the arena, outside buildings, clear of walls), or lands closer than
    /// 2 × radius + [`WorldConfig::hand_over_gap`] to another robot,
    /// moving or not.
    pub fn relocate(&mut self, moves: &[(AgentId, Pose)]) -> Result<(), WorldError> {
        let mut after = self.poses();
        for &(agent, pose) in moves {
            if !self.index.contains_key(&agent) {
                return Err(WorldError::UnknownAgent { agent });
            }
            check_start(&self.config, &self.statics, agent, pose)?;
            after.insert(agent, pose);
        }
        let least = 2.0 * self.config.robot_radius + self.config.hand_over_gap;
        for &(agent, pose) in moves {
            let near = (after.iter())
                .filter(|(other, _)| **other != agent)
                .map(|(other, p)| (*other, (p.position - pose.position).norm()))
                .find(|(_, d)| *d < least);
            if let Some((other, distance)) = near {
                return Err(WorldError::LandsTooClose {
                    agent,
                    other,
                    distance,
                    least,
                });
            }
        }
        for &(agent, pose) in moves {
            let i = self.index[&agent];
            self.physics.set_position(i, pose.position);
            self.robots[i].heading = wrap_angle(pose.heading);
        }
        self.physics.refresh();
        Ok(())
    }

    /// Carries out the complete hand-overs among this tick's asks.
    fn hand_over(&mut self) -> (Vec<HandedOver>, HandOverStats) {
        let asks = std::mem::take(&mut self.asks);
        let mut stats = HandOverStats::default();
        if asks.is_empty() {
            return (Vec::new(), stats);
        }
        let (moves, unknown) = complete_groups(&asks, &self.config.hand_overs, &self.poses());
        stats.unknown_door = unknown;
        let mut done = Vec::new();
        for m in moves {
            match self.relocate(&m.landings) {
                Ok(()) => {
                    stats.done += 1;
                    done.push(HandedOver {
                        building: m.ask.building,
                        inward: m.ask.inward,
                        agents: m.landings.iter().map(|(id, _)| *id).collect(),
                    });
                }
                Err(_) => stats.refused += 1,
            }
        }
        (done, stats)
    }

    /// Advances one tick under `commands` (see the module docs).
    pub fn step(&mut self, commands: &BTreeMap<AgentId, Command>) -> TickReport {
        let dt = self.config.dt;
        let (hand_overs, hand_over_stats) = self.hand_over();
        let mut stats = CommandStats {
            unknown_agent: commands
                .keys()
                .filter(|id| !self.index.contains_key(id))
                .count() as u64,
            ..CommandStats::default()
        };
        for (i, robot) in self.robots.iter_mut().enumerate() {
            let command = match commands.get(&robot.id) {
                Some(c) => *c,
                None => {
                    stats.missing += 1;
                    Command::stop(&robot.dynamics)
                }
            };
            let (command, issue) = limit(&command, &robot.dynamics);
            match issue {
                Some(CommandIssue::Clipped) => stats.clipped += 1,
                Some(CommandIssue::NonFinite) => stats.non_finite += 1,
                Some(CommandIssue::Mismatched) => stats.mismatched += 1,
                None => {}
            }
            let velocity = match command {
                Command::Velocity(u) => u,
                Command::Unicycle { v, omega } => {
                    let (d, turn) = unicycle_motion(robot.heading, v, omega, dt);
                    robot.heading = wrap_angle(robot.heading + turn);
                    d / dt
                }
            };
            self.physics.set_velocity(i, velocity);
        }
        self.physics.step();
        self.tick += 1;

        let poses = self.poses();
        let contacts = self.contacts();
        self.counters.ticks = self.tick;
        self.counters.commands.add(&stats);
        self.counters.hand_overs.add(&hand_over_stats);
        self.counters.contacts.record(&self.touching, &contacts);
        let d = self.min_robot_distance(&poses);
        self.counters.contacts.record_distance(d);
        self.touching = contacts.iter().copied().collect();
        let (links, work) = self.counted_link_graph(&poses);
        self.counters.work.link_pairs_examined += work.pairs_examined;
        self.counters.work.ray_casts += work.ray_casts;
        let detections = self.run_sensors(&poses);
        TickReport {
            tick: self.tick,
            time: self.time(),
            poses,
            links,
            contacts,
            detections,
            commands: stats,
            subject: self.subject(),
            hand_overs,
        }
    }

    /// Marks `id`'s agent lost: its robot is a body that stands still,
    /// and the sensors count it in no escort (a subject does not follow a
    /// robot no one drives).
    pub fn mark_lost(&mut self, id: AgentId) {
        self.lost.insert(id);
    }

    /// The subject's true position, if a sensor simulates one.
    pub fn subject(&self) -> Option<Vec2> {
        self.sensors.iter().find_map(|s| s.subject())
    }

    fn run_sensors(&mut self, poses: &BTreeMap<AgentId, Pose>) -> Vec<Detection> {
        let mut sensors = std::mem::take(&mut self.sensors);
        let physics = &self.physics;
        let los = |a: Vec2, b: Vec2| physics.line_of_sight(a, b);
        let view = WorldView::new(self.tick, self.time(), poses, &self.statics, &los)
            .with_lost(&self.lost);
        let detections = sensors.iter_mut().flat_map(|s| s.sense(&view)).collect();
        self.sensors = sensors;
        detections
    }

    /// Pairs touching now, sorted, each once.
    fn contacts(&self) -> Vec<Contact> {
        let mut out = BTreeSet::new();
        for (i, robot) in self.robots.iter().enumerate() {
            for t in self.physics.touching(i) {
                out.insert(match t {
                    Touched::Robot(j) => Contact::robots(robot.id, self.robots[j].id),
                    Touched::Static(o) => Contact::Obstacle(robot.id, o),
                });
            }
        }
        out.into_iter().collect()
    }

    /// The closest two robots' distance (searched within Δ first, on a
    /// grid: [`mission_kit::spatial::closest_pair`]).
    fn min_robot_distance(&self, poses: &BTreeMap<AgentId, Pose>) -> Option<f64> {
        let p: Vec<Vec2> = poses.values().map(|p| p.position).collect();
        closest_pair(&p, self.config.radio_range).map(|(_, _, d)| d)
    }
}

impl std::fmt::Debug for World {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("World")
            .field("tick", &self.tick)
            .field("agents", &self.agents().collect::<Vec<_>>())
            .field("sensors", &self.sensors.len())
            .field("counters", &self.counters)
            .finish_non_exhaustive()
    }
}
