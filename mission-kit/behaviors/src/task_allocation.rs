//! Task allocation: agents to slots (role slots, goal points) by the
//! Hungarian method, then each agent drives to its slot.
//!
//! # The assignment
//! [`assign`] solves the linear assignment problem
//!
//! ```text
//! min over one-to-one a: agents → slots of  Σᵢ ‖xᵢ − y_a(i)‖
//! ```
//!
//! with the Kuhn–Munkres (Hungarian) algorithm (Kuhn, "The Hungarian method
//! for the assignment problem", Naval Research Logistics Quarterly 2, 1955;
//! Munkres, J. SIAM 5, 1957), O(n³), from the `pathfinding` crate
//! (`kuhn_munkres_min`). That implementation needs totally ordered costs,
//! so distances are rounded to integer multiples of a resolution
//! ([`ASSIGNMENT_RESOLUTION`] = 1 µm by default): among assignments whose
//! totals differ by less than about n·resolution any may be chosen.
//!
//! Determinism: agents are taken in ascending [`AgentId`] order and slots in
//! the order given, and the algorithm has no randomness or hashing of its
//! own, so every agent that calls [`assign`] with the same positions (the
//! mission executor passes positions every agent agrees on) gets the same
//! answer, exact ties included (they are resolved by the algorithm's fixed
//! scan order over agents by ascending id and slots as given). With more slots than agents some slots
//! stay empty; with more agents than slots the extra agents get none.
//!
//! Minimising the total distance (not its square) also gives paths that do
//! not cross: two crossing straight moves could swap goals and both get
//! shorter (triangle inequality).
//!
//! # The behavior
//! [`TaskAllocation`] fixes the assignment when it is built and then is a
//! [`GoToGoal`] to the assigned slots: same law, graph and completion;
//! agents without a slot hold and are done.

use super::control::NotPositive;
use super::go_to_goal::{GoToGoal, GoToGoalError};
use mission_kit::behavior::{Behavior, BehaviorContext, Parameter};
use mission_kit::geometry::Vec2;
use mission_kit::graph::Graph;
use mission_kit::ids::AgentId;
use pathfinding::kuhn_munkres::kuhn_munkres_min;
use pathfinding::matrix::Matrix;
use std::collections::BTreeMap;
use thiserror::Error;

/// Default rounding of distances before the assignment (m): 1 µm.
pub const ASSIGNMENT_RESOLUTION: f64 = 1e-6;

/// The largest rounded distance accepted, so that sums of n such costs stay
/// far from i64 overflow (2⁴⁰ resolutions: 1100 km at 1 µm).
const MAX_COST: f64 = (1u64 << 40) as f64;

