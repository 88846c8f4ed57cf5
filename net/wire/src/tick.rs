//! [`WorldTick`]: the world service's physical truth, once per tick.

use super::codec::{WireMessage, first_bad, first_bad_item, first_out_of_range, pose_finite};
use super::sensed::Sensed;
use mission_kit::graph::{Edge, Graph};
use mission_kit::ids::AgentId;
use mission_kit::pose::Pose;
use serde::{Deserialize, Serialize};

/// One step of the simulated world, on `baton/S/world/tick`
/// (schema `baton.WorldTick/v1`).
///
/// What a Python `cbor2.loads` user sees:
///
/// ```text
/// {
///   "version": 1,
///   "tick": 120,
///   "time": 1.2,                       # sim time, s
///   "poses": [{"id": 1, "pose": {"position": [x, y], "heading": theta}}, ...],
///   "links": [[1, 2], [2, 5], ...],    # agents in radio range (and sight)
///   "collisions": {"agent_agent": 0, "agent_wall": 3},  # totals since start
///   # optional, absent when empty: facts the world's sensors taught agents
///   "sensed": [{"agent": 3, "fact": {"name": "target", "value": {"name": "north"}, "tracking": false}}],
///   # optional, absent when false: the world steps on the wall clock
///   "realtime": true
/// }
/// ```
///
/// `links` are pairs of agent ids; the world writes each pair once with the
/// smaller id first, and readers should not rely on it ([`Self::link_graph`]
/// normalises and skips self-loops).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WorldTick {
    pub version: u16,
    pub tick: u64,
    pub time: f64,
    pub poses: Vec<AgentPose>,
    pub links: Vec<(AgentId, AgentId)>,
    pub collisions: CollisionCounters,
    /// Facts the world's sensors taught agents this tick (see
    /// [`super::sensed`]); absent on the wire when empty, so older payloads
    /// decode unchanged.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sensed: Vec<Sensed>,
    /// The world steps on the wall clock, whether or not its agents
    /// answered (a lockstep world waits for them): the agents' states,
    /// telemetry and commands are then superseded by the next tick's, and
    /// travel as `net::Delivery::Latest`. Absent on the wire when false.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub realtime: bool,
}

/// The pose of one robot.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AgentPose {
    pub id: AgentId,
    pub pose: Pose,
}

/// Contacts counted by the world since it started (a contact is counted
/// once when it begins).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct CollisionCounters {
    pub agent_agent: u64,
    pub agent_wall: u64,
}

impl WorldTick {
    /// The pose of agent `id`, if the world has it.
    pub fn pose_of(&self, id: AgentId) -> Option<Pose> {
        // The world publishes its poses in id order: a binary search
        // (a thousand agents each look themselves up every tick), the
        // first of equal ids as a scan would find; a scan for a list in
        // another order.
        let by_id = |p: &AgentPose| p.id;
        match self.poses.binary_search_by_key(&id, by_id) {
            Ok(mut i) => {
                while i > 0 && self.poses[i - 1].id == id {
                    i -= 1;
                }
                Some(self.poses[i].pose)
            }
            Err(_) => self.poses.iter().find(|p| p.id == id).map(|p| p.pose),
        }
    }

    /// The link graph: every posed agent is a node, every link an edge.
    pub fn link_graph(&self) -> Graph {
        let mut g = Graph::empty(self.poses.iter().map(|p| p.id));
        for e in self.links.iter().filter_map(|&(a, b)| Edge::new(a, b)) {
            g.add_edge(e);
        }
        g
    }
}

impl Default for WorldTick {
    fn default() -> Self {
        WorldTick {
            version: Self::VERSION,
            tick: 0,
            time: 0.0,
            poses: Vec::new(),
            links: Vec::new(),
            collisions: CollisionCounters::default(),
            sensed: Vec::new(),
            realtime: false,
        }
    }
}

impl WireMessage for WorldTick {
    const SCHEMA: &'static str = "baton.WorldTick";
    const VERSION: u16 = 1;

    fn version(&self) -> u16 {
        self.version
    }

    fn non_finite_field(&self) -> Option<String> {
        first_bad([("time", self.time.is_finite())])
            .or_else(|| {
                first_bad_item("poses", &self.poses, |p| {
                    (!pose_finite(&p.pose)).then_some("pose")
                })
            })
            .or_else(|| {
                first_bad_item("sensed", &self.sensed, |s| {
                    (!s.fact.is_finite()).then_some("fact.value")
                })
            })
    }

    fn out_of_range_field(&self) -> Option<(String, &'static str)> {
        use crate::codec::{
            COORDINATE_LIMIT, MAX_COORDINATE, TIME_LIMIT, time_within, vec2_within,
        };
        first_out_of_range([("time", time_within(self.time), TIME_LIMIT)]).or_else(|| {
            let bad =
                (self.poses.iter()).position(|p| !vec2_within(&p.pose.position, MAX_COORDINATE))?;
            Some((format!("poses[{bad}].pose"), COORDINATE_LIMIT))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn link_graph_normalises_pairs() {
        let t = WorldTick {
            poses: [1, 2, 3, 4]
                .map(|i| AgentPose {
                    id: AgentId(i),
                    pose: Pose::new(i as f64, 0.0, 0.0),
                })
                .to_vec(),
            links: vec![
                (AgentId(2), AgentId(1)),
                (AgentId(1), AgentId(2)),
                (AgentId(3), AgentId(3)),
            ],
            ..WorldTick::default()
        };
        let g = t.link_graph();
        assert_eq!(g.node_count(), 4);
        assert_eq!(g.edge_count(), 1);
        assert!(g.has_pair(AgentId(1), AgentId(2)));
        assert_eq!(t.pose_of(AgentId(3)).unwrap().position.x, 3.0);
        assert_eq!(t.pose_of(AgentId(9)), None);
    }

    #[test]
    fn nan_pose_is_refused_with_its_index() {
        let mut t = WorldTick::default();
        t.poses.push(AgentPose {
            id: AgentId(1),
            pose: Pose::new(0.0, 0.0, 0.0),
        });
        t.poses.push(AgentPose {
            id: AgentId(2),
            pose: Pose::new(0.0, 0.0, f64::NAN),
        });
        let err = WorldTick::decode(&t.encode()).unwrap_err();
        assert_eq!(
            err.to_string(),
            "baton.WorldTick: field `poses[1].pose` is not a finite number"
        );
    }
}