/// Why an assignment or allocation was refused.
#[derive(Debug, Error, PartialEq)]
pub enum AllocationError {
    #[error("the position of {0} is not a finite point")]
    BadPosition(AgentId),
    #[error("slot {0} is not a finite point")]
    BadSlot(usize),
    #[error("a distance of {distance} m is too large at a resolution of {resolution} m")]
    TooFar { distance: f64, resolution: f64 },
    #[error(transparent)]
    Parameter(#[from] NotPositive),
}

impl From<GoToGoalError> for AllocationError {
    fn from(e: GoToGoalError) -> Self {
        match e {
            GoToGoalError::Parameter(p) => AllocationError::Parameter(p),
            // Goals are slots, checked finite before.
            GoToGoalError::BadGoal(id) => AllocationError::BadPosition(id),
        }
    }
}

/// The result of [`assign`]: each assigned agent's slot index.
#[derive(Clone, Debug, PartialEq)]
pub struct Assignment {
    pub slot_of: BTreeMap<AgentId, usize>,
    /// Σ ‖xᵢ − y_a(i)‖ of the chosen assignment, unrounded (m).
    pub total_distance: f64,
}

impl Assignment {
    /// The agent holding slot `slot`, if any.
    pub fn agent_of(&self, slot: usize) -> Option<AgentId> {
        self.slot_of
            .iter()
            .find(|&(_, &s)| s == slot)
            .map(|(&id, _)| id)
    }
}

/// The minimum-total-distance assignment of `agents` to `slots` (module
/// docs), distances rounded to `resolution` (m; use
/// [`ASSIGNMENT_RESOLUTION`]).
pub fn assign(
    agents: &BTreeMap<AgentId, Vec2>,
    slots: &[Vec2],
    resolution: f64,
) -> Result<Assignment, AllocationError> {
    let resolution = super::control::positive("resolution", resolution)?;
    if let Some((&id, _)) = agents.iter().find(|(_, p)| !super::control::finite(**p)) {
        return Err(AllocationError::BadPosition(id));
    }
    if let Some(k) = slots.iter().position(|p| !super::control::finite(*p)) {
        return Err(AllocationError::BadSlot(k));
    }
    let ids: Vec<AgentId> = agents.keys().copied().collect();
    if ids.is_empty() || slots.is_empty() {
        return Ok(Assignment {
            slot_of: BTreeMap::new(),
            total_distance: 0.0,
        });
    }
    let cost = |i: usize, k: usize| -> Result<i64, AllocationError> {
        let distance = (agents[&ids[i]] - slots[k]).norm();
        let scaled = (distance / resolution).round();
        if scaled > MAX_COST {
            return Err(AllocationError::TooFar {
                distance,
                resolution,
            });
        }
        Ok(scaled as i64)
    };
    let pairs = matching(ids.len(), slots.len(), cost)?;
    let slot_of: BTreeMap<AgentId, usize> = pairs.into_iter().map(|(i, k)| (ids[i], k)).collect();
    let total_distance = slot_of
        .iter()
        .map(|(id, &k)| (agents[id] - slots[k]).norm())
        .sum();
    Ok(Assignment {
        slot_of,
        total_distance,
    })
}

/// The minimum-total-cost one-to-one matching of `a` things to `b` things
/// (Kuhn–Munkres, module docs) with integer costs `cost(i, k)`: the pairs
/// (i, k), one for each of the smaller side. Deterministic: the same costs
/// give the same pairs, ties included.
pub(crate) fn matching<E>(
    a: usize,
    b: usize,
    cost: impl Fn(usize, usize) -> Result<i64, E>,
) -> Result<Vec<(usize, usize)>, E> {
    if a == 0 || b == 0 {
        return Ok(Vec::new());
    }
    // kuhn_munkres needs rows ≤ columns: rows are whichever side is smaller.
    let a_rows = a <= b;
    let (rows, cols) = if a_rows { (a, b) } else { (b, a) };
    let mut data = Vec::with_capacity(rows * cols);
    for r in 0..rows {
        for c in 0..cols {
            data.push(if a_rows { cost(r, c)? } else { cost(c, r)? });
        }
    }
    let matrix = Matrix::from_vec(rows, cols, data).expect("rows × cols entries");
    let (_, row_to_col) = kuhn_munkres_min(&matrix);
    Ok((row_to_col.iter().enumerate())
        .map(|(r, &c)| if a_rows { (r, c) } else { (c, r) })
        .collect())
}

/// Agents to slots by [`assign`], then go-to-goal (module docs).
#[derive(Clone, Debug)]
pub struct TaskAllocation {
    slots: Vec<Vec2>,
    assignment: Assignment,
    drive: GoToGoal,
}

impl TaskAllocation {
    /// Assigns `agents` (positions every agent agrees on) to `slots` and
    /// drives each to its slot at up to `max_speed`, done within `epsilon`,
    /// keeping `graph`.
    pub fn new(
        graph: Graph,
        agents: &BTreeMap<AgentId, Vec2>,
        slots: Vec<Vec2>,
        max_speed: f64,
        epsilon: f64,
    ) -> Result<Self, AllocationError> {
        let assignment = assign(agents, &slots, ASSIGNMENT_RESOLUTION)?;
        let goals = assignment
            .slot_of
            .iter()
            .map(|(&id, &k)| (id, slots[k]))
            .collect();
        let drive = GoToGoal::new(graph, goals, max_speed, epsilon)?;
        Ok(TaskAllocation {
            slots,
            assignment,
            drive,
        })
    }

    pub fn assignment(&self) -> &Assignment {
        &self.assignment
    }

    pub fn slots(&self) -> &[Vec2] {
        &self.slots
    }

    /// The slot index of agent `id`, if it got one.
    pub fn slot_of(&self, id: AgentId) -> Option<usize> {
        self.assignment.slot_of.get(&id).copied()
    }

    /// The go-to-goal that drives agents to their slots.
    pub fn drive(&self) -> &GoToGoal {
        &self.drive
    }
}

impl Behavior for TaskAllocation {
    fn name(&self) -> &str {
        "task-allocation"
    }

    fn required_graph(&self) -> &Graph {
        self.drive.required_graph()
    }

    fn nominal_control(&self, ctx: &BehaviorContext<'_>) -> Vec2 {
        self.drive.nominal_control(ctx)
    }

    fn is_complete(&self, ctx: &BehaviorContext<'_>) -> bool {
        self.drive.is_complete(ctx)
    }

    fn parameters(&self) -> Vec<Parameter> {
        let mut p = self.drive.parameters();
        p.push(Parameter {
            name: "resolution",
            value: ASSIGNMENT_RESOLUTION,
            unit: "m",
            meaning: "distances are rounded to this before the assignment",
        });
        p.push(Parameter {
            name: "total_distance",
            value: self.assignment.total_distance,
            unit: "m",
            meaning: "sum of agent-to-slot distances of the assignment",
        });
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testkit::TestRng;
    use crate::testsim::{Sim, ids};

    fn positions(team: &[AgentId], x: &[Vec2]) -> BTreeMap<AgentId, Vec2> {
        team.iter().copied().zip(x.iter().copied()).collect()
    }

    /// Every permutation of 0..n (n small), for brute force.
    fn permutations(n: usize) -> Vec<Vec<usize>> {
        if n == 0 {
            return vec![vec![]];
        }
        let mut out = Vec::new();
        for p in permutations(n - 1) {
            for k in 0..=p.len() {
                let mut q = p.clone();
                q.insert(k, n - 1);
                out.push(q);
            }
        }
        out
    }

    #[test]
    fn matches_brute_force_on_random_instances() {
        for seed in 0..40 {
            let mut rng = TestRng::new(seed);
            let n = 2 + (seed as usize % 5);
            let team = ids(n as u32);
            let x = rng.spread(n, 2.0, 0.0);
            let slots = rng.spread(n, 2.0, 0.0);
            let a = assign(&positions(&team, &x), &slots, ASSIGNMENT_RESOLUTION).unwrap();
            let best = permutations(n)
                .iter()
                .map(|p| (0..n).map(|i| (x[i] - slots[p[i]]).norm()).sum::<f64>())
                .fold(f64::INFINITY, f64::min);
            assert!(
                (a.total_distance - best).abs() < n as f64 * ASSIGNMENT_RESOLUTION,
                "seed {seed}: {} vs {best}",
                a.total_distance
            );
            let mut used: Vec<usize> = a.slot_of.values().copied().collect();
            used.sort();
            assert_eq!(used, (0..n).collect::<Vec<_>>());
        }
    }

    #[test]
    fn unequal_sides_leave_slots_or_agents_out() {
        let team = ids(3);
        let x = [
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(5.0, 0.0),
        ];
        let two = [Vec2::new(0.9, 0.1), Vec2::new(-0.1, 0.0)];
        let a = assign(&positions(&team, &x), &two, ASSIGNMENT_RESOLUTION).unwrap();
        assert_eq!(a.slot_of.len(), 2);
        assert_eq!(a.slot_of[&AgentId(1)], 1);
        assert_eq!(a.slot_of[&AgentId(2)], 0);
        assert_eq!(a.agent_of(0), Some(AgentId(2)));
        let four = [two[0], two[1], Vec2::new(5.0, 1.0), Vec2::new(9.0, 9.0)];
        let a = assign(&positions(&team, &x), &four, ASSIGNMENT_RESOLUTION).unwrap();
        assert_eq!(a.slot_of[&AgentId(3)], 2);
        assert_eq!(a.agent_of(3), None);
    }

    #[test]
    fn ties_are_broken_the_same_way_every_time() {
        // Four agents on a square's corners, slots on the corners of the
        // same square rotated by 90° about its centre: many optimal answers.
        let team = ids(4);
        let corners = [
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
        ];
        let slots = [corners[1], corners[2], corners[3], corners[0]];
        let first = assign(&positions(&team, &corners), &slots, ASSIGNMENT_RESOLUTION).unwrap();
        // Each agent stays on its corner: total 0.
        assert!(first.total_distance < 1e-12);
        // Same inputs built in another order (a BTreeMap sorts by id).
        let mut shuffled = BTreeMap::new();
        for k in [2usize, 0, 3, 1] {
            shuffled.insert(team[k], corners[k]);
        }
        for _ in 0..5 {
            assert_eq!(
                assign(&shuffled, &slots, ASSIGNMENT_RESOLUTION).unwrap(),
                first
            );
        }
        // An exact tie: two agents on one point, two slots equally far.
        let twins = BTreeMap::from([(AgentId(7), Vec2::zeros()), (AgentId(3), Vec2::zeros())]);
        let pair = [Vec2::new(1.0, 0.0), Vec2::new(-1.0, 0.0)];
        let a = assign(&twins, &pair, ASSIGNMENT_RESOLUTION).unwrap();
        let b = assign(&twins, &pair, ASSIGNMENT_RESOLUTION).unwrap();
        assert_eq!(a, b);
        assert_ne!(a.slot_of[&AgentId(3)], a.slot_of[&AgentId(7)]);
    }

    #[test]
    fn refuses_bad_inputs() {
        let team = BTreeMap::from([(AgentId(1), Vec2::new(f64::NAN, 0.0))]);
        assert_eq!(
            assign(&team, &[Vec2::zeros()], 1e-6).unwrap_err(),
            AllocationError::BadPosition(AgentId(1))
        );
        let team = BTreeMap::from([(AgentId(1), Vec2::zeros())]);
        assert_eq!(
            assign(&team, &[Vec2::zeros(), Vec2::new(0.0, f64::INFINITY)], 1e-6).unwrap_err(),
            AllocationError::BadSlot(1)
        );
        assert!(matches!(
            assign(&team, &[Vec2::new(1e7, 0.0)], 1e-6),
            Err(AllocationError::TooFar { .. })
        ));
        assert!(assign(&team, &[Vec2::zeros()], 0.0).is_err());
        assert!(
            TaskAllocation::new(Graph::empty(ids(1)), &team, vec![Vec2::zeros()], -1.0, 0.01)
                .is_err()
        );
        let empty = assign(&BTreeMap::new(), &[Vec2::zeros()], 1e-6).unwrap();
        assert!(empty.slot_of.is_empty());
    }

    #[test]
    fn six_agents_reach_their_assigned_slots_from_spread_starts() {
        let team = ids(6);
        for seed in 0..25 {
            let mut rng = TestRng::new(300 + seed);
            let x = rng.spread(6, 1.5, 0.1);
            let slots = rng.spread(6, 1.5, 0.1);
            let b = TaskAllocation::new(
                Graph::empty(team.clone()),
                &positions(&team, &x),
                slots.clone(),
                0.2,
                0.01,
            )
            .unwrap();
            let mut sim = Sim::new(&team, x, 0.01, 0.2);
            assert!(sim.run_until_complete(&b, 4000), "seed {seed}");
            for (i, id) in team.iter().enumerate() {
                let k = b.slot_of(*id).unwrap();
                assert!((sim.x[i] - slots[k]).norm() <= 0.01, "seed {seed} {id}");
            }
        }
    }
}
